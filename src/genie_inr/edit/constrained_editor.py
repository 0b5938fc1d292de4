"""Direct manipulation in closed form: one weighted, constrained solve per drag or brush, and its locality.

A :class:`ConstrainedEditor` is the :class:`~genie_inr.edit.stroke_targets.StrokeTargets` of one head
(targets, keep weights and constraints, see there) plus the solve: it minimizes
sum_i w_i (h_i^T dtheta - y_i)^2 + gamma |dtheta|^2 subject to exact constraints C dtheta = d
(handles, fixed points, the volume), and reports eta, the residual and the locality numbers
(:class:`~genie_inr.edit.LocalityDiagnostics`) next to each other. The far surface of the locality
numbers begins at :func:`~genie_inr.edit.locality.far_field_distance` from the handles.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import Deformation
from genie_inr.edit.constraints import (
    LinearConstraints,
    check_constraints,
    constrained_solve,
    domain_points,
    no_constraints,
)
from genie_inr.edit.defaults import DEFAULT_DRAG_RADIUS, DEFAULT_KEEP_WEIGHT
from genie_inr.edit.displacement import InversePoints
from genie_inr.edit.locality import (
    BaseSurface,
    LocalEditResult,
    LocalityDiagnostics,
    far_field_distance,
)
from genie_inr.edit.session import EditDiagnostics, FitNorms, gram_residual_sq
from genie_inr.edit.stroke_targets import Drag, RegionWeights, StrokeTargets
from genie_inr.edit.targets import check_raw_target
from genie_inr.edit.weighted import WeightedRidge
from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    from typing_extensions import Unpack


class KeepOptions(TypedDict, total=False):
    """The keywords of a drag or brush that say what else it keeps; :class:`KeepSettings` documents each."""

    keep_beyond: float | None
    keep_weight: float
    keep_volume: bool
    volume_change: float | None
    fixed_points: ArrayLike | None
    far_distance: float | None


@dataclass(frozen=True)
class KeepSettings:
    """What a drag or brush keeps besides its target, and where its far surface begins."""

    keep_beyond: float | None = None
    """Samples farther than this from every handle (a brush: its centre) weigh ``keep_weight``, with y = 0
    there; None: no keep region."""
    keep_weight: float = DEFAULT_KEEP_WEIGHT
    """The weight of the keep region's samples."""
    keep_volume: bool = False
    """Add the constraint that the enclosed volume stays as it is."""
    volume_change: float | None = None
    """Add the constraint that the volume changes by this much (first order)."""
    fixed_points: ArrayLike | None = None
    """(k, 3) points whose SDF stays as it is."""
    far_distance: float | None = None
    """Where far-surface motion is measured from: :func:`~genie_inr.edit.locality.far_field_distance` (this,
    else ``keep_beyond``, else three radii) from the handles."""


