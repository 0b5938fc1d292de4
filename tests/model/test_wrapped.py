import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.edit import EditSession, edited_copy, mode_target
from genie_inr.errors import GenieInputError
from genie_inr.mesh import extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import WrappedModel, evaluate_sdf, head_parameters, trunk_fingerprint, wrap
from genie_inr.shapes import make_shape


class RadialNet(nn.Module):
    """A user's model with features [|x|, x] and a linear head: with w = (1, 0, 0, 0), b = -r, a sphere."""

    def __init__(self, radius: float = 0.5) -> None:
        super().__init__()
        self.head = nn.Linear(4, 1)
        with torch.no_grad():
            self.head.weight.copy_(torch.tensor([[1.0, 0.0, 0.0, 0.0]]))
            self.head.bias.fill_(-radius)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(torch.cat([x.norm(dim=1, keepdim=True), x], dim=1))


def mlp() -> nn.Sequential:
    torch.manual_seed(0)
    return nn.Sequential(nn.Linear(3, 32), nn.Softplus(), nn.Linear(32, 32), nn.Softplus(), nn.Linear(32, 2))


def test_wrapped_features_are_the_input_of_the_last_layer():
    net = mlp()
    model = wrap(net)  # the last nn.Linear
    x = torch.rand(200, 3) * 2 - 1
    torch.testing.assert_close(model.features(x), net[:4](x), rtol=0, atol=0)
    torch.testing.assert_close(model(x), net(x), rtol=0, atol=1e-6)
    assert model.final is net[4] and model.num_heads == 2
    assert isinstance(wrap(net, last_layer="4"), WrappedModel)
    assert wrap(net, last_layer=net[4]).final is net[4]


def test_wrapped_features_come_out_whole_from_several_threads_at_once():
    # host_features runs chunks on several threads, each with its own hook on the same output layer.
    from genie_inr.gram import host_features

    net = mlp()
    X = np.random.default_rng(0).uniform(-1, 1, (20_000, 3))
    H = host_features(wrap(net), X, bias=False, workers=4, chunk_size=512)
    with torch.no_grad():
        expected = net[:4](torch.from_numpy(X.astype(np.float32))).numpy()
    np.testing.assert_allclose(H, expected, rtol=0, atol=1e-6)


def test_a_wrapped_sphere_meshes_measures_and_edits_in_closed_form():
    model = wrap(RadialNet(0.5))
    sphere = make_shape("sphere")  # radius 0.9
    V, F = extract_mesh(model, resolution=48)
    assert np.linalg.norm(V, axis=1) == pytest.approx(0.5, abs=2e-3)
    # Inflate to the 0.9 sphere: y = -0.4 everywhere is in span through the bias column.
    X = np.random.default_rng(0).uniform(-1, 1, (3000, 3))
    session = EditSession(model, X)
    result = session.solve(sphere.signed_distance(X) - session.head_output(0), head=0)
    assert result.diagnostics.relative_residual <= 1e-6
    edited = edited_copy(model, 0, result.delta)
    np.testing.assert_allclose(head_parameters(edited, 0), [1.0, 0.0, 0.0, 0.0, -0.9], atol=1e-6)
    V2, F2 = extract_mesh(edited, resolution=48)
    assert surface_distances(sphere.V, sphere.F, V2, F2, n=5000).chamfer < 0.01
    # The user's module is untouched; the edited copy's trunk has the same fingerprint.
    assert float(model.final.bias.detach()) == pytest.approx(-0.5)
    assert trunk_fingerprint(edited) == trunk_fingerprint(model)
    np.testing.assert_allclose(evaluate_sdf(edited.model, X)[:, 0], sphere.signed_distance(X), atol=1e-6)


def test_an_in_span_edit_of_a_wrapped_mlp_is_recovered():
    model = wrap(mlp())
    X = np.random.default_rng(1).uniform(-1, 1, (2000, 3))
    session = EditSession(model, X)
    y = mode_target(session.H, session.modes, {0: 0.01, 2: -0.02, 5: 0.005})
    result = session.solve(y, head=1)
    assert result.diagnostics.relative_residual <= 1e-6
    edited = edited_copy(model, 1, result.delta)
    change = evaluate_sdf(edited, X) - evaluate_sdf(model, X)
    np.testing.assert_allclose(change[:, 1], y, atol=1e-5)
    np.testing.assert_array_equal(change[:, 0], 0.0)  # the other head is bit-identical


class Residual(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.head = nn.Linear(3, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(x) + x[:, :1] ** 2


class TwiceUsed(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.head = nn.Linear(3, 3)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.head(x))


@pytest.mark.parametrize("after", [nn.Tanh(), nn.ReLU(), nn.Softplus()])
def test_a_nonlinearity_after_the_last_layer_is_refused(after):
    with pytest.raises(GenieInputError, match="not a linear function of the input of its last layer '0.4'"):
        wrap(nn.Sequential(mlp(), after))


def test_other_non_linear_or_malformed_heads_are_refused():
    with pytest.raises(GenieInputError, match="not a linear function"):
        wrap(Residual())
    with pytest.raises(GenieInputError, match="ran 2 times"):
        wrap(TwiceUsed())
    with pytest.raises(GenieInputError, match="not an nn.Linear"):
        wrap(mlp(), last_layer="3")
    with pytest.raises(GenieInputError, match="no submodule 'head'"):
        wrap(mlp(), last_layer="head")
    with pytest.raises(GenieInputError, match="not a submodule"):
        wrap(mlp(), last_layer=nn.Linear(32, 2))
    with pytest.raises(GenieInputError, match="no nn.Linear"):
        wrap(nn.Sequential(nn.Tanh()))
    with pytest.raises(GenieInputError, match="no bias"):
        wrap(nn.Sequential(nn.Linear(3, 8), nn.ReLU(), nn.Linear(8, 1, bias=False)))
    with pytest.raises(GenieInputError, match="expected \\(512, 2\\)"):
        wrap(nn.Sequential(mlp(), nn.Flatten(0)))
    with pytest.raises(GenieInputError, match="torch.nn.Module"):
        wrap("model")  # type: ignore[arg-type]


def test_an_earlier_layer_is_refused_when_layers_follow_it():
    net = nn.Sequential(nn.Linear(3, 8), nn.ReLU(), nn.Linear(8, 8), nn.ReLU(), nn.Linear(8, 8))
    with pytest.raises(GenieInputError, match="not a linear function of the input of its last layer '2'"):
        wrap(net, last_layer="2")
    assert wrap(net).final is net[4]
