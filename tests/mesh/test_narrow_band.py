import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.mesh import NarrowBandMesher, crossing_blocks_mesh, grid_features
from genie_inr.mesh.block_classification import certified_signs
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters

R = 40


@pytest.fixture(scope="module")
def torus_model(closed_form_model):
    return closed_form_model


@pytest.fixture(scope="module")
def dense(torus_model):
    return grid_features(torus_model, R)


def assert_same_mesh(V, F, Vd, Fd):
    """Same vertex and face counts, and every vertex of one on the other (float32 mat-vec rounding)."""
    assert (len(V), len(F)) == (len(Vd), len(Fd))
    d = surface_distances(V, F, Vd, Fd, n=5000, seed=0)
    assert d.hausdorff < 1e-5
    assert d.chamfer < 1e-6


def test_band_mesh_equals_the_dense_mesh_of_cached_grid_features(torus_model, dense):
    theta = head_parameters(torus_model, 0)
    mesher = NarrowBandMesher(torus_model, R)
    V, F = mesher.mesh(theta)
    assert_same_mesh(V, F, *dense.mesh(theta))
    stats = mesher.last_stats
    assert stats is not None and stats.evaluated_blocks == stats.cached_blocks > 0
    # The band is a fraction of the grid: that is the point.
    assert stats.cached_blocks < 0.7 * mesher.num_blocks**3


def test_band_follows_an_edit_and_reuses_the_cache(torus_model, dense):
    theta = head_parameters(torus_model, 0)
    mesher = NarrowBandMesher(torus_model, R)
    mesher.mesh(theta)
    edited = theta.copy()
    edited[-1] -= 0.08  # a bias shift grows the shape by about 0.08: new blocks enter the band
    V, F = mesher.mesh(edited)
    assert mesher.last_stats is not None and mesher.last_stats.evaluated_blocks > 0
    assert_same_mesh(V, F, *dense.mesh(edited))
    V2, F2 = mesher.mesh(edited)
    assert mesher.last_stats.evaluated_blocks == 0
    np.testing.assert_allclose(V2, V, atol=1e-12)
    np.testing.assert_array_equal(F2, F)
    # Back to the base: stale values left from the edit must not leak into the mesh.
    assert_same_mesh(*mesher.mesh(theta), *dense.mesh(theta))


def test_a_small_memory_budget_bounds_the_cache_and_keeps_the_mesh(torus_model, dense):
    theta = head_parameters(torus_model, 0)
    roomy = NarrowBandMesher(torus_model, R)
    roomy.mesh(theta)
    assert roomy.last_stats is not None
    budget = roomy.cache_bytes // 2
    small = NarrowBandMesher(torus_model, R, memory_budget=budget)
    for t in (theta, theta + 0.05 * np.eye(len(theta))[-1], theta):
        V, F = small.mesh(t)
        assert small.cache_bytes <= budget
        assert_same_mesh(V, F, *dense.mesh(t))


def test_bad_input_is_refused(torus_model):
    mesher = NarrowBandMesher(torus_model, 16)
    with pytest.raises(GenieInputError, match="entries"):
        mesher.mesh(np.zeros(3))
    theta = head_parameters(torus_model, 0)
    with pytest.raises(GenieInputError, match="NaN"):
        mesher.mesh(np.full_like(theta, np.nan))
    away = np.zeros_like(theta)
    away[-1] = 5.0
    with pytest.raises(GenieInputError, match="no zero crossing"):
        mesher.mesh(away)
    with pytest.raises(GenieInputError, match="memory budget"):
        NarrowBandMesher(torus_model, 64, memory_budget=1000)
    with pytest.raises(GenieInputError, match="at least 8"):
        NarrowBandMesher(torus_model, 7)


def test_a_basis_gives_the_same_meshes_in_and_out_of_its_span(torus_model, dense):
    theta = head_parameters(torus_model, 0)
    mode = np.random.default_rng(1).normal(size=len(theta)) * 1e-3
    mesher = NarrowBandMesher(torus_model, R)
    mesher.set_basis(np.stack([theta, mode], axis=1))
    for t in (theta, theta + 2.0 * mode):  # in the span: the projected features serve it, 2 columns
        assert_same_mesh(*mesher.mesh(t), *dense.mesh(t))
        assert mesher.last_stats is not None and mesher.last_stats.matvec_columns == 2
    outside = theta + 0.05 * np.eye(len(theta))[-1]
    assert_same_mesh(*mesher.mesh(outside), *dense.mesh(outside))
    assert mesher.last_stats.matvec_columns == len(theta)
    mesher.set_basis(None)
    assert_same_mesh(*mesher.mesh(theta), *dense.mesh(theta))
    assert mesher.last_stats.matvec_columns == len(theta)
    with pytest.raises(GenieInputError, match="basis"):
        mesher.set_basis(np.zeros((3, 2)))