@dataclass(frozen=True)
class ConstrainedEditResult(LocalEditResult):
    """The update dtheta (D,) of one constrained edit and everything measured about it.

    ``diagnostics`` holds eta of the target (the paper's, from the session's unweighted projection: how much
    of y the span holds), the relative residual of this edit (a drag: over the target's support, the samples
    with y != 0; a brush: over all samples, as its target is one at every sample; constraints and keep weights
    trade it away), the weighted factorization's conditioning, the update's size and the timings.
    """

    inverse: InversePoints | None = None
    """The inverse map phi^-1 at the samples of the pullback and distance targets (None for the others)."""

    def warnings(self) -> list[str]:
        """Return the edit's warnings (large update, low eta), the locality's (leakage) and the inverse map's."""
        out = super().warnings()
        if self.inverse is not None and self.inverse.unconverged:
            out.append(
                f"the stroke's map x + u(x) has no inverse found at {self.inverse.unconverged} of "
                f"{len(self.inverse.residual)} samples (it folds there, |grad u| >= 1; largest residual "
                f"{self.inverse.max_unconverged_residual:.2e}): they are left out of the fit (weight 0)"
            )
        return out

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict of every diagnostic."""
        inverse = None if self.inverse is None else _inverse_record(self.inverse)
        return {**super().to_dict(), "inverse": inverse}


class ConstrainedEditor(StrokeTargets):
    """Drags, brushes and constrained edits of one head, on an :class:`EditSession`.

    Made as its :class:`~genie_inr.edit.StrokeTargets` (``session``, ``head``, ``surface_resolution``,
    ``cache_size``), whose targets, weights and constraints it solves for.
    """

    _far: tuple[tuple[bytes, float], BaseSurface, NDArray[np.bool_]] | None = None
    """The last far-surface mask: (handles and distance, the base surface it was found on, the mask)."""

    def solve(
        self,
        y: ArrayLike,
        weights: ArrayLike | WeightedRidge | None = None,
        constraints: LinearConstraints | None = None,
        handles: ArrayLike | None = None,
        handle_rows: LinearConstraints | None = None,
        far_distance: float | None = None,
        largest_move: float = 0.0,
        seconds_target: float = 0.0,
        whole_target: bool = False,
    ) -> ConstrainedEditResult:
        """Return the weighted, constrained update for target y (N,) with its diagnostics.

        Parameters
        ----------
        y : (N,) the wanted SDF change at the samples.
        weights : (N,) per-sample weights (their factorization is cached), or a :class:`WeightedRidge`
            already made for them; None: all 1.
        constraints : exact constraints; None: none.
        handles : (k, 3) where the edit is meant to act (drag points, brush centres): far-surface
            motion is measured farther than ``far_distance`` from all of them.
        handle_rows : the handle constraints (rows h(q), values -f(q)), for the handle miss
            |f'(q)| = |h(q)^T (theta + dtheta)|; None: no handles.
        far_distance : None skips the far-surface numbers (and the base surface, unless the
            constraints already needed it).
        largest_move : the scale the leakage warning compares with.
        whole_target : y is a target at every sample, 0 meaning "no change here" (a brush), so the relative
            residual is over all samples, as :meth:`EditSession.solve`'s; False: over the samples where
            y != 0 (a drag's ball).
        """
        t0 = time.perf_counter()
        session = self.session
        g = session.gram
        D = session.H.shape[1]
        if isinstance(weights, WeightedRidge):
            ridge = weights
        else:
            ridge = self.cache.get(np.ones(session.num_points) if weights is None else weights)
        C = no_constraints(D) if constraints is None else constraints
        check_constraints(C)
        yv = check_raw_target(y, session.num_points)
        support = np.flatnonzero(yv)
        # Rows of the support only when it is small (a drag); a copy of most of H would cost more than H itself.
        small = len(support) < session.num_points // 4
        if small:
            b = ridge.right_hand_side(yv, support)
        else:  # one pass over H serves the solve and eta, unless many samples are reweighted (a keep region)
            plain = session.H.T @ yv
            few = len(ridge.reweighted) < session.num_points // 8
            b = ridge.reweighted_right_hand_side(plain, yv) if few else ridge.right_hand_side(yv, support)
        delta = constrained_solve(ridge.solver.solve, b, C)
        t1 = time.perf_counter()
        change_sq = float(delta @ g.G @ delta)  # ||H dtheta||^2 over all samples
        ys = yv[support]
        yy = float(ys @ ys)
        Hs = session.H[support] if small else session.H
        # eta as in the paper: the share of y in the span, from the session's own (unweighted) projection.
        d0 = session.solver.solve(Hs.T @ ys if small else plain)
        span_sq = float(d0 @ g.G @ d0)
        if small:
            fit = Hs @ delta
            misfit_sq = float((fit - ys) @ (fit - ys))
            if whole_target:  # the rows off the support, where y = 0, add ||H dtheta||^2 there
                misfit_sq += max(change_sq - float(fit @ fit), 0.0)
        else:
            misfit_sq = self._support_misfit(yv, yy, plain, delta, change_sq, over_support=not whole_target)
        locality = self._locality(ridge, C, delta, handles, handle_rows, far_distance, largest_move)
        t2 = time.perf_counter()
        diagnostics = EditDiagnostics.of_update(
            delta,
            self.theta,
            ridge.solver,
            FitNorms(yy, span_sq, misfit_sq, change_sq),
            num_points=session.num_points,
            seconds=(
                g.seconds_features + self.seconds_gradients,
                g.seconds_gram + ridge.seconds_gram,
                session.seconds_factorization + ridge.seconds_factorization,
                t1 - t0,
                t2 - t1,
            ),
        )
        return ConstrainedEditResult(delta, diagnostics, locality, seconds_target)

    def _support_misfit(
        self,
        y: NDArray[np.float64],
        yy: float,
        plain: NDArray[np.float64],
        delta: NDArray[np.float64],
        change_sq: float,
        over_support: bool = True,
    ) -> float:
        """Return ||H dtheta - y||^2 over the samples where y != 0 (or all), given ||y||^2, H^T y, ||H dtheta||^2.

        Over all samples it is ||y||^2 - 2 dtheta^T H^T y + dtheta^T G dtheta (O(D^2)); the rows off
        the support, where y = 0, add (H dtheta)_i^2 each, read from those rows only when they are few.
        Otherwise, or when the difference loses its digits to cancellation (:func:`gram_residual_sq`, as in
        :meth:`EditSession.solve`), H dtheta is formed directly.
        """
        H = self.session.H
        off = np.flatnonzero(y == 0.0) if over_support else np.empty(0, dtype=np.int64)
        if len(off) < len(y) // 8 and yy > 0.0:
            fit_off = H[off] @ delta  # ||H dtheta||^2 over the support is the whole one less these rows'
            fit_sq = change_sq - float(fit_off @ fit_off)
            misfit_sq = gram_residual_sq(yy, plain, delta, fit_sq)
            if misfit_sq is not None:
                return misfit_sq
        misfit = H @ delta - y
        if over_support:
            misfit = misfit[y != 0.0]
        return float(misfit @ misfit)

    def _locality(self, ridge, C, delta, handles, handle_rows, far_distance, largest_move) -> LocalityDiagnostics:
        miss: list[float] = []
        if handle_rows is not None:
            miss = np.abs(handle_rows.rows @ (self.theta + delta)).tolist()
        far_n, far_max, far_mean = 0, None, None
        if far_distance is not None and handles is not None:
            mask = self._far_mask(handles, far_distance)
            far_n = int(np.sum(mask))
            if far_n:
                motion = np.abs(self.surface.normal_motion(delta)[mask])
                far_max, far_mean = float(motion.max()), float(motion.mean())
        volume_base = volume_change = None
        if self._surface is not None:
            volume_base = self._surface.volume
            volume_change = float(self._surface.volume_row @ delta)
        keep = len(ridge.reweighted)
        return LocalityDiagnostics(
            handle_miss=miss,
            keep_samples=keep,
            keep_rms_change=ridge.reweighted_rms(delta) if keep else None,
            far_distance=far_distance,
            far_surface_points=far_n,
            far_max_normal_motion=far_max,
            far_mean_normal_motion=far_mean,
            volume_base=volume_base,
            volume_change=volume_change,
            constraint_names=list(C.names),
            constraint_residuals=C.residuals(delta).tolist(),
            largest_move=float(largest_move),
        )

    def _far_mask(self, handles: ArrayLike, far_distance: float) -> NDArray[np.bool_]:
        """Return the base-surface points farther than ``far_distance`` from every handle (the last one cached)."""
        H = np.asarray(handles, dtype=np.float64)
        key = (H.tobytes(), float(far_distance))
        surface = self.surface  # a rebase makes a new one
        if self._far is None or self._far[0] != key or self._far[1] is not surface:
            self._far = (key, surface, surface.farther_than(H, far_distance))
        return self._far[2]

    def drag(
        self, drags: Sequence[Drag], radius: float = DEFAULT_DRAG_RADIUS, **keep: Unpack[KeepOptions]
    ) -> ConstrainedEditResult:
        """Return the edit that moves each drag's point p to its target q exactly, the rest by the falloff.

        Target y = -grad f . sum_j d_j phi(|x - p_j| / radius); a handle constraint per drag
        (f'(q_j) = 0); ``keep`` says what else the edit keeps (:class:`KeepSettings`: a keep region beyond
        ``keep_beyond`` from every p_j, the volume, fixed points) and where its far surface begins.
        """
        t0 = time.perf_counter()
        if not drags:
            raise GenieInputError("no drag given")
        k = KeepSettings(**keep)
        P = domain_points([d.point for d in drags], "handle")
        Q = domain_points([d.target for d in drags], "handle target")
        geometry = self._geometry(drags, radius, k.keep_beyond, k.keep_weight)
        y = self._drag_target(drags, geometry)
        handles = self.handle_constraints(Q)
        C = self._constraints([handles], k.keep_volume, k.volume_change, k.fixed_points)
        far = far_field_distance(radius, k.keep_beyond, k.far_distance)
        largest = float(max(np.linalg.norm(d.move) for d in drags))
        seconds_target = time.perf_counter() - t0
        return self.solve(y, geometry.ridge, C, P, handles, far, largest, seconds_target)

    def brush(
        self,
        deformation: Deformation,
        region_weights: ArrayLike | RegionWeights | None = None,
        order: str = "linear",
        **keep: Unpack[KeepOptions],
    ) -> ConstrainedEditResult:
        """Return the edit toward a brush's displacement-field target (no target mesh).

        ``region_weights`` (N,) restrict the stroke (a selection's falloff at the samples, or a
        function of points); ``order`` is the target of :meth:`brush_target`. ``keep`` as for :meth:`drag`,
        measured from the brush centre (the far surface from its radius). With the pullback and
        the distance target, samples where the stroke's map has no inverse (a fold) weigh 0, and the
        result says so. A keep region weighs the target as it is: with the distance target that is,
        off the surface, also its correction of the head's small departures from a distance.
        """
        t0 = time.perf_counter()
        k = KeepSettings(**keep)
        y, u, inverse = self._brush_target(deformation, region_weights, order)
        center = np.asarray(deformation.center, dtype=np.float64)[None]
        weights = None if k.keep_beyond is None else self.keep_weights(center, k.keep_beyond, k.keep_weight)
        if inverse is not None and inverse.unconverged:
            weights = np.where(inverse.converged, 1.0 if weights is None else weights, 0.0)
        C = self._constraints([], k.keep_volume, k.volume_change, k.fixed_points)
        far = far_field_distance(deformation.radius, k.keep_beyond, k.far_distance)
        largest = float(np.sqrt(np.max(np.einsum("ij,ij->i", u, u))))
        seconds_target = time.perf_counter() - t0
        result = self.solve(y, weights, C, center, None, far, largest, seconds_target, whole_target=True)
        return result if inverse is None else replace(result, inverse=inverse)


def _inverse_record(inverse: InversePoints) -> dict[str, object]:
    """Return the inverse map's convergence numbers, JSON-ready."""
    return {
        "max_residual_converged": inverse.max_residual,
        "tolerance": inverse.tolerance,
        "unconverged_samples": inverse.unconverged,
        "fixed_point_steps": inverse.fixed_point_steps,
        "newton_points": inverse.newton_points,
        "bounded_samples": inverse.bounded_points,
    }
