import math

import numpy as np
import pytest
import torch

from genie_inr.gram import feature_matrix
from genie_inr.model import ReluPE, ReluPEConfig, evaluate_sdf, head_parameters, positional_encoding


def reference_features(model: ReluPE, x: torch.Tensor) -> torch.Tensor:
    """The NeRF-style forward pass written out by hand, in float64."""
    x = x.double()
    e = [x]
    for k in range(model.config.num_frequencies):
        e += [torch.sin(2.0**k * math.pi * x), torch.cos(2.0**k * math.pi * x)]
    enc = torch.cat(e, dim=1)
    h = enc
    for i, layer in enumerate(model.layers):
        if i in model.config.skips:
            h = torch.cat([h, enc], dim=1)
        h = torch.clamp(h @ layer.weight.double().T + layer.bias.double(), min=0.0)
    return h


def test_positional_encoding_of_known_points():
    x = torch.tensor([[0.0, 0.5, 1.0]])
    e = positional_encoding(x, 2)
    assert e.shape == (1, 3 * 5)
    # [x, sin(pi x), cos(pi x), sin(2 pi x), cos(2 pi x)]
    expected = [0, 0.5, 1, 0, 1, 0, 1, 0, -1, 0, 0, 0, 1, -1, 1]
    np.testing.assert_allclose(e.numpy()[0], expected, atol=1e-6)
    assert positional_encoding(x, 0).equal(x)


def test_layer_widths_follow_the_config():
    m = ReluPE(ReluPEConfig(hidden_dim=32, hidden_layers=4, num_frequencies=3, skip_in=(2,), out_dim=2))
    assert [layer.in_features for layer in m.layers] == [21, 32, 32 + 21, 32]
    assert (m.final.in_features, m.final.out_features, m.num_heads) == (32, 2, 2)


def test_features_reproduce_the_output_through_the_last_layer():
    torch.manual_seed(0)
    m = ReluPE(ReluPEConfig(hidden_dim=48, hidden_layers=4, skip_in=(2,), out_dim=2))
    x = torch.rand(500, 3) * 2 - 1
    h = m.features(x)
    torch.testing.assert_close(h.double(), reference_features(m, x), rtol=1e-5, atol=1e-5)
    assert torch.equal(m(x), m.final(h))
    H = feature_matrix(m, x.numpy())
    for k in range(2):
        np.testing.assert_allclose(H @ head_parameters(m, k), evaluate_sdf(m, x.numpy())[:, k], rtol=0, atol=1e-6)


def test_config_round_trip_and_bad_values():
    c = ReluPEConfig(hidden_dim=16, hidden_layers=3, num_frequencies=4, skip_in=(1,), out_dim=3)
    d = c.to_dict()
    assert d["name"] == "relu-pe"
    assert ReluPEConfig.from_dict(d) == c
    with pytest.raises(ValueError, match="frequencies"):
        ReluPEConfig(num_frequencies=-1)
    assert ReluPEConfig(hidden_layers=6).skip_in == (3,) and ReluPEConfig(hidden_layers=1).skip_in == ()
    with pytest.raises(ValueError, match="skip"):
        ReluPEConfig(hidden_layers=3, skip_in=(3,))
