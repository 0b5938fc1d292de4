"""Constrained and direct edits: weighted ridge, exact constraints, displacement targets, locality numbers."""

import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.deform import Deformation
from genie_inr.edit import (
    FAR_RADII,
    ConstrainedEditor,
    Drag,
    EditSession,
    LinearConstraints,
    WeightedRidge,
    WeightedRidgeCache,
    base_surface,
    brush_displacement,
    check_constraints,
    constrained_solve,
    displacement_target,
    drag_displacement,
    drag_falloff,
    edited_copy,
    far_field_distance,
    inverse_points,
    project_drags,
    pullback_target,
    stroked_distance_target,
    stroked_point_distances,
    surface_point_distances,
    transported_target,
)
from genie_inr.edit.stroked_distance import BAND_PER_SPACING, TOLERANCE_PER_SPACING
from genie_inr.edit.targets import PULLBACK_MIN_MOVE
from genie_inr.errors import GenieInputError
from genie_inr.mesh import enclosed_volume, extract_mesh
from genie_inr.model import LastLayerModel, evaluate_sdf

RADIUS = 0.5


class RadialModel(LastLayerModel):
    """f(x) = |x| - R exactly, over features [|x|, x, y, z, |x|^2]: spheres about the origin are in its span."""

    def __init__(self) -> None:
        super().__init__()
        self.final = nn.Linear(5, 1)
        with torch.no_grad():
            self.final.weight.copy_(torch.tensor([[1.0, 0.0, 0.0, 0.0, 0.0]]))
            self.final.bias.fill_(-RADIUS)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        r = torch.linalg.norm(x, dim=1, keepdim=True)
        return torch.cat([r, x, r**2], dim=1)


@pytest.fixture(scope="module")
def radial():
    model = RadialModel().eval()
    X = np.random.default_rng(0).uniform(-1, 1, size=(6000, 3))
    return model, ConstrainedEditor(EditSession(model, X), surface_resolution=64)


@pytest.fixture(scope="module")
def siren_session(closed_form_model):
    X = np.random.default_rng(1).uniform(-1, 1, size=(3000, 3))
    return EditSession(closed_form_model, X, ridge=1e-6)


def _radius_of_zero_level_set(model, delta, direction):
    """Bisect f'(t direction) = 0 on t in (0, 1)."""
    edited = edited_copy(model, 0, delta)
    lo, hi = 0.05, 0.99
    for _ in range(40):
        mid = (lo + hi) / 2
        f = evaluate_sdf(edited, np.asarray(direction, dtype=np.float64)[None] * mid)[0, 0]
        lo, hi = (mid, hi) if f < 0 else (lo, mid)
    return (lo + hi) / 2


def test_uniform_radial_displacement_changes_the_radius_by_its_length(radial):
    model, editor = radial
    X = editor.session.X
    step = 0.03
    u = step * X / np.linalg.norm(X, axis=1, keepdims=True)
    y = displacement_target(editor.gradients, u)
    np.testing.assert_allclose(y, -step, atol=1e-6)  # |grad f| = 1 along the radius
    result = editor.solve(y)
    np.testing.assert_allclose(result.delta, [0, 0, 0, 0, 0, -step], atol=1e-6)  # only the bias moves
    for direction in ([1, 0, 0], [0, 0.6, 0.8]):
        assert _radius_of_zero_level_set(model, result.delta, direction) == pytest.approx(RADIUS + step, abs=1e-5)


def test_handle_constraint_in_span_is_met_exactly(radial):
    model, editor = radial
    p, q = (RADIUS, 0.0, 0.0), (RADIUS + 0.04, 0.0, 0.0)
    result = editor.drag([Drag(p, q)], radius=0.3)
    assert result.locality.handle_miss[0] <= 1e-12
    assert abs(result.locality.constraint_residuals[0]) <= 1e-12
    edited = edited_copy(model, 0, result.delta)
    assert abs(evaluate_sdf(edited, np.array([q]))[0, 0]) <= 1e-6  # float32 weights


