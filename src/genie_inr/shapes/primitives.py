"""Analytic primitives with exact signed distance functions (negative inside).

All are centred at the origin, with the z axis as their axis of symmetry, and sized so that
they already sit in the normalized frame (longest side 1.8).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _points(X: ArrayLike) -> NDArray[np.float64]:
    P = np.asarray(X, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"query points must have shape (n, 3), got {P.shape}")
    return P


def sphere_sdf(X: ArrayLike, radius: float = 0.9) -> NDArray[np.float64]:
    """Exact SDF (n,) of a sphere of ``radius`` at the origin, at points X (n, 3)."""
    P = _points(X)
    return np.linalg.norm(P, axis=1) - radius


def torus_sdf(X: ArrayLike, major_radius: float = 0.6, minor_radius: float = 0.3) -> NDArray[np.float64]:
    """Exact SDF (n,) of a torus around the z axis: tube of ``minor_radius`` on a ring of ``major_radius``."""
    P = _points(X)
    ring = np.hypot(P[:, 0], P[:, 1]) - major_radius
    return np.hypot(ring, P[:, 2]) - minor_radius


def capped_cylinder_sdf(X: ArrayLike, radius: float = 0.5, half_height: float = 0.9) -> NDArray[np.float64]:
    """Exact SDF (n,) of a solid cylinder around the z axis with flat caps at z = +-half_height."""
    P = _points(X)
    dr = np.hypot(P[:, 0], P[:, 1]) - radius
    dz = np.abs(P[:, 2]) - half_height
    outside = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
    inside = np.minimum(np.maximum(dr, dz), 0.0)
    return outside + inside


def box_sdf(X: ArrayLike, half_extents: ArrayLike = (0.9, 0.9, 0.1)) -> NDArray[np.float64]:
    """Exact SDF (n,) of an axis-aligned box with the given half extents (3,)."""
    P = _points(X)
    q = np.abs(P) - np.asarray(half_extents, dtype=np.float64)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    return outside + inside
