"""The lifted drag: the plain drag's problem, solved whole or locally; it hits the handle and holds far functions."""

import numpy as np
import pytest

from genie_inr.edit import ConstrainedEditor, Drag, EditSession, edited_copy, project_drags
from genie_inr.errors import GenieInputError
from genie_inr.lift import (
    LIFTED_EDIT_BIAS,
    LiftedDragEditor,
    LiftedEditSession,
    function_columns,
    lift,
)
from genie_inr.model import evaluate_sdf, head_parameters

RIDGE = 1e-8
RADIUS = 0.25


def _setup(model, cells, n=2500, seed=0, corner=(0.35, 0.35, 0.35)):
    """The lifted model, a session on uniform samples and 500 more around the handle, its editor and a drag."""
    lifted = lift(model, cells)
    (drag,), _ = project_drags(lifted, [Drag(corner, corner)])
    rng = np.random.default_rng(seed)
    near = np.clip(np.asarray(drag.point) + rng.normal(scale=0.1, size=(500, 3)), -1, 1)
    X = np.concatenate([rng.uniform(-1, 1, (n, 3)), near])
    session = LiftedEditSession(lifted, X, ridge=RIDGE)
    editor = LiftedDragEditor(session, surface_resolution=24)
    moved = Drag.between(drag.point, np.asarray(drag.point) + [0.04, -0.02, 0.0])
    return lifted, session, editor, moved


@pytest.fixture(scope="module")
def m4(small_sphere_model):
    return _setup(small_sphere_model, 4)


def _dense_constrained_least_squares(H, y, gamma, C, d):
    """min |H x - y|^2 + gamma |x|^2 subject to C x = d, by the dense KKT system."""
    n, m = H.shape[1], len(C)
    K = np.block([[H.T @ H + gamma * np.eye(n), C.T], [C, np.zeros((m, m))]])
    return np.linalg.solve(K, np.r_[H.T @ y, d])[:n]


@pytest.mark.parametrize("solve", ["local", "full"])
def test_the_drag_hits_the_handle_and_keeps_the_volume(m4, solve):
    lifted, _, editor, drag = m4
    result = editor.drag([drag], RADIUS, keep_volume=True, solve=solve)
    assert result.locality.handle_miss[0] <= 1e-9
    assert abs(result.locality.volume_change) <= 1e-9 * result.locality.volume_base
    edited = edited_copy(lifted, 0, result.delta, bias=LIFTED_EDIT_BIAS)
    assert abs(evaluate_sdf(edited, np.array([drag.target]))[0, 0]) <= 1e-5  # float32 evaluation
    assert result.solve == solve and result.locality.constraint_names == ["handle 0", "volume"]
    assert 0.0 < result.diagnostics.eta <= 1.0 and np.isfinite(result.diagnostics.relative_residual)


def test_the_full_drag_is_the_plain_drags_problem_on_the_lifted_model(m4):
    """The plain ConstrainedEditor on a plain session of the lifted model (dense H') solves the same problem."""
    lifted, session, editor, drag = m4
    plain_session = EditSession(lifted, session.X, bias=LIFTED_EDIT_BIAS, ridge=RIDGE, method="cholesky")
    plain = ConstrainedEditor(plain_session, surface_resolution=24)
    y, y_plain = editor.drag_target([drag], RADIUS), plain.drag_target([drag], RADIUS)
    assert np.abs(y - y_plain).max() <= 1e-6 * np.abs(y_plain).max()
    assert np.array_equal(editor.handle_constraints([drag.target]).rows, plain.handle_constraints([drag.target]).rows)
    ours = editor.drag([drag], RADIUS, solve="full")
    theirs = plain.drag([drag], RADIUS)
    assert np.linalg.norm(ours.delta - theirs.delta) <= 1e-3 * np.linalg.norm(theirs.delta)
    assert ours.diagnostics.eta == pytest.approx(theirs.diagnostics.eta, rel=1e-4)
    assert ours.diagnostics.gamma == pytest.approx(theirs.diagnostics.gamma, rel=1e-5)


@pytest.mark.parametrize("solve", ["local", "full"])
def test_the_constrained_solve_equals_dense_constrained_least_squares(m4, solve):
    lifted, session, editor, drag = m4
    result = editor.drag([drag], RADIUS, keep_volume=True, solve=solve)
    cols = function_columns(result.functions, lifted.function_dim)
    H = session.features.dense()[:, cols]
    y = editor.drag_target([drag], RADIUS)
    C = np.vstack([editor.handle_constraints([drag.target]).rows, editor.volume_constraint().rows])[:, cols]
    d = np.r_[editor.handle_constraints([drag.target]).values, 0.0]
    expected = _dense_constrained_least_squares(H, y, result.diagnostics.gamma, C, d)
    assert np.linalg.norm(result.delta[cols] - expected) <= 1e-6 * np.linalg.norm(expected)
    fit = H @ expected
    assert result.diagnostics.rms_change == pytest.approx(np.sqrt(np.mean(fit**2)), rel=1e-6)
    support = y != 0
    misfit = np.linalg.norm(fit[support] - y[support]) / np.linalg.norm(y)
    assert result.diagnostics.relative_residual == pytest.approx(misfit, rel=1e-6)


