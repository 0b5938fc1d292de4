import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import DeepSDF, DeepSDFConfig, WeightNormLinear, evaluate_sdf, head_parameters


def reference_features(model: DeepSDF, x: torch.Tensor) -> torch.Tensor:
    """The DeepSDF decoder written out by hand, in float64: u = [z, x], skip re-injects u."""
    x = x.double()
    u = torch.cat([model.latent.double().expand(len(x), -1), x], dim=1)
    h = u
    for i, layer in enumerate(model.layers):
        if i in model.config.skips:
            h = torch.cat([h, u], dim=1)
        V = layer.direction.double()
        W = layer.scale.double()[:, None] * V / V.norm(dim=1, keepdim=True)
        h = torch.clamp(h @ W.T + layer.bias.double(), min=0.0)
    return h


def test_weight_norm_separates_length_and_direction():
    torch.manual_seed(0)
    layer = WeightNormLinear(5, 7)
    with torch.no_grad():
        layer.scale.fill_(2.5)
        layer.direction.mul_(10.0)  # the direction's length does not matter
    torch.testing.assert_close(layer.weight.norm(dim=1), torch.full((7,), 2.5))
    x = torch.randn(4, 5)
    torch.testing.assert_close(layer(x), x @ layer.weight.T + layer.bias)


def test_default_skip_is_the_middle_layer_and_widths_include_the_code():
    m = DeepSDF(DeepSDFConfig(hidden_dim=32, hidden_layers=6, latent_dim=8))
    assert m.config.skips == (3,)
    assert [layer.direction.shape[1] for layer in m.layers] == [11, 32, 32, 32 + 11, 32, 32]
    assert m.latent.shape == (8,)
    assert DeepSDF(DeepSDFConfig(hidden_layers=1)).config.skips == ()


def test_features_reproduce_the_output_through_the_last_layer():
    torch.manual_seed(0)
    m = DeepSDF(DeepSDFConfig(hidden_dim=40, hidden_layers=4, latent_dim=5, out_dim=2))
    x = torch.rand(500, 3) * 2 - 1
    h = m.features(x)
    torch.testing.assert_close(h.double(), reference_features(m, x), rtol=1e-5, atol=1e-5)
    assert torch.equal(m(x), m.final(h))
    H = feature_matrix(m, x.numpy())
    for k in range(2):
        np.testing.assert_allclose(H @ head_parameters(m, k), evaluate_sdf(m, x.numpy())[:, k], rtol=0, atol=1e-6)


def test_the_latent_code_changes_the_features_and_with_latent_copies():
    torch.manual_seed(0)
    m = DeepSDF(DeepSDFConfig(hidden_dim=16, hidden_layers=4, latent_dim=3))
    x = torch.rand(100, 3)
    other = m.with_latent([1.0, -2.0, 0.5])
    assert torch.equal(other.latent, torch.tensor([1.0, -2.0, 0.5]))
    assert not torch.equal(m.latent, other.latent)  # the original keeps its code
    assert not torch.allclose(other.features(x), m.features(x))
    with pytest.raises(GenieInputError, match="expects"):
        m.with_latent([1.0, 2.0])
    with pytest.raises(GenieInputError, match="NaN"):
        m.with_latent([1.0, np.nan, 0.0])


def test_config_round_trip():
    c = DeepSDFConfig(hidden_dim=16, hidden_layers=5, latent_dim=4, out_dim=2)
    d = c.to_dict()
    assert d["name"] == "deepsdf" and d["skip_in"] == [2]
    assert DeepSDFConfig.from_dict(d).to_dict() == d
    with pytest.raises(ValueError, match="latent"):
        DeepSDFConfig(latent_dim=-1)
