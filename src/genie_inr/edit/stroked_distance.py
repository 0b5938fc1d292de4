"""The signed distance to the stroked surface: a brush target that stays a distance off the surface.

The pullback F(x) = f(phi^-1(x)) of :func:`genie_inr.edit.targets.pullback_target` has exactly the
moved surface phi(S) as its zero level set, but off the surface it is f stretched by the stroke:
|grad F| = |(I + grad u)^-T grad f| is not 1 where the stroke stretches or squeezes, and the error
grows with the distance from the surface (on the ear pull of ``study external`` its rms departure
from the target's true SDF is 0.03 to 0.05 at distances 0.1 to 0.3). A span fits a field whose
zero level set it can hold and whose far values are not a distance only in a compromise, and the
compromise lands on the surface. This target (``order="distance"``) is instead

    T(x) = b(|F|) F(x) + (1 - b(|F|)) (sign(F(x)) d_1(x) + e_kept(x)),    y = T - f,

- b = 1 within ``band`` of the surface, 0 beyond twice it, a smoothstep between: near the surface
  T is F, so its zero level set is exactly phi of the head's;
- d_1: the distance to the stroked surface phi(S), the head's own zero level set S sampled at
  points (the base-surface vertices of :class:`~genie_inr.edit.locality.BaseSurface`) pushed
  through the stroke, nearest point by a k-d tree (no target mesh, no mesh distance queries); a
  point the stroke moves by a quarter spacing or less counts as unmoved, so d_1 is within that of
  the distance to all the moved points;
- e = f - sign(f) d_0, with d_0 the distance to the unstroked points: how far the head's field
  departs from the distance to its own zero level set. Departures below ``tolerance`` are dropped
  (e_kept = 0: the target is a distance there, so it also corrects the head's ordinary fit error,
  as the mesh target sdf_target - f does); larger ones are kept (e_kept = e): there the field
  holds shape its zero level set lacks (a thin part the fit left as a shallow valley without a
  zero crossing, say), and a pure distance would erase it. Where the stroke changes nothing,
  d_1 = d_0, sign(F) = sign(f) and y is 0 wherever the departure is kept.

The defaults are tied to the spacing h of the surface points (median distance to the nearest
other point): ``band`` = h / 2 (within about a spacing of the surface the nearest point's distance
is no better than the spacing, and the pullback is exact there) and ``tolerance`` = h (the accuracy
of d_0 itself).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from genie_inr.errors import GenieInputError

#: The default band of :func:`stroked_distance_target`, in spacings of the surface points.
BAND_PER_SPACING = 0.5
#: The default departure tolerance of :func:`stroked_distance_target`, in spacings of the surface points.
TOLERANCE_PER_SPACING = 1.0
#: :func:`stroked_point_distances` queries the moved points in this many groups of similar bound.
QUERY_GROUPS = 16
#: Leaf size of the k-d trees of :func:`stroked_point_distances`, which split at the sliding midpoint
#: (``balanced_tree=False``): many samples lie far from the surface, where a query visits many leaves, and larger
#: leaves prune faster there than scipy's defaults (16, median splits); the timings are in docs/constrained-edits.md.
#: The distances never depend on it.
QUERY_LEAF_SIZE = 64
#: The relative margin of a query's upper bound that a known point attains, so the tree still finds it.
REACH_MARGIN = 1e-6
#: :func:`stroked_point_distances` counts a surface point moved by at most this many spacings as unmoved. The
#: nearest-point distance is itself a spacing-scale approximation of the distance to the surface (the band and the
#: tolerance of :func:`stroked_distance_target` are a half and a whole spacing), and the far field of a Kelvinlet moves
#: many points by far less than a spacing: counting those as moved would send their samples' distances through the
#: k-d trees for no visible change (docs/constrained-edits.md). A distance changes by at most the largest move left
#: out.
MIN_MOVE_PER_SPACING = 0.25
#: Nearest surface points kept per sample (:class:`SurfacePointDistances`): a sample whose nearest point
#: moved takes its new distance from them and the moved points alone wherever all points nearer than that
#: are among them, which spares most of the queries against the unmoved points.
NEIGHBOURS = 8


@dataclass(frozen=True)
class SurfacePointDistances:
    """Points on a head's zero level set and each sample's distance to the nearest of them (once per session)."""

    points: NDArray[np.float64]
    """(M, 3) points on the surface, normalized frame."""
    distances: NDArray[np.float64]
    """(N,) distance from each sample to the nearest point."""
    nearest: NDArray[np.int64]
    """(N,) index of that point."""
    neighbours: NDArray[np.int64]
    """(N, k) indices of the k nearest points (k = min(NEIGHBOURS, M)), nearest first; column 0 is ``nearest``."""
    neighbour_distances: NDArray[np.float64]
    """(N, k) their distances, increasing; column 0 is ``distances``."""
    spacing: float
    """Median distance from a point to its nearest other point."""
    seconds: float
    """Time to build the k-d tree and query the samples."""


def surface_point_distances(points: ArrayLike, X: ArrayLike) -> SurfacePointDistances:
    """Return the distance from each sample X (N, 3) to the nearest surface point (M, 3), M >= 2.

    Examples
    --------
    >>> d = surface_point_distances([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[0.0, 2.0, 0.0], [0.9, 0.0, 0.0]])
    >>> d.distances.round(12).tolist(), d.nearest.tolist(), d.spacing
    ([2.0, 0.1], [0, 1], 1.0)
    """
    t0 = time.perf_counter()
    S = np.asarray(points, dtype=np.float64)
    P = np.asarray(X, dtype=np.float64)
    if S.ndim != 2 or S.shape[1] != 3 or len(S) < 2 or not np.all(np.isfinite(S)):
        raise GenieInputError(f"surface points must be a finite (M, 3) array with M >= 2, got {S.shape}")
    if P.ndim != 2 or P.shape[1] != 3:
        raise GenieInputError(f"samples have shape {P.shape}, expected (N, 3)")
    tree = cKDTree(S)
    gaps, _ = tree.query(S, k=2)
    r, j = tree.query(P, k=min(NEIGHBOURS, len(S)))
    j = j.astype(np.int64)
    spacing = float(np.median(gaps[:, 1]))
    return SurfacePointDistances(S, r[:, 0].copy(), j[:, 0].copy(), j, r, spacing, time.perf_counter() - t0)


def stroked_point_distances(
    base: SurfacePointDistances, X: ArrayLike, stroked: ArrayLike, min_move: float | None = None
) -> tuple[NDArray[np.float64], int]:
    """Return the distance (N,) from each sample to the stroked points, and how many queries it took.

    ``stroked`` (M, 3) are ``base.points`` after the stroke; a point moved by ``min_move`` or less
    counts as unmoved (None: ``MIN_MOVE_PER_SPACING`` spacings of the points), so each distance is
    within ``min_move`` of the distance to all the stroked points. A sample whose nearest base point
    did not move keeps that distance to the unmoved points, and is queried against the moved points
    only where it is closer to their box than that; a sample whose nearest base point moved starts
    from its k nearest base points (``base.neighbours``: the moved ones stroked, the unmoved ones where
    they are), is queried against the moved points for anything nearer, and against the unmoved ones
    only where that distance exceeds the k-th nearest base distance (every unmoved point outside the k
    lies at least that far, where it was). Each query carries an upper bound (what the sample already
    has), so the k-d tree prunes what lies farther. The result is exactly the distance to the nearest
    point of the stroked moved points and the unmoved points where they were.
    """
    P = np.asarray(X, dtype=np.float64)
    S1 = np.asarray(stroked, dtype=np.float64)
    if S1.shape != base.points.shape or not np.all(np.isfinite(S1)):
        raise GenieInputError(f"stroked points {S1.shape} must be finite and shaped like the surface points")
    if min_move is None:
        min_move = MIN_MOVE_PER_SPACING * base.spacing
    moved = np.linalg.norm(S1 - base.points, axis=1) > min_move
    distances = base.distances.copy()
    if not np.any(moved):
        return distances, 0
    lost_mask = moved[base.nearest]
    lost = np.flatnonzero(lost_mask)
    # the squared distance to the moved points' box, a coordinate at a time (no (N, 3) temporaries)
    lo, hi = S1[moved].min(axis=0), S1[moved].max(axis=0)
    to_box = np.zeros(len(P))
    for k in range(3):
        gap = np.maximum(np.maximum(lo[k] - P[:, k], P[:, k] - hi[k]), 0.0)
        to_box += gap * gap
    reach = distances * (1.0 + REACH_MARGIN)
    near = np.flatnonzero(~lost_mask & (to_box < reach * reach))  # nearer the moved points' box than they are now
    tree = cKDTree(S1[moved], leafsize=QUERY_LEAF_SIZE, balanced_tree=False)
    farther = lost[:0]
    if len(lost):
        # the k nearest base points, the moved ones stroked, bound the distance; a little beyond it bounds the query
        J = base.neighbours[lost]
        squared = np.zeros(J.shape)
        for k in range(3):  # summed in the order np.linalg.norm and the tree's query sum, so the same roundings
            gap = P[lost, k, None] - S1[J, k]
            squared += gap * gap
        bound = np.where(moved[J], np.sqrt(squared), base.neighbour_distances[lost]).min(axis=1)
        distances[lost] = np.minimum(bound, _nearer(tree, P[lost], bound * (1.0 + REACH_MARGIN)))
        # an unmoved point outside the k lies at least the k-th distance away, where it was
        if not moved.all():
            farther = lost[distances[lost] > base.neighbour_distances[lost, -1]]
    distances[near] = _nearer(tree, P[near], distances[near])
    if len(farther):
        unmoved = base.points[~moved]
        distances[farther] = _nearer(
            cKDTree(unmoved, leafsize=QUERY_LEAF_SIZE, balanced_tree=False), P[farther], distances[farther]
        )
    return distances, len(lost) + len(near) + len(farther)


def _nearer(tree: cKDTree, P: NDArray[np.float64], bound: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return min(bound, the distance from each point (n, 3) to the tree's nearest point), exactly.

    The points are queried in groups of similar bound (sorted), each with its group's largest bound
    as the query's upper bound: a point with nothing nearer than its own bound keeps the bound.
    """
    out = bound.copy()
    if len(out) == 0:
        return out
    order = np.argsort(bound, kind="stable")
    for group in np.array_split(order, min(QUERY_GROUPS, len(order))):
        found = tree.query(P[group], k=1, distance_upper_bound=float(bound[group[-1]]))[0]
        out[group] = np.minimum(bound[group], found)
    return out


