"""Drags and brushes in the editor, in-process: the handle is met, the edit is ConstrainedEditor's, undo restores."""

import asyncio
import time
from types import SimpleNamespace

import numpy as np
import pytest

from genie_inr.deform import Deformation
from genie_inr.edit import ConstrainedEditor, Drag, EditSession
from genie_inr.errors import GenieInputError
from genie_inr.mesh import NarrowBandMesher
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters, with_head_parameters
from genie_inr.shapes import mesh_unsigned_distance
from genie_inr.view.editor import STROKE_SURFACE_RESOLUTION
from genie_inr.view.picking import first_ray_hit
from genie_inr.view.strokes import MAX_MOVE, MAX_TWIST_DEGREES, StrokeSettings, bounded_move

R = 40
NUM_MODES = 3
# The torus head (major radius 0.55, minor 0.25) crosses the +x axis at x = 0.8.
RAY = ((1.5, 0.0, 0.0), (-1.0, 0.0, 0.0))


def chamfer(a, b):
    return surface_distances(a[0], a[1], b[0], b[1], n=3000, seed=0).chamfer


def point_to_mesh(q, V, F):
    return float(mesh_unsigned_distance(V, F, np.asarray([q]))[0])


def test_first_ray_hit_is_the_nearest_crossing_of_a_closed_mesh():
    # An octahedron |x| + |y| + |z| = 1: the ray along -x from x = 3 enters at x = 1, the one from inside at -1.
    V = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    np.testing.assert_allclose(first_ray_hit([3.0, 0.1, 0.2], [-2.0, 0, 0], V, F), [0.7, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(first_ray_hit([0.0, 0.1, 0.2], [-1.0, 0, 0], V, F), [-0.7, 0.1, 0.2], atol=1e-12)
    assert first_ray_hit([3.0, 0.1, 0.2], [1.0, 0, 0], V, F) is None  # pointing away
    with pytest.raises(GenieInputError, match="direction is zero"):
        first_ray_hit([3.0, 0, 0], [0, 0, 0], V, F)


def test_a_click_picks_the_shown_surface_on_the_ray(fresh):
    p = fresh.editor.pick(*RAY)
    assert p is not None and p[1] == 0.0 and p[2] == 0.0
    assert abs(p[0] - 0.8) < 2.0 / (R - 1)  # the torus's outer equator, within a grid step
    assert fresh.editor.pick((1.5, 0.9, 0.9), (1.0, 0.0, 0.0)) is None
    assert fresh.click((1.5, 0.9, 0.9), (1.0, 0.0, 0.0)) is None and "missed" in fresh.status_text


def test_rebase_equals_an_editor_on_the_model_with_that_theta(closed_form_model):
    X = np.random.default_rng(1).uniform(-1, 1, size=(3000, 3))
    session = EditSession(closed_form_model, X)
    theta = head_parameters(closed_form_model, 0) + 0.02 * session.modes.vectors[:, 0]
    rebased = ConstrainedEditor(session, 0, 32)
    rebased.rebase(theta)
    direct = ConstrainedEditor(EditSession(with_head_parameters(closed_form_model, 0, theta), X), 0, 32)
    direct.theta = theta  # the model stores theta in float32; the rebased editor keeps it in float64
    drag = [Drag((0.8, 0.0, 0.0), (0.85, 0.0, 0.02))]
    a, b = rebased.drag(drag, 0.2, keep_volume=True), direct.drag(drag, 0.2, keep_volume=True)
    np.testing.assert_allclose(a.delta, b.delta, rtol=1e-6, atol=1e-9 * np.abs(b.delta).max())
    np.testing.assert_allclose(rebased.gradients, direct.gradients, atol=1e-6)
    with pytest.raises(GenieInputError, match="shape"):
        rebased.rebase(theta[:-1])


def test_a_handle_drag_passes_through_the_handle_and_undo_restores_the_mesh(fresh):
    ed = fresh.editor
    base = ed.last_update
    p = fresh.click(*RAY)
    q = p + np.array([0.06, 0.0, 0.03])
    version = fresh.mesh_version
    update = fresh.move_stroke(q)
    assert fresh.mesh_version == version + 1
    assert update.handle_miss < 1e-9  # an exact constraint, float64
    assert point_to_mesh(q, update.mesh.V, update.mesh.F) < 0.01  # the meshed surface passes through the handle
    assert "handle miss" in fresh.status_text and "leakage" in fresh.status_text and "η" in fresh.status_text
    # The edit is ConstrainedEditor.drag's from the shown theta, and the mesh is the mesher's mesh of it.
    theta0 = head_parameters(ed.checkpoint.model, 0)
    own = ConstrainedEditor(ed.session, 0, STROKE_SURFACE_RESOLUTION).drag(
        [Drag(tuple(p), tuple(q))], 0.15, far_distance=0.45
    )
    np.testing.assert_allclose(update.result.delta, own.delta, rtol=1e-9, atol=1e-12)
    expected = NarrowBandMesher(ed.checkpoint.model, R).mesh(theta0 + own.delta)
    assert chamfer((update.mesh.V, update.mesh.F), expected) < 1e-6
    assert chamfer((update.mesh.V, update.mesh.F), (base.V, base.F)) > 1e-4
    # A second move solves from the same start, not from the first move's result.
    again = fresh.move_stroke(q)
    np.testing.assert_allclose(again.result.delta, own.delta, rtol=1e-9, atol=1e-12)
    restored = fresh.undo()
    assert fresh.handle is None and ed.stroke is None
    np.testing.assert_array_equal(restored.F, base.F)
    np.testing.assert_allclose(restored.V, base.V, atol=1e-6)


def test_released_strokes_stack_commit_keeps_them_and_undo_drops_the_last(fresh):
    ed = fresh.editor
    base = ed.last_update
    p = fresh.click(*RAY)
    fresh.move_stroke(p + np.array([0.05, 0.0, 0.0]))
    fresh.end_stroke()
    one = ed.last_update
    assert fresh.handle is None and len(ed.strokes) == 1
    second = ed.pick((0.0, 0.9, 0.0), (0.0, -1.0, 0.0))  # the torus's top, far from the first stroke
    assert second is not None
    fresh.begin_stroke(second)
    fresh.move_stroke(ed.stroke.point + np.array([0.0, 0.0, 0.04]))
    two = ed.last_update
    undone = fresh.undo()  # drops the second stroke only (float32 rounding of the band's values apart)
    np.testing.assert_array_equal(undone.F, one.F)
    np.testing.assert_allclose(undone.V, one.V, atol=1e-4)
    committed = fresh.commit()
    assert chamfer((committed.V, committed.F), (one.V, one.F)) < 1e-6
    record = ed.edited_checkpoint().edits[-1]
    assert record["tool"] == "view" and record["target"] == "sliders" and record["strokes"][0]["tool"] == "drag"
    assert chamfer((two.V, two.F), (one.V, one.F)) > 1e-5
    back = fresh.undo()  # now the commit
    np.testing.assert_array_equal(back.F, base.F)


def test_grab_and_twist_brushes_are_constrained_editor_brushes(fresh):
    ed = fresh.editor
    base = ed.last_update
    p = fresh.click(*RAY)
    settings = StrokeSettings("grab", radius=0.2, keep_beyond=0.5, keep=True)
    fresh.begin_stroke(p, settings)
    grab = fresh.move_stroke(p + np.array([0.05, 0.0, 0.0]))
    own = ConstrainedEditor(ed.session, 0, STROKE_SURFACE_RESOLUTION).brush(
        Deformation("grab", tuple(p), 0.2, move=(0.05, 0.0, 0.0)), keep_beyond=0.5, far_distance=0.5
    )
    np.testing.assert_allclose(grab.result.delta, own.delta, rtol=1e-9, atol=1e-12)
    assert grab.handle_miss is None and grab.result.locality.keep_samples > 0
    assert chamfer((grab.mesh.V, grab.mesh.F), (base.V, base.F)) > 1e-5
    fresh.undo()
    fresh.begin_stroke(p, StrokeSettings("twist", radius=0.2, keep_volume=True))
    half = np.deg2rad(30.0) / 2
    twist = fresh.move_stroke(p, (np.cos(half), np.sin(half), 0.0, 0.0))  # 30 degrees about +x
    own = ConstrainedEditor(ed.session, 0, STROKE_SURFACE_RESOLUTION).brush(
        Deformation("twist", tuple(p), 0.2, angle_degrees=30.0, axis=(1.0, 0.0, 0.0)),
        keep_volume=True,
        far_distance=0.45,
    )
    np.testing.assert_allclose(twist.result.delta, own.delta, rtol=1e-6, atol=1e-9 * np.abs(own.delta).max())
    assert abs(twist.result.locality.constraint_residuals[0]) < 1e-10  # the first-order volume is held


def test_the_handle_callback_solves_for_the_latest_pose_of_the_shown_handle(fresh):
    p = fresh.click(*RAY)
    version = fresh.mesh_version
    q = p + np.array([0.04, 0.0, 0.0])
    # A late pose of a handle no longer shown (a new click replaced it) is dropped, whatever comes after it.
    stale = SimpleNamespace(position=p + 0.1, wxyz=np.array([1.0, 0, 0, 0]))
    asyncio.run(fresh._on_handle_update(SimpleNamespace(target=stale, phase="update")))
    assert fresh.controls.wait_idle(60)
    assert fresh.mesh_version == version and "target" not in fresh.editor.stroke.record
    for target in (p + 0.01, q):  # two poses at once: the worker may skip the first, never the last
        fresh.handle.position = tuple(target)
        asyncio.run(fresh._on_handle_update(SimpleNamespace(target=fresh.handle, phase="update")))
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
        fresh.editor.stroke is not None and fresh.editor.stroke.record.get("target") == q.tolist()
    ):
        time.sleep(0.05)
    assert fresh.editor.stroke.record["target"] == q.tolist()
    # the record is written before the mesh is shown: wait for the worker before counting meshes
    assert fresh.controls.wait_idle(60) and fresh.editor.stroke.record["target"] == q.tolist()
    assert fresh.mesh_version > version


def test_strokes_are_bounded_and_bad_input_is_refused(fresh):
    m = bounded_move([0.0, 0, 0], [1.0, 0, 0], [0.0, 1.0, 0, 0])  # 180 degrees about x
    assert np.linalg.norm(m.target) == pytest.approx(MAX_MOVE) and m.angle_degrees == MAX_TWIST_DEGREES
    with pytest.raises(GenieInputError, match="no drag or brush"):
        fresh.editor.move_stroke([0.0, 0.0, 0.0])
    with pytest.raises(GenieInputError, match="unknown stroke tool"):
        StrokeSettings("smudge")
    with pytest.raises(GenieInputError, match="radius"):
        StrokeSettings(radius=0.0)
    with pytest.raises(GenieInputError, match="inside"):
        fresh.editor.begin_stroke([2.0, 0.0, 0.0])
    fresh.begin_stroke(fresh.editor.pick(*RAY))
    with pytest.raises(GenieInputError, match="finite"):
        fresh.editor.move_stroke([np.nan, 0.0, 0.0])