def test_marching_cubes_input_is_what_mesh_meshes(torus_model):
    theta = head_parameters(torus_model, 0)
    mesher = NarrowBandMesher(torus_model, R)
    values, crossing = mesher.marching_cubes_input(theta)
    assert values.shape == (R,) * 3 and crossing.shape == (mesher.num_blocks,) * 3
    assert 0 < crossing.sum() < crossing.size
    V, F = crossing_blocks_mesh(values, crossing, mesher.block, mesher.step)
    Vm, Fm = mesher.mesh(theta)
    np.testing.assert_array_equal(V, Vm)
    np.testing.assert_array_equal(F, Fm)


def test_flying_edges_meshes_the_same_surface_after_an_edit(torus_model, dense):
    theta = head_parameters(torus_model, 0)
    edited = theta.copy()
    edited[-1] -= 0.08
    mesher = NarrowBandMesher(torus_model, R, marching_cubes="flying-edges")
    for t in (theta, edited, theta):
        V, F = mesher.mesh(t)
        Vd, Fd = dense.mesh(t)
        d = surface_distances(V, F, Vd, Fd, n=5000, seed=0)
        assert d.chamfer < 1e-6 and d.hausdorff < 1e-5
    with pytest.raises(GenieInputError, match="unknown marching-cubes method"):
        NarrowBandMesher(torus_model, R, marching_cubes="skimage")


def test_flying_edges_leaves_certified_upper_neighbours_constant_and_meshes_the_same(torus_model):
    # Flying edges reads values only on edges that change sign: an inactive upper neighbour whose computed lower
    # neighbours keep its sign keeps its constant, and the mesh is the one of all true values.
    from genie_inr.mesh import flying_edges_mesh

    theta = head_parameters(torus_model, 0)
    rng = np.random.default_rng(3)
    mesher = NarrowBandMesher(torus_model, R, marching_cubes="flying-edges")
    for t in (theta, theta + 0.002 * rng.standard_normal(theta.shape), 1.5 * theta, theta):  # 1.5x: steeper
        V, F = mesher.mesh(t)
        stats = mesher.last_stats
        values, _ = mesher.marching_cubes_input(t)  # every upper neighbour computed, for any method
        Vf, Ff = flying_edges_mesh(values, mesher.step)
        np.testing.assert_array_equal(F, Ff)  # the same triangles: only signs are read at the constants
        np.testing.assert_allclose(V, Vf, rtol=0, atol=1e-6)  # a mat-vec over other rows may round differently
        full = NarrowBandMesher(torus_model, R, marching_cubes="lewiner")
        full.mesh(t)
        assert full.last_stats.active_blocks == stats.active_blocks
        assert stats.active_blocks <= stats.computed_blocks < full.last_stats.computed_blocks
    mesher.certify_neighbours = False  # the comparison switch: every upper neighbour computed, the same mesh
    Vo, Fo = mesher.mesh(theta)
    assert mesher.last_stats.computed_blocks == full.last_stats.computed_blocks
    np.testing.assert_array_equal(Fo, F)
    np.testing.assert_allclose(Vo, V, rtol=0, atol=1e-6)


def test_an_upper_neighbour_is_certified_only_when_every_computed_node_below_keeps_its_sign(torus_model):
    mesher = NarrowBandMesher(torus_model, R, marching_cubes="flying-edges")
    nb, b, step = mesher.num_blocks, mesher.block, mesher.step
    threshold = 2.0 * mesher.lipschitz * step
    upper = np.zeros((nb,) * 3, dtype=bool)
    computed = np.zeros_like(upper)
    sign = np.ones((nb,) * 3, dtype=np.int8)
    upper[2, 2, 3] = upper[2, 3, 2] = upper[3, 2, 2] = upper[5, 5, 5] = True
    computed[2, 2, 2] = True  # the lower neighbour of the first three; (5, 5, 5) has none
    sign[2, 3, 2] = -1  # a constant of the other sign than the computed values below it
    values = np.ones((R,) * 3, dtype=np.float32)
    values[2 * b : 3 * b, 2 * b : 3 * b, 2 * b : 3 * b] = 1.01 * threshold
    values[3 * b - 1, 2 * b, 2 * b] = 0.99 * threshold  # one node of the top layer along axis 0 too close
    certified = certified_signs(upper, computed, sign, values, mesher.grid, mesher.lipschitz)
    assert certified[2, 2, 3] and certified[5, 5, 5]
    assert not certified[2, 3, 2] and not certified[3, 2, 2]
    assert int(certified.sum()) == 2
