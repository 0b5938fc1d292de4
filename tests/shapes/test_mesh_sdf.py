import numpy as np
import trimesh

from genie_inr.shapes import make_shape, mesh_signed_distance, mesh_unsigned_distance


def test_mesh_sdf_of_a_cube_is_exact():
    cube = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    Q = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [3.0, 0.0, 0.0], [2.0, 2.0, 1.0], [1.0, 1.0, 1.0]])
    expected = np.array([-1.0, -0.5, 2.0, np.sqrt(2.0), 0.0])
    np.testing.assert_allclose(mesh_signed_distance(cube.vertices, cube.faces, Q), expected, atol=1e-12)


def test_open_bunny_sign_agrees_with_the_closed_bunny_away_from_the_holes():
    # The scan has holes; the winding-number sign must still match the watertight copy.
    scan, closed = make_shape("bunny"), make_shape("bunny-closed")
    Q = np.random.default_rng(1).uniform(-1, 1, size=(20000, 3))
    d_closed = closed.signed_distance(Q)
    d_scan = scan.signed_distance(Q)
    far = mesh_unsigned_distance(closed.V, closed.F, Q) > 0.05
    assert far.sum() > 15000
    assert np.array_equal(np.sign(d_scan[far]), np.sign(d_closed[far]))
    assert (d_closed < 0).sum() > 1000  # a real inside exists
