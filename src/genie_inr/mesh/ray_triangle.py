"""Where a ray meets a triangle (Moller-Trumbore), for many triangles at once: picking and self-intersection tests.

The ray is o + t d; the triangle abc holds the points a + u (b - a) + v (c - a) with u, v >= 0 and
u + v <= 1. Moller-Trumbore solves o + t d = a + u e1 + v e2 (e1 = b - a, e2 = c - a) by Cramer's rule
with det = e1 . (d x e2). A ray counts as parallel to the triangle's plane when
|det| <= :data:`PARALLEL_TOLERANCE` |d| |e1| |e2|: det over that product is the cosine between d and
the plane's normal times the sine of the triangle's angle at a, so the test does not depend on the
mesh's scale or the ray's length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Relative |det| at or below which a ray is taken as parallel to a triangle's plane (see the module docstring).
PARALLEL_TOLERANCE = 1e-12


@dataclass(frozen=True)
class RayTriangleHits:
    """Where each ray meets each triangle's plane, in the ray's and the triangle's own coordinates."""

    t: NDArray[np.float64]
    """(n,) the ray parameter of the crossing, o + t d (0 where the ray is parallel)."""
    u: NDArray[np.float64]
    """(n,) the crossing's barycentric coordinate along b - a (0 where parallel)."""
    v: NDArray[np.float64]
    """(n,) the crossing's barycentric coordinate along c - a (0 where parallel)."""
    crosses_plane: NDArray[np.bool_]
    """(n,) False where the ray is parallel to the triangle's plane."""

    def inside(self, margin: float = 0.0) -> NDArray[np.bool_]:
        """Return (n,) whether the crossing lies in the triangle, at least ``margin`` (barycentric) from its edges.

        ``margin = 0`` counts the edges and corners as inside; a positive margin keeps faces that only
        touch from counting as crossing.
        """
        m = float(margin)
        return self.crosses_plane & (self.u >= m) & (self.v >= m) & (self.u + self.v <= 1.0 - m)


def _dot(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.einsum("...j,...j->...", x, y)


def ray_triangle_hits(
    origin: ArrayLike, direction: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike
) -> RayTriangleHits:
    """Return where the rays origin + t direction meet the planes of the triangles abc (Moller-Trumbore).

    Parameters
    ----------
    origin, direction : (3,) one ray for every triangle, or (n, 3) one per triangle; ``direction``
        need not be unit length (t is in its units).
    a, b, c : (n, 3) the triangles' corners.

    Examples
    --------
    >>> hits = ray_triangle_hits([0.2, 0.3, 1.0], [0.0, 0.0, -2.0], [[0, 0, 0]], [[1, 0, 0]], [[0, 1, 0]])
    >>> hits.t.tolist(), hits.u.round(12).tolist(), hits.v.round(12).tolist(), hits.inside().tolist()
    ([0.5], [0.2], [0.3], [True])
    """
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    A = np.asarray(a, dtype=np.float64)
    e1 = np.asarray(b, dtype=np.float64) - A
    e2 = np.asarray(c, dtype=np.float64) - A
    p = np.cross(d, e2)
    det = _dot(e1, p)
    scale = np.sqrt(_dot(d, d) * _dot(e1, e1) * _dot(e2, e2))
    ok = np.abs(det) > PARALLEL_TOLERANCE * scale
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - A
    u = _dot(s, p) * inv
    q = np.cross(s, e1)
    v = _dot(d, q) * inv
    t = _dot(e2, q) * inv
    return RayTriangleHits(t=t, u=u, v=v, crosses_plane=ok)