def test_handles_project_radially_onto_the_exact_sphere_keeping_their_moves(radial):
    model, _ = radial
    drags = [Drag((0.3, 0.4, 0.0), (0.35, 0.4, 0.0)), Drag((0.0, -0.2, 0.0), (0.0, -0.25, 0.0))]
    moved, distances = project_drags(model, drags)
    # f = |x| - R: the projection of p is R p / |p|, at distance | |p| - R |.
    np.testing.assert_allclose(moved[0].point, [0.3, 0.4, 0.0], atol=1e-7)  # |p| = 0.5 = R: already on it
    np.testing.assert_allclose(moved[1].point, [0.0, -RADIUS, 0.0], atol=1e-7)
    np.testing.assert_allclose(distances, [0.0, RADIUS - 0.2], atol=1e-7)
    for before, after in zip(drags, moved, strict=True):
        np.testing.assert_allclose(after.move, before.move, atol=1e-12)
    with pytest.raises(GenieInputError, match="handle 0 did not project onto the surface"):
        project_drags(model, [Drag((0.3, 0.4, 0.0), (0.3, 0.4, 0.0))], tolerance=0.0)


def test_the_far_surface_begins_at_the_far_distance_else_the_keep_region_else_three_radii(radial):
    assert FAR_RADII == 3.0
    assert far_field_distance(0.25) == 0.75
    assert far_field_distance(0.25, keep_beyond=0.6) == 0.6 and far_field_distance(0.25, 0.6, 0.5) == 0.5
    with pytest.raises(GenieInputError, match="radius must be a positive number"):
        far_field_distance(0.0)
    _, editor = radial
    drag = [Drag((RADIUS, 0.0, 0.0), (RADIUS + 0.02, 0.0, 0.0))]
    assert editor.drag(drag, radius=0.2).locality.far_distance == pytest.approx(0.6, rel=1e-15)
    assert editor.drag(drag, radius=0.2, keep_beyond=0.7).locality.far_distance == 0.7
    assert editor.drag(drag, radius=0.2, far_distance=0.9).locality.far_distance == 0.9


def test_several_handles_at_once(siren_session):
    editor = ConstrainedEditor(siren_session, head=1)  # head 1: a sphere of radius 0.6
    drags = [Drag((0.6, 0.0, 0.0), (0.65, 0.0, 0.0)), Drag((0.0, 0.0, -0.6), (0.0, 0.0, -0.56))]
    result = editor.drag(drags, radius=0.3)
    theta = editor.theta + result.delta
    rows = editor.handle_constraints([d.target for d in drags]).rows
    np.testing.assert_allclose(rows @ theta, 0.0, atol=1e-10)
    assert result.locality.constraint_names == ["handle 0", "handle 1"]


def test_constrained_solve_equals_the_dense_kkt_system(siren_session):
    s = siren_session
    rng = np.random.default_rng(3)
    D = s.H.shape[1]
    C = LinearConstraints(rng.normal(size=(3, D)), rng.normal(size=3), ("a", "b", "c"))
    b = s.H.T @ rng.normal(size=s.num_points)
    delta = constrained_solve(s.solver.solve, b, C)
    A = s.gram.G + s.solver.gamma * np.eye(D)
    K = np.block([[A, C.rows.T], [C.rows, np.zeros((3, 3))]])
    dense = np.linalg.solve(K, np.concatenate([b, C.values]))[:D]
    np.testing.assert_allclose(delta, dense, rtol=1e-6, atol=1e-9 * np.abs(dense).max())
    np.testing.assert_allclose(C.residuals(delta), 0.0, atol=1e-9)


