"""Each baseline, on a trained `test`-preset sphere, moves the surface toward a slightly shrunk sphere."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genie_inr.baselines import (
    EDIT_METHODS,
    BoundaryTarget,
    MethodSettings,
    PointValues,
    SurfacePoints,
    boundary_sensitivity_update,
    boundary_target,
    edit_with_method,
    fine_tune_all_parameters,
    fine_tune_last_layer,
    fine_tune_last_layer_loop,
    sdf_and_gradient,
    zero_level_set_points,
)
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.mesh import extract_mesh, grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.training import fit_sdf, resolve_fit_config

SHRUNK = 0.85  # the target sphere's radius; the trained one has 0.9


def _shrunk_sdf(X):
    return np.linalg.norm(np.asarray(X, dtype=np.float64), axis=1) - SHRUNK


@pytest.fixture(scope="module")
def sphere_model():
    fit = fit_sdf(
        [make_shape("sphere")],
        resolve_fit_config("test", overrides={"steps": 200, "num_points": 8000, "seed": 0}),
        progress=False,
    )
    return fit.model


@pytest.fixture(scope="module")
def samples():
    return sample_points(make_shape("sphere"), parse_distribution("0.5*band:0.05+0.5*volumetric"), 3000, seed=0)


def test_sdf_and_gradient_of_a_linear_field():
    model = torch.nn.Linear(3, 2)
    with torch.no_grad():
        model.weight.copy_(torch.tensor([[1.0, -2.0, 0.5], [0.0, 0.0, 1.0]]))
        model.bias.copy_(torch.tensor([0.25, 0.0]))
    X = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    f, g = sdf_and_gradient(model, X, head=0)
    np.testing.assert_allclose(f, [0.25, -0.25], atol=1e-6)
    np.testing.assert_allclose(g, [[1.0, -2.0, 0.5]] * 2, atol=1e-6)


def test_surface_points_lie_on_the_trained_sphere(sphere_model, samples):
    s = zero_level_set_points(sphere_model, samples, 500, seed=0)
    assert len(s.points) == 500
    assert np.abs(s.values).max() < 1e-3
    # The fitted sphere has radius 0.9 to within the fit's error; gradients are unit-ish and radial.
    np.testing.assert_allclose(np.linalg.norm(s.points, axis=1), 0.9, atol=0.02)
    normals = s.gradients / s.gradient_norms[:, None]
    radial = s.points / np.linalg.norm(s.points, axis=1)[:, None]
    assert np.min(np.sum(normals * radial, axis=1)) > 0.95
    assert abs(np.median(s.gradient_norms) - 1.0) < 0.1 and np.all((s.gradient_norms > 0.5) & (s.gradient_norms < 1.5))


def test_surface_points_refuse_a_field_without_surface(sphere_model):
    with pytest.raises(GenieInputError, match="converged"):
        zero_level_set_points(sphere_model, np.zeros((10, 3)), 5)  # the centre is far from the surface


def test_boundary_target_asks_the_sphere_to_move_inward(sphere_model, samples):
    target = boundary_target(sphere_model, _shrunk_sdf, samples, 400, seed=0)
    # delta = -(|x| - 0.85), about -0.05 everywhere: inward along the outward normal.
    np.testing.assert_allclose(target.displacement, -0.05, atol=0.02)
    assert target.features.shape == (len(target.displacement), 65)
    assert np.all(target.features[:, -1] == 1.0)
    assert np.all(target.sdf_change > 0)  # the field must rise at the old surface


def test_boundary_sensitivity_solves_an_exact_system_and_shrinks_with_regularization():
    rng = np.random.default_rng(1)
    S = SurfacePoints(rng.normal(size=(40, 3)), np.zeros(40), np.tile([0.0, 3.0, 0.0], (40, 1)))
    H = np.c_[rng.normal(size=(40, 5)), np.ones(40)]
    d = rng.normal(size=6)
    t = BoundaryTarget(S, -H @ d / 3.0, H)
    np.testing.assert_allclose(boundary_sensitivity_update(t, 0.0), d, atol=1e-10)
    regularized = boundary_sensitivity_update(t, 10.0)
    assert np.linalg.norm(regularized) < np.linalg.norm(d)
    with pytest.raises(GenieInputError, match="Tikhonov"):
        boundary_sensitivity_update(t, -1.0)


def test_adam_last_layer_and_all_parameters_reduce_their_objectives(tiny_model):
    H = torch.randn(200, 4, generator=torch.Generator().manual_seed(0))
    y = H @ torch.tensor([0.3, -0.1, 0.2, 0.05])
    fit = fine_tune_last_layer(H, y, learning_rate=1e-2, steps=400)
    assert fit.final_loss < 1e-3 * float(torch.mean(y**2))
    X = np.random.default_rng(0).uniform(-1, 1, (100, 3))
    z = np.full(100, 0.5)
    before = float(np.mean((tiny_model(torch.from_numpy(X).float())[:, 0].detach().numpy() - z) ** 2))
    net = fine_tune_all_parameters(tiny_model, PointValues(X, z, head=0), learning_rate=1e-3, steps=100)
    assert net.final_loss < 0.1 * before
    assert net.model is not tiny_model
    with pytest.raises(GenieInputError, match="learning rate"):
        fine_tune_last_layer(H, y, learning_rate=0.0)


def test_last_layer_loop_has_the_iterates_of_the_cached_features(tiny_model):
    X = np.random.default_rng(1).uniform(-1, 1, (300, 3))
    z = 0.1 * np.sin(3 * X[:, 0]) + 0.05
    before = head_parameters(tiny_model, 1)
    loop = fine_tune_last_layer_loop(tiny_model, PointValues(X, z, head=1), learning_rate=1e-2, steps=60)
    H = torch.from_numpy(feature_matrix(tiny_model, X).astype(np.float32))
    theta = torch.from_numpy(head_parameters(tiny_model, 1).astype(np.float32))
    cached = fine_tune_last_layer(H, torch.from_numpy(z.astype(np.float32)) - H @ theta, 1e-2, steps=60)
    assert np.linalg.norm(loop.delta) > 1e-2  # it moved
    np.testing.assert_allclose(loop.delta, cached.delta, rtol=0, atol=1e-4 * np.abs(loop.delta).max())
    np.testing.assert_allclose(loop.final_loss, cached.final_loss, rtol=1e-3)
    # The model itself is untouched.
    np.testing.assert_array_equal(head_parameters(tiny_model, 1), before)


_LEARNING_RATES = {
    "gd-sdf-last": 1e-2,
    "gd-sdf-last-cached": 1e-2,
    "gd-bs-last": 1e-2,
    "gd-bs-all": 1e-4,
}  # larger steps fracture the field away from the points


@pytest.mark.parametrize("method", EDIT_METHODS)
def test_each_method_moves_the_sphere_toward_the_shrunk_sphere(method, sphere_model, samples):
    target = make_shape("sphere")
    VT, FT = target.V * (SHRUNK / 0.9), target.F
    grid = grid_features(sphere_model, 40)
    V0, F0 = grid.mesh(head_parameters(sphere_model, 0))
    before = surface_distances(VT, FT, V0, F0, n=4000, seed=0).chamfer
    # Fewer points and steps for the whole network keep the test fast; 400 for the last layer.
    settings = MethodSettings(
        surface_points=400 if method == "gd-bs-all" else 1000, steps=150 if method == "gd-bs-all" else 400
    )
    outcome = edit_with_method(
        method, sphere_model, samples, _shrunk_sdf(samples), _shrunk_sdf, settings, _LEARNING_RATES.get(method)
    )
    if outcome.theta is not None:
        V, F = grid.mesh(outcome.theta)
    else:
        assert outcome.model is not None
        V, F = extract_mesh(outcome.model, 40)
    after = surface_distances(VT, FT, V, F, n=4000, seed=0).chamfer
    # About 0.1 before (the 0.05 offset, both ways); every method must remove most of it.
    assert before > 0.08
    assert after < 0.5 * before, f"{method}: CD {before:.4f} -> {after:.4f}"
    # The original model is untouched.
    np.testing.assert_array_equal(grid.mesh(head_parameters(sphere_model, 0))[0], V0)


def test_gradient_methods_need_a_learning_rate(sphere_model, samples):
    with pytest.raises(GenieInputError, match="learning rate"):
        edit_with_method("gd-sdf-last", sphere_model, samples, _shrunk_sdf(samples), _shrunk_sdf, MethodSettings())
    with pytest.raises(GenieInputError, match="unknown method"):
        edit_with_method("sgd", sphere_model, samples, _shrunk_sdf(samples), _shrunk_sdf, MethodSettings())
