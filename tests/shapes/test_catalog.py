import numpy as np
import pytest
import trimesh

from genie_inr.shapes import SHAPE_NAMES, make_shape


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_named_shapes_are_normalized_and_signed(name):
    s = make_shape(name)
    lo, hi = s.V.min(axis=0), s.V.max(axis=0)
    assert np.all(lo >= -1.0) and np.all(hi <= 1.0)
    assert np.max(hi - lo) == pytest.approx(1.8, abs=2e-2)
    assert s.signed_distance([[0.0, 0.0, 0.99]])[0] > 0  # outside, near the top of the box
    assert s.signed_distance([[0.99, 0.99, 0.99]])[0] > 0


@pytest.mark.parametrize("name", ["sphere", "torus", "cylinder", "sheet", "ellipsoid", "double-torus", "bunny-closed"])
def test_closed_shapes_are_watertight_and_outward(name):
    s = make_shape(name)
    m = trimesh.Trimesh(s.V, s.F, process=False)
    assert m.is_watertight
    assert m.volume > 0


def test_double_torus_has_genus_two():
    s = make_shape("double-torus")
    m = trimesh.Trimesh(s.V, s.F, process=False)
    assert m.euler_number == 2 - 2 * 2
    # Inside the tube of the left ring, outside in the centre of its hole.
    assert s.signed_distance([[-0.75, 0.0, 0.0]])[0] < 0
    assert s.signed_distance([[-0.4, 0.0, 0.0]])[0] > 0


def test_ellipsoid_semi_axes():
    s = make_shape("ellipsoid")
    np.testing.assert_allclose(s.V.max(axis=0), [0.9, 0.6, 0.45], atol=1e-9)
    assert s.signed_distance([[0.0, 0.0, 0.0]])[0] == pytest.approx(-0.45, abs=1e-3)
