"""Bends, regions and trajectories: identity at angle 0, rigid inside the region, same faces."""

from __future__ import annotations

import numpy as np
import pytest

from genie_inr.deform import (
    Deformation,
    ball_weights,
    bent_points,
    deformation_sequence,
    load_vertex_selection,
    selection_weights,
    trajectory_times,
)
from genie_inr.errors import GenieInputError

#: One stroke of each brush.
STROKES = [
    Deformation("grab", (0.1, 0.2, 0.0), 0.3, move=(0.0, 0.1, 0.05), biscale=True),
    Deformation("twist", (0.0, 0.1, 0.0), 0.4, angle_degrees=30.0, axis=(0.0, 1.0, 0.0)),
    Deformation("scale", (0.0, 0.0, 0.1), 0.5, factor=1.2),
    Deformation("bend", (0.0, 0.5, 0.0), 0.3, angle_degrees=20.0, axis=(0, 0, 1), hinge=(0.0, 0.3, 0.0)),
]


def test_bend_at_angle_zero_is_the_identity(sphere_mesh):
    V, _ = sphere_mesh
    w = ball_weights(V, [0, 0.9, 0], 0.5, 0.3)
    assert np.array_equal(bent_points(V, [0, 0.5, 0], [1, 0, 0], 0.0, w), V)


def test_bend_turns_the_region_rigidly_and_leaves_the_far_side():
    X = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    w = ball_weights(X, [0, 1, 0], 0.2, 0.2)
    assert w.tolist() == [1.0, 0.0]
    Y = bent_points(X, [0, 0, 0], [1, 0, 0], np.pi / 2, w)
    np.testing.assert_allclose(Y, [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0]], atol=1e-15)


def test_ball_weights_fall_smoothly_from_one_to_zero():
    d = np.linspace(0, 2, 201)
    w = ball_weights(d[:, None] * np.array([1.0, 0, 0]), [0, 0, 0], 0.5, 1.0)
    assert np.all(w[d <= 0.5] == 1.0) and np.all(w[d >= 1.5] == 0.0)
    assert np.all(np.diff(w) <= 0)
    assert w[np.argmin(np.abs(d - 1.0))] == pytest.approx(0.5)


@pytest.mark.parametrize(
    "deformation",
    [
        Deformation("grab", (0.0, 0.9, 0.0), 0.3, move=(0.2, 0.0, 0.0), biscale=True),
        Deformation("twist", (0.0, 0.9, 0.0), 0.3, angle_degrees=40.0, axis=(0.0, 1.0, 0.0)),
        Deformation("scale", (0.0, 0.9, 0.0), 0.3, factor=1.3),
        Deformation("bend", (0.0, 0.9, 0.0), 0.4, angle_degrees=30.0, axis=(1.0, 0.0, 0.0), hinge=(0, 0.5, 0)),
    ],
    ids=lambda d: d.brush,
)
def test_a_sequence_starts_at_the_input_keeps_faces_and_moves_monotonically(sphere_mesh, deformation):
    V, F = sphere_mesh
    seq = deformation_sequence(V, deformation, 5)
    assert len(seq) == 5 and all(s.shape == V.shape for s in seq)
    assert np.array_equal(seq[0], V)
    moved = [float(np.abs(s - V).max()) for s in seq]
    assert np.all(np.diff(moved) > 0)
    # Same faces, and no triangle flips to zero area: the mesh stays a manifold with the same connectivity.
    areas = np.linalg.norm(np.cross(seq[-1][F[:, 1]] - seq[-1][F[:, 0]], seq[-1][F[:, 2]] - seq[-1][F[:, 0]]), axis=1)
    assert areas.min() > 0


def test_grab_sequence_moves_the_centre_along_the_requested_vector():
    d = Deformation("grab", (0.1, 0.2, 0.3), 0.25, move=(0.0, 0.3, -0.3))
    seq = deformation_sequence([[0.1, 0.2, 0.3]], d, 4)
    np.testing.assert_allclose([s[0] for s in seq], [[0.1, 0.2 + 0.1 * k, 0.3 - 0.1 * k] for k in range(4)], atol=1e-15)


def test_selection_weights_and_file(tmp_path, sphere_mesh):
    V, _ = sphere_mesh
    path = tmp_path / "sel.txt"
    path.write_text("# the top vertices\n" + ",".join(map(str, np.flatnonzero(V[:, 1] > 0.8))) + "\n")
    idx = load_vertex_selection(path, len(V))
    w = selection_weights(V, idx, 0.2)
    assert np.all(w[idx] == 1.0) and np.all(w[V[:, 1] < 0.5] == 0.0)
    path.write_text(f"0 {len(V)}\n")
    with pytest.raises(GenieInputError, match="out of range"):
        load_vertex_selection(path, len(V))


def test_bad_strokes_are_refused():
    with pytest.raises(GenieInputError, match="needs --move"):
        Deformation("grab", (0, 0, 0), 0.1)
    with pytest.raises(GenieInputError, match="does not apply"):
        Deformation("scale", (0, 0, 0), 0.1, factor=1.1, move=(0, 0, 1))
    with pytest.raises(GenieInputError, match="axis"):
        Deformation("bend", (0, 0, 0), 0.1, angle_degrees=10, axis=(0, 0, 0))
    with pytest.raises(GenieInputError, match="unknown brush"):
        Deformation("smear", (0, 0, 0), 0.1)
    with pytest.raises(GenieInputError, match="at least 2"):
        trajectory_times(1)


@pytest.mark.parametrize("stroke", STROKES)
def test_strokes_are_covariant_under_a_similarity(stroke):
    V = np.random.default_rng(0).uniform(-1, 1, size=(200, 3))
    origin, scale = np.array([0.3, -0.2, 0.1]), 2.5
    moved = stroke.in_frame(origin, scale).deformed_vertices((V - origin) * scale, 0.7)
    np.testing.assert_allclose(moved, (stroke.deformed_vertices(V, 0.7) - origin) * scale, atol=1e-12)


@pytest.mark.parametrize("stroke", STROKES)
def test_the_displacement_is_the_full_stroke_less_the_points(stroke):
    rng = np.random.default_rng(1)
    V = rng.uniform(-1, 1, size=(300, 3))
    w = rng.uniform(0, 1, size=300)
    for weights in (None, w):
        u = stroke.displacement(V, weights)
        np.testing.assert_allclose(u, stroke.deformed_vertices(V, 1.0, weights) - V, rtol=0, atol=1e-15)
        assert np.abs(u).max() > 1e-3  # the stroke moves these points
    with pytest.raises(GenieInputError, match="weights have shape"):
        stroke.displacement(V, w[:5])