def near_surface_weight(values: ArrayLike, band: float) -> NDArray[np.float64]:
    """Return b (N,): 1 where |value| <= band, 0 where |value| >= 2 band, a smoothstep between.

    Examples
    --------
    >>> near_surface_weight([0.0, -0.25, 0.375, 0.5, 2.0], 0.25).tolist()
    [1.0, 1.0, 0.5, 0.0, 0.0]
    """
    if not (np.isfinite(band) and band > 0.0):
        raise GenieInputError(f"the near-surface band must be a positive number, got {band}")
    t = np.clip((np.abs(np.asarray(values, dtype=np.float64)) - band) / band, 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def stroked_distance_target(
    values: ArrayLike,
    pulled_back: ArrayLike,
    distances: ArrayLike,
    base_distances: ArrayLike,
    band: float,
    tolerance: float,
    valid: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Return y (N,) = T - f with T = b F + (1 - b) (sign(F) d_1 + e_kept): the signed distance to the stroked surface.

    Parameters
    ----------
    values : (N,) f, the head's SDF at the samples.
    pulled_back : (N,) F = f(phi^-1(x)) there (its zero level set is the stroked surface).
    distances : (N,) d_1, the distance to the stroked surface's points (:func:`stroked_point_distances`).
    base_distances : (N,) d_0, the distance to the unstroked points (:class:`SurfacePointDistances`).
    band : F is kept where |F| <= band, the distance used where |F| >= 2 band
        (:func:`near_surface_weight`).
    tolerance : the head's departure e = f - sign(f) d_0 is kept where |e| >= tolerance, dropped below.
    valid : (N,) bool, where F is known (the inverse converged); y = 0 elsewhere. None: everywhere.

    Examples
    --------
    >>> # no stroke (F = f, d_1 = d_0): a departure of 0.2 is kept (y = 0), one of 0.005 corrected
    >>> f, d0 = np.array([0.5, 0.3]), np.array([0.3, 0.295])
    >>> stroked_distance_target(f, f, d0, d0, 0.01, 0.02).round(12).tolist()
    [0.0, -0.005]
    """
    f = np.asarray(values, dtype=np.float64)
    F = np.asarray(pulled_back, dtype=np.float64)
    d1 = np.asarray(distances, dtype=np.float64)
    d0 = np.asarray(base_distances, dtype=np.float64)
    if f.ndim != 1 or any(a.shape != f.shape for a in (F, d1, d0)):
        raise GenieInputError(
            f"values {f.shape}, pulled-back values {F.shape} and distances {d1.shape}, {d0.shape} differ"
        )
    if not (np.isfinite(tolerance) and tolerance > 0.0):
        raise GenieInputError(f"the departure tolerance must be a positive number, got {tolerance}")
    departure = f - np.sign(f) * d0
    kept = np.where(np.abs(departure) >= tolerance, departure, 0.0)
    b = near_surface_weight(F, band)
    y = b * F + (1.0 - b) * (np.sign(F) * d1 + kept) - f
    if valid is not None:
        y = np.where(np.asarray(valid, dtype=bool), y, 0.0)
    return y
