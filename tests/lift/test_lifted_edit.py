"""Existing edit paths run on a lifted model; the lifted session solves the same problem, block-sparsely."""

import numpy as np
import pytest

from genie_inr.edit import EditSession, edited_copy
from genie_inr.lift import LIFTED_EDIT_BIAS, LiftedEditSession, lift, lifted_features
from genie_inr.model import evaluate_sdf


@pytest.fixture()
def lifted(tiny_model):
    return lift(tiny_model, 3, 2)


@pytest.fixture(scope="module")
def samples():
    return np.random.default_rng(0).uniform(-1, 1, (2000, 3))


def test_an_in_span_raw_target_is_realized_by_the_plain_edit_session(lifted, samples):
    """y = H' v for a v that changes only the corner function k = 0: the edit recovers it at the samples."""
    session = EditSession(lifted, samples, bias=LIFTED_EDIT_BIAS, ridge=1e-12)
    v = np.zeros(lifted.final.in_features)
    v[: lifted.function_dim] = np.random.default_rng(1).normal(scale=0.05, size=lifted.function_dim)
    y = lifted_features(lifted, samples).matvec(v)
    result = session.solve(y, head=1)
    edited = edited_copy(lifted, 1, result.delta, bias=LIFTED_EDIT_BIAS)
    change = evaluate_sdf(edited, samples) - evaluate_sdf(lifted, samples)
    assert result.diagnostics.dim == 27 * 17 and result.diagnostics.eta >= 1 - 1e-6
    assert np.abs(change[:, 1] - y).max() <= 1e-4 * np.abs(y).max()
    assert np.array_equal(change[:, 0], np.zeros(len(samples)))  # the other head is bit-identical


def test_lifted_session_equals_the_plain_session_on_a_lifted_model(lifted, samples):
    """The same ridge problem: the plain session's H' is the model's float32 kron features, the lifted one's float64."""
    y = 0.02 * np.exp(-20 * np.sum((samples - [0.5, 0.3, -0.2]) ** 2, axis=1))
    plain = EditSession(lifted, samples, bias=LIFTED_EDIT_BIAS, ridge=1e-6, method="cholesky")
    session = LiftedEditSession(lifted, samples, ridge=1e-6)
    p, result = plain.solve(y, head=0), session.solve(y, head=0)
    fit_plain, fit = plain.H @ p.delta, session.features.matvec(result.delta)
    assert np.abs(fit - fit_plain).max() <= 1e-5 * np.abs(fit_plain).max()
    assert np.linalg.norm(result.delta - p.delta) <= 1e-3 * np.linalg.norm(p.delta)
    d, e = result.diagnostics, p.diagnostics
    assert d.eta == pytest.approx(e.eta, rel=1e-5) and d.gamma == pytest.approx(e.gamma, rel=1e-5)
    assert d.relative_residual == pytest.approx(e.relative_residual, rel=1e-4)
    assert d.dim == e.dim == 27 * 17 and d.method == "cholesky"


def test_a_local_target_beats_the_plain_model_and_leaves_empty_functions_alone(tiny_model):
    """Samples only in x < 0: the functions of the last B-spline in x (support x > 0) keep their weights."""
    lifted = lift(tiny_model, 4, 2)
    X = np.random.default_rng(2).uniform(-1, 1, (3000, 3))
    X[:, 0] = -np.abs(X[:, 0])
    y = 0.03 * np.exp(-30 * np.sum((X - [-0.6, 0.4, 0.1]) ** 2, axis=1))
    session = LiftedEditSession(lifted, X)
    result = session.solve(y, head=0)
    delta = result.delta.reshape(4, 4, 4, lifted.function_dim)
    assert np.all(delta[3] == 0.0)
    edited = edited_copy(lifted, 0, result.delta, bias=LIFTED_EDIT_BIAS)
    far = np.random.default_rng(3).uniform(-1, 1, (500, 3))
    far[:, 0] = 1.0  # only the last B-spline in x is nonzero on this face
    assert np.array_equal(evaluate_sdf(edited, far), evaluate_sdf(lifted, far))
    plain = EditSession(tiny_model, X, ridge=1e-12).solve(y, head=0)
    assert result.diagnostics.relative_residual < plain.diagnostics.relative_residual


def test_head_output_at_the_samples_is_the_model(lifted, samples):
    session = LiftedEditSession(lifted, samples)
    assert np.abs(session.head_output(1) - evaluate_sdf(lifted, samples)[:, 1]).max() <= 1e-5


def test_the_plain_session_with_a_bias_column_runs_and_fits_the_same_values(lifted, samples):
    """bias=True adds a column of ones that duplicates sum_k psi_k: the Gram is singular, the fit nearly the same."""
    y = 0.01 * np.sin(4 * samples[:, 1])
    with_bias = EditSession(lifted, samples, bias=True, ridge=1e-10).solve(y, head=0)
    without = EditSession(lifted, samples, bias=False, ridge=1e-10).solve(y, head=0)
    assert with_bias.delta.shape == (27 * 17 + 1,)
    assert with_bias.diagnostics.eta == pytest.approx(without.diagnostics.eta, rel=1e-4)  # the ridges differ a little
