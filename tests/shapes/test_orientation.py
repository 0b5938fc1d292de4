"""Inside/outside does not depend on which way the triangles face: reversed, mixed, nested and open meshes."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from genie_inr.shapes import load_mesh, make_shape, mesh_signed_distance, orient_faces, save_mesh, sphere_sdf

SPHERE = trimesh.creation.icosphere(subdivisions=3, radius=0.8)
CUBE = trimesh.creation.box(extents=(1.2, 1.2, 1.2)).subdivide().subdivide()
TORUS = trimesh.creation.torus(major_radius=0.6, minor_radius=0.25, major_sections=24, minor_sections=12)


def _probe_points(seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, size=(2000, 3))


def test_a_reversed_sphere_gets_the_sdf_of_the_outward_sphere():
    V, F = np.asarray(SPHERE.vertices), np.asarray(SPHERE.faces)
    fixed = orient_faces(V, F[:, ::-1])
    assert np.array_equal(fixed.F, F)
    assert (fixed.reversed_pieces, fixed.mixed_pieces, fixed.flipped_faces) == (1, 0, len(F))
    X = _probe_points()
    assert np.array_equal(mesh_signed_distance(V, fixed.F, X), mesh_signed_distance(V, F, X))
    # and that SDF is the sphere's, up to the polygon's chord error
    assert np.max(np.abs(mesh_signed_distance(V, fixed.F, X) - sphere_sdf(X, 0.8))) < 0.01


def test_a_cube_with_half_its_faces_flipped_gets_the_sdf_of_the_outward_cube():
    V, F = np.asarray(CUBE.vertices), np.asarray(CUBE.faces)
    mixed = F.copy()
    half = np.asarray(CUBE.triangles_center)[:, 0] > 0.0  # every face on one side of a plane
    mixed[half] = mixed[half][:, ::-1]
    X = _probe_points(1)
    inside = np.all(np.abs(X) < 0.6, axis=1)
    # the mixed cube's winding number is about 0 inside, so its raw sign is wrong there
    assert np.mean(mesh_signed_distance(V, mixed, X)[inside] > 0) > 0.2
    fixed = orient_faces(V, mixed)
    assert fixed.mixed_pieces == 1 and fixed.flipped_faces == int(half.sum())
    assert np.array_equal(fixed.F, F)
    assert np.array_equal(mesh_signed_distance(V, fixed.F, X), mesh_signed_distance(V, F, X))


def test_a_hollow_ball_keeps_its_cavity_whichever_way_its_inner_wall_faces():
    outer = trimesh.creation.icosphere(subdivisions=3, radius=0.9)
    inner = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    V = np.vstack([outer.vertices, inner.vertices])
    right = np.vstack([outer.faces, inner.faces[:, ::-1] + len(outer.vertices)])  # inner wall faces the cavity
    wrong = np.vstack([outer.faces, inner.faces + len(outer.vertices)])
    assert not orient_faces(V, right).changed
    fixed = orient_faces(V, wrong)
    assert np.array_equal(fixed.F, right) and fixed.reversed_pieces == 1
    d = mesh_signed_distance(V, fixed.F, [[0.0, 0.0, 0.0], [0.7, 0.0, 0.0], [0.0, 0.0, 0.95]])
    assert d[0] > 0.45 and d[1] < -0.15 and d[2] > 0.0


def test_the_open_bunny_scan_keeps_every_triangle():
    shape = make_shape("bunny")
    assert shape.repairs == ()
    fixed = orient_faces(shape.V, shape.F)
    assert not fixed.changed and fixed.pieces == 1


def test_a_reversed_mesh_file_loads_outward_and_says_so(tmp_path, caplog):
    path = tmp_path / "inward.ply"
    save_mesh(path, SPHERE.vertices, np.asarray(SPHERE.faces)[:, ::-1])
    with caplog.at_level(logging.WARNING, logger="genie_inr"):
        shape = make_shape(path)
    assert len(shape.repairs) == 1 and "fixed the orientation" in shape.repairs[0]
    assert [r.getMessage() for r in caplog.records if "orientation" in r.getMessage()] == list(shape.repairs)
    X = _probe_points(2)
    expected = make_shape(_written(tmp_path / "outward.ply", SPHERE.vertices, SPHERE.faces)).signed_distance(X)
    assert np.array_equal(shape.signed_distance(X), expected)


def _written(path, V, F):
    save_mesh(path, V, F)
    return path


@settings(max_examples=25, deadline=None)
@given(
    mesh=st.sampled_from([SPHERE, CUBE, TORUS]),
    flips=st.integers(min_value=0, max_value=2**32 - 1),
    fraction=st.sampled_from([0.0, 0.1, 0.5, 0.9, 1.0]),
)
def test_any_pattern_of_reversed_faces_is_undone(mesh, flips, fraction):
    """Reversed faces, a generated class: any subset of a closed mesh's triangles, all of them included."""
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    chosen = np.random.default_rng(flips).random(len(F)) < fraction
    scrambled = F.copy()
    scrambled[chosen] = scrambled[chosen][:, ::-1]
    fixed = orient_faces(V, scrambled)
    assert np.array_equal(fixed.F, F)
    assert fixed.flipped_faces == int(chosen.sum())
    assert fixed.changed == bool(chosen.any())


def _sheet(bend: float) -> tuple[np.ndarray, np.ndarray]:
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, 5), np.linspace(-1, 1, 5), indexing="ij"), -1).reshape(-1, 2)
    V = np.column_stack([grid, bend * grid[:, 0] ** 2])
    quads = [(i * 5 + j, (i + 1) * 5 + j, (i + 1) * 5 + j + 1, i * 5 + j + 1) for i in range(4) for j in range(4)]
    return V, np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])


def test_a_flat_open_sheet_keeps_its_orientation_either_way():
    V, F = _sheet(0.0)
    for faces in (F, F[:, ::-1]):
        fixed = orient_faces(V, faces)
        assert not fixed.changed and fixed.pieces == 1


def test_a_curved_open_sheet_faces_the_same_way_from_either_orientation():
    V, F = _sheet(0.3)
    assert np.array_equal(orient_faces(V, F).F, orient_faces(V, F[:, ::-1]).F)


SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"


@pytest.mark.parametrize("name", ["stanford-bunny", "spot", "cow", "fandisk"])
def test_reversed_and_mixed_copies_of_the_shared_meshes_orient_to_the_original(name):
    path = SHARED_DATA / f"{name}.obj"
    if not path.exists():
        pytest.skip(f"{path} is not here (the shared test meshes come with the development checkout)")
    V, F = load_mesh(path)
    assert not orient_faces(V, F).changed
    mixed = F.copy()
    half = np.random.default_rng(0).random(len(F)) < 0.5
    mixed[half] = mixed[half][:, ::-1]
    for variant in (F[:, ::-1], mixed):
        assert np.array_equal(orient_faces(V, variant).F, F)  # so their fits are the original's, bit for bit
