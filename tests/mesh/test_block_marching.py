import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.mesh import crossing_blocks_mesh, edge_face_counts, grid_points, marching_cubes_mesh


def field_on_grid(sdf, R):
    X = grid_points(R)
    return sdf(X).reshape(R, R, R).astype(np.float32)


def sphere(center, radius):
    return lambda X: np.linalg.norm(X - np.asarray(center), axis=1) - radius


def torus(X):
    return np.hypot(np.hypot(X[:, 0], X[:, 1]) - 0.5, X[:, 2]) - 0.2


def three_balls(X):
    return np.minimum.reduce(
        [sphere((-0.5, -0.4, 0.0), 0.3)(X), sphere((0.45, 0.4, 0.1), 0.35)(X), sphere((0.0, 0.5, -0.6), 0.2)(X)]
    )


def crossing_blocks_of(values, block):
    """Blocks (nb, nb, nb) owning a cell with a sign change (skimage's test: value > 0 or not)."""
    R = values.shape[0]
    nb = -(-R // block)
    positive = values > 0
    corners = [positive[i : R - 1 + i, j : R - 1 + j, k : R - 1 + k] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    change = np.logical_or.reduce(corners) & ~np.logical_and.reduce(corners)  # cells by lower corner
    padded = np.zeros((nb * block,) * 3, dtype=bool)
    padded[: R - 1, : R - 1, : R - 1] = change
    return padded.reshape(nb, block, nb, block, nb, block).any(axis=(1, 3, 5))


def edges_in_one_face(F):
    return int((edge_face_counts(F) == 1).sum())


def oriented_triangles(V, F):
    """Faces as sorted rows of vertex coordinates, each rotated to start at its smallest vertex."""
    order = np.lexsort(V.T[::-1])
    rank = np.empty(len(V), dtype=np.int64)
    rank[order] = np.arange(len(V))
    G = rank[F]
    r = np.argmin(G, axis=1)
    rows = np.arange(len(G))
    G = np.stack([G[rows, (r + i) % 3] for i in range(3)], axis=1)
    return G[np.lexsort(G.T[::-1])]


def assert_same_mesh(V, F, Vd, Fd):
    """The same vertex set (exactly), the same triangles with the same orientation, the same open edges."""
    assert V.dtype == np.float64 and F.dtype == np.int64
    assert (len(V), len(F)) == (len(Vd), len(Fd))
    np.testing.assert_array_equal(V[np.lexsort(V.T[::-1])], Vd[np.lexsort(Vd.T[::-1])])
    np.testing.assert_array_equal(oriented_triangles(V, F), oriented_triangles(Vd, Fd))
    assert edges_in_one_face(F) == edges_in_one_face(Fd)


@pytest.mark.parametrize(
    ("name", "sdf", "R", "block"),
    [
        ("sphere", sphere((0.05, -0.1, 0.02), 0.55), 33, 4),
        ("torus", torus, 40, 4),
        ("three components", three_balls, 36, 4),
        ("touching the border", sphere((0.8, 0.0, 0.0), 0.5), 30, 4),
        ("block not dividing R", torus, 31, 7),
        ("block not dividing R - 1", three_balls, 30, 4),
    ],
)
def test_crossing_blocks_mesh_is_the_dense_mesh(name, sdf, R, block):
    values = field_on_grid(sdf, R)
    crossing = crossing_blocks_of(values, block)
    assert not crossing.all()  # the band is a part of the grid
    V, F = crossing_blocks_mesh(values, crossing, block, 2 / (R - 1))
    Vd, Fd = marching_cubes_mesh(values.astype(np.float64))
    assert_same_mesh(V, F, Vd, Fd)
    closed = name != "touching the border"
    assert (edges_in_one_face(Fd) == 0) == closed


def test_cells_outside_the_crossing_blocks_make_no_triangle():
    R, block = 36, 4
    values = field_on_grid(three_balls, R)
    alone = field_on_grid(sphere((0.45, 0.4, 0.1), 0.35), R)
    # The blocks of one ball only: the mesh is that ball's, the other two are not meshed.
    V, F = crossing_blocks_mesh(values, crossing_blocks_of(alone, block), block, 2 / (R - 1))
    assert_same_mesh(V, F, *marching_cubes_mesh(alone.astype(np.float64)))
    assert edges_in_one_face(F) == 0


def test_no_crossing_cell_gives_an_empty_mesh_and_bad_shapes_are_refused():
    R, block = 20, 4
    values = field_on_grid(sphere((0, 0, 0), 0.5), R)
    V, F = crossing_blocks_mesh(values, np.zeros((5, 5, 5), dtype=bool), block, 2 / (R - 1))
    assert V.shape == (0, 3) and F.shape == (0, 3)
    far = np.zeros((5, 5, 5), dtype=bool)
    far[0, 0, 0] = True  # a corner block, all outside the sphere
    V, F = crossing_blocks_mesh(values, far, block, 2 / (R - 1))
    assert V.shape == (0, 3) and F.shape == (0, 3)
    with pytest.raises(GenieInputError, match="crossing blocks"):
        crossing_blocks_mesh(values, np.ones((4, 4, 4), dtype=bool), block, 2 / (R - 1))


def signed_volume(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize("sdf", [sphere((0.1, -0.2, 0.05), 0.55), torus, three_balls], ids=["sphere", "torus", "balls"])
def test_flying_edges_gives_the_same_vertices_winding_and_a_closed_surface(sdf):
    from scipy.spatial import cKDTree

    R = 37
    values = field_on_grid(sdf, R)
    V, F = crossing_blocks_mesh(values, crossing_blocks_of(values, 4), 4, 2 / (R - 1), method="flying-edges")
    Vd, Fd = marching_cubes_mesh(values.astype(np.float64))
    assert V.dtype == np.float64 and F.dtype == np.int64
    # The same interpolation on the same grid edges: every vertex of one is a vertex of the other (skimage
    # may keep several vertices where the surface passes through a grid node; VTK keeps one).
    assert len(np.unique(V.round(6), axis=0)) == len(np.unique(Vd.round(6), axis=0))
    assert cKDTree(Vd).query(V)[0].max() < 1e-6 and cKDTree(V).query(Vd)[0].max() < 1e-6
    assert edges_in_one_face(F) == edges_in_one_face(Fd) == 0
    assert (edge_face_counts(F) <= 2).all()
    # Normals towards increasing values (outward): the same positive enclosed volume.
    assert signed_volume(V, F) > 0
    assert signed_volume(V, F) == pytest.approx(signed_volume(Vd, Fd), rel=1e-3)


def test_an_unknown_marching_cubes_method_is_refused():
    values = field_on_grid(sphere((0, 0, 0), 0.5), 20)
    with pytest.raises(GenieInputError, match="unknown marching-cubes method 'dual'"):
        crossing_blocks_mesh(values, crossing_blocks_of(values, 4), 4, 2 / 19, method="dual")


def test_flying_edges_gives_the_same_mesh_on_one_and_two_threads():
    import torch

    from genie_inr.mesh import flying_edges_mesh

    values = field_on_grid(three_balls, 41)
    before = torch.get_num_threads()
    try:
        meshes = []
        for threads in (1, 2):
            torch.set_num_threads(threads)
            meshes.append(flying_edges_mesh(values, 2 / 40))
    finally:
        torch.set_num_threads(before)
    (V1, F1), (V2, F2) = meshes
    assert len(F1) > 0
    np.testing.assert_array_equal(V1, V2)
    np.testing.assert_array_equal(F1, F2)
