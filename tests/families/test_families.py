import numpy as np
import pytest
import trimesh

from genie_inr.errors import GenieInputError
from genie_inr.families import (
    DEFAULT_FAMILY_AMPLITUDE,
    FAMILIES,
    deformed_shape,
    family_training_shapes,
    laplace_beltrami_eigenpairs,
    real_spherical_harmonic,
)
from genie_inr.modes import subspace_similarity
from genie_inr.sampling import surface_points_with_normals
from genie_inr.shapes import Shape, mesh_unsigned_distance, mesh_winding_number
from genie_inr.studies.enrichment import target_combinations

HARMONICS = [(d, m) for d in range(4) for m in range(-d, d + 1)]


def test_real_spherical_harmonics_are_orthonormal():
    U = np.random.default_rng(0).normal(size=(400_000, 3))
    Y = np.stack([real_spherical_harmonic(d, m, U) for d, m in HARMONICS], axis=1)
    gram = Y.T @ Y * (4 * np.pi / len(U))  # Monte-Carlo integral over the unit sphere
    np.testing.assert_allclose(gram, np.eye(len(HARMONICS)), atol=0.02)
    np.testing.assert_allclose(real_spherical_harmonic(0, 0, U[:5]), 1 / np.sqrt(4 * np.pi))


def test_cotangent_laplacian_eigenvectors_match_the_harmonics():
    m = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    lam, phi = laplace_beltrami_eigenpairs(m.vertices, m.faces, 9)
    np.testing.assert_allclose(lam[0], 0.0, atol=1e-6)
    np.testing.assert_allclose(lam[1:4], 2.0, rtol=5e-3)  # l = 1: l (l + 1) = 2
    np.testing.assert_allclose(lam[4:9], 6.0, rtol=5e-3)  # l = 2: 6
    Y2 = np.stack([real_spherical_harmonic(2, mm, m.vertices) for mm in range(-2, 3)], axis=1)
    A, _ = np.linalg.qr(phi[:, 4:9])
    B, _ = np.linalg.qr(Y2)
    assert subspace_similarity(A, B).similarity > 0.999


def test_torus_breathing_grows_the_tube_by_the_amplitude():
    a = 0.1
    s = deformed_shape("torus", {"breathing": a})
    assert s.signed_distance([[0.6, 0.0, 0.0]])[0] == pytest.approx(-(0.3 + a * 0.9), abs=2e-3)
    assert s.signed_distance([[0.6 + 0.3 + a * 0.9, 0.0, 0.0]])[0] == pytest.approx(0.0, abs=2e-3)


def test_mode_displacements_have_unit_maximum():
    for family in FAMILIES:
        base = deformed_shape(family, {})
        for mode in FAMILIES[family].modes:
            moved = deformed_shape(family, {mode: 0.1})
            assert np.max(np.linalg.norm(moved.V - base.V, axis=1)) == pytest.approx(0.09, rel=1e-9), (family, mode)


def _combinations(family):
    trained, untrained = target_combinations(family)
    return [{m: DEFAULT_FAMILY_AMPLITUDE} for m in FAMILIES[family].modes] + trained + [untrained]


def overlaps_itself(s) -> bool:  # type: ignore[no-untyped-def]
    """A closed surface without self-intersections has winding number 0 or 1 everywhere off the surface;
    where it overlaps itself the winding number reaches 2 (or -1). Checked at points farther than 2e-3
    from the surface (sharp edges make thinner tests ambiguous), near the surface and in the volume.

    The distance to the surface (the costly query) is measured only where it decides something: at the
    points whose winding number is neither 0 nor 1, and at inside points until more than 500 of them
    are known to lie off the surface; the answer is the one of measuring it everywhere."""
    rng = np.random.default_rng(0)
    P, N = surface_points_with_normals(s.V, s.F, 4000, seed=0)
    Q = np.concatenate([P + rng.uniform(-0.05, 0.05, size=(4000, 1)) * N, rng.uniform(-1, 1, size=(4000, 3))])
    w = mesh_winding_number(s.V, s.F, Q)

    def off_surface(index: np.ndarray) -> np.ndarray:
        return index[mesh_unsigned_distance(s.V, s.F, Q[index]) > 2e-3] if len(index) else index

    inside = np.flatnonzero(np.abs(w - 1) < 0.05)
    inside_off = off_surface(inside[:1000])
    if len(inside_off) <= 500:
        inside_off = np.concatenate([inside_off, off_surface(inside[1000:])])
    assert len(inside_off) > 500  # the test points do reach the inside
    neither = np.flatnonzero(~((np.abs(w) < 0.05) | (np.abs(w - 1) < 0.05)))
    return len(off_surface(neither)) > 0


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_deformed_meshes_do_not_self_intersect(family):
    for combination in _combinations(family):
        s = deformed_shape(family, combination)
        m = trimesh.Trimesh(s.V, s.F, process=False)
        assert m.is_watertight and m.volume > 0
        assert not overlaps_itself(s), (family, combination)


def test_the_self_intersection_check_can_fail():
    # Two overlapping spheres in one mesh: winding number 2 where they overlap.
    a = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    V = np.concatenate([a.vertices - [0.25, 0, 0], a.vertices + [0.25, 0, 0]])
    F = np.concatenate([a.faces, a.faces + len(a.vertices)])
    assert overlaps_itself(Shape("two spheres", V, F))


def test_training_shapes_and_names():
    shapes = family_training_shapes("cylinder", 4, 0.05)
    assert [s.name for s in shapes] == [
        "cylinder",
        "cylinder+0.05*breathing",
        "cylinder+0.05*ovalize2",
        "cylinder+0.05*bulge",
    ]
    with pytest.raises(GenieInputError, match="1..6 heads"):
        family_training_shapes("cylinder", 7)
    with pytest.raises(GenieInputError, match="no mode"):
        deformed_shape("torus", {"bulge": 0.1})
