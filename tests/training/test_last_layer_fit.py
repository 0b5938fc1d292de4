"""The closed-form last layer: the least-squares solution on the trunk's features, for every head at once."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import Siren, SirenConfig, evaluate_sdf
from genie_inr.training.last_layer_fit import (
    ProjectedLastLayer,
    fit_last_layer,
    least_squares_last_layer,
    solve_last_layer_equations,
)


@pytest.fixture()
def small_siren() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=24, hidden_layers=3, skip_in=(2,), out_dim=2, w0=10.0, w0_hidden=10.0))


def _points_and_targets(n: int = 3000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    X = np.random.default_rng(seed).uniform(-1, 1, (n, 3))
    Y = np.stack([np.linalg.norm(X, axis=1) - 0.6, X[:, 0] ** 2 + X[:, 1] - 0.2], axis=1)
    return X, Y


def test_fit_last_layer_is_numpy_lstsq_on_the_features_for_every_head(small_siren):
    X, Y = _points_and_targets()
    W, b = fit_last_layer(small_siren, torch.from_numpy(X.astype(np.float32)), torch.from_numpy(Y), ridge=0.0)
    H = feature_matrix(small_siren, X)  # (N, D + 1), the bias column last
    expected, *_ = np.linalg.lstsq(H, Y, rcond=None)  # (D + 1, K)
    np.testing.assert_allclose(W.numpy(), expected[:-1].T, rtol=1e-6, atol=1e-8 * np.abs(expected).max())
    np.testing.assert_allclose(b.numpy(), expected[-1], rtol=1e-6, atol=1e-8 * np.abs(expected).max())
    # written into the model, rounded once to float32: the model's output is the least-squares fit
    np.testing.assert_allclose(evaluate_sdf(small_siren, X), H @ expected, atol=1e-5)


def test_each_head_gets_the_solution_it_would_get_alone(small_siren):
    X, Y = _points_and_targets()
    h = small_siren.features(torch.from_numpy(X.astype(np.float32))).detach()
    W, b = least_squares_last_layer(h, torch.from_numpy(Y), ridge=1e-6)
    for k in range(2):
        Wk, bk = least_squares_last_layer(h, torch.from_numpy(Y[:, k : k + 1]), ridge=1e-6)
        torch.testing.assert_close(W[k], Wk[0], rtol=1e-10, atol=1e-12)
        torch.testing.assert_close(b[k], bk[0], rtol=1e-10, atol=1e-12)


def test_the_ridge_is_relative_to_the_mean_eigenvalue_of_the_gram(small_siren):
    X, Y = _points_and_targets()
    h = small_siren.features(torch.from_numpy(X.astype(np.float32))).detach()
    W, b = least_squares_last_layer(h, torch.from_numpy(Y), ridge=0.1)
    H = feature_matrix(small_siren, X)
    G = H.T @ H
    theta = np.linalg.solve(G + 0.1 * np.trace(G) / len(G) * np.eye(len(G)), H.T @ Y)
    np.testing.assert_allclose(W.numpy(), theta[:-1].T, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b.numpy(), theta[-1], rtol=1e-9, atol=1e-12)


def test_a_rank_deficient_sample_without_ridge_gets_the_minimum_norm_solution():
    h = torch.zeros(50, 4, dtype=torch.float64)
    h[:, 0] = torch.linspace(-1, 1, 50, dtype=torch.float64)
    h[:, 1] = h[:, 0]  # a repeated column: the Gram is singular
    Y = (3.0 * h[:, :1]) + 1.0
    W, b = least_squares_last_layer(h, Y, ridge=0.0)
    np.testing.assert_allclose(W.numpy(), [[1.5, 1.5, 0.0, 0.0]], atol=1e-9)
    np.testing.assert_allclose(b.numpy(), [1.0], atol=1e-9)


def test_bad_inputs_are_input_errors():
    with pytest.raises(GenieInputError, match="as many rows"):
        least_squares_last_layer(torch.zeros(5, 3), torch.zeros(4, 1))
    with pytest.raises(GenieInputError, match="ridge"):
        solve_last_layer_equations(torch.eye(3, dtype=torch.float64), torch.ones(3, 1, dtype=torch.float64), -1.0)
    with pytest.raises(GenieInputError, match="memory"):
        ProjectedLastLayer(torch.nn.Linear(3, 1), 0.0, memory=1.0)


def test_projection_returns_the_batch_fit_writes_it_and_lets_gradients_reach_the_trunk(small_siren):
    X, Y = _points_and_targets(500)
    x, y = torch.from_numpy(X.astype(np.float32)), torch.from_numpy(Y.astype(np.float32))
    small_siren.final.requires_grad_(False)
    projection = ProjectedLastLayer(small_siren.final, ridge=0.0)
    h = small_siren.features(x)
    pred = projection.sdf(h, y)
    W, b = least_squares_last_layer(h.detach(), y)
    assert torch.equal(small_siren.final.weight, W.float()) and torch.equal(small_siren.final.bias, b.float())
    torch.testing.assert_close(pred.detach(), small_siren(x).detach(), rtol=0, atol=1e-6)
    ((pred - y) ** 2).mean().backward()
    first = small_siren.layers[0].linear.weight
    assert first.grad is not None and bool(first.grad.abs().sum() > 0) and small_siren.final.weight.grad is None


def test_projection_with_memory_solves_the_decayed_sum_of_the_normal_equations(small_siren):
    X, Y = _points_and_targets(800)
    x, y = torch.from_numpy(X.astype(np.float32)), torch.from_numpy(Y.astype(np.float32))
    projection = ProjectedLastLayer(small_siren.final, ridge=0.0, memory=0.5)
    with torch.no_grad():
        h1, h2 = small_siren.features(x[:400]), small_siren.features(x[400:])
    projection.sdf(h1, y[:400])
    projection.sdf(h2, y[400:])
    H1, H2 = feature_matrix(small_siren, X[:400]), feature_matrix(small_siren, X[400:])
    G = 0.5 * H1.T @ H1 + H2.T @ H2
    theta = np.linalg.solve(G, 0.5 * H1.T @ Y[:400].astype(np.float32) + H2.T @ Y[400:].astype(np.float32))
    np.testing.assert_allclose(small_siren.final.weight.detach().numpy(), theta[:-1].T, rtol=1e-4, atol=1e-5)
