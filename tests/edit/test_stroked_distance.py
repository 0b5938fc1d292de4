"""The stroked-distance brush target: the pullback near the surface, the distance to the stroked surface off it."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from genie_inr.deform import (
    Deformation,
    bend_displacement_envelope,
    scale_displacement_envelope,
    twist_displacement_envelope,
)
from genie_inr.edit import (
    brush_displacement,
    drag_displacement,
    inverse_points,
    near_surface_weight,
    pullback_target,
    stroked_distance_target,
    stroked_point_distances,
    surface_point_distances,
)
from genie_inr.edit.displacement import ENVELOPE_MARGIN, inverse_move_bound, stroke_move_bound
from genie_inr.edit.stroked_distance import MIN_MOVE_PER_SPACING
from genie_inr.errors import GenieInputError

RADIUS = 0.5
STRETCH = np.diag([1.3, 1.0, 0.8])  # phi(x) = A x takes the sphere of radius 0.5 to the ellipsoid (0.65, 0.5, 0.4)


def _sphere_sdf(P):
    return np.linalg.norm(P, axis=1) - RADIUS


def _sphere_points(n, radius=RADIUS):
    """Return n Fibonacci points on the sphere of ``radius`` about the origin (n, 3)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    a = np.pi * (1.0 + 5**0.5) * k
    s = np.sqrt(1.0 - z**2)
    return radius * np.stack([s * np.cos(a), s * np.sin(a), z], axis=1)


def _stretch(P):
    return P @ (STRETCH - np.eye(3)).T


def _ellipsoid_target(X, points=40_000):
    f = _sphere_sdf(X)
    pulled = f + pullback_target(X, f, _stretch, _sphere_sdf, tolerance=1e-13, min_move=0.0).y
    base = surface_point_distances(_sphere_points(points), X)
    S1 = base.points + _stretch(base.points)
    d, _ = stroked_point_distances(base, X, S1, 0.0)
    band, tolerance = 0.5 * base.spacing, base.spacing
    return f, pulled, stroked_distance_target(f, pulled, d, base.distances, band, tolerance) + f, band, base.spacing


def test_on_the_image_ellipsoid_the_target_is_zero():
    p = _sphere_points(500)
    X = p @ STRETCH.T  # on phi(sphere)
    _, pulled, T, _, _ = _ellipsoid_target(X, points=2000)
    np.testing.assert_allclose(pulled, 0.0, atol=1e-12)  # the pullback's zero set is the ellipsoid
    np.testing.assert_allclose(T, 0.0, atol=1e-12)  # and the target keeps it: T = F within the band


def test_off_the_ellipsoid_the_target_is_its_distance_where_the_pullback_is_not():
    t = np.array([0.1, 0.2, 0.3])
    outer = np.concatenate([np.outer(0.65 + t, [1, 0, 0]), np.outer(0.4 + t, [0, 0, 1])])
    inner = np.outer([0.4 - 0.1, 0.4 - 0.2], [0, 0, 1])  # on the shortest axis inside: distance 0.1, 0.2
    X = np.concatenate([outer, inner])
    exact = np.concatenate([t, t, [-0.1, -0.2]])  # distances to the ellipsoid's vertices along its axes
    _, pulled, T, _, spacing = _ellipsoid_target(X)
    # The pullback is the sphere's SDF stretched: t / 1.3 along x, t / 0.8 along z (and inside).
    np.testing.assert_allclose(pulled, np.concatenate([t / 1.3, t / 0.8, [-0.1 / 0.8, -0.2 / 0.8]]), atol=1e-12)
    assert np.all(np.sign(T) == np.sign(exact))
    excess = np.abs(T) - np.abs(exact)  # nearest-point distance: never below the true one, at most a spacing above
    assert np.all(excess >= -1e-12) and np.all(excess <= spacing)
    assert np.max(np.abs(T - exact)) < 0.1 * np.max(np.abs(pulled - exact))
    slope = np.diff(T[:3]) / np.diff(t)  # a distance: slope 1 along the axis, where the pullback's is 1 / 1.3
    np.testing.assert_allclose(slope, 1.0, atol=2 * spacing / 0.1)


def test_within_the_band_the_target_is_the_pullback_and_beyond_twice_it_a_distance():
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    f, pulled, T, band, _ = _ellipsoid_target(X, points=5000)
    near, far = np.abs(pulled) <= band, np.abs(pulled) >= 2 * band
    assert near.any() and far.any()
    np.testing.assert_array_equal(T[near], pulled[near])
    assert np.all(np.sign(T[far]) == np.sign(pulled[far]))


