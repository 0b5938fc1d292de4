"""Direct manipulation in closed form: drags, brushes, keep regions, fixed points and the volume, on one session.

A :class:`ConstrainedEditor` sits on an :class:`EditSession` (features H, Gram G at N samples) and
adds what direct manipulation needs, each computed once and reused by every edit after it:

- the SDF gradients at the samples (autograd), for displacement-field targets y = -grad f . u
  (the pullback target f(phi^-1(x)) - f(x) needs none: one forward pass per edit instead);
- for the stroked-distance target, each sample's distance to the base surface's points
  (:class:`SurfacePointDistances`);
- weighted factorizations, one per keep region (:class:`WeightedRidgeCache`), so dragging with a
  fixed keep region costs no new Gram;
- the base surface (:class:`BaseSurface`), meshed only when the volume or the far-surface motion
  is asked for.

One edit then solves min sum_i w_i (h_i^T dtheta - y_i)^2 + gamma |dtheta|^2 subject to exact
constraints C dtheta = d (handles, fixed points, the volume), and reports eta, the residual and
the locality numbers next to each other.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import Deformation
from genie_inr.edit.constraints import (
    LinearConstraints,
    check_constraints,
    combined_constraints,
    constrained_solve,
    domain_points,
    fixed_point_constraints,
    handle_constraints,
    no_constraints,
)
from genie_inr.edit.displacement import (
    InversePoints,
    brush_displacement,
    check_drag,
    drag_falloff,
    stroke_move_bound,
)
from genie_inr.edit.locality import (
    DEFAULT_SURFACE_RESOLUTION,
    BaseSurface,
    LocalityDiagnostics,
    base_surface,
    nearest_distance,
)
from genie_inr.edit.session import EditDiagnostics, EditSession, gram_residual_sq
from genie_inr.edit.stroked_distance import (
    BAND_PER_SPACING,
    TOLERANCE_PER_SPACING,
    SurfacePointDistances,
    stroked_distance_target,
    stroked_point_distances,
    surface_point_distances,
)
from genie_inr.edit.targets import (
    PULLBACK_MIN_MOVE,
    PullbackTarget,
    check_raw_target,
    displacement_target,
    pullback_skip_move,
    pullback_target,
    transported_target,
)
from genie_inr.edit.weighted import DEFAULT_CACHE_SIZE, WeightedRidge, WeightedRidgeCache
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import head_parameters, sdf_and_gradient, with_head_parameters

#: Brush targets: first order in u, the SDF transported along u, the SDF pulled back through x + u, or the
#: signed distance to the stroked surface (the pullback near the surface).
TARGET_ORDERS = ("linear", "transported", "pullback", "distance")
#: The targets that evaluate the stroke away from the samples (at the pulled-back points).
PULLED_BACK_ORDERS = ("pullback", "distance")

RegionWeights = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""A brush's region as a function: points (n, 3) -> weights (n,) (a selection's falloff)."""

#: Weight of a keep-region sample relative to the others (the drag's own samples have weight 1).
DEFAULT_KEEP_WEIGHT = 100.0


@dataclass(frozen=True)
class Drag:
    """Move the surface point ``point`` (p) to ``target`` (q), in the model's normalized frame."""

    point: tuple[float, float, float]
    target: tuple[float, float, float]

    @property
    def move(self) -> NDArray[np.float64]:
        """d = q - p (3,)."""
        return np.asarray(self.target, dtype=np.float64) - np.asarray(self.point, dtype=np.float64)


