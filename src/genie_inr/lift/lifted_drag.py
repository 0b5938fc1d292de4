"""Drags of a lifted model: the plain drag's target and constraints, solved locally or whole with a cached factor.

A :class:`LiftedDragEditor` asks what :meth:`genie_inr.edit.ConstrainedEditor.drag` asks, built by the same
public functions: the target y = -grad f . u with u the drag's Wendland falloff field
(:func:`~genie_inr.edit.drag_displacement`, :func:`~genie_inr.edit.displacement_target`), the handle rows
f'(q) = 0 (:func:`~genie_inr.edit.handle_constraints`), fixed points
(:func:`~genie_inr.edit.fixed_point_constraints`) and the first-order volume row, here integrated on the
lifted head's own surface (:class:`~genie_inr.lift.LiftedSurface`). The solve differs:

- ``"local"`` (the default): only the partition functions whose supports come within the radius (plus a
  margin) of a handle are free, every other one is held exactly (:mod:`genie_inr.lift.local_solve`). The
  field does not move at all outside the free functions' supports; the factorization of their block of G'
  is cached per set of free functions, so a later drag whose ball meets the same functions costs a
  back-substitution; and a session that only drags locally never factorizes all of G'.
- ``"full"``: every function is free, on the factorization of the whole G' (made once per session).

Either way the constraint rows come in through the bordered system (:func:`~genie_inr.lift.bordered_solve`),
so no drag refactorizes for a new target. The local solve is the default because it is cheaper, per drag and
at start-up, and about as local as the full one: docs/lifted-edits.md has the measurements.

Keep region. As for the plain drag, the samples farther than ``keep_beyond`` from every handle weigh
``keep_weight`` (y = 0 there), and the far-surface motion is measured beyond it. The weights move with the
handle, so a new handle costs the Gram of the samples near it and one factorization of the free block
(:mod:`genie_inr.lift.keep_region`); drags from the same handle to new targets reuse it. ``keep_weight=None``
leaves every sample at weight 1: then no drag factorizes more than once per set of free functions.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit import (
    DEFAULT_DRAG_RADIUS,
    DEFAULT_KEEP_WEIGHT,
    Drag,
    EditDiagnostics,
    EditedHead,
    FitNorms,
    LinearConstraints,
    LocalEditResult,
    LocalityDiagnostics,
    check_constraints,
    combined_constraints,
    displacement_target,
    domain_points,
    drag_displacement,
    far_field_distance,
    fixed_point_constraints,
    handle_constraints,
    nearest_distance,
)
from genie_inr.errors import GenieInputError
from genie_inr.lift.bordered_solve import bordered_solve, constrained_fit_sq
from genie_inr.lift.defaults import DEFAULT_DRAG_SOLVE, DRAG_SOLVES
from genie_inr.lift.function_bounds import FunctionChangeBounds, function_change_bounds, lifted_edit_warnings
from genie_inr.lift.keep_region import KeepRegionSolve
from genie_inr.lift.lifted_features import LiftedFeatures
from genie_inr.lift.lifted_model import LIFTED_EDIT_BIAS, LiftedModel
from genie_inr.lift.lifted_ridge import LiftedRidgeSolver
from genie_inr.lift.lifted_session import LiftedEditSession
from genie_inr.lift.lifted_surface import LIFTED_SURFACE_RESOLUTION, LiftedSurface, lifted_surface
from genie_inr.lift.local_solve import DEFAULT_LOCAL_MARGIN, function_columns, local_functions


@dataclass(frozen=True)
class LiftedDragResult(LocalEditResult):
    """The update of one lifted drag and everything measured about it.

    ``delta`` is the head's dtheta (K (D + 1),) in ``bias=False`` order, zero on the held functions;
    ``diagnostics`` holds eta of the target in the span the solve used (a local solve: the free functions'),
    the relative residual over the drag's ball, gamma, the update's size (over the free columns) and the
    timings; ``locality`` is measured on the lifted base surface (first order); ``seconds_target`` covers y,
    the constraint rows and the free functions.
    """

    bounds: FunctionChangeBounds
    """Per function, |dw_k| and the bound |dw_k| max|[h; 1]| of what it can move."""
    functions: NDArray[np.int64]
    """(n,) the free functions (all K for the full solve)."""
    solve: str
    """``"local"`` or ``"full"``."""

    def warnings(self) -> list[str]:
        """Return the drag's warnings: a function's update larger than its weights, low eta, leakage."""
        return lifted_edit_warnings(self.diagnostics, self.bounds) + self.locality.warnings()

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict of every diagnostic."""
        extra = {"bounds": self.bounds.to_dict(), "free_functions": self.functions.tolist(), "solve": self.solve}
        return {**super().to_dict(), **extra}


class LiftedDragEditor(EditedHead[LiftedModel]):
    """Drags of one head of a lifted model, on a :class:`~genie_inr.lift.LiftedEditSession`.

    Parameters
    ----------
    session : the lifted features and Gram of the samples (normalized frame).
    head : the head to edit.
    surface_resolution : marching-cubes resolution of the base surface (volume, far-surface motion).
    condition_numbers : report cond(G' + gamma I) in each drag's diagnostics (a Lanczos run per new
        factorization); False: NaN.

    Examples
    --------
    >>> import genie_inr as gi
    >>> from genie_inr.checkpoint import bundled_bunny_checkpoint
    >>> from genie_inr.edit import Drag, project_drags
    >>> from genie_inr.lift import LiftedEditSession, lift
    >>> model = lift(gi.load_checkpoint(bundled_bunny_checkpoint()).model, cells=3)
    >>> X = np.random.default_rng(0).uniform(-1, 1, (3000, 3))
    >>> editor = LiftedDragEditor(LiftedEditSession(model, X), surface_resolution=24)
    >>> (drag,), _ = project_drags(model, [Drag((0.0, 0.0, 0.6), (0.0, 0.0, 0.62))])
    >>> result = editor.drag([drag], radius=0.3)
    >>> result.solve, bool(result.locality.handle_miss[0] < 1e-6)
    ('local', True)
    """

    def __init__(
        self,
        session: LiftedEditSession,
        head: int = 0,
        surface_resolution: int = LIFTED_SURFACE_RESOLUTION,
        condition_numbers: bool = False,
    ) -> None:
        super().__init__(session.model, session.X, head, LIFTED_EDIT_BIAS)
        self.session = session
        self.surface_resolution = surface_resolution
        self.condition_numbers = condition_numbers
        self._surface: LiftedSurface | None = None
        self._balls: dict[tuple[tuple[float, float, float], float], NDArray[np.int64]] = {}
        self._far: tuple[tuple[bytes, float], LiftedSurface, LiftedFeatures, NDArray[np.float64]] | None = None
        self._units: dict[tuple[object, ...], tuple[LiftedRidgeSolver, NDArray[np.float64]]] = {}
        self._near: tuple[tuple[bytes, tuple[int, ...], float], NDArray[np.int64]] | None = None
        self.feature_bound = session.features.largest_feature_norm()
        """A of the bounds: the samples' largest |[h; 1]|."""

    @property
    def function_dim(self) -> int:
        """D + 1."""
        return self.session.features.function_dim

    def forget_theta(self) -> None:
        """Drop what depends on theta (K (D + 1),): the gradients, the surface and what was measured on it."""
        super().forget_theta()
        self._surface = self._far = None
        self._units = {}

    @property
    def surface(self) -> LiftedSurface:
        """The head's lifted base surface, meshed on first use."""
        if self._surface is None:
            self._surface = lifted_surface(self.model, self.head, self.surface_resolution)
        return self._surface

    def ball(self, point: ArrayLike, radius: float) -> NDArray[np.int64]:
        """Return the samples (n,) within ``radius`` of ``point`` (3,), where a drag's target can be nonzero; cached."""
        p = np.asarray(point, dtype=np.float64).reshape(3)
        key = ((float(p[0]), float(p[1]), float(p[2])), float(radius))
        idx = self._balls.get(key)
        if idx is None:
            if len(self._balls) >= 8:
                self._balls.pop(next(iter(self._balls)))
            idx = np.flatnonzero(np.linalg.norm(self.session.X - p, axis=1) < radius)
            self._balls[key] = idx
        return idx

    def drag_target(self, drags: Sequence[Drag], radius: float = DEFAULT_DRAG_RADIUS) -> NDArray[np.float64]:
        """Return y (N,) = -grad f . sum_j u_j, u_j the drags' falloff fields: the plain drag's target."""
        if not drags:
            raise GenieInputError("no drag given")
        X, g = self.session.X, self.gradients
        y = np.zeros(self.session.num_points)
        for i, drag in enumerate(drags):
            idx = self.ball(drag.point, radius)
            if len(idx) == 0:
                raise GenieInputError(
                    f"the drag radius {radius:g} around handle {i} holds no sample point: give a larger radius"
                )
            y[idx] += displacement_target(g[idx], drag_displacement(X[idx], drag.point, drag.move, radius))
        return y

    def handle_constraints(self, targets: ArrayLike) -> LinearConstraints:
        """Return the constraints that the edited surface passes through each target (k, 3)."""
        return handle_constraints(self.session.model, targets, self.theta, LIFTED_EDIT_BIAS)

    def volume_constraint(self, change: float = 0.0) -> LinearConstraints:
        """Return the constraint that the first-order volume change is ``change``."""
        if not np.isfinite(change):
            raise GenieInputError(f"volume change must be a finite number, got {change}")
        return LinearConstraints(self.surface.volume_row[None, :], np.array([float(change)]), ("volume",))

    def drag(
        self,
        drags: Sequence[Drag],
        radius: float = DEFAULT_DRAG_RADIUS,
        keep_beyond: float | None = None,
        keep_weight: float | None = DEFAULT_KEEP_WEIGHT,
        keep_volume: bool = False,
        volume_change: float | None = None,
        fixed_points: ArrayLike | None = None,
        far_distance: float | None = None,
        solve: str = DEFAULT_DRAG_SOLVE,
        margin: float = DEFAULT_LOCAL_MARGIN,
    ) -> LiftedDragResult:
        """Return the edit that moves each drag's point p to its target q exactly, the rest by the falloff.

        Parameters
        ----------
        drags : the handles p_j (on the surface: :func:`~genie_inr.edit.project_drags`) and targets q_j.
        radius : the falloff radius of every drag.
        keep_beyond : samples farther than this from every handle weigh ``keep_weight`` (y = 0 there), and the
            far surface begins there (``far_distance`` overrides it; without either, three radii out).
        keep_weight : the keep region's weight; None: no weights, ``keep_beyond`` only marks the far surface.
        keep_volume, volume_change : the first-order volume change is 0, or ``volume_change``.
        fixed_points : (k, 3) points whose SDF must not change.
        solve : ``"local"`` or ``"full"`` (see the module).
        margin : a local solve frees the functions whose supports come within ``radius + margin`` of a handle.
        """
        t0 = time.perf_counter()
        if solve not in DRAG_SOLVES:
            raise GenieInputError(f"unknown lifted drag solve '{solve}': use one of {', '.join(DRAG_SOLVES)}")
        if not drags:
            raise GenieInputError("no drag given")
        session = self.session
        P = domain_points([d.point for d in drags], "handle")
        Q = domain_points([d.target for d in drags], "handle target")
        y = self.drag_target(drags, radius)
        handles = self.handle_constraints(Q)
        parts = [handles]
        if fixed_points is not None:
            parts.append(fixed_point_constraints(session.model, fixed_points, LIFTED_EDIT_BIAS))
        if keep_volume or volume_change is not None:
            parts.append(self.volume_constraint(0.0 if volume_change is None else volume_change))
        C = combined_constraints(parts)
        K, d = session.features.num_functions, self.function_dim
        if solve == "local":
            functions = local_functions(session.model.partition, P, radius, margin, points=Q)
        else:
            functions = np.arange(K, dtype=np.int64)
        cols = function_columns(functions, d)
        local = LinearConstraints(C.rows[:, cols], C.values, C.names) if solve == "local" else C
        check_constraints(local)
        near = None if keep_beyond is None or keep_weight is None else self.near_samples(P, keep_beyond)
        far = far_field_distance(radius, keep_beyond, far_distance)
        support = np.flatnonzero(y)
        seconds_target = time.perf_counter() - t0

        plain = session.local_solver(functions) if solve == "local" else session.solver
        keep = None
        if near is not None and keep_weight is not None:
            keep = session.keep_region_solver(functions if solve == "local" else None, near, keep_weight)
        solver = plain if keep is None else keep.solver
        t2 = time.perf_counter()  # factorizations made above are reported as such, not as the solve
        ball = session.features.rows(support)
        ys = y[support]
        b = ball.rmatvec(ys)[cols]
        weighted_b = b if keep is None else ball.rmatvec(keep.weights(support) * ys)[cols]
        if self._cached_units(drags, radius, functions, solver) is not None:  # a second drag from these handles
            solver.invert()
        solution = bordered_solve(
            solver, weighted_b, local, unconstrained=self._unit_solution(drags, radius, functions, solver, keep)
        )
        delta = np.zeros(K * d)
        delta[cols] = solution.delta
        t3 = time.perf_counter()

        yy = float(ys @ ys)
        fit_sq = constrained_fit_sq(solution, weighted_b, local.rows, solver.gamma)  # with the solve's Gram
        fit = ball.matvec(delta)
        misfit_sq = float((fit - ys) @ (fit - ys))
        if keep is None:
            x0, change_sq, keep_rms = solution.unconstrained, fit_sq, None
        else:
            # G' = (G'(w) + (kw - 1) G'_near) / kw; the near part from the near samples' features, no pass over G'.
            near_sq = float(np.sum(keep.near_features.matvec(delta) ** 2))
            change_sq = (fit_sq + (keep.keep_weight - 1.0) * near_sq) / keep.keep_weight
            kept = session.num_points - len(keep.near)
            keep_rms = float(np.sqrt(max(change_sq - near_sq, 0.0) / max(kept, 1)))
            x0 = self._unit_solution(drags, radius, functions, plain)
        # eta as in the paper: the share of y in the span, from the unweighted projection x0 (of the same span).
        span_sq = float(x0 @ b) - plain.gamma * float(x0 @ x0)
        largest = float(max(np.linalg.norm(dr.move) for dr in drags))
        locality = self._locality(C, delta, handles, P, far, largest, keep, keep_rms)
        bounds = function_change_bounds(delta, self.theta, d, self.feature_bound)
        # The one-off costs this drag rests on, made now or by an earlier drag (as the plain editor reports them).
        factorization = session.seconds_reference + plain.seconds
        if keep is not None:
            factorization += keep.seconds_gram + keep.seconds_factorization
        diagnostics = EditDiagnostics.of_update(
            solution.delta,
            self.theta[cols],
            solver,
            FitNorms(yy, span_sq, misfit_sq, change_sq),
            num_points=session.num_points,
            seconds=(
                session.seconds_features + self.seconds_gradients,
                session.seconds_gram,
                factorization,
                t3 - t2,
                time.perf_counter() - t3,
            ),
            condition_numbers=self.condition_numbers,
        )
        return LiftedDragResult(delta, diagnostics, locality, seconds_target, bounds, functions, solve)

    def _unit_solution(
        self,
        drags: Sequence[Drag],
        radius: float,
        functions: NDArray[np.int64],
        solver: LiftedRidgeSolver,
        keep: KeepRegionSolve | None = None,
    ) -> NDArray[np.float64]:
        """Return solver's (G'_FF + gamma I)^-1 H'_F^T W y of the drags' target (W: ``keep``'s weights, or 1).

        y is linear in the moves d_j for fixed handles, so the solutions of the 3 k unit moves, solved once per
        handle and solver (one multi-column solve), give every later drag's by a product: a drag to a new target
        then solves only for its constraint rows.
        """
        units = self._cached_units(drags, radius, functions, solver)
        if units is None:
            X, g = self.session.X, self.gradients
            cols = function_columns(functions, self.function_dim)
            columns = []
            for drag in drags:
                idx = self.ball(drag.point, radius)
                rows = self.session.features.rows(idx)
                weights = 1.0 if keep is None else keep.weights(idx)
                for axis in np.eye(3):
                    y = displacement_target(g[idx], drag_displacement(X[idx], drag.point, axis, radius))
                    columns.append(rows.rmatvec(weights * y)[cols])
            if len(self._units) >= 4:
                self._units.pop(next(iter(self._units)))
            units = solver.solve(np.stack(columns, axis=1))
            self._units[self._units_key(drags, radius, functions, solver)] = (solver, units)
        return units @ np.concatenate([d.move for d in drags])

    @staticmethod
    def _units_key(
        drags: Sequence[Drag], radius: float, functions: NDArray[np.int64], solver: LiftedRidgeSolver
    ) -> tuple[object, ...]:
        return (tuple(d.point for d in drags), float(radius), functions.tobytes(), id(solver))

    def _cached_units(
        self, drags: Sequence[Drag], radius: float, functions: NDArray[np.int64], solver: LiftedRidgeSolver
    ) -> NDArray[np.float64] | None:
        """Return the unit-move solutions of these handles with ``solver`` if an earlier drag made them, else None."""
        found = self._units.get(self._units_key(drags, radius, functions, solver))
        return found[1] if found is not None and found[0] is solver else None  # not a solver that reuses the id

    def near_samples(self, centers: ArrayLike, keep_beyond: float) -> NDArray[np.int64]:
        """Return the samples (n,) within ``keep_beyond`` of a centre (k, 3): those outside the keep region."""
        if not (np.isfinite(keep_beyond) and keep_beyond > 0.0):
            raise GenieInputError(f"keep-beyond distance must be a positive number, got {keep_beyond}")
        C = np.asarray(centers, dtype=np.float64)
        key = (C.tobytes(), C.shape, float(keep_beyond))
        if self._near is not None and self._near[0] == key:  # slider moves of one grab keep their handles
            return self._near[1]
        near = nearest_distance(self.session.X, C) <= keep_beyond
        if np.all(near):
            raise GenieInputError(f"no sample point lies farther than {keep_beyond:g} from the handles: no keep region")
        self._near = (key, np.flatnonzero(near))
        return self._near[1]

    def _locality(
        self,
        C: LinearConstraints,
        delta: NDArray[np.float64],
        handles: LinearConstraints,
        P: NDArray[np.float64],
        far_distance: float,
        largest_move: float,
        keep: KeepRegionSolve | None,
        keep_rms: float | None,
    ) -> LocalityDiagnostics:
        surface = self.surface
        features, norms = self._far_features(P, far_distance)
        motion = np.abs(features.matvec(delta)) / norms if len(norms) else np.zeros(0)
        return LocalityDiagnostics(
            handle_miss=np.abs(handles.rows @ (self.theta + delta)).tolist(),
            keep_samples=0 if keep is None else self.session.num_points - len(keep.near),
            keep_rms_change=keep_rms,
            far_distance=far_distance,
            far_surface_points=len(motion),
            far_max_normal_motion=float(motion.max()) if len(motion) else None,
            far_mean_normal_motion=float(motion.mean()) if len(motion) else None,
            volume_base=surface.volume,
            volume_change=float(surface.volume_row @ delta),
            constraint_names=list(C.names),
            constraint_residuals=C.residuals(delta).tolist(),
            largest_move=largest_move,
        )

    def _far_features(self, P: NDArray[np.float64], distance: float) -> tuple[LiftedFeatures, NDArray[np.float64]]:
        """Return the lifted features and |grad f| of the base-surface points farther than ``distance`` (cached)."""
        key = (P.tobytes(), float(distance))
        surface = self.surface
        if self._far is None or self._far[0] != key or self._far[1] is not surface:
            mask = surface.farther_than(P, distance)
            self._far = (key, surface, surface.features.rows(mask), surface.gradient_norms[mask])
        return self._far[2], self._far[3]