def test_the_local_solve_frees_the_functions_near_the_handle_and_holds_the_rest(m4):
    lifted, _, editor, drag = m4
    result = editor.drag([drag], RADIUS)
    # The ball lies in the knot cell [0, 1]^3: per axis the B-splines 1..3 meet it, B_0 (on [-1, 0]) does not.
    a, b, c = np.unravel_index(result.functions, (4, 4, 4))
    assert len(result.functions) == 27 and (a >= 1).all() and (b >= 1).all() and (c >= 1).all()
    delta = result.delta.reshape(64, lifted.function_dim)
    held = np.setdiff1d(np.arange(64), result.functions)
    assert np.all(delta[held] == 0.0)
    assert np.all(np.abs(delta[result.functions]).max(axis=1) > 0.0)
    assert np.array_equal(result.bounds.moving_functions(0.0), result.functions)


def test_the_far_field_of_a_local_drag_does_not_move_at_all(small_sphere_model):
    """m = 6: per axis the B-splines 0..2 live on [-1, 0.5] and 3..5 on [-0.5, 1]; a ball in y > 0.5 frees only
    functions 3..5 in y, so every point with y < -0.5 lies in the supports of held functions only."""
    lifted, session, editor, drag = _setup(small_sphere_model, 6, corner=(0.05, 0.9, 0.05))
    assert drag.point[1] > 0.55
    result = editor.drag([drag], drag.point[1] - 0.52, solve="local")
    assert (np.unravel_index(result.functions, (6, 6, 6))[1] >= 3).all()
    assert result.locality.handle_miss[0] <= 1e-9
    edited = edited_copy(lifted, 0, result.delta, bias=LIFTED_EDIT_BIAS)
    far = np.random.default_rng(1).uniform(-1, 1, (2000, 3))
    far[:, 1] = np.random.default_rng(2).uniform(-1, -0.5, 2000)
    assert np.array_equal(evaluate_sdf(edited, far), evaluate_sdf(lifted, far))
    near = np.asarray(drag.point)[None] + np.random.default_rng(3).normal(scale=0.02, size=(50, 3))
    assert np.abs(evaluate_sdf(edited, near) - evaluate_sdf(lifted, near)).max() > 1e-4
    assert session.local_factorizations == 1


def test_a_warm_drag_reuses_the_local_factorization(m4):
    lifted, session, editor, drag = m4
    editor.drag([drag], RADIUS)
    before = session.local_factorizations
    for k in range(3):
        moved = Drag.between(drag.point, np.asarray(drag.target) + [0.0, 0.005 * k, 0.0])
        result = editor.drag([moved], RADIUS, keep_volume=True)
        assert result.locality.handle_miss[0] <= 1e-9
    assert session.local_factorizations == before


def test_the_update_bounds_hold_at_the_samples(m4):
    """|df(x)| <= sum_k psi_k(x) |dw_k| max|[h; 1]| at every sample."""
    lifted, session, editor, drag = m4
    result = editor.drag([drag], RADIUS, solve="full")
    change = np.abs(session.features.matvec(result.delta))
    bound = result.bounds.field_change_bound(session.features.psi)
    assert np.all(change <= bound * (1 + 1e-12))
    assert result.bounds.largest_bound >= change.max()
    assert result.to_dict()["bounds"]["changed_functions"] == 64


def test_a_drag_without_samples_in_its_ball_or_with_a_bad_solve_is_refused(m4):
    lifted, _, editor, drag = m4
    with pytest.raises(GenieInputError, match="holds no sample"):
        editor.drag([drag], 1e-4)
    with pytest.raises(GenieInputError, match="unknown lifted drag solve"):
        editor.drag([drag], RADIUS, solve="sparse")
    with pytest.raises(GenieInputError, match="no drag"):
        editor.drag([], RADIUS)


def test_rebase_edits_from_the_current_shape(m4):
    lifted, session, editor, drag = m4
    first = editor.drag([drag], RADIUS)
    editor.rebase(editor.theta + first.delta)
    again = editor.drag([drag], RADIUS)  # the surface already passes through q: a small correction
    assert again.locality.handle_miss[0] <= 1e-9
    assert np.linalg.norm(again.delta) < 0.1 * np.linalg.norm(first.delta)
    original = head_parameters(lifted, 0, LIFTED_EDIT_BIAS)
    editor.rebase(original)
    assert np.array_equal(editor.theta, original)
    assert editor.drag([drag], RADIUS).locality.handle_miss == pytest.approx(first.locality.handle_miss, abs=1e-12)


