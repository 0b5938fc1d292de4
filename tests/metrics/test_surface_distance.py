import numpy as np
import pytest
import trimesh

from genie_inr.metrics import chamfer_distance, compare_meshes, hausdorff_distance, surface_distances


def sphere(radius, center=(0.0, 0.0, 0.0)):
    m = trimesh.creation.icosphere(subdivisions=6, radius=radius)
    return np.asarray(m.vertices) + np.asarray(center), np.asarray(m.faces)


def test_identical_meshes_give_zero():
    V, F = sphere(0.9)
    d = surface_distances(V, F, V, F, n=20000)
    assert d.chamfer < 1e-12 and d.chamfer_squared < 1e-24 and d.hausdorff < 1e-12


def test_translated_mesh_gives_hausdorff_equal_to_the_shift():
    V, F = sphere(0.9)
    t = np.array([0.03, -0.04, 0.0])  # |t| = 0.05
    d = hausdorff_distance(V, F, V + t, F, n=100000)
    # The farthest point of a sphere from its shifted copy is at distance |t|; sampling
    # reaches it to within the spacing of the samples.
    assert d == pytest.approx(0.05, abs=1e-3)
    assert d <= 0.05 + 1e-4


def test_concentric_spheres_give_chamfer_twice_the_gap():
    r1, r2 = 0.9, 0.8
    VA, FA = sphere(r1)
    VB, FB = sphere(r2)
    d = surface_distances(VA, FA, VB, FB, n=50000)
    # Tessellation moves face points inwards by at most the chord sag (~1e-4 here).
    assert d.chamfer == pytest.approx(2 * (r1 - r2), abs=5e-4)
    assert d.chamfer_squared == pytest.approx(2 * (r1 - r2) ** 2, rel=1e-2)
    assert d.hausdorff == pytest.approx(r1 - r2, abs=5e-4)
    assert chamfer_distance(VA, FA, VB, FB, n=50000) == d.chamfer


def test_metrics_are_seeded():
    VA, FA = sphere(0.9)
    VB, FB = sphere(0.85, (0.01, 0, 0))
    assert surface_distances(VA, FA, VB, FB, n=5000, seed=1) == surface_distances(VA, FA, VB, FB, n=5000, seed=1)
    assert surface_distances(VA, FA, VB, FB, n=5000, seed=1) != surface_distances(VA, FA, VB, FB, n=5000, seed=2)


def test_compare_meshes_measures_in_the_reference_normalized_frame():
    VA, FA = sphere(0.9)  # already normalized: longest side 1.8, centred
    VB, FB = sphere(0.8)
    plain = surface_distances(VA, FA, VB, FB, n=20000)
    assert compare_meshes(VA, FA, VB, FB, n=20000).chamfer == pytest.approx(plain.chamfer, rel=1e-9)
    # The same pair in another frame (scaled by 10 and moved) measures the same.
    moved = compare_meshes(VA * 10 + 3.0, FA, VB * 10 + 3.0, FB, n=20000)
    assert moved.chamfer == pytest.approx(plain.chamfer, rel=1e-9)
    assert moved.hausdorff == pytest.approx(plain.hausdorff, rel=1e-9)
