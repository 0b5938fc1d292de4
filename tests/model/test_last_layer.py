import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.model import (
    ARCHITECTURES,
    EditableModel,
    Siren,
    SirenConfig,
    architecture_config,
    build_model,
    head_parameters,
    last_layer,
    trunk_fingerprint,
    with_head_parameters,
)


@pytest.fixture()
def model() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=3))


def test_with_head_parameters_is_the_inverse_of_head_parameters(model):
    theta = np.random.default_rng(0).normal(size=17)
    edited = with_head_parameters(model, 1, theta)
    np.testing.assert_allclose(head_parameters(edited, 1), theta, rtol=1e-7, atol=1e-7)  # float32 rounding
    np.testing.assert_array_equal(head_parameters(edited, 1), head_parameters(edited, 1).astype(np.float32))
    for h in (0, 2):  # other heads, the trunk and the original are untouched
        np.testing.assert_array_equal(head_parameters(edited, h), head_parameters(model, h))
    assert trunk_fingerprint(edited) == trunk_fingerprint(model)
    assert not np.allclose(head_parameters(model, 1), theta)
    # Round trip: a model's own parameters give a bit-identical copy.
    same = with_head_parameters(model, 2, head_parameters(model, 2))
    assert torch.equal(same.final.weight, model.final.weight) and torch.equal(same.final.bias, model.final.bias)


def test_without_bias_the_bias_is_kept(model):
    w = np.zeros(16)
    edited = with_head_parameters(model, 0, w, bias=False)
    assert torch.equal(edited.final.bias, model.final.bias)
    assert not torch.any(edited.final.weight[0])
    np.testing.assert_array_equal(head_parameters(edited, 0, bias=False), w)


def test_bad_heads_and_parameters_are_refused(model):
    with pytest.raises(GenieInputError, match="head 3 out of range: the model has 3 heads"):
        head_parameters(model, 3)
    with pytest.raises(GenieInputError, match="head -1 out of range"):
        with_head_parameters(model, -1, np.zeros(17))
    with pytest.raises(GenieInputError, match="16 entries, expected 17"):
        with_head_parameters(model, 0, np.zeros(16))
    with pytest.raises(GenieInputError, match="NaN or Inf"):
        with_head_parameters(model, 0, np.full(17, np.nan))
    with pytest.raises(GenieInputError, match="no linear last layer"):
        last_layer(nn.Sequential(nn.Linear(3, 4)))


@pytest.mark.parametrize("name", sorted(ARCHITECTURES))
def test_built_in_models_satisfy_the_protocol(name):
    torch.manual_seed(0)
    model = build_model(architecture_config(name, hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2))
    assert isinstance(model, EditableModel)
    assert not isinstance(nn.Linear(3, 1), EditableModel)
    # What the protocol promises: features (n, D) whose last layer is every head, f_k(x) = [h(x); 1] . theta_k.
    x = torch.from_numpy(np.random.default_rng(0).uniform(-1, 1, size=(64, 3))).float()
    with torch.no_grad():
        h, f = model.features(x), model(x)
    assert h.shape == (64, model.final.in_features) and f.shape == (64, 2)
    H1 = np.c_[h.double().numpy(), np.ones(64)]
    for k in range(2):
        np.testing.assert_allclose(f[:, k].double().numpy(), H1 @ head_parameters(model, k), rtol=0, atol=1e-6)
