"""The signed distance to the stroked surface: a brush target that stays a distance off the surface.

The pullback F(x) = f(phi^-1(x)) of :func:`genie_inr.edit.targets.pullback_target` has exactly the
moved surface phi(S) as its zero level set, but off the surface it is f stretched by the stroke:
|grad F| = |(I + grad u)^-T grad f| is not 1 where the stroke stretches or squeezes, and the error
grows with the distance from the surface (on the ear pull of ``study external`` its rms departure
from the target's true SDF is 0.03 to 0.07 at distances 0.1 to 0.3). A span fits a field whose
zero level set it can hold and whose far values are not a distance only in a compromise, and the
compromise lands on the surface. This target (``order="distance"``) is instead

    T(x) = b(|F|) F(x) + (1 - b(|F|)) sign(F(x)) dist(x, phi(S)),    y = T - f,

with b = 1 within ``band`` of the surface, 0 beyond twice it, and a smoothstep between. T is F
(the exact zero level set) near the surface and the distance to the stroked surface off it, with
the side from F. The stroked surface is the head's own zero level set S sampled at points (the
base-surface vertices of :class:`~genie_inr.edit.locality.BaseSurface`) pushed through the stroke;
dist is the distance to the nearest of them (a k-d tree, no target mesh and no mesh distance
queries). Like the mesh target y = sdf_target - f, T is a distance everywhere, so it also corrects
the head's own field where the head is not a distance (far from its surface, say).

The default band is half the median spacing of the surface points: within about a spacing of the
surface the nearest point's distance is no better than the spacing, and the pullback is exact there.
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


@dataclass(frozen=True)
class SurfacePointDistances:
    """Points on a head's zero level set and each sample's distance to the nearest of them (once per session)."""

    points: NDArray[np.float64]
    """(M, 3) points on the surface, normalized frame."""
    distances: NDArray[np.float64]
    """(N,) distance from each sample to the nearest point."""
    nearest: NDArray[np.int64]
    """(N,) index of that point."""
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
    distances, nearest = tree.query(P, k=1)
    spacing = float(np.median(gaps[:, 1]))
    return SurfacePointDistances(S, distances, nearest.astype(np.int64), spacing, time.perf_counter() - t0)


def stroked_point_distances(
    base: SurfacePointDistances, X: ArrayLike, stroked: ArrayLike, min_move: float
) -> tuple[NDArray[np.float64], int]:
    """Return the distance (N,) from each sample to the stroked points, and how many queries it took.

    ``stroked`` (M, 3) are ``base.points`` after the stroke; a point moved by ``min_move`` or less
    counts as unmoved. A sample's distance to the unmoved points is its base distance unless its
    nearest base point moved (then it is queried against the unmoved points); its distance to the
    moved points is queried only where it can be below that: where the nearest base point moved, and
    where the sample is closer to the box around the moved points than to its nearest base point.
    The result is exactly the distance to the nearest stroked point.
    """
    P = np.asarray(X, dtype=np.float64)
    S1 = np.asarray(stroked, dtype=np.float64)
    if S1.shape != base.points.shape or not np.all(np.isfinite(S1)):
        raise GenieInputError(f"stroked points {S1.shape} must be finite and shaped like the surface points")
    moved = np.linalg.norm(S1 - base.points, axis=1) > min_move
    distances = base.distances.copy()
    if not np.any(moved):
        return distances, 0
    lost = np.flatnonzero(moved[base.nearest])
    if len(lost):
        unmoved = base.points[~moved]
        distances[lost] = cKDTree(unmoved).query(P[lost], k=1)[0] if len(unmoved) else np.inf
    lo, hi = S1[moved].min(axis=0), S1[moved].max(axis=0)
    to_box = np.linalg.norm(np.maximum(np.maximum(lo - P, P - hi), 0.0), axis=1)
    near = np.flatnonzero(to_box < distances)
    if len(near):
        distances[near] = np.minimum(distances[near], cKDTree(S1[moved]).query(P[near], k=1)[0])
    return distances, len(lost) + len(near)


def near_surface_weight(values: ArrayLike, band: float) -> NDArray[np.float64]:
    """Return b (N,): 1 where |value| <= band, 0 where |value| >= 2 band, a smoothstep between.

    Examples
    --------
    >>> near_surface_weight([0.0, -0.01, 0.015, 0.02, 0.5], 0.01).tolist()
    [1.0, 1.0, 0.5, 0.0, 0.0]
    """
    if not (np.isfinite(band) and band > 0.0):
        raise GenieInputError(f"the near-surface band must be a positive number, got {band}")
    t = np.clip((np.abs(np.asarray(values, dtype=np.float64)) - band) / band, 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def stroked_distance_target(
    values: ArrayLike, pulled_back: ArrayLike, distances: ArrayLike, band: float, valid: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Return y (N,) = T - f with T = b F + (1 - b) sign(F) d: the signed distance to the stroked surface.

    Parameters
    ----------
    values : (N,) f, the head's SDF at the samples.
    pulled_back : (N,) F = f(phi^-1(x)) there (its zero level set is the stroked surface).
    distances : (N,) d, the distance to the stroked surface (:func:`stroked_point_distances`).
    band : F is kept where |F| <= band, the distance used where |F| >= 2 band
        (:func:`near_surface_weight`).
    valid : (N,) bool, where F is known (the inverse converged); y = 0 elsewhere. None: everywhere.
    """
    f = np.asarray(values, dtype=np.float64)
    F = np.asarray(pulled_back, dtype=np.float64)
    d = np.asarray(distances, dtype=np.float64)
    if F.shape != f.shape or d.shape != f.shape or f.ndim != 1:
        raise GenieInputError(f"values {f.shape}, pulled-back values {F.shape} and distances {d.shape} differ")
    b = near_surface_weight(F, band)
    y = b * F + (1.0 - b) * np.sign(F) * d - f
    if valid is not None:
        y = np.where(np.asarray(valid, dtype=bool), y, 0.0)
    return y
