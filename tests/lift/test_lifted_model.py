"""Lifting is exact: the lifted model is the trained model, in float32 and float64, head by head."""

import numpy as np
import pytest
import torch

import genie_inr as gi
from genie_inr.checkpoint import bundled_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.lift import LiftedModel, lift
from genie_inr.model import EditableModel, head_parameters, trunk_fingerprint


def _uniform(n: int, seed: int, low: float = -1.0, high: float = 1.0, dtype=torch.float32) -> torch.Tensor:
    return torch.from_numpy(np.random.default_rng(seed).uniform(low, high, (n, 3))).to(dtype)


@pytest.mark.parametrize(("cells", "degree"), [(4, 2), (4, 3)])
def test_lift_is_exact_in_float32_at_1e5_points(closed_form_model, cells, degree):
    lifted = lift(closed_form_model, cells, degree)
    x = _uniform(100_000, cells, -1.1, 1.1)
    with torch.no_grad():
        difference = (lifted(x) - closed_form_model(x)).abs().max().item()
    assert difference <= 1e-6


def test_lift_is_exact_in_float64_at_1e5_points(tiny_model):
    model = tiny_model.double()
    lifted = lift(model, 5, 3)
    x = _uniform(100_000, 7, dtype=torch.float64)
    with torch.no_grad():
        difference = (lifted(x) - model(x)).abs().max().item()
    assert lifted.final.weight.dtype == torch.float64
    assert difference <= 1e-12


@pytest.mark.parametrize(("name", "cells", "degree"), [("bunny", 3, 2), ("double-torus", 5, 3)])
def test_lift_of_a_bundled_model_is_exact(name, cells, degree):
    model = gi.load_checkpoint(bundled_checkpoint(name)).model
    lifted = lift(model, cells, degree)
    x = _uniform(20_000, 3)
    with torch.no_grad():
        assert (lifted(x) - model(x)).abs().max().item() <= 1e-6


def test_forward_equals_the_last_layer_of_the_features(closed_form_model):
    lifted = lift(closed_form_model, 4, 3)
    with torch.no_grad():
        lifted.final.weight.normal_(generator=torch.Generator().manual_seed(0))  # every w_k different
        lifted.final.bias.fill_(0.25)
        x = _uniform(3000, 1, -1.2, 1.2)
        dense = lifted.final(lifted.features(x))
        assert (lifted(x) - dense).abs().max().item() <= 1e-4 * dense.abs().max().item()


def test_each_head_holds_the_trained_head_in_every_function(closed_form_model):
    lifted = lift(closed_form_model, 3)
    assert isinstance(lifted, EditableModel) and isinstance(lifted, LiftedModel)
    assert lifted.num_heads == 2 and lifted.final.in_features == 27 * 65
    for head in range(2):
        W = lifted.function_weights(head)
        assert W.shape == (27, 65)
        assert np.array_equal(W, np.tile(head_parameters(closed_form_model, head), (27, 1)))
    assert float(lifted.final.bias.detach().abs().max()) == 0.0


def test_lifted_features_are_the_kronecker_product_of_psi_and_the_base_features(tiny_model):
    lifted = lift(tiny_model, 3, 2)
    x = _uniform(50, 2)
    with torch.no_grad():
        H = lifted.features(x).numpy().astype(np.float64)
        h = tiny_model.features(x).numpy().astype(np.float64)
    psi = lifted.partition.dense_values(x.numpy())
    a = np.concatenate([h, np.ones((50, 1))], axis=1)
    expected = np.stack([np.kron(psi[i], a[i]) for i in range(50)])
    assert H.shape == (50, 27 * 17)
    assert np.abs(H - expected).max() <= 1e-6


def test_gradients_flow_through_the_lifted_model(closed_form_model):
    lifted = lift(closed_form_model, 4)
    x = _uniform(200, 4, -0.9, 0.9).requires_grad_(True)
    y = _uniform(200, 4, -0.9, 0.9).requires_grad_(True)
    (g_lifted,) = torch.autograd.grad(lifted(x)[:, 0].sum(), x)
    (g_model,) = torch.autograd.grad(closed_form_model(y)[:, 0].sum(), y)
    assert torch.allclose(x, y)
    assert (g_lifted - g_model).abs().max().item() <= 1e-4 * g_model.abs().max().item()


def test_lift_copies_the_model_and_keeps_its_training_mode(tiny_model):
    lifted = lift(tiny_model.eval(), 3)
    with torch.no_grad():
        tiny_model.final.weight.add_(1.0)
    assert not lifted.training
    assert not torch.equal(lifted.base.final.weight, tiny_model.final.weight)


def test_the_fingerprint_tells_partitions_apart_and_survives_an_edit(tiny_model):
    a, b, c = lift(tiny_model, 3, 2), lift(tiny_model, 4, 2), lift(tiny_model, 4, 3)
    assert len({trunk_fingerprint(a), trunk_fingerprint(b), trunk_fingerprint(c)}) == 3
    edited = gi.edited_copy(a, 0, np.ones(a.final.in_features), bias=False)
    assert trunk_fingerprint(edited) == trunk_fingerprint(a)


def test_lifting_a_lifted_model_or_a_non_module_is_refused(tiny_model):
    with pytest.raises(GenieInputError, match="already lifted"):
        lift(lift(tiny_model, 3), 4)
    with pytest.raises(GenieInputError):
        lift(object(), 3)  # type: ignore[arg-type]
    with pytest.raises(GenieInputError):
        lift(tiny_model, 2, 2)