def test_weighted_solve_equals_dense_weighted_least_squares(siren_session):
    s = siren_session
    rng = np.random.default_rng(4)
    w = rng.uniform(0.0, 5.0, size=s.num_points)
    w[:200] = 0.0
    y = rng.normal(size=s.num_points) * 0.01
    ridge = WeightedRidge(s, w)
    sw = np.sqrt(w)
    A = np.vstack([sw[:, None] * s.H, np.sqrt(ridge.solver.gamma) * np.eye(s.H.shape[1])])
    rhs = np.concatenate([sw * y, np.zeros(s.H.shape[1])])
    dense, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    np.testing.assert_allclose(ridge.solve(y), dense, rtol=1e-6, atol=1e-8 * np.abs(dense).max())


def test_unit_weights_give_the_sessions_unweighted_solve(siren_session):
    y = np.random.default_rng(5).normal(size=siren_session.num_points)
    ridge = WeightedRidge(siren_session, np.ones(siren_session.num_points))
    np.testing.assert_allclose(ridge.solve(y), siren_session.solve(y, head=0).delta, rtol=1e-9, atol=1e-12)


def test_cached_weighted_solve_equals_uncached(siren_session):
    s = siren_session
    w = np.where(np.linalg.norm(s.X, axis=1) > 0.7, 50.0, 1.0)
    y = np.random.default_rng(6).normal(size=s.num_points)
    cache = WeightedRidgeCache(s, size=2)
    first = cache.get(w)
    assert cache.get(w.copy()) is first and len(cache) == 1
    np.testing.assert_array_equal(first.solve(y), WeightedRidge(s, w).solve(y))
    cache.get(np.ones(s.num_points))
    cache.get(np.full(s.num_points, 2.0))
    assert len(cache) == 2 and cache.get(w) is not first  # the least recently used was dropped


def test_keep_region_leakage_is_the_rms_over_keep_samples(siren_session):
    editor = ConstrainedEditor(siren_session, head=1)
    result = editor.drag([Drag((0.6, 0.0, 0.0), (0.66, 0.0, 0.0))], radius=0.3, keep_beyond=0.8, keep_weight=20.0)
    X = siren_session.X
    keep = np.linalg.norm(X - [0.6, 0.0, 0.0], axis=1) > 0.8
    change = siren_session.H[keep] @ result.delta
    assert result.locality.keep_samples == int(keep.sum())
    assert result.locality.keep_rms_change == pytest.approx(float(np.sqrt(np.mean(change**2))), rel=1e-9)
    far = editor.surface.farther_than([[0.6, 0.0, 0.0]], 0.8)
    motion = np.abs(editor.surface.features[far] @ result.delta / editor.surface.gradient_norms[far])
    assert result.locality.far_max_normal_motion == pytest.approx(float(motion.max()), rel=1e-12)


def test_a_keep_region_reduces_leakage(siren_session):
    editor = ConstrainedEditor(siren_session, head=1)
    drag = [Drag((0.6, 0.0, 0.0), (0.66, 0.0, 0.0))]
    free = editor.drag(drag, radius=0.3, far_distance=0.8)
    kept = editor.drag(drag, radius=0.3, keep_beyond=0.8, keep_weight=100.0)
    assert kept.locality.far_mean_normal_motion < free.locality.far_mean_normal_motion


def test_volume_row_of_a_sphere_is_its_area(radial):
    model, editor = radial
    row = editor.surface.volume_row
    # dV for f -> f - eps (the bias) is eps * int 1 / |grad f| dA = eps * 4 pi R^2.
    assert -row[-1] == pytest.approx(4 * np.pi * RADIUS**2, rel=2e-3)
    # f -> f + eps |x|^2 moves the surface in by eps R^2: dV = -eps R^2 4 pi R^2.
    assert row[4] == pytest.approx(-4 * np.pi * RADIUS**4, rel=2e-3)