@dataclass(frozen=True)
class ConstrainedEditResult:
    """The update of one constrained edit and everything measured about it."""

    delta: NDArray[np.float64]
    """(D,) dtheta."""
    diagnostics: EditDiagnostics
    """eta of the target (the paper's, from the session's unweighted projection: how much of y the span
    holds), the relative residual of this edit (a drag: over the target's support, the samples with
    y != 0; a brush: over all samples, as its target is one at every sample; constraints and keep
    weights trade it away), the weighted factorization's conditioning, the
    update's size and the timings."""
    locality: LocalityDiagnostics
    seconds_target: float
    """Time to build y, the weights and the constraints of this edit."""
    inverse: InversePoints | None = None
    """The inverse map phi^-1 at the samples of the pullback and distance targets (None for the others)."""

    def warnings(self) -> list[str]:
        """Return the edit's warnings (large update, low eta), the locality's (leakage) and the inverse map's."""
        out = self.diagnostics.warnings() + self.locality.warnings()
        if self.inverse is not None and self.inverse.unconverged:
            out.append(
                f"the stroke's map x + u(x) has no inverse found at {self.inverse.unconverged} of "
                f"{len(self.inverse.residual)} samples (it folds there, |grad u| >= 1; largest residual "
                f"{self.inverse.max_unconverged_residual:.2e}): they are left out of the fit (weight 0)"
            )
        return out

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict of every diagnostic."""
        return {
            "diagnostics": self.diagnostics.to_dict(),
            "locality": self.locality.to_dict(),
            "seconds_target": self.seconds_target,
            "inverse": None if self.inverse is None else _inverse_record(self.inverse),
            "warnings": self.warnings(),
        }


class ConstrainedEditor:
    """Drags, brushes and constrained edits of one head, on an :class:`EditSession`.

    Parameters
    ----------
    session : the features and Gram of the samples (normalized frame).
    head : the head to edit.
    surface_resolution : marching-cubes resolution of the base surface (volume, far-surface motion).
    cache_size : weighted factorizations kept.
    """

    def __init__(
        self,
        session: EditSession,
        head: int = 0,
        surface_resolution: int = DEFAULT_SURFACE_RESOLUTION,
        cache_size: int = DEFAULT_CACHE_SIZE,
    ) -> None:
        self.session = session
        self.head = head
        self.theta = head_parameters(session.model, head, session.bias)
        self.surface_resolution = surface_resolution
        self.cache = WeightedRidgeCache(session, cache_size)
        self._gradients: NDArray[np.float64] | None = None
        self._surface: BaseSurface | None = None
        self._drag_geometry: _DragGeometry | None = None
        self._values: NDArray[np.float64] | None = None
        self._far: tuple[tuple[bytes, float], NDArray[np.bool_]] | None = None
        self._surface_distances: SurfacePointDistances | None = None
        self._model = session.model
        self.seconds_gradients = 0.0

    def rebase(self, theta: ArrayLike) -> None:
        """Edit from ``theta`` (D,) instead of the head's trained parameters (an editor's current shape).

        What depends on theta is dropped and recomputed on first use (the gradients at the samples,
        the base surface, the head's values); what depends only on the samples stays (the weighted
        factorizations, the drag balls). The same theta again costs nothing.
        """
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != self.theta.shape:
            raise GenieInputError(f"theta has shape {t.shape}, expected {self.theta.shape}")
        if np.array_equal(t, self.theta):
            return
        self.theta = t.copy()
        self._model = with_head_parameters(self.session.model, self.head, t, self.session.bias)
        self._gradients = self._surface = self._values = self._far = self._surface_distances = None

    @property
    def gradients(self) -> NDArray[np.float64]:
        """(N, 3) grad f of the head at the samples, by autograd on first use."""
        if self._gradients is None:
            t0 = time.perf_counter()
            _, self._gradients = sdf_and_gradient(self._model, self.session.X, self.head)
            self.seconds_gradients = time.perf_counter() - t0
        return self._gradients

    @property
    def surface(self) -> BaseSurface:
        """The head's base surface, meshed on first use."""
        if self._surface is None:
            self._surface = base_surface(self._model, self.head, self.session.bias, self.surface_resolution)
        return self._surface

    @property
    def surface_distances(self) -> SurfacePointDistances:
        """Each sample's distance to the base surface's points (the stroked-distance target), on first use."""
        if self._surface_distances is None:
            self._surface_distances = surface_point_distances(self.surface.points, self.session.X)
        return self._surface_distances

    # --- building blocks -------------------------------------------------------------------

    def keep_weights(
        self, centers: ArrayLike, keep_beyond: float, keep_weight: float = DEFAULT_KEEP_WEIGHT
    ) -> NDArray[np.float64]:
        """Return weights (N,): ``keep_weight`` farther than ``keep_beyond`` from every centre, 1 elsewhere."""
        if not (np.isfinite(keep_beyond) and keep_beyond > 0.0):
            raise GenieInputError(f"keep-beyond distance must be a positive number, got {keep_beyond}")
        if not (np.isfinite(keep_weight) and keep_weight > 0.0):
            raise GenieInputError(f"keep weight must be a positive number, got {keep_weight}")
        far = nearest_distance(self.session.X, centers) > keep_beyond
        if not np.any(far):
            raise GenieInputError(f"no sample point lies farther than {keep_beyond:g} from the handles: no keep region")
        return np.where(far, keep_weight, 1.0)

    def drag_target(self, drags: Sequence[Drag], radius: float) -> NDArray[np.float64]:
        """Return y (N,) = -grad f . sum_j d_j phi(|x - p_j| / r), the drags' displacement-field target."""
        return self._drag_target(drags, self._geometry(drags, radius, None, DEFAULT_KEEP_WEIGHT))

    def _geometry(
        self, drags: Sequence[Drag], radius: float, keep_beyond: float | None, keep_weight: float
    ) -> _DragGeometry:
        """Return what depends on the handle points only (samples in each ball, falloff, keep weights), cached."""
        key = (tuple(d.point for d in drags), float(radius), keep_beyond, float(keep_weight))
        if self._drag_geometry is not None and self._drag_geometry.key == key:
            return self._drag_geometry
        X = self.session.X
        inside, phi = [], []
        for i, drag in enumerate(drags):
            p, _ = check_drag(drag.point, drag.move, radius)
            s = np.linalg.norm(X - p, axis=1) / radius
            idx = np.flatnonzero(s < 1.0)
            if len(idx) == 0:
                raise GenieInputError(
                    f"the drag radius {radius:g} around handle {i} holds no sample point: give a larger --radius"
                )
            inside.append(idx)
            phi.append(drag_falloff(s[idx]))
        ridge = None
        if keep_beyond is not None:
            ridge = self.cache.get(self.keep_weights([d.point for d in drags], keep_beyond, keep_weight))
        self._drag_geometry = _DragGeometry(key, inside, phi, ridge)
        return self._drag_geometry

    def _drag_target(self, drags: Sequence[Drag], geometry: _DragGeometry) -> NDArray[np.float64]:
        g = self.gradients
        y = np.zeros(self.session.num_points)
        for drag, idx, phi in zip(drags, geometry.inside, geometry.phi, strict=True):
            y[idx] -= phi * (g[idx] @ drag.move)
        return y

    def brush_target(
        self, deformation: Deformation, weights: ArrayLike | RegionWeights | None = None, order: str = "linear"
    ) -> NDArray[np.float64]:
        """Return y (N,) for the brush's full stroke u at the samples (``weights``: a selection).

        ``order="linear"``: y = -grad f . u; ``"transported"``: the SDF carried along by u
        (:func:`transported_target`), for strokes larger than the features they move;
        ``"pullback"``: f(phi^-1(x)) - f(x) (:func:`pullback_target`), exact at any stroke size
        where phi(x) = x + u(x) is invertible (0 at samples where no inverse was found);
        ``"distance"``: the signed distance to the stroked surface (:func:`stroked_distance_target`),
        the pullback within half a point spacing of the surface, the distance to the base surface's
        points pushed through phi beyond (its side from the pullback), plus the head's own departure
        from a distance where that exceeds a point spacing; the pullback's forward pass skips the
        samples whose side, and |F| >= a spacing, follow from |grad f| <=
        :data:`~genie_inr.edit.targets.ASSUMED_LIPSCHITZ`.
        ``weights`` (N,) at the samples, or a function of points (the pullback and distance need one).
        """
        return self._brush_target(deformation, weights, order)[0]

    def _brush_target(
        self, deformation: Deformation, weights: ArrayLike | RegionWeights | None, order: str
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], InversePoints | None]:
        """Return y (N,), u (N, 3) at the samples and, for the pullback and distance, the inverse map."""
        if order not in TARGET_ORDERS:
            raise GenieInputError(f"unknown target order '{order}': use one of {', '.join(TARGET_ORDERS)}")
        if order in PULLED_BACK_ORDERS and weights is not None and not callable(weights):
            raise GenieInputError(
                f"the {order} target evaluates the stroke away from the samples: give the region's weights as a "
                "function of points, not their values at the samples"
            )

        def stroke(P: NDArray[np.float64]) -> NDArray[np.float64]:
            w = weights(P) if callable(weights) else weights
            return brush_displacement(deformation, P, w)

        X = self.session.X
        if order == "linear":
            u = stroke(X)
            return displacement_target(self.gradients, u), u, None
        if self._values is None:
            self._values = self.session.H @ self.theta
        if order == "transported":
            u = stroke(X)
            return transported_target(X, self._values, self.gradients, u), u, None
        if order == "pullback":
            u = stroke(X)
            bound = None if weights is not None else stroke_move_bound(deformation, X, PULLBACK_MIN_MOVE)
            target = pullback_target(X, self._values, stroke, self.head_sdf, initial=u, move_bound=bound)
            return target.y, u, target.inverse
        values = self._values

        def pull_back(level: float) -> PullbackTarget:
            # F is needed only where |F| < level (beyond, only its sign): with a bound on the stroke's reach (a
            # grab, a bend) the samples that keep their side or hardly move skip the inverse map, and all that keep
            # their side the forward pass; a sample's bound is refined only while it could still change that
            floor = pullback_skip_move(values, settled_level=level)
            bound = None if weights is not None else stroke_move_bound(deformation, X, floor)
            return pullback_target(X, values, stroke, self.head_sdf, settled_level=level, move_bound=bound)

        base = self.surface_distances
        # u at the samples (for the largest move) beside the distances, unless it calls a region's own weights
        y, target, moves = self.distance_target(
            base.points + stroke(base.points), pull_back, stroke if weights is None else None
        )
        return y, stroke(X) if moves is None else moves, target.inverse

    def distance_target(
        self,
        stroked_points: ArrayLike,
        pull_back: Callable[[float], PullbackTarget],
        displacement: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    ) -> tuple[NDArray[np.float64], PullbackTarget, NDArray[np.float64] | None]:
        """Return y (N,) of the stroked-distance target (:func:`stroked_distance_target`), its pullback and u.

        ``stroked_points`` (M, 3) are the base surface's points (:attr:`surface_distances`) after the stroke;
        ``pull_back(level)`` returns the head's SDF pulled back through the stroke less f at the samples
        (:func:`pullback_target`), exact where |F| < ``level`` (twice the band, ``settled_level=level``) and of
        the right side elsewhere. ``displacement``: u, evaluated at the samples as well (the third result;
        None: not evaluated). :meth:`brush` builds both from a :class:`Deformation`; a stroke that is not one
        (a composite map, say) can call this directly.

        The distances to the stroked points (and u) need nothing of the pullback, so a second thread computes
        them while this one pulls back; both spend their time outside the GIL, in k-d tree queries and in the
        forward pass.
        """
        X = self.session.X
        if self._values is None:
            self._values = self.session.H @ self.theta
        base = self.surface_distances
        band, tolerance = BAND_PER_SPACING * base.spacing, TOLERANCE_PER_SPACING * base.spacing
        with ThreadPoolExecutor(max_workers=1) as pool:
            pending = pool.submit(stroked_point_distances, base, X, stroked_points)
            moves = None if displacement is None else pool.submit(displacement, X)
            target = pull_back(2.0 * band)
            d, _ = pending.result()
            u = None if moves is None else moves.result()
        F = self._values + target.y
        y = stroked_distance_target(self._values, F, d, base.distances, band, tolerance, target.inverse.converged)
        return y, target, u

    def head_sdf(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the head's SDF (n,) at points P (n, 3): one forward pass, h(P) theta in float64."""
        return feature_matrix(self.session.model, P, self.session.bias) @ self.theta

    def handle_constraints(self, targets: ArrayLike) -> LinearConstraints:
        """Return the constraints that the edited surface passes through each target (k, 3)."""
        return handle_constraints(self.session.model, targets, self.theta, self.session.bias)

    def fixed_point_constraints(self, points: ArrayLike) -> LinearConstraints:
        """Return the constraints that the SDF does not change at each point (k, 3)."""
        return fixed_point_constraints(self.session.model, points, self.session.bias)

    def volume_constraint(self, change: float = 0.0) -> LinearConstraints:
        """Return the constraint that the first-order volume change is ``change``."""
        if not np.isfinite(change):
            raise GenieInputError(f"volume change must be a finite number, got {change}")
        return LinearConstraints(self.surface.volume_row[None, :], np.array([float(change)]), ("volume",))

    # --- solves ----------------------------------------------------------------------------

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
        eta = float(d0 @ g.G @ d0) / yy if yy > 0 else 1.0
        if small:
            fit = Hs @ delta
            misfit_sq = float((fit - ys) @ (fit - ys))
            if whole_target:  # the rows off the support, where y = 0, add ||H dtheta||^2 there
                misfit_sq += max(change_sq - float(fit @ fit), 0.0)
        else:
            misfit_sq = self._support_misfit(yv, yy, plain, delta, change_sq, over_support=not whole_target)
        residual = float(np.sqrt(misfit_sq / yy)) if yy > 0 else 0.0
        locality = self._locality(ridge, C, delta, handles, handle_rows, far_distance, largest_move)
        t2 = time.perf_counter()
        diagnostics = EditDiagnostics.of_update(
            delta,
            self.theta,
            ridge.solver,
            eta=eta,
            relative_residual=residual,
            change_sq=change_sq,
            target_rms=float(np.sqrt(yy / session.num_points)),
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
        if self._far is None or self._far[0] != key:
            self._far = (key, self.surface.farther_than(H, far_distance))
        return self._far[1]

    def _constraints(
        self,
        parts: list[LinearConstraints],
        keep_volume: bool,
        volume_change: float | None,
        fixed_points: ArrayLike | None,
    ) -> LinearConstraints:
        if fixed_points is not None:
            parts.append(self.fixed_point_constraints(fixed_points))
        if keep_volume or volume_change is not None:
            parts.append(self.volume_constraint(0.0 if volume_change is None else volume_change))
        return combined_constraints(parts) if parts else no_constraints(self.session.H.shape[1])

    def drag(
        self,
        drags: Sequence[Drag],
        radius: float,
        keep_beyond: float | None = None,
        keep_weight: float = DEFAULT_KEEP_WEIGHT,
        keep_volume: bool = False,
        volume_change: float | None = None,
        fixed_points: ArrayLike | None = None,
        far_distance: float | None = None,
    ) -> ConstrainedEditResult:
        """Return the edit that moves each drag's point p to its target q exactly, the rest by the falloff.

        Target y = -grad f . sum_j d_j phi(|x - p_j| / radius); a handle constraint per drag
        (f'(q_j) = 0); samples farther than ``keep_beyond`` from every p_j weigh ``keep_weight``
        (with y = 0 there); ``keep_volume`` (or ``volume_change``) adds the volume constraint;
        ``fixed_points`` (k, 3) keep their SDF. Far-surface motion is measured beyond
        ``far_distance`` (default ``keep_beyond``) from the points p_j.
        """
        t0 = time.perf_counter()
        if not drags:
            raise GenieInputError("no drag given")
        P = domain_points([d.point for d in drags], "handle")
        Q = domain_points([d.target for d in drags], "handle target")
        geometry = self._geometry(drags, radius, keep_beyond, keep_weight)
        y = self._drag_target(drags, geometry)
        handles = self.handle_constraints(Q)
        C = self._constraints([handles], keep_volume, volume_change, fixed_points)
        far = keep_beyond if far_distance is None else far_distance
        largest = float(max(np.linalg.norm(d.move) for d in drags))
        seconds_target = time.perf_counter() - t0
        return self.solve(y, geometry.ridge, C, P, handles, far, largest, seconds_target)

    def brush(
        self,
        deformation: Deformation,
        region_weights: ArrayLike | RegionWeights | None = None,
        keep_beyond: float | None = None,
        keep_weight: float = DEFAULT_KEEP_WEIGHT,
        keep_volume: bool = False,
        volume_change: float | None = None,
        fixed_points: ArrayLike | None = None,
        far_distance: float | None = None,
        order: str = "linear",
    ) -> ConstrainedEditResult:
        """Return the edit toward a brush's displacement-field target (no target mesh).

        ``region_weights`` (N,) restrict the stroke (a selection's falloff at the samples, or a
        function of points); ``order`` is the target of :meth:`brush_target`. Keep region, volume
        and fixed points as for :meth:`drag`, measured from the brush centre. With the pullback and
        the distance target, samples where the stroke's map has no inverse (a fold) weigh 0, and the
        result says so. A keep region weighs the target as it is: with the distance target that is,
        off the surface, also its correction of the head's small departures from a distance.
        """
        t0 = time.perf_counter()
        y, u, inverse = self._brush_target(deformation, region_weights, order)
        center = np.asarray(deformation.center, dtype=np.float64)[None]
        weights = None if keep_beyond is None else self.keep_weights(center, keep_beyond, keep_weight)
        if inverse is not None and inverse.unconverged:
            weights = np.where(inverse.converged, 1.0 if weights is None else weights, 0.0)
        C = self._constraints([], keep_volume, volume_change, fixed_points)
        far = keep_beyond if far_distance is None else far_distance
        largest = float(np.sqrt(np.max(np.einsum("ij,ij->i", u, u))))
        seconds_target = time.perf_counter() - t0
        result = self.solve(y, weights, C, center, None, far, largest, seconds_target, whole_target=True)
        return result if inverse is None else replace(result, inverse=inverse)


@dataclass(frozen=True)
class _DragGeometry:
    """What a drag's cost depends on besides the targets: the samples in each ball, the falloff there, the weights."""

    key: tuple[object, ...]
    inside: list[NDArray[np.int64]]
    phi: list[NDArray[np.float64]]
    ridge: WeightedRidge | None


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
