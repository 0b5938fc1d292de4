"""Ground-truth signed distance to a triangle mesh, with libigl.

The distance is the exact unsigned distance to the triangles
(``igl.point_mesh_squared_distance``); the sign comes from the generalized winding number
(``igl.fast_winding_number`` > 0.5 means inside), which stays right on open scans such as the
Stanford bunny, where ray parity fails. libigl's own fast-winding signed-distance mode is not
used: it scales distance values by the approximate winding number, so they are off away from
the surface. Negative inside.
"""

from __future__ import annotations

import igl
import numpy as np
from numpy.typing import ArrayLike, NDArray


def mesh_unsigned_distance(V: ArrayLike, F: ArrayLike, Q: ArrayLike) -> NDArray[np.float64]:
    """Return the exact distance (n,) from each query point in Q (n, 3) to the mesh (V, F)."""
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    sq, _, _ = igl.point_mesh_squared_distance(Q, V, F)
    return np.sqrt(np.maximum(np.asarray(sq, dtype=np.float64), 0.0))


def mesh_winding_number(V: ArrayLike, F: ArrayLike, Q: ArrayLike) -> NDArray[np.float64]:
    """Return the generalized winding number (n,) of the mesh at each query point."""
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    return np.asarray(igl.fast_winding_number(V, F, Q), dtype=np.float64)


def mesh_signed_distance(V: ArrayLike, F: ArrayLike, Q: ArrayLike) -> NDArray[np.float64]:
    """Return the signed distance (n,) from Q (n, 3) to the mesh: negative inside.

    Examples
    --------
    >>> import trimesh
    >>> s = trimesh.creation.icosphere(subdivisions=4)
    >>> d = mesh_signed_distance(s.vertices, s.faces, [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    >>> bool(d[0] < -0.99 and abs(d[1] - 1.0) < 1e-12)
    True
    """
    d = mesh_unsigned_distance(V, F, Q)
    inside = mesh_winding_number(V, F, Q) > 0.5
    return np.where(inside, -d, d)