def test_volume_formula_matches_a_finite_difference_of_the_meshed_volume(closed_form_model):
    surface = base_surface(closed_form_model, head=0, resolution=80)  # head 0: a torus
    rng = np.random.default_rng(7)
    direction = rng.normal(size=surface.features.shape[1])
    direction *= 0.01 / np.sqrt(np.mean((surface.features @ direction) ** 2))  # rms change 0.01 on the surface
    eps = 0.5
    volumes = []
    for sign in (1.0, -1.0):
        edited = edited_copy(closed_form_model, 0, sign * eps * direction)
        volumes.append(enclosed_volume(*extract_mesh(edited, 80, head=0)))
    finite_difference = (volumes[0] - volumes[1]) / (2 * eps)
    assert surface.volume_row @ direction == pytest.approx(finite_difference, rel=0.03)


def test_keep_volume_holds_the_first_order_volume(radial):
    _, editor = radial
    result = editor.drag([Drag((RADIUS, 0.0, 0.0), (RADIUS + 0.05, 0.0, 0.0))], radius=0.3, keep_volume=True)
    assert abs(result.locality.volume_change) <= 1e-12
    free = editor.drag([Drag((RADIUS, 0.0, 0.0), (RADIUS + 0.05, 0.0, 0.0))], radius=0.3)
    assert free.locality.volume_change > 1e-3


def test_contradicting_constraints_are_refused(radial):
    _, editor = radial
    q = np.array([[0.2, 0.1, 0.0]])  # not on the surface: f(q) != 0
    both = [editor.handle_constraints(q), editor.fixed_point_constraints(q)]
    with pytest.raises(GenieInputError, match="contradict"):
        check_constraints(LinearConstraints(*_stack(both)))


