import math

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.model import Siren, SirenConfig, evaluate_sdf, head_parameters


def reference_features(model: Siren, x: torch.Tensor) -> torch.Tensor:
    """The authors' forward pass, written out by hand."""
    h = x
    for i, layer in enumerate(model.layers):
        if i == 4:
            h = torch.cat([h, x], dim=-1) / math.sqrt(2.0)
        h = torch.sin(30.0 * (h @ layer.linear.weight.T + layer.linear.bias))
    return h


def test_default_is_the_authors_architecture():
    torch.manual_seed(0)
    m = Siren()
    assert len(m.layers) == 8
    widths = [layer.linear.in_features for layer in m.layers]
    assert widths == [3, 128, 128, 128, 128 + 3, 128, 128, 128]
    assert all(layer.linear.out_features == 128 for layer in m.layers)
    assert all(layer.w0 == 30.0 for layer in m.layers)
    assert m.final.in_features == 128 and m.final.out_features == 1
    x = torch.rand(64, 3) * 2 - 1
    torch.testing.assert_close(m.features(x), reference_features(m, x), rtol=0, atol=0)


def test_skip_scale_is_one_over_sqrt_two():
    torch.manual_seed(0)
    m = Siren()
    x = torch.rand(32, 3) * 2 - 1
    captured = {}

    def capture(module, inputs, output):
        captured["in"] = inputs[0]

    m.layers[4].linear.register_forward_hook(capture)
    h = x
    for layer in m.layers[:4]:
        h = layer(h)
    m.features(x)
    torch.testing.assert_close(captured["in"], torch.cat([h, x], dim=-1) / math.sqrt(2.0), rtol=0, atol=0)


def test_output_is_linear_in_the_features():
    torch.manual_seed(1)
    m = Siren(SirenConfig(out_dim=3))
    x = torch.rand(50, 3)
    out = m(x)
    torch.testing.assert_close(out, m.features(x) @ m.final.weight.T + m.final.bias, rtol=0, atol=0)
    theta = torch.from_numpy(head_parameters(m, 2)).float()
    torch.testing.assert_close(out[:, 2], m.features(x) @ theta[:-1] + theta[-1])
    with pytest.raises(GenieInputError, match="out of range"):
        head_parameters(m, 3)


def test_siren_initialization_bounds():
    torch.manual_seed(0)
    m = Siren()
    assert m.layers[0].linear.weight.abs().max() <= 1.0 / 3.0
    bound = math.sqrt(6.0 / 128) / 30.0
    assert m.layers[1].linear.weight.abs().max() <= bound
    assert m.layers[1].linear.weight.abs().max() > 0.9 * bound


def test_configurable_architecture():
    m = Siren(SirenConfig(hidden_dim=32, hidden_layers=5, skip_in=(2, 3), out_dim=2, w0=20.0))
    assert [layer.linear.in_features for layer in m.layers] == [3, 32, 35, 35, 32]
    assert m.layers[0].w0 == 20.0
    assert m(torch.zeros(4, 3)).shape == (4, 2)
    with pytest.raises(ValueError):
        SirenConfig(skip_in=(0,))
    assert SirenConfig.from_dict(m.config.to_dict()) == m.config


def test_batched_evaluation_matches_one_pass(tiny_model):
    X = np.random.default_rng(0).uniform(-1, 1, size=(1000, 3))
    full = tiny_model(torch.from_numpy(X.astype(np.float32))).detach().double().numpy()
    np.testing.assert_array_equal(evaluate_sdf(tiny_model, X, batch_size=97), full)
