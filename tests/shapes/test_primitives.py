import numpy as np
import pytest

from genie_inr.shapes import box_sdf, capped_cylinder_sdf, make_shape, sphere_sdf, torus_sdf

RNG = np.random.default_rng(0)
POINTS = RNG.uniform(-1, 1, size=(4000, 3))


def test_sphere_sdf_is_exact():
    r = 0.7
    np.testing.assert_array_equal(sphere_sdf(POINTS, r), np.linalg.norm(POINTS, axis=1) - r)
    assert sphere_sdf([[0.0, 0.0, 0.0]], r)[0] == -r  # negative inside


def test_known_values():
    assert torus_sdf([[0.6, 0.0, 0.0]], 0.6, 0.3)[0] == pytest.approx(-0.3)
    assert torus_sdf([[0.0, 0.0, 0.0]], 0.6, 0.3)[0] == pytest.approx(0.6 - 0.3)
    assert torus_sdf([[0.0, 0.0, 0.5]], 0.6, 0.3)[0] == pytest.approx(np.hypot(0.6, 0.5) - 0.3)
    assert capped_cylinder_sdf([[0.0, 0.0, 0.0]], 0.5, 0.9)[0] == pytest.approx(-0.5)
    assert capped_cylinder_sdf([[0.8, 0.0, 1.3]], 0.5, 0.9)[0] == pytest.approx(0.5)  # corner: 3-4-5
    assert capped_cylinder_sdf([[0.0, 0.0, 1.0]], 0.5, 0.9)[0] == pytest.approx(0.1)
    assert box_sdf([[0.0, 0.0, 0.0]], (0.9, 0.9, 0.1))[0] == pytest.approx(-0.1)
    assert box_sdf([[1.2, 1.3, 0.1]], (0.9, 0.9, 0.1))[0] == pytest.approx(0.5)  # corner: 3-4-5


@pytest.mark.parametrize("sdf", [sphere_sdf, torus_sdf, capped_cylinder_sdf, box_sdf])
def test_primitive_sdfs_have_unit_gradient(sdf):
    # An exact SDF satisfies |grad| = 1 almost everywhere (away from its medial axis).
    h = 1e-6
    grad = np.stack([(sdf(POINTS + h * e) - sdf(POINTS - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    norms = np.linalg.norm(grad, axis=1)
    assert np.mean(np.abs(norms - 1.0) < 1e-5) > 0.99


@pytest.mark.parametrize("name", ["sphere", "torus", "cylinder", "sheet"])
def test_primitive_mesh_matches_its_exact_sdf(name):
    s = make_shape(name)
    # Mesh vertices lie on the exact surface, up to the tessellation of curved parts.
    assert np.max(np.abs(s.signed_distance(s.V))) < 1e-9
    # The mesh-based and analytic SDF agree up to the tessellation error.
    from genie_inr.shapes import mesh_signed_distance

    d_mesh = mesh_signed_distance(s.V, s.F, POINTS)
    d_exact = s.signed_distance(POINTS)
    assert np.max(np.abs(d_mesh - d_exact)) < 2e-3
    assert np.array_equal(np.sign(d_mesh[np.abs(d_exact) > 2e-3]), np.sign(d_exact[np.abs(d_exact) > 2e-3]))
