"""Displacement fields u at the sample points: drags and :mod:`genie_inr.deform` brushes.

:func:`genie_inr.edit.targets.displacement_target` turns one into an edit target. The drag is
u(x) = d phi(|x - p| / r) with the Wendland falloff phi(s) = (1 - s)^4 (4 s + 1): 1 at the handle p
with zero slope, and exactly 0 (with two continuous derivatives) from s = 1 on.

:func:`inverse_points` inverts a stroke's map phi(x) = x + u(x) at the samples (the pulled-back
points of :func:`genie_inr.edit.targets.pullback_target`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import (
    Deformation,
    bend_displacement_envelope,
    grab_displacement_envelope,
    scale_displacement_envelope,
    twist_displacement_envelope,
)
from genie_inr.errors import GenieInputError


def drag_falloff(s: ArrayLike) -> NDArray[np.float64]:
    """Return the Wendland C2 falloff (1 - s)^4 (4 s + 1) for s in [0, 1], and 0 beyond (s >= 0)."""
    t = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    return (1.0 - t) ** 4 * (4.0 * t + 1.0)


def check_drag(point: ArrayLike, move: ArrayLike, radius: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the handle p (3,) and the move d (3,) as float64, or raise on NaN or a radius that is not > 0."""
    p = np.asarray(point, dtype=np.float64)
    d = np.asarray(move, dtype=np.float64)
    if p.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(d))):
        raise GenieInputError(
            f"a drag needs a point and a move of 3 finite numbers each, got {p.tolist()}, {d.tolist()}"
        )
    if not (np.isfinite(radius) and radius > 0.0):
        raise GenieInputError(f"drag radius must be a positive number, got {radius}")
    return p, d


def drag_displacement(X: ArrayLike, point: ArrayLike, move: ArrayLike, radius: float) -> NDArray[np.float64]:
    """Return u (N, 3) = move * phi(|x - point| / radius) at X (N, 3): the drag's displacement field.

    Examples
    --------
    >>> drag_displacement([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [2.0, 0.0, 0.0]], [0, 0, 0], [0, 0, 1], 1.0)[:, 2]
    array([1.    , 0.1875, 0.    ])
    """
    p, d = check_drag(point, move, radius)
    P = np.asarray(X, dtype=np.float64)
    phi = drag_falloff(np.linalg.norm(P - p, axis=1) / radius)
    return phi[:, None] * d


