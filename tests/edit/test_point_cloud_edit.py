"""Point-cloud targets: rows, the in-span recovery, Huber IRLS against outliers, and scan files."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from genie_inr.baselines import zero_level_set_points
from genie_inr.edit import (
    edit_to_points,
    edited_copy,
    huber_weights,
    mode_basis,
    penalized_least_squares,
    point_cloud_rows,
    robust_scale,
    tukey_weights,
    weighted_ridge_solve,
)
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix, gram_operator
from genie_inr.model import head_parameters
from genie_inr.modes import deformation_modes
from genie_inr.shapes import load_point_cloud

HEAD = 1


@pytest.fixture(scope="module")
def in_span(closed_form_model):
    """A target in span(B) for a 6-mode basis B of head 1, and points on the target's zero level set."""
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    gram = gram_operator(closed_form_model, X)
    B = mode_basis(deformation_modes(gram), 6)
    c_true = np.array([0.02, -0.015, 0.0, 0.01, 0.0, -0.005])
    target = edited_copy(closed_form_model, HEAD, B @ c_true)
    start = np.random.default_rng(1).normal(size=(3000, 3))
    start = 0.6 * start / np.linalg.norm(start, axis=1, keepdims=True)
    surface = zero_level_set_points(target, start, 1500, head=HEAD, newton_steps=8, tolerance=1e-6)
    return gram, B, c_true, target, surface.points


def test_mode_basis_is_in_sdf_units(in_span):
    gram, B, *_ = in_span
    assert B.T @ gram.G @ B == pytest.approx(gram.num_points * np.eye(6), abs=1e-6 * gram.num_points)


def test_points_in_span_are_recovered_exactly_in_the_basis(closed_form_model, in_span):
    gram, B, c_true, target, P = in_span
    r = edit_to_points(closed_form_model, P, gram, HEAD, k=6, smoothness=0.0, tolerance=1e-5)
    assert r.coordinates == pytest.approx(c_true, abs=1e-4)
    assert r.rms_change == pytest.approx(np.linalg.norm(c_true), rel=1e-3)
    assert r.fraction_within == 1.0 and r.eta == pytest.approx(1.0, abs=1e-6)
    assert r.num_points == r.num_rows == len(P)
    # The model's own normal rows are consistent with the target to first order only.
    r = edit_to_points(closed_form_model, P, gram, HEAD, model_normals=True, k=6, smoothness=0.0)
    assert r.num_rows == 3 * len(P) and r.coordinates == pytest.approx(c_true, abs=2e-3)


def test_whole_last_layer_puts_the_surface_through_the_points(closed_form_model, in_span):
    gram, _, _, target, P = in_span
    r = edit_to_points(closed_form_model, P, gram, HEAD, smoothness=1e-6, tolerance=1e-4)
    assert r.coordinates is None and r.fraction_within == 1.0
    f = feature_matrix(edited_copy(closed_form_model, HEAD, r.delta), P) @ head_parameters(
        edited_copy(closed_form_model, HEAD, r.delta), HEAD
    )
    assert np.abs(f).max() < 2e-4  # float32 rounding of the edited layer


def test_normal_rows_fix_the_slope(closed_form_model, in_span):
    gram, B, c_true, target, P = in_span
    n = P / np.linalg.norm(P, axis=1, keepdims=True)  # outward, roughly
    X, z = point_cloud_rows(P, n, offset=0.01)
    assert X.shape == (3 * len(P), 3) and z.tolist() == [0.0] * len(P) + [0.01] * len(P) + [-0.01] * len(P)
    r = edit_to_points(closed_form_model, P, gram, HEAD, normals=n, k=6)
    assert r.num_rows == 3 * len(P) and r.fraction_within > 0.9


