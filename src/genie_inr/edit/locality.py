"""How local a last-layer edit is, known before meshing: the base surface as quadrature, and the numbers.

:class:`BaseSurface` is the edited head's own zero level set, meshed once (marching cubes), with
each vertex's area share, |grad f| and features there. A change dtheta moves the surface along its
outward normal by -dtheta^T h / |grad f| (first order), so

- the normal motion of base-surface points far from a handle is one mat-vec over those points;
- the first-order volume change is dV = -int_S dtheta^T h / |grad f| dA = ``volume_row @ dtheta``,
  the row of the volume constraint.

:class:`LocalityDiagnostics` gathers the handle miss, the leakage (rms SDF change over keep-region
samples, and the largest and mean normal motion of the base surface farther than a stated
distance from every handle), the volume change and the constraint residuals of one edit.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit.defaults import FAR_RADII
from genie_inr.edit.session import EditResult
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.mesh import enclosed_volume, extract_mesh, vertex_areas
from genie_inr.model import EditableModel, sdf_and_gradient

#: Marching-cubes resolution of the base surface by default: quadrature, not a deliverable mesh.
DEFAULT_SURFACE_RESOLUTION = 64
#: Warn when the far surface moves on average by more than this fraction of the largest handle move.
LEAKAGE_WARNING = 0.1


def far_field_distance(radius: float, keep_beyond: float | None = None, far_distance: float | None = None) -> float:
    """Return the distance from the handles beyond which the base surface counts as far (the leakage's region).

    ``far_distance`` when given, else the keep region's ``keep_beyond``, else :data:`FAR_RADII` times the
    drag's or brush's ``radius``: the far surface is where the edit was asked not to act.

    Examples
    --------
    >>> far_field_distance(0.25), far_field_distance(0.25, keep_beyond=0.6), far_field_distance(0.25, 0.6, 0.5)
    (0.75, 0.6, 0.5)
    """
    if far_distance is not None:
        return float(far_distance)
    if keep_beyond is not None:
        return float(keep_beyond)
    if not (np.isfinite(radius) and radius > 0.0):
        raise GenieInputError(f"the radius must be a positive number, got {radius}")
    return FAR_RADII * float(radius)


@dataclass(frozen=True)
class BaseSurface:
    """A head's zero level set as quadrature points: vertices, area shares, |grad f| and features."""

    points: NDArray[np.float64]
    """(M, 3) mesh vertices, normalized frame."""
    areas: NDArray[np.float64]
    """(M,) each vertex's share of the area."""
    gradient_norms: NDArray[np.float64]
    """(M,) |grad f| at the vertices."""
    features: NDArray[np.float64]
    """(M, D) h at the vertices (with the bias column when the session has it)."""
    volume_row: NDArray[np.float64]
    """(D,) c with c @ dtheta = the first-order volume change -int_S dtheta^T h / |grad f| dA."""
    volume: float
    """Volume enclosed by the mesh."""
    resolution: int
    """Marching-cubes resolution it was meshed at."""
    seconds: float
    """Time to mesh it and evaluate gradients and features."""

    def normal_motion(self, delta: ArrayLike) -> NDArray[np.float64]:
        """Return the first-order outward normal motion (M,) of the surface points under dtheta."""
        return -(self.features @ np.asarray(delta, dtype=np.float64)) / self.gradient_norms

    def farther_than(self, centers: ArrayLike, distance: float) -> NDArray[np.bool_]:
        """Return the mask (M,) of points farther than ``distance`` from every centre (k, 3)."""
        return np.asarray(nearest_distance(self.points, centers) > distance)


def nearest_distance(X: ArrayLike, centers: ArrayLike) -> NDArray[np.float64]:
    """Return the distance (N,) from each point of X (N, 3) to the nearest of the centres (k, 3)."""
    P = np.asarray(X, dtype=np.float64)
    C = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    out = np.full(len(P), np.inf)
    for c in C:
        out = np.minimum(out, np.linalg.norm(P - c, axis=1))
    return out


def base_surface_mesh(
    model: EditableModel, head: int = 0, resolution: int = DEFAULT_SURFACE_RESOLUTION
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """Return head ``head``'s zero level set meshed at ``resolution``: V (M, 3), F (T, 3) and |grad f| (M,) at V.

    The mesh and the gradient norms that :func:`base_surface` and the lifted
    :func:`~genie_inr.lift.lifted_surface` build their quadrature on; a vanishing gradient on the surface
    (no normal, so no normal motion) is refused.

    Examples
    --------
    >>> import genie_inr as gi
    >>> from genie_inr.checkpoint import bundled_bunny_checkpoint
    >>> V, F, norms = base_surface_mesh(gi.load_checkpoint(bundled_bunny_checkpoint()).model, resolution=16)
    >>> V.shape[1], F.shape[1], norms.shape == (len(V),), bool(np.all(norms > 0.0))
    (3, 3, True, True)
    """
    V, F = extract_mesh(model, resolution, head)
    _, g = sdf_and_gradient(model, V, head)
    norms = np.linalg.norm(g, axis=1)
    if np.any(norms == 0.0):
        raise GenieInputError("the SDF gradient vanishes on the zero level set: the surface has no normal there")
    return V, F, norms


def base_surface(
    model: EditableModel, head: int = 0, bias: bool = True, resolution: int = DEFAULT_SURFACE_RESOLUTION
) -> BaseSurface:
    """Mesh head ``head``'s zero level set at ``resolution`` and return it as a :class:`BaseSurface`."""
    t0 = time.perf_counter()
    V, F, norms = base_surface_mesh(model, head, resolution)
    H = feature_matrix(model, V, bias)
    areas = vertex_areas(V, F)
    row = -(H.T @ (areas / norms))
    return BaseSurface(V, areas, norms, H, row, enclosed_volume(V, F), resolution, time.perf_counter() - t0)


@dataclass(frozen=True)
class LocalityDiagnostics:
    """How local one constrained edit is; every length in the model's normalized frame."""

    handle_miss: list[float]
    """|f'(q)| at each handle target q, f' the edited head (float64 parameters)."""
    keep_samples: int
    """Samples in the keep region (weight != 1)."""
    keep_rms_change: float | None
    """rms SDF change over the keep-region samples; None without a keep region."""
    far_distance: float | None
    """Base-surface points farther than this from every handle count as far; None: not measured."""
    far_surface_points: int
    """How many base-surface points are far."""
    far_max_normal_motion: float | None
    """Largest |normal motion| of a far base-surface point (first order)."""
    far_mean_normal_motion: float | None
    """Mean |normal motion| of the far base-surface points (first order)."""
    volume_base: float | None
    """Volume enclosed by the base surface's mesh; None when the base surface was not needed."""
    volume_change: float | None
    """First-order volume change of this edit, integrated on the base surface."""
    constraint_names: list[str]
    """Each exact constraint, in order."""
    constraint_residuals: list[float]
    """C dtheta - d of each constraint."""
    largest_move: float
    """The largest handle move (or brush displacement) asked for, the scale the leakage is compared with."""

    def warnings(self) -> list[str]:
        """Return one-line warnings when the span could not keep the far surface still."""
        if self.far_mean_normal_motion is None or self.largest_move <= 0.0:
            return []
        share = self.far_mean_normal_motion / self.largest_move
        if share <= LEAKAGE_WARNING:
            return []
        return [
            f"the edit leaks: the base surface farther than {self.far_distance:g} from the handles moves by "
            f"{self.far_mean_normal_motion:.3g} on average ({share:.0%} of the largest move, max "
            f"{self.far_max_normal_motion:.3g}); this head's span cannot make the edit more local (a keep region, "
            "or a span-enriched model, can)"
        ]

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict."""
        return asdict(self)


@dataclass(frozen=True)
class LocalEditResult(EditResult):
    """An update and its diagnostics, with how local the edit stayed and the time its target took.

    The common part of :class:`~genie_inr.edit.ConstrainedEditResult` and
    :class:`~genie_inr.lift.LiftedDragResult`, which add what their edits measure besides.
    """

    locality: LocalityDiagnostics
    """Handle miss, far-surface motion, volume change and the constraints' residuals."""
    seconds_target: float
    """Time to build this edit's target, weights and constraints."""

    def warnings(self) -> list[str]:
        """Return the edit's warnings (large update, low eta) and the locality's (leakage)."""
        return self.diagnostics.warnings() + self.locality.warnings()

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict of every diagnostic."""
        return {
            "diagnostics": self.diagnostics.to_dict(),
            "locality": self.locality.to_dict(),
            "seconds_target": self.seconds_target,
            "warnings": self.warnings(),
        }