def test_stroked_distances_are_those_of_a_full_query():
    rng = np.random.default_rng(1)
    S0 = _sphere_points(3000)
    X = rng.uniform(-1, 1, size=(5000, 3))
    base = surface_point_distances(S0, X)
    for min_move in (0.0, 1e-3):
        S1 = S0 + drag_displacement(S0, [0.0, 0.0, RADIUS], [0.2, 0.0, 0.1], 0.3)  # a compact stroke
        d, queried = stroked_point_distances(base, X, S1, min_move)
        moved = np.linalg.norm(S1 - S0, axis=1) > min_move
        full, _ = cKDTree(np.where(moved[:, None], S1, S0)).query(X, k=1)
        np.testing.assert_array_equal(d, full)  # exact: every pruned query had nothing nearer
        assert 0 < queried < len(X)  # the far samples keep their base distance without a query
    same, queried = stroked_point_distances(base, X, S0, 0.0)
    np.testing.assert_array_equal(same, base.distances)
    assert queried == 0
    # by default a point moved by a quarter spacing or less counts as unmoved: each distance is off by at most that
    default, _ = stroked_point_distances(base, X, S1)
    np.testing.assert_array_equal(default, stroked_point_distances(base, X, S1, MIN_MOVE_PER_SPACING * base.spacing)[0])
    off = np.abs(default - cKDTree(S1).query(X, k=1)[0])
    assert 0.0 < off.max() <= MIN_MOVE_PER_SPACING * base.spacing