def test_robust_weights_reject_outliers(closed_form_model, in_span):
    gram, B, c_true, _, P = in_span
    outliers = np.random.default_rng(4).uniform(-1, 1, size=(len(P) // 20, 3))
    scan = np.concatenate([P, outliers])
    plain = edit_to_points(closed_form_model, scan, gram, HEAD, k=6, smoothness=0.0)
    robust = edit_to_points(closed_form_model, scan, gram, HEAD, k=6, smoothness=0.0, robust=True)
    plain_error = np.linalg.norm(plain.coordinates - c_true)
    robust_error = np.linalg.norm(robust.coordinates - c_true)
    assert robust_error < plain_error / 10
    assert robust.weights is not None and robust.weights[len(P) :].mean() < 0.5 * robust.weights[: len(P)].mean()
    assert robust.fraction_within_inliers > plain.fraction_within


def test_huber_weights_scale_and_weighted_solve():
    assert huber_weights([0.5, -2.0, 0.0], 1.0).tolist() == [1.0, 0.5, 1.0]
    assert tukey_weights([0.0, -0.5, 2.0], 1.0).tolist() == [1.0, 0.5625, 0.0]
    rng = np.random.default_rng(0)
    assert robust_scale(rng.normal(0, 0.3, 200_000)) == pytest.approx(0.3, rel=0.01)
    H = rng.normal(size=(100, 4))
    y = rng.normal(size=100)
    w = rng.uniform(0.1, 1.0, 100)
    direct = np.linalg.solve(H.T @ (w[:, None] * H), H.T @ (w * y))
    assert penalized_least_squares(H, y, w) == pytest.approx(direct, rel=1e-9)
    M = np.diag([1.0, 2.0, 0.0, 3.0])
    regularized = np.linalg.solve(H.T @ (w[:, None] * H) + 0.5 * M, H.T @ (w * y))
    assert penalized_least_squares(H, y, w, 0.5, M) == pytest.approx(regularized, rel=1e-9)
    with pytest.deprecated_call():
        assert np.array_equal(weighted_ridge_solve(H, y, w, 0.5, M), penalized_least_squares(H, y, w, 0.5, M))
    with pytest.raises(GenieInputError, match="threshold"):
        huber_weights([1.0], 0.0)


def test_bad_points(closed_form_model, in_span):
    gram = in_span[0]
    with pytest.raises(GenieInputError, match="NaN"):
        edit_to_points(closed_form_model, [[np.nan, 0.0, 0.0]], gram)
    with pytest.raises(GenieInputError, match="n >= 1"):
        edit_to_points(closed_form_model, np.zeros((0, 3)), gram)
    with pytest.raises(GenieInputError, match="k = 70"):
        edit_to_points(closed_form_model, np.zeros((5, 3)), gram, k=70)
    with pytest.raises(GenieInputError, match="smoothness"):
        edit_to_points(closed_form_model, np.zeros((5, 3)), gram, smoothness=-1.0)


def test_scan_files(tmp_path):
    P = np.random.default_rng(0).normal(size=(30, 3))
    N = P / np.linalg.norm(P, axis=1, keepdims=True)
    np.save(tmp_path / "a.npy", np.concatenate([P, 2 * N], axis=1))
    np.savetxt(tmp_path / "a.xyz", P)
    pc = trimesh.PointCloud(P)
    pc.export(tmp_path / "a.ply")
    points, normals = load_point_cloud(tmp_path / "a.npy", normals=True)
    assert points == pytest.approx(P) and normals == pytest.approx(N)
    assert load_point_cloud(tmp_path / "a.xyz")[0] == pytest.approx(P)
    assert load_point_cloud(tmp_path / "a.ply")[0] == pytest.approx(P)
    with pytest.raises(GenieInputError, match="no normals"):
        load_point_cloud(tmp_path / "a.xyz", normals=True)
    bad = P.copy()
    bad[3, 1] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    with pytest.raises(GenieInputError, match="NaN"):
        load_point_cloud(tmp_path / "nan.npy")
    np.save(tmp_path / "empty.npy", np.zeros((0, 3)))
    with pytest.raises(GenieInputError, match="no points"):
        load_point_cloud(tmp_path / "empty.npy")
    with pytest.raises(GenieInputError, match="not found"):
        load_point_cloud(tmp_path / "missing.npy")
    (tmp_path / "a.obj").write_text("v 0 0 0\n")
    with pytest.raises(GenieInputError, match="unsupported"):
        load_point_cloud(tmp_path / "a.obj")
