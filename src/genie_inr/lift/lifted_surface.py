"""A lifted head's zero level set as quadrature, with the lifted features held factored.

The lifted counterpart of :class:`~genie_inr.edit.BaseSurface`, built the same way (marching cubes of
the head, |grad f| and each vertex's area share), except that the features at the M vertices are a
:class:`~genie_inr.lift.LiftedFeatures`: the dense M x K (D + 1) matrix of the plain base surface would
hold K times the base features. So, to first order under a lifted update dtheta,

- the outward normal motion of the vertices is -(H' dtheta) / |grad f| (:meth:`LiftedSurface.normal_motion`);
- the volume change is ``volume_row @ dtheta`` with volume_row = -H'^T (area / |grad f|), the row of the
  volume constraint, as in :mod:`genie_inr.edit.locality`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit import base_surface_mesh, nearest_distance
from genie_inr.lift.lifted_features import LiftedFeatures, lifted_features
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.mesh import enclosed_volume, vertex_areas

LIFTED_SURFACE_RESOLUTION = 64
"""Marching-cubes resolution of a lifted base surface by default (the plain editor's): quadrature, not a mesh."""


@dataclass(frozen=True)
class LiftedSurface:
    """A lifted head's zero level set as quadrature points: vertices, area shares, |grad f| and lifted features."""

    points: NDArray[np.float64]
    """(M, 3) mesh vertices, normalized frame."""
    areas: NDArray[np.float64]
    """(M,) each vertex's share of the area."""
    gradient_norms: NDArray[np.float64]
    """(M,) |grad f| at the vertices."""
    features: LiftedFeatures
    """The lifted features at the vertices, factored."""
    volume_row: NDArray[np.float64]
    """(K (D + 1),) c with c @ dtheta = the first-order volume change -int_S dtheta^T h' / |grad f| dA."""
    volume: float
    """Volume enclosed by the mesh."""
    resolution: int
    """Marching-cubes resolution it was meshed at."""
    seconds: float
    """Time to mesh it and evaluate gradients and features."""

    def normal_motion(self, delta: ArrayLike) -> NDArray[np.float64]:
        """Return the first-order outward normal motion (M,) of the surface points under the lifted update dtheta."""
        return -self.features.matvec(np.asarray(delta, dtype=np.float64)) / self.gradient_norms

    def farther_than(self, centers: ArrayLike, distance: float) -> NDArray[np.bool_]:
        """Return the mask (M,) of points farther than ``distance`` from every centre (k, 3)."""
        return np.asarray(nearest_distance(self.points, centers) > distance)


def lifted_surface(model: LiftedModel, head: int = 0, resolution: int = LIFTED_SURFACE_RESOLUTION) -> LiftedSurface:
    """Mesh head ``head`` of a lifted model at ``resolution`` and return it as a :class:`LiftedSurface`.

    Examples
    --------
    >>> import genie_inr as gi
    >>> from genie_inr.checkpoint import bundled_bunny_checkpoint
    >>> from genie_inr.lift import lift
    >>> model = lift(gi.load_checkpoint(bundled_bunny_checkpoint()).model, cells=3)
    >>> surface = lifted_surface(model, resolution=24)
    >>> still = surface.normal_motion(np.zeros_like(surface.volume_row))
    >>> surface.volume_row.shape, bool(surface.volume > 0.0), bool(np.all(still == 0.0))
    ((3483,), True, True)
    """
    t0 = time.perf_counter()
    V, F, norms = base_surface_mesh(model, head, resolution)
    features = lifted_features(model, V)
    areas = vertex_areas(V, F)
    row = -features.rmatvec(areas / norms)
    return LiftedSurface(V, areas, norms, features, row, enclosed_volume(V, F), resolution, time.perf_counter() - t0)
