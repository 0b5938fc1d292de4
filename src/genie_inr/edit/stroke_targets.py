"""The targets of direct manipulation on one session: drags, brushes, keep regions and exact constraints.

:class:`StrokeTargets` sits on an :class:`~genie_inr.edit.EditSession` (features H, Gram G at N samples)
and builds what a drag or a brush asks for, each part computed once and reused by every edit after it:

- the SDF gradients at the samples (autograd), for displacement-field targets y = -grad f . u
  (the pullback target f(phi^-1(x)) - f(x) needs none: one forward pass per edit instead);
- for the stroked-distance target, each sample's distance to the base surface's points
  (:class:`~genie_inr.edit.SurfacePointDistances`);
- the keep region's weights and their factorization (:class:`~genie_inr.edit.WeightedRidgeCache`), so
  dragging with a fixed keep region costs no new Gram;
- the base surface (:class:`~genie_inr.edit.BaseSurface`), meshed only when the volume or the
  far-surface motion is asked for;
- the handle, fixed-point and volume constraints.

:class:`~genie_inr.edit.ConstrainedEditor` adds the solve and its locality numbers. A drag's handle is
a point on the surface: :func:`project_drags` moves each handle onto it first.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import Deformation
from genie_inr.edit.constraints import (
    LinearConstraints,
    combined_constraints,
    fixed_point_constraints,
    handle_constraints,
    no_constraints,
)
from genie_inr.edit.defaults import DEFAULT_KEEP_WEIGHT, TARGET_ORDERS
from genie_inr.edit.displacement import (
    InversePoints,
    brush_displacement,
    check_drag,
    drag_falloff,
    stroke_move_bound,
)
from genie_inr.edit.edited_head import EditedHead
from genie_inr.edit.locality import DEFAULT_SURFACE_RESOLUTION, BaseSurface, base_surface, nearest_distance
from genie_inr.edit.session import EditSession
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
    displacement_target,
    pullback_skip_move,
    pullback_target,
    transported_target,
)
from genie_inr.edit.weighted import DEFAULT_CACHE_SIZE, WeightedRidge, WeightedRidgeCache
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import EditableModel, newton_projection

#: The targets that evaluate the stroke away from the samples (at the pulled-back points).
PULLED_BACK_ORDERS = ("pullback", "distance")

RegionWeights = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""A brush's region as a function: points (n, 3) -> weights (n,) (a selection's falloff)."""

#: A handle projected onto the surface counts as on it below this |f| (:func:`project_drags`).
PROJECTION_TOLERANCE = 1e-4


@dataclass(frozen=True)
class Drag:
    """Move the surface point ``point`` (p) to ``target`` (q), in the model's normalized frame."""

    point: tuple[float, float, float]
    target: tuple[float, float, float]

    @classmethod
    def between(cls, point: ArrayLike, target: ArrayLike) -> Drag:
        """Return the drag from ``point`` (3,) to ``target`` (3,), any array-likes of three numbers."""
        p, q = (np.asarray(v, dtype=np.float64).reshape(-1) for v in (point, target))
        if p.shape != (3,) or q.shape != (3,):
            raise GenieInputError(f"a drag needs two 3D points, got shapes {p.shape} and {q.shape}")
        return cls((float(p[0]), float(p[1]), float(p[2])), (float(q[0]), float(q[1]), float(q[2])))

    @property
    def move(self) -> NDArray[np.float64]:
        """d = q - p (3,)."""
        return np.asarray(self.target, dtype=np.float64) - np.asarray(self.point, dtype=np.float64)


def project_drags(
    model: EditableModel, drags: Sequence[Drag], head: int = 0, tolerance: float = PROJECTION_TOLERANCE
) -> tuple[list[Drag], NDArray[np.float64]]:
    """Return the drags with each point p moved onto head ``head``'s zero level set, and how far each moved.

    Each point takes Newton steps along the SDF's gradient (:func:`~genie_inr.model.newton_projection`)
    and keeps its move q - p, so the drag is the same stroke started on the surface. The distances (k,)
    are |p' - p| in the model's normalized frame.

    Raises
    ------
    GenieInputError
        If a point does not reach |f| < ``tolerance`` or leaves the domain [-1, 1]^3 on the way.
    """
    if not drags:
        raise GenieInputError("no drag given")
    P = np.array([d.point for d in drags], dtype=np.float64)
    projected, f, _ = newton_projection(model, P, head)
    bad = np.flatnonzero(~(np.abs(f) < tolerance) | np.any(np.abs(projected) > 1.0, axis=1))
    if len(bad):
        i = int(bad[0])
        raise GenieInputError(
            f"handle {i} did not project onto the surface (|f| = {abs(f[i]):.3g} after Newton steps): "
            "give a point closer to the surface"
        )
    moved = [Drag.between(p, p + d.move) for p, d in zip(projected, drags, strict=True)]
    return moved, np.linalg.norm(projected - P, axis=1)


class StrokeTargets(EditedHead[EditableModel]):
    """The targets, weights and constraints of drags and brushes on one head, on an :class:`EditSession`.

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
        super().__init__(session.model, session.X, head, session.bias)
        self.session = session
        self.surface_resolution = surface_resolution
        self.cache = WeightedRidgeCache(session, cache_size)
        self._surface: BaseSurface | None = None
        self._drag_geometry: _DragGeometry | None = None
        self._values: NDArray[np.float64] | None = None
        self._surface_distances: SurfacePointDistances | None = None

    def forget_theta(self) -> None:
        """Drop what depends on theta: the gradients, the base surface, the head's values.

        What depends only on the samples stays: the weighted factorizations, the drag balls.
        """
        super().forget_theta()
        self._surface = self._values = self._surface_distances = None

    @property
    def surface(self) -> BaseSurface:
        """The head's base surface, meshed on first use."""
        if self._surface is None:
            self._surface = base_surface(self.model, self.head, self.session.bias, self.surface_resolution)
        return self._surface

    @property
    def surface_distances(self) -> SurfacePointDistances:
        """Each sample's distance to the base surface's points (the stroked-distance target), on first use."""
        if self._surface_distances is None:
            self._surface_distances = surface_point_distances(self.surface.points, self.session.X)
        return self._surface_distances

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


@dataclass(frozen=True)
class _DragGeometry:
    """What a drag's cost depends on besides the targets: the samples in each ball, the falloff there, the weights."""

    key: tuple[object, ...]
    inside: list[NDArray[np.int64]]
    phi: list[NDArray[np.float64]]
    ridge: WeightedRidge | None