def brush_displacement(deformation: Deformation, X: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """Return u (N, 3) = the brush's full stroke (t = 1) at X minus X, for any :class:`Deformation`.

    ``weights`` (N,) restricts the stroke to a region as in :meth:`Deformation.deformed_vertices`
    (a selection's falloff evaluated at X); None uses the brush's own region.
    """
    return deformation.displacement(X, weights)


def stroke_move_bound(deformation: Deformation, X: ArrayLike, floor: ArrayLike = 0.0) -> NDArray[np.float64]:
    """Return :func:`inverse_move_bound` (N,) of the brush's full stroke at X (N, 3), with its own region (weight 1).

    Every brush has an envelope: the grab, twist and scale Kelvinlets
    (:func:`~genie_inr.deform.grab_displacement_envelope`, :func:`~genie_inr.deform.twist_displacement_envelope`,
    :func:`~genie_inr.deform.scale_displacement_envelope`) and the bend
    (:func:`~genie_inr.deform.bend_displacement_envelope`: its ball region holds still beyond radius + falloff).
    ``floor``: as in :func:`inverse_move_bound`.
    """
    d = deformation
    envelope: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    if d.brush == "grab":
        move = d.move
        assert move is not None

        def envelope(rho: NDArray[np.float64]) -> NDArray[np.float64]:
            return grab_displacement_envelope(rho, d.radius, move, d.poisson_ratio, d.biscale)

    elif d.brush == "scale":
        factor = d.factor
        assert factor is not None

        def envelope(rho: NDArray[np.float64]) -> NDArray[np.float64]:
            return scale_displacement_envelope(rho, d.radius, factor, d.biscale)

    elif d.brush == "twist":
        assert d.angle_degrees is not None
        angle = float(np.deg2rad(d.angle_degrees))

        def envelope(rho: NDArray[np.float64]) -> NDArray[np.float64]:
            return twist_displacement_envelope(rho, d.radius, angle, d.biscale)

    else:
        assert d.angle_degrees is not None
        angle = float(np.deg2rad(d.angle_degrees))
        hinge = d.center if d.hinge is None else d.hinge

        def envelope(rho: NDArray[np.float64]) -> NDArray[np.float64]:
            return bend_displacement_envelope(rho, d.center, d.radius + d.bend_falloff, hinge, angle)

    r = np.asarray(X, dtype=np.float64) - np.asarray(d.center, dtype=np.float64)
    return inverse_move_bound(np.sqrt(np.einsum("ij,ij->i", r, r)), envelope, d.radius, floor)


#: A point's inverse has converged when |z + u(z) - x| is at most this (normalized frame).
INVERSE_TOLERANCE = 1e-8
#: Fixed-point steps z <- x - u(z) of :func:`inverse_points`, at most.
INVERSE_STEPS = 30
#: Newton steps, at most, for the points where the fixed-point iteration has not converged.
NEWTON_STEPS = 30
#: Finite-difference step of the Jacobian of u in the Newton steps.
JACOBIAN_STEP = 1e-6

Displacement = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""u as a function: points (n, 3) -> displacements (n, 3)."""


@dataclass(frozen=True)
class InversePoints:
    """z = phi^-1(x) for phi(z) = z + u(z) at points x, with how well each holds."""

    points: NDArray[np.float64]
    """(N, 3) z."""
    residual: NDArray[np.float64]
    """(N,) |z + u(z) - x|."""
    tolerance: float
    fixed_point_steps: int
    """Fixed-point steps taken (until every point converged, or the limit)."""
    newton_points: int
    """Points handed to Newton because the fixed-point iteration did not converge there (|grad u| >= 1)."""
    bounded: NDArray[np.bool_] | None = None
    """(N,) the points not inverted, because a bound on |z - x| told the caller all it needed (their z is x
    and their residual NaN); None: every point was inverted."""

    @property
    def converged(self) -> NDArray[np.bool_]:
        """(N,) whether |z + u(z) - x| <= tolerance, or the point was not needed (:attr:`bounded`)."""
        ok = self.residual <= self.tolerance
        return ok if self.bounded is None else ok | self.bounded

    @property
    def unconverged(self) -> int:
        """Points where no inverse was found (a fold of phi, or a very strong stroke)."""
        return int(np.sum(~self.converged))

    @property
    def bounded_points(self) -> int:
        """Points left out of the inverse map by a bound (:attr:`bounded`)."""
        return 0 if self.bounded is None else int(np.sum(self.bounded))

    @property
    def max_residual(self) -> float:
        """The largest residual over the converged, inverted points (0 when there are none)."""
        ok = self.residual[self.converged if self.bounded is None else self.converged & ~self.bounded]
        return float(ok.max()) if len(ok) else 0.0

    @property
    def max_unconverged_residual(self) -> float:
        """The largest residual over the points without an inverse (0 when there are none)."""
        bad = self.residual[~self.converged]
        return float(bad.max()) if len(bad) else 0.0


def scattered_inverse(inverse: InversePoints, needed: NDArray[np.bool_], X: NDArray[np.float64]) -> InversePoints:
    """Return ``inverse`` of the points X[needed] as the inverse of all of X (N, 3): the others :attr:`bounded`."""
    z = X.copy()
    z[needed] = inverse.points
    residual = np.full(len(X), np.nan)
    residual[needed] = inverse.residual
    return InversePoints(z, residual, inverse.tolerance, inverse.fixed_point_steps, inverse.newton_points, ~needed)


#: Grid ratio of the radial envelope in :func:`inverse_move_bound` (geometric, from a thousandth of the brush radius).
ENVELOPE_RATIO = 1.005
#: Relative margin on the envelope's grid values, for what lies between two grid points.
ENVELOPE_MARGIN = 1.01
#: The envelope's grid reaches this many brush radii beyond the farthest point (the Kelvinlets decay there).
ENVELOPE_REACH = 100.0
#: Steps of the bound's fixed point in :func:`inverse_move_bound`.
BOUND_STEPS = 4


def inverse_move_bound(
    distances: ArrayLike,
    envelope: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    radius: float,
    floor: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Return s (n,) >= |z - x| for every z with z + u(z) = x, at points x at ``distances`` from the brush centre.

    ``envelope(rho)`` (k,) is the largest |u| over the points at distance rho from the centre (for the grab
    Kelvinlet :func:`genie_inr.deform.grab_displacement_envelope`, exact). Let E(rho) be its largest value at
    distances >= rho, taken on a geometric grid from ``radius`` / 1000 to ``ENVELOPE_REACH`` radii beyond the
    farthest point (ratio :data:`ENVELOPE_RATIO`; each grid value times :data:`ENVELOPE_MARGIN` for what lies
    between grid points; the envelope is taken to decrease beyond the grid, as a Kelvinlet's does, as 1/rho or
    1/rho^3). Any preimage z has s = |z - x| = |u(z)| <= E(|z - c|) <= E(max(0, rho_x - s)); from s = E(0),
    each step s <- min(s, E(max(0, rho_x - s))) is again such a bound ( :data:`BOUND_STEPS` of them). So the
    bound holds at folds too, for every preimage, and needs no evaluation of u at the points. A point whose
    bound is at most ``floor`` (a number, or one per point) stops there: for a caller to whom any move up to
    the floor is the same.

    Examples
    --------
    >>> s = inverse_move_bound([0.0, 10.0], lambda r: 0.1 / (1.0 + r**2), 1.0)  # |u| <= 0.1 / (1 + rho^2)
    >>> bool(s[0] >= 0.1 and 0.1 / 101 < s[1] < 1.02 * 0.1 / (1 + 9.9**2))
    True
    """
    rho = np.asarray(distances, dtype=np.float64)
    if rho.ndim != 1 or not np.all(np.isfinite(rho)) or np.any(rho < 0.0):
        raise GenieInputError(f"distances must be finite, non-negative and of shape (n,), got {rho.shape}")
    start = radius * 1e-3
    end = (float(rho.max(initial=0.0)) + ENVELOPE_REACH * radius) / start
    count = int(np.ceil(np.log(end) / np.log(ENVELOPE_RATIO))) + 1
    grid = np.concatenate([[0.0], start * ENVELOPE_RATIO ** np.arange(count)])
    values = ENVELOPE_MARGIN * np.asarray(envelope(grid), dtype=np.float64)
    # M_i >= the envelope on [grid_i, inf): the larger end of each interval, then the running maximum inwards
    ends = np.maximum(values, np.append(values[1:], values[-1]))
    largest = np.maximum.accumulate(ends[::-1])[::-1]
    low = np.broadcast_to(np.asarray(floor, dtype=np.float64), rho.shape)
    s = np.full(len(rho), largest[0])
    active = np.arange(len(rho))
    for _ in range(BOUND_STEPS):
        r, sa = rho[active], s[active]
        inner = np.maximum(r - sa, start)  # below the first grid point the index is 0 or 1: both bound it
        # the grid point at or below each distance: its index from the logarithm, one down where rounding overshot
        index = np.minimum(np.log(inner / start) / np.log(ENVELOPE_RATIO), count - 1).astype(np.int64) + 1
        index -= grid[index] > np.maximum(r - sa, 0.0)
        sa = np.minimum(sa, largest[index])
        s[active] = sa
        active = active[sa > low[active]]
    return s


def inverse_points(
    X: ArrayLike,
    displacement: Displacement,
    tolerance: float = INVERSE_TOLERANCE,
    steps: int = INVERSE_STEPS,
    newton_steps: int = NEWTON_STEPS,
    initial: ArrayLike | None = None,
) -> InversePoints:
    """Return z with z + u(z) = x at each x (N, 3): the inverse of the stroke's map phi(x) = x + u(x).

    The fixed-point iteration z <- x - u(z) from z = x converges wherever u is a contraction
    (|grad u| < 1 along the way); each point stops once |z + u(z) - x| <= ``tolerance``. The points
    where it has not converged after ``steps`` steps go to Newton's method on z + u(z) - x = 0,
    started again from x - u(x), with the Jacobian I + grad u by central differences and step
    halving. Where phi folds (det(I + grad u) <= 0), no inverse need exist: those points keep
    their best z and a residual above the tolerance (:attr:`InversePoints.converged` is False).
    ``initial`` (N, 3) is u(x) when the caller has it already (the first residual); None evaluates it.
    """
    P = np.asarray(X, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise GenieInputError(f"points have shape {P.shape}, expected (N, 3)")
    z = P.copy()
    r = displacement(z) if initial is None else np.array(initial, dtype=np.float64)  # z + u(z) - x at z = x
    if r.shape != P.shape:
        raise GenieInputError(f"the initial displacements have shape {r.shape}, expected {P.shape}")
    res = np.linalg.norm(r, axis=1)
    active = np.flatnonzero(res > tolerance)
    # the active points' z, residual and x, compacted: each step works on contiguous arrays of the points left
    za, ra, Pa = z[active], r[active], P[active]
    taken = 0
    for _ in range(steps):
        if len(active) == 0:
            break
        taken += 1
        za -= ra  # z <- x - u(z)
        ra = za + displacement(za) - Pa
        resa = np.linalg.norm(ra, axis=1)
        done = resa <= tolerance
        if np.any(done):
            z[active[done]], res[active[done]] = za[done], resa[done]
            keep = ~done
            active, za, ra, Pa, resa = active[keep], za[keep], ra[keep], Pa[keep], resa[keep]
        if taken == steps or len(active) == 0:
            z[active], res[active] = za, resa
    newton = len(active)
    if newton:
        zn, rn = _newton_inverse(Pa, displacement, tolerance, newton_steps)
        better = rn < res[active]
        z[active[better]], res[active[better]] = zn[better], rn[better]
    return InversePoints(z, res, float(tolerance), taken, newton)


def _newton_inverse(
    P: NDArray[np.float64], displacement: Displacement, tolerance: float, steps: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return z (n, 3) and |z + u(z) - x| (n,) after Newton steps with step halving, from z = x - u(x)."""
    z = P - displacement(P)
    r = z + displacement(z) - P
    res = np.linalg.norm(r, axis=1)
    active = np.flatnonzero(res > tolerance)
    for _ in range(steps):
        if len(active) == 0:
            break
        za = z[active]
        n = len(active)
        # the six displaced copies of the points in one call of u: (z + h e_a, z - h e_a) for a = 0, 1, 2
        e = JACOBIAN_STEP * np.eye(3)
        shifted = displacement(np.concatenate([za + e[a] * sign for a in range(3) for sign in (1.0, -1.0)]))
        shifted = shifted.reshape(3, 2, n, 3)  # (axis a, +/-, point, component)
        J = np.eye(3) + np.moveaxis((shifted[:, 0] - shifted[:, 1]) / (2.0 * JACOBIAN_STEP), 0, -1)
        ok = np.abs(np.linalg.det(J)) > 1e-12
        step = np.zeros_like(za)
        step[ok] = np.linalg.solve(J[ok], r[active][ok][:, :, None])[:, :, 0]
        scale = np.ones(len(active))
        trial = za - step
        rt = trial + displacement(trial) - P[active]
        rest = np.linalg.norm(rt, axis=1)
        for _ in range(7):  # halve the step where the residual does not drop (only those points again)
            worse = rest >= res[active]
            scale[worse] *= 0.5
            again = np.flatnonzero(worse & ok)
            if len(again) == 0:
                break
            trial[again] = za[again] - scale[again, None] * step[again]
            rt[again] = trial[again] + displacement(trial[again]) - P[active[again]]
            rest[again] = np.linalg.norm(rt[again], axis=1)
        accept = ok & (rest < res[active])
        idx = active[accept]
        z[idx], r[idx], res[idx] = trial[accept], rt[accept], rest[accept]
        active = active[accept & (res[active] > tolerance)]
    return z, res