def test_the_band_weight_and_bad_input():
    np.testing.assert_allclose(near_surface_weight([0.0, 0.1, 0.125, 0.15, 0.2, 0.3], 0.1), [1, 1, 0.84375, 0.5, 0, 0])
    with pytest.raises(GenieInputError, match="band must be a positive"):
        near_surface_weight([0.0], 0.0)
    with pytest.raises(GenieInputError, match="M >= 2"):
        surface_point_distances([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    base = surface_point_distances(_sphere_points(10), np.zeros((2, 3)))
    with pytest.raises(GenieInputError, match="shaped like the surface points"):
        stroked_point_distances(base, np.zeros((2, 3)), np.zeros((9, 3)), 0.0)
    with pytest.raises(GenieInputError, match="differ"):
        stroked_distance_target(np.zeros(3), np.zeros(2), np.zeros(3), np.zeros(3), 0.1, 0.1)
    with pytest.raises(GenieInputError, match="tolerance must be a positive"):
        stroked_distance_target(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 0.1, np.nan)


def test_a_departure_of_the_head_above_the_tolerance_is_kept_and_one_below_corrected():
    """A head that is the sphere's SDF plus 0.05 beyond |x| = 0.8: without a stroke only the small errors change."""
    X = np.random.default_rng(2).uniform(-1, 1, size=(3000, 3))
    r = np.linalg.norm(X, axis=1)
    f = r - RADIUS + np.where(r > 0.8, 0.05, 0.0)
    base = surface_point_distances(_sphere_points(20_000), X)
    tolerance = base.spacing
    y = stroked_distance_target(f, f, base.distances, base.distances, 0.5 * base.spacing, tolerance)
    departure = f - np.sign(f) * base.distances
    kept = np.abs(departure) >= tolerance
    assert np.all(kept[r > 0.8]) and not np.any(kept[r <= 0.8])  # the offset is kept, the sampling error is not
    np.testing.assert_array_equal(y[kept], 0.0)  # nothing moved: the target is the head where it is kept
    assert np.all(np.abs(y[~kept]) < tolerance)  # elsewhere it is the distance, less than a spacing from f
    far = ~kept & (np.abs(f) >= base.spacing)  # beyond twice the band: the distance itself
    np.testing.assert_allclose(y[far] + f[far], np.sign(f[far]) * base.distances[far], atol=1e-12, rtol=0)


def _drag(P):
    return drag_displacement(P, [0.0, 0.0, RADIUS], [0.15, 0.0, 0.1], 0.6)  # a compact stroke


def _distance_target_from(f, pulled, X, base, S1):
    d, _ = stroked_point_distances(base, X, S1, 0.0)
    return stroked_distance_target(f, pulled, d, base.distances, 0.5 * base.spacing, base.spacing)


@pytest.mark.parametrize("slope", [1.0, 3.0])
def test_the_settled_pullback_gives_the_same_distance_target_with_fewer_forward_points(slope):
    """f = slope (|x| - 0.5): |grad f| = slope <= 4, so skipping the samples that keep their side changes nothing."""
    X = np.random.default_rng(3).uniform(-1, 1, size=(4000, 3))

    def sdf(P):
        return slope * _sphere_sdf(P)

    f = sdf(X)
    base = surface_point_distances(_sphere_points(4000), X)
    S1 = base.points + _drag(base.points)
    full = pullback_target(X, f, _drag, sdf, tolerance=1e-13, min_move=0.0)
    settled = pullback_target(X, f, _drag, sdf, tolerance=1e-13, min_move=0.0, settled_level=base.spacing)
    assert settled.evaluated < 0.7 * full.evaluated  # many moving samples keep their side
    skipped = (full.y != 0.0) & (settled.y == 0.0)
    assert np.all(np.abs(f[skipped] + full.y[skipped]) >= base.spacing)  # |F| >= 2 band where skipped
    np.testing.assert_array_equal(settled.y[~skipped], full.y[~skipped])
    np.testing.assert_array_equal(
        _distance_target_from(f, f + settled.y, X, base, S1), _distance_target_from(f, f + full.y, X, base, S1)
    )


def test_a_settled_pullback_with_a_lipschitz_bound_below_the_slope_changes_the_target():
    """The assumed bound is what makes the skip safe: with 0.1 for a field of slope 3, samples change side."""
    X = np.random.default_rng(4).uniform(-1, 1, size=(4000, 3))

    def sdf(P):
        return 3.0 * _sphere_sdf(P)

    f = sdf(X)
    base = surface_point_distances(_sphere_points(4000), X)
    S1 = base.points + _drag(base.points)
    full = pullback_target(X, f, _drag, sdf, tolerance=1e-13, min_move=0.0)
    wrong = pullback_target(X, f, _drag, sdf, tolerance=1e-13, min_move=0.0, settled_level=base.spacing, lipschitz=0.1)
    differ = _distance_target_from(f, f + wrong.y, X, base, S1) != _distance_target_from(f, f + full.y, X, base, S1)
    assert np.any(differ)
    with pytest.raises(GenieInputError, match="settled level"):
        pullback_target(X, f, _drag, sdf, settled_level=0.0)


def test_the_inverse_map_from_given_initial_displacements_is_the_same():
    X = np.random.default_rng(5).uniform(-1, 1, size=(500, 3))
    a = inverse_points(X, _drag)
    b = inverse_points(X, _drag, initial=_drag(X))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.residual, b.residual)
    with pytest.raises(GenieInputError, match="initial displacements"):
        inverse_points(X, _drag, initial=np.zeros((3, 3)))


_GRABS = {
    "smooth": Deformation("grab", center=(0.2, 0.1, 0.5), radius=0.4, move=(0.15, 0.0, 0.1)),
    "folding": Deformation("grab", center=(0.0, 0.0, 0.5), radius=0.12, move=(0.3, 0.0, 0.25), biscale=True),
}


@pytest.mark.parametrize("name", list(_GRABS))
def test_the_move_bound_of_a_grab_holds_at_every_inverted_point_and_is_tight(name):
    grab = _GRABS[name]
    X = np.random.default_rng(6).uniform(-1, 1, size=(20_000, 3))
    inverse = inverse_points(X, lambda P: brush_displacement(grab, P))
    size = np.linalg.norm(inverse.points - X, axis=1)
    bound = stroke_move_bound(grab, X)
    ok = inverse.converged
    assert np.all(size[ok] <= bound[ok])  # every preimage found lies within the bound
    assert np.all(bound <= np.linalg.norm(grab.move) * ENVELOPE_MARGIN)  # never more than the centre's move
    moving = size > 1e-6
    assert np.min(bound[moving] / size[moving]) < 1.02  # and it is tight: the 1% grid margin, nearly
    floor = float(np.median(bound))
    floored = stroke_move_bound(grab, X, floor=floor)  # a point stops once its bound is at most the floor
    above = floored > floor
    assert 0 < above.sum() < len(X)
    np.testing.assert_array_equal(floored[above], bound[above])  # above it, the full iteration
    assert np.all(bound[~above] <= floored[~above])  # below, still a bound, and at most the floor


_BEND = Deformation("bend", center=(0.0, 0.0, 0.5), radius=0.2, angle_degrees=50.0, axis=(0, 1, 0), hinge=(0, 0, 0.3))
#: The other brushes with a move bound: the bend, twist and scale.
_TURNS = {
    "bend": _BEND,
    "twist": Deformation(
        "twist", center=(0.0, 0.1, 0.5), radius=0.15, angle_degrees=60.0, axis=(1, 0, 1), biscale=True
    ),
    "scale": Deformation("scale", center=(0.1, 0.0, 0.5), radius=0.15, factor=1.4),
}


@pytest.mark.parametrize("name", ["twist", "scale"])
def test_the_move_bound_of_a_twist_or_scale_holds_at_every_inverted_point(name):
    stroke = _TURNS[name]
    X = np.random.default_rng(9).uniform(-1, 1, size=(20_000, 3))
    u = np.linalg.norm(brush_displacement(stroke, X), axis=1)
    rho = np.linalg.norm(X - stroke.center, axis=1)
    if name == "twist":
        envelope = twist_displacement_envelope(rho, stroke.radius, np.deg2rad(60.0), biscale=True)
        assert np.all(u <= envelope + 1e-15)  # a turn about an axis through the centre moves a point at most this
    else:
        envelope = scale_displacement_envelope(rho, stroke.radius, 1.4)
        np.testing.assert_allclose(u, envelope, rtol=1e-12, atol=1e-16)  # radial: exactly the envelope
    inverse = inverse_points(X, lambda P: brush_displacement(stroke, P))
    size = np.linalg.norm(inverse.points - X, axis=1)
    bound = stroke_move_bound(stroke, X)
    ok = inverse.converged
    assert ok.mean() > 0.99 and np.all(size[ok] <= bound[ok])  # every preimage found lies within the bound
    moving = size > 1e-6
    assert np.min(bound[moving] / size[moving]) < 1.1  # and it comes close to the true move somewhere


def test_the_move_bound_of_a_bend_holds_at_every_inverted_point_and_is_zero_beyond_its_region():
    X = np.random.default_rng(8).uniform(-1, 1, size=(20_000, 3))
    u = brush_displacement(_BEND, X)
    rho = np.linalg.norm(X - _BEND.center, axis=1)
    reach = _BEND.radius + _BEND.bend_falloff
    envelope = bend_displacement_envelope(rho, _BEND.center, reach, _BEND.hinge, np.deg2rad(50.0))
    assert np.all(np.linalg.norm(u, axis=1) <= envelope + 1e-15)  # every point moves by at most its envelope
    inverse = inverse_points(X, lambda P: brush_displacement(_BEND, P))
    size = np.linalg.norm(inverse.points - X, axis=1)
    bound = stroke_move_bound(_BEND, X)
    ok = inverse.converged
    assert np.all(size[ok] <= bound[ok])  # every preimage found lies within the bound
    still = bound == 0.0
    assert 0 < still.sum() < len(X) and np.all(size[still] == 0.0)  # beyond the region's reach nothing moves
    assert np.all(rho[still] >= reach)


def test_the_move_bound_of_a_constant_envelope_is_that_constant_with_the_grid_margin():
    bound = inverse_move_bound(np.array([0.0, 0.3, 5.0]), lambda r: np.full(len(r), 0.02), 0.1)
    np.testing.assert_allclose(bound, 0.02 * ENVELOPE_MARGIN, rtol=1e-15)
    with pytest.raises(GenieInputError, match="distances"):
        inverse_move_bound(np.array([-1.0]), lambda r: r, 0.1)


@pytest.mark.parametrize("name", [*_GRABS, *_TURNS])
def test_a_bounded_pullback_gives_the_same_distance_target_without_inverting_the_far_samples(name):
    """On |x| - 0.5 (slope 1 <= 4): the samples the bound shows skipped anyway are not inverted, and nothing changes."""
    grab = _TURNS[name] if name in _TURNS else _GRABS[name]
    X = np.random.default_rng(7).uniform(-1, 1, size=(20_000, 3))
    f = _sphere_sdf(X)

    def stroke(P):
        return brush_displacement(grab, P)

    base = surface_point_distances(_sphere_points(4000), X)
    S1 = base.points + stroke(base.points)
    level = base.spacing
    full = pullback_target(X, f, stroke, _sphere_sdf, settled_level=level)
    bounded = pullback_target(X, f, stroke, _sphere_sdf, settled_level=level, move_bound=stroke_move_bound(grab, X))
    assert bounded.inverse.bounded_points > len(X) // 2  # most samples need no inverse
    b = bounded.inverse.bounded
    assert b is not None and np.all(bounded.inverse.converged[b]) and np.all(np.isnan(bounded.inverse.residual[b]))
    np.testing.assert_array_equal(bounded.y, full.y)
    np.testing.assert_array_equal(bounded.inverse.converged, full.inverse.converged)
    assert bounded.evaluated == full.evaluated
    valid = full.inverse.converged
    np.testing.assert_array_equal(
        stroked_distance_target(f, f + bounded.y, *_distances(base, X, S1), 0.5 * level, level, valid),
        stroked_distance_target(f, f + full.y, *_distances(base, X, S1), 0.5 * level, level, valid),
    )
    with pytest.raises(GenieInputError, match="move bound"):
        pullback_target(X, f, stroke, _sphere_sdf, move_bound=np.ones(3))


def _distances(base, X, S1):
    return stroked_point_distances(base, X, S1, 0.0)[0], base.distances