def test_dependent_constraints_are_refused(radial):
    _, editor = radial
    twice = editor.handle_constraints([[0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])
    with pytest.raises(GenieInputError, match="linearly dependent: handle 0, handle 1"):
        check_constraints(twice)
    many = editor.fixed_point_constraints(np.random.default_rng(0).uniform(-0.5, 0.5, size=(7, 3)))
    with pytest.raises(GenieInputError, match="7 constraints on 6 parameters"):
        check_constraints(many)
    with pytest.raises(GenieInputError, match="linearly dependent"):
        editor.drag([Drag((0.5, 0, 0), (0.55, 0, 0)), Drag((0.5, 0, 0), (0.55, 0, 0))], radius=0.2)


def _stack(parts):
    return (
        np.concatenate([p.rows for p in parts]),
        np.concatenate([p.values for p in parts]),
        tuple(n for p in parts for n in p.names),
    )


def test_drag_falloff_is_smooth_and_compact():
    s = np.array([0.0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(drag_falloff(s), [1.0, 0.1875, 0.0, 0.0])
    h = 1e-6
    assert abs(drag_falloff(h) - 1.0) < 1e-10  # zero slope at the handle
    assert drag_falloff(1.0 - h) < 1e-20  # (1 - s)^4: flat where it reaches 0
    assert np.all(np.diff(drag_falloff(np.linspace(0, 1, 101))) <= 0)


def test_drag_displacement_moves_the_handle_by_the_move():
    u = drag_displacement([[0.1, 0.2, 0.3], [0.9, 0.2, 0.3]], [0.1, 0.2, 0.3], [0.0, 0.05, 0.0], 0.5)
    np.testing.assert_array_equal(u[0], [0.0, 0.05, 0.0])
    np.testing.assert_array_equal(u[1], 0.0)


def test_brush_target_is_the_brush_stroke_dotted_with_the_gradient(radial):
    _, editor = radial
    grab = Deformation("grab", center=(0.5, 0.0, 0.0), radius=0.2, move=(0.0, 0.0, 0.02))
    u = brush_displacement(grab, editor.session.X)
    np.testing.assert_allclose(u, grab.deformed_vertices(editor.session.X, 1.0) - editor.session.X)
    y = editor.brush_target(grab)
    np.testing.assert_allclose(y, -np.einsum("ij,ij->i", editor.gradients, u))
    result = editor.brush(grab, keep_beyond=0.6)
    assert result.locality.keep_samples > 0 and result.locality.far_distance == 0.6


@pytest.mark.parametrize(
    ("drag", "radius", "message"),
    [
        (Drag((1.2, 0.0, 0.0), (1.25, 0.0, 0.0)), 0.2, "outside the model's domain"),
        (Drag((0.5, 0.0, 0.0), (0.5, 0.0, 1.5)), 0.2, "handle target 0 .* outside"),
        (Drag((float("nan"), 0.0, 0.0), (0.5, 0.0, 0.0)), 0.2, "NaN"),
        (Drag((0.5, 0.0, 0.0), (0.55, 0.0, 0.0)), 0.0, "radius must be a positive number"),
        (Drag((0.5, 0.0, 0.0), (0.55, 0.0, 0.0)), 1e-4, "holds no sample point"),
    ],
)
def test_bad_drags_are_refused(radial, drag, radius, message):
    _, editor = radial
    with pytest.raises(GenieInputError, match=message):
        editor.drag([drag], radius=radius)


def test_bad_weights_are_refused(siren_session):
    with pytest.raises(GenieInputError, match="non-negative"):
        WeightedRidge(siren_session, -np.ones(siren_session.num_points))
    with pytest.raises(GenieInputError, match="one per sample"):
        WeightedRidge(siren_session, np.ones(3))


def test_transported_target_of_a_translation_of_a_linear_field_is_exact():
    rng = np.random.default_rng(8)
    X = rng.uniform(-1, 1, size=(2000, 3))
    a, c = np.array([0.3, -0.2, 0.9]), 0.1
    shift = np.array([0.05, 0.02, -0.04])
    y = transported_target(X, X @ a + c, np.tile(a, (len(X), 1)), np.tile(shift, (len(X), 1)))
    np.testing.assert_allclose(y, -(a @ shift), atol=1e-12)  # f(x - t) - f(x)


def test_transported_brush_moves_a_sphere_by_a_large_stroke(radial):
    _, editor = radial
    big = np.array([0.0, 0.0, 0.3])  # 60% of the radius: far beyond first order for the far side
    u = np.tile(big, (editor.session.num_points, 1))
    values = editor.session.head_output(0)
    y = transported_target(editor.session.X, values, editor.gradients, u)
    shifted = np.linalg.norm(editor.session.X - big, axis=1) - RADIUS
    near = np.abs(shifted) < 0.05  # where the moved zero level set is decided
    transported = np.sqrt(np.mean((values + y - shifted)[near] ** 2))
    linear = np.sqrt(np.mean((values + displacement_target(editor.gradients, u) - shifted)[near] ** 2))
    assert transported < 0.01 and transported < 0.1 * linear  # 6,000 samples: spacing ~0.1


def test_a_drag_with_a_fixed_keep_region_builds_no_new_gram(siren_session):
    editor = ConstrainedEditor(siren_session, head=1)
    p = (0.6, 0.0, 0.0)
    first = editor.drag([Drag(p, (0.65, 0.0, 0.0))], radius=0.3, keep_beyond=0.8)
    ridge = editor.cache.get(np.where(np.linalg.norm(siren_session.X - p, axis=1) > 0.8, 100.0, 1.0))
    second = editor.drag([Drag(p, (0.64, 0.03, 0.0))], radius=0.3, keep_beyond=0.8)
    assert len(editor.cache) == 1 and editor.cache.get(ridge.weights) is ridge
    assert not np.array_equal(first.delta, second.delta)
    assert second.diagnostics.seconds_gram == first.diagnostics.seconds_gram  # the same cached factorization


def test_leakage_warning_says_the_span_cannot_localize():
    from genie_inr.edit import LocalityDiagnostics

    numbers = dict(handle_miss=[0.0], keep_samples=0, keep_rms_change=None, far_distance=0.45, far_surface_points=10)
    numbers.update(volume_base=None, volume_change=None, constraint_names=[], constraint_residuals=[])
    quiet = LocalityDiagnostics(far_max_normal_motion=0.01, far_mean_normal_motion=0.004, largest_move=0.05, **numbers)
    loud = LocalityDiagnostics(far_max_normal_motion=0.02, far_mean_normal_motion=0.006, largest_move=0.05, **numbers)
    assert quiet.warnings() == []
    assert "moves by 0.006 on average (12% of the largest move" in loud.warnings()[0]


def _sphere_sdf(P):
    return np.linalg.norm(P, axis=1) - RADIUS


def test_pullback_of_a_uniform_translation_is_the_translated_sdf():
    X = np.random.default_rng(9).uniform(-1, 1, size=(3000, 3))
    d = np.array([0.3, -0.1, 0.2])  # 60% of the radius: no first order would do
    target = pullback_target(X, _sphere_sdf(X), lambda P: np.broadcast_to(d, P.shape).copy(), _sphere_sdf)
    np.testing.assert_allclose(target.inverse.points, X - d, rtol=0, atol=1e-15)  # one fixed-point step
    np.testing.assert_allclose(target.y, _sphere_sdf(X - d) - _sphere_sdf(X), rtol=0, atol=1e-12)
    assert target.inverse.unconverged == 0 and target.evaluated == len(X)


def test_pullback_of_a_small_linear_field_matches_the_linear_target_to_second_order():
    X = np.random.default_rng(10).uniform(-1, 1, size=(3000, 3))
    X = X[np.linalg.norm(X, axis=1) > 0.2]  # away from the kink of |x| at 0
    A = np.array([[0.2, -0.5, 0.1], [0.4, 0.1, -0.3], [0.0, 0.3, 0.2]])
    gradients = X / np.linalg.norm(X, axis=1, keepdims=True)
    gaps = []
    for eps in (1e-2, 5e-3):
        u = lambda P, e=eps: e * P @ A.T  # noqa: E731
        y = pullback_target(X, _sphere_sdf(X), u, _sphere_sdf, tolerance=1e-14, min_move=0.0).y
        gaps.append(np.max(np.abs(y - displacement_target(gradients, u(X)))))
    assert gaps[0] < 20 * 1e-2**2  # O(eps^2), with the constant of |A|^2 |x| / r
    assert gaps[1] / gaps[0] == pytest.approx(0.25, abs=0.03)  # halving eps quarters the gap: second order


def test_inverse_map_of_a_smooth_kelvinlet_converges_to_1e_10():
    X = np.random.default_rng(11).uniform(-1, 1, size=(4000, 3))
    grab = Deformation("grab", center=(0.2, 0.1, 0.0), radius=0.4, move=(0.15, 0.0, 0.1))  # |grad u| < 1

    def stroke(P):
        return brush_displacement(grab, P)

    inverse = inverse_points(X, stroke, tolerance=1e-10)
    residual = np.linalg.norm(inverse.points + stroke(inverse.points) - X, axis=1)
    assert inverse.unconverged == 0 and inverse.newton_points == 0
    assert residual.max() <= 1e-10 and inverse.max_residual == pytest.approx(residual.max(), abs=1e-15)
    assert np.max(np.linalg.norm(inverse.points - X, axis=1)) > 0.1  # the stroke does move the points


def test_a_folding_stroke_is_reported_and_its_samples_left_out(radial):
    _, editor = radial
    grab = Deformation("grab", center=(0.5, 0.0, 0.0), radius=0.2, move=(0.0, 0.0, 0.8))  # 4 radii: it folds
    result = editor.brush(grab, order="pullback")
    inverse = result.inverse
    assert inverse is not None and inverse.unconverged > 0
    bad = ~inverse.converged
    stroke = brush_displacement(grab, inverse.points[bad])
    assert np.all(np.linalg.norm(inverse.points[bad] + stroke - editor.session.X[bad], axis=1) > inverse.tolerance)
    assert any("no inverse found" in w for w in result.warnings())
    assert result.to_dict()["inverse"]["unconverged_samples"] == inverse.unconverged


def test_pullback_brush_on_the_sphere_is_the_pulled_back_network(radial):
    model, editor = radial
    scale = Deformation("scale", center=(0.0, 0.0, 0.0), radius=0.6, factor=1.3)  # radial: spheres stay spheres
    result = editor.brush(scale, order="pullback")
    inverse = result.inverse
    assert inverse is not None and inverse.unconverged == 0 and inverse.max_residual <= inverse.tolerance
    y = editor.brush_target(scale, order="pullback")
    X = editor.session.X
    moved = np.linalg.norm(inverse.points - X, axis=1) > 1e-3
    np.testing.assert_allclose(y[moved], _sphere_sdf(inverse.points[moved]) - _sphere_sdf(X[moved]), atol=1e-6)
    np.testing.assert_array_equal(y[~moved], 0.0)
    with pytest.raises(GenieInputError, match="function of points"):
        editor.brush(scale, np.ones(len(X)), order="pullback")
    with pytest.raises(GenieInputError, match="unknown target order 'cubic'"):
        editor.brush_target(scale, order="cubic")


def test_distance_brush_on_the_sphere_moves_the_radius_by_the_stroke(radial):
    model, editor = radial
    scale = Deformation("scale", center=(0.0, 0.0, 0.0), radius=0.6, factor=1.3)  # radial: spheres stay spheres
    wanted = RADIUS + np.linalg.norm(brush_displacement(scale, np.array([[RADIUS, 0.0, 0.0]]))[0])
    assert wanted - RADIUS > 0.05  # a large stroke: a tenth of the radius
    result = editor.brush(scale, order="distance")
    inverse = result.inverse
    assert inverse is not None and inverse.unconverged == 0
    for direction in ([1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [-0.48, 0.6, -0.64]):
        # 4e-4 off here; the linear, transported and pullback targets miss by 4e-3 to 7e-3 on this stroke
        assert _radius_of_zero_level_set(model, result.delta, direction) == pytest.approx(wanted, abs=1e-3)
    with pytest.raises(GenieInputError, match="the distance target evaluates the stroke"):
        editor.brush(scale, np.ones(editor.session.num_points), order="distance")


def _half_space(P):
    return (P[:, 2] > 0.0).astype(float)


@pytest.mark.parametrize(
    "stroke, region",
    [
        (Deformation("grab", center=(0.5, 0.0, 0.0), radius=0.2, move=(0.0, 0.05, 0.1), biscale=True), None),
        (Deformation("scale", center=(0.0, 0.0, 0.0), radius=0.6, factor=1.3), None),
        (Deformation("twist", center=(0.3, 0.0, 0.2), radius=0.3, angle_degrees=40, axis=(0, 0, 1)), _half_space),
    ],
)
def test_the_distance_brush_is_its_parts_assembled_one_after_the_other(radial, stroke, region):
    """The editor computes the distances on a second thread and bounds the pull-backs it needs (none with a
    region of its own, which has no bound): the same target."""
    _, editor = radial
    X, f = editor.session.X, editor.session.head_output(0)
    base = editor.surface_distances
    band, tolerance = BAND_PER_SPACING * base.spacing, TOLERANCE_PER_SPACING * base.spacing

    def u(P):
        return brush_displacement(stroke, P, None if region is None else region(P))

    target = pullback_target(X, f, u, editor.head_sdf, settled_level=2.0 * band)
    d, _ = stroked_point_distances(base, X, base.points + u(base.points))
    wanted = stroked_distance_target(f, f + target.y, d, base.distances, band, tolerance, target.inverse.converged)
    np.testing.assert_array_equal(editor.brush_target(stroke, region, order="distance"), wanted)


def test_the_distance_target_of_a_map_that_is_no_brush_is_the_distance_to_the_moved_surface(radial):
    """A stroke that is no :class:`Deformation` calls distance_target itself: a translation by t, |x - t| - R."""
    _, editor = radial
    X, f = editor.session.X, editor.session.head_output(0)
    t = np.array([0.05, -0.03, 0.02])

    def shift(P):
        return np.broadcast_to(t, P.shape).copy()

    def pull_back(level):
        return pullback_target(X, f, shift, editor.head_sdf, settled_level=level)

    base = editor.surface_distances
    y, target, u = editor.distance_target(base.points + t, pull_back, shift)
    np.testing.assert_array_equal(u, shift(X))
    assert target.inverse.unconverged == 0
    exact = np.linalg.norm(X - t, axis=1) - RADIUS
    T = f + y
    near = np.abs(exact) <= 0.4 * base.spacing  # within the band: the pullback, f(x - t) itself
    assert near.sum() > 10
    np.testing.assert_allclose(T[near], exact[near], rtol=0, atol=1e-7)  # the features are float32
    assert np.all(np.sign(T) == np.sign(exact))
    # beyond: the distance to the moved points, off by at most how far a point of the sphere can lie from them
    on_sphere = np.random.default_rng(9).normal(size=(20_000, 3))
    on_sphere *= RADIUS / np.linalg.norm(on_sphere, axis=1, keepdims=True)
    cover = surface_point_distances(base.points, on_sphere).distances.max()
    assert np.max(np.abs(T - exact)) <= cover


def test_a_region_given_as_a_function_is_the_region_at_the_samples(radial):
    _, editor = radial
    grab = Deformation("grab", center=(0.5, 0.0, 0.0), radius=0.2, move=(0.0, 0.0, 0.05))

    def region(P):
        return np.clip(1.0 - np.abs(P[:, 2]), 0.0, 1.0)

    at_samples = editor.brush_target(grab, region(editor.session.X))
    np.testing.assert_array_equal(editor.brush_target(grab, region), at_samples)
    pulled = editor.brush_target(grab, region, order="pullback")
    X = editor.session.X
    z = inverse_points(X, lambda P: brush_displacement(grab, P, region(P))).points  # the region moves with z
    evaluated = np.linalg.norm(z - X, axis=1) > PULLBACK_MIN_MOVE
    np.testing.assert_allclose(pulled[evaluated], _sphere_sdf(z[evaluated]) - _sphere_sdf(X[evaluated]), atol=1e-6)
    np.testing.assert_array_equal(pulled[~evaluated], 0.0)
    # |grad f| = 1 and |u(x) - u(z)| <= |grad u| |x - z| with |grad u| < 0.3 here: y is small where skipped
    assert np.max(np.abs(at_samples[~evaluated])) <= 1.3 * PULLBACK_MIN_MOVE


def test_a_brush_residual_is_over_all_samples_whatever_its_support(radial):
    # A brush's target is one at every sample (0: no change there), as a mesh target's: small support or not.
    _, editor = radial
    X, H = editor.session.X, editor.session.H
    grab = Deformation("grab", center=(0.5, 0.0, 0.0), radius=0.2, move=(0.0, 0.0, 0.02))
    for region in (None, (np.linalg.norm(X - [0.5, 0.0, 0.0], axis=1) < 0.3).astype(float)):
        y = editor.brush_target(grab, region)
        support = np.count_nonzero(y) / len(y)
        result = editor.brush(grab, region)
        misfit = H @ result.delta - y
        expected = np.sqrt(misfit @ misfit / (y @ y))
        np.testing.assert_allclose(result.diagnostics.relative_residual, expected, rtol=1e-9)
        assert (support < 0.25) == (region is not None)  # both of solve's paths: a few rows, and all of H
