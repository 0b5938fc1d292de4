"""The closed-form edit on every built-in architecture, and a DeepSDF code held fixed through it."""

import numpy as np
import pytest
import torch

from genie_inr.edit import EditSession, edited_copy, mode_target
from genie_inr.gram import feature_matrix
from genie_inr.model import architecture_config, build_model, evaluate_sdf, trunk_fingerprint


def small_model(name: str):
    extra = {"latent_dim": 6} if name == "deepsdf" else {"skip_in": (2,)} if name == "siren" else {}
    torch.manual_seed(0)
    return build_model(architecture_config(name, hidden_dim=32, hidden_layers=4, out_dim=2, **extra))


@pytest.mark.parametrize("name", ["siren", "relu-pe", "deepsdf"])
def test_an_in_span_edit_is_recovered(name):
    model = small_model(name)
    X = np.random.default_rng(0).uniform(-1, 1, (3000, 3))
    session = EditSession(model, X)
    y = mode_target(session.H, session.modes, {1: 0.01, 3: -0.008, 6: 0.008})
    result = session.solve(y, head=1)
    assert result.diagnostics.relative_residual <= 1e-6
    assert result.diagnostics.eta == pytest.approx(1.0, abs=1e-7)  # ridge shrinkage ~1e-12 lambda_1/lambda_k
    edited = edited_copy(model, 1, result.delta)
    change = evaluate_sdf(edited, X) - evaluate_sdf(model, X)
    np.testing.assert_allclose(change[:, 1], y, atol=1e-5)
    np.testing.assert_array_equal(change[:, 0], 0.0)
    assert trunk_fingerprint(edited) == trunk_fingerprint(model)


def test_a_deepsdf_latent_is_held_fixed_through_an_edit():
    model = small_model("deepsdf").with_latent([0.3, -0.1, 0.0, 0.2, 0.5, -0.4])
    X = np.random.default_rng(1).uniform(-1, 1, (2000, 3))
    session = EditSession(model, X)
    result = session.solve(np.full(len(X), -0.05), head=0)  # an offset: in span through the bias
    assert result.diagnostics.relative_residual <= 1e-6
    edited = edited_copy(model, 0, result.delta)
    assert torch.equal(edited.latent, model.latent)
    for a, b in zip(edited.layers.parameters(), model.layers.parameters(), strict=True):
        assert torch.equal(a, b)
    np.testing.assert_array_equal(feature_matrix(edited, X), session.H)  # the features of *that* code
    np.testing.assert_allclose(evaluate_sdf(edited, X)[:, 0] - evaluate_sdf(model, X)[:, 0], -0.05, atol=1e-6)
    # The edit is one of the decoder for that code: another code gives other features.
    other = edited.with_latent(np.zeros(6))
    assert not np.allclose(feature_matrix(other, X), session.H)