@pytest.mark.parametrize("solve", ["local", "full"])
def test_a_keep_region_weighs_the_far_samples_as_the_dense_weighted_problem(m4, solve):
    lifted, session, editor, drag = m4
    result = editor.drag([drag], RADIUS, keep_beyond=0.5, keep_weight=50.0, keep_volume=True, solve=solve)
    cols = function_columns(result.functions, lifted.function_dim)
    H = session.features.dense()[:, cols]
    far = np.linalg.norm(session.X - np.asarray(drag.point), axis=1) > 0.5
    w = np.where(far, 50.0, 1.0)
    y = editor.drag_target([drag], RADIUS)
    C = np.vstack([editor.handle_constraints([drag.target]).rows, editor.volume_constraint().rows])[:, cols]
    d = np.r_[editor.handle_constraints([drag.target]).values, 0.0]
    sw = np.sqrt(w)[:, None]
    expected = _dense_constrained_least_squares(sw * H, np.sqrt(w) * y, result.diagnostics.gamma, C, d)
    assert np.linalg.norm(result.delta[cols] - expected) <= 1e-6 * np.linalg.norm(expected)
    assert result.diagnostics.gamma == pytest.approx(50.0 * RIDGE * session.ridge_reference, rel=1e-12)
    assert result.locality.keep_samples == int(far.sum())
    change = H[far] @ expected
    assert result.locality.keep_rms_change == pytest.approx(np.sqrt(np.mean(change**2)), rel=1e-6)
    unweighted = editor.drag([drag], RADIUS, keep_beyond=0.5, keep_weight=None, keep_volume=True, solve=solve)
    # eta: the unweighted span. The solver may answer one drag by its factor and the next by its inverse
    # (lifted_ridge), which agree to about cond(G' + gamma I) times the rounding unit: 1e-8 at this ridge.
    assert unweighted.diagnostics.eta == pytest.approx(result.diagnostics.eta, rel=1e-7)
    assert result.locality.keep_rms_change < np.sqrt(np.mean((H[far] @ unweighted.delta[cols]) ** 2))


def test_the_keep_region_matches_the_plain_keep_region_on_the_lifted_model(m4):
    """The plain drag's keep region, on a plain session of the lifted model, with its ridge set to the same gamma.

    (The plain ridge is relative to lambda_max of the weighted Gram, the lifted one to keep_weight lambda_max(G').)
    """
    lifted, session, editor, drag = m4
    ours = editor.drag([drag], RADIUS, keep_beyond=0.5, solve="full")

    def plain(ridge):
        plain_session = EditSession(lifted, session.X, bias=LIFTED_EDIT_BIAS, ridge=ridge, method="cholesky")
        return ConstrainedEditor(plain_session, surface_resolution=24).drag([drag], RADIUS, keep_beyond=0.5)

    weighted_lambda_max = plain(RIDGE).diagnostics.gamma / RIDGE
    theirs = plain(ours.diagnostics.gamma / weighted_lambda_max)
    assert theirs.diagnostics.gamma == pytest.approx(ours.diagnostics.gamma, rel=1e-4)
    assert ours.locality.keep_samples == theirs.locality.keep_samples
    assert np.linalg.norm(ours.delta - theirs.delta) <= 1e-3 * np.linalg.norm(theirs.delta)


def test_a_handle_reuses_its_keep_region_factorization(m4):
    lifted, session, editor, drag = m4
    editor.drag([drag], RADIUS, keep_beyond=0.5)
    solver = session.keep_region_solver(
        editor.drag([drag], RADIUS, keep_beyond=0.5).functions, editor.near_samples([drag.point], 0.5), 100.0
    ).solver
    moved = Drag.between(drag.point, np.asarray(drag.target) + [0.0, 0.01, 0.0])
    editor.drag([moved], RADIUS, keep_beyond=0.5)
    again = session.keep_region_solver(
        editor.drag([moved], RADIUS, keep_beyond=0.5).functions, editor.near_samples([drag.point], 0.5), 100.0
    ).solver
    assert again is solver
    with pytest.raises(GenieInputError, match="no keep region"):
        editor.drag([drag], RADIUS, keep_beyond=10.0)


@pytest.mark.parametrize("keep_beyond", [None, 0.5])
def test_a_warm_drag_from_cached_unit_moves_equals_a_cold_drag_to_the_same_target(small_sphere_model, keep_beyond):
    lifted, session, editor, drag = _setup(small_sphere_model, 3, n=1500)
    editor.drag([drag], RADIUS, keep_beyond=keep_beyond, keep_volume=True)  # caches this handle's unit moves
    target = Drag.between(drag.point, np.asarray(drag.target) + [0.01, 0.02, -0.01])
    warm = editor.drag([target], RADIUS, keep_beyond=keep_beyond, keep_volume=True)
    cold_editor = LiftedDragEditor(LiftedEditSession(lifted, session.X, ridge=RIDGE), surface_resolution=24)
    cold = cold_editor.drag([target], RADIUS, keep_beyond=keep_beyond, keep_volume=True)
    assert np.linalg.norm(warm.delta - cold.delta) <= 1e-9 * np.linalg.norm(cold.delta)
    assert warm.diagnostics.eta == pytest.approx(cold.diagnostics.eta, rel=1e-9)
    assert warm.locality.handle_miss[0] <= 1e-9
