"""Measures of a closed triangle mesh: its enclosed volume and the area that each vertex stands for."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def enclosed_volume(V: ArrayLike, F: ArrayLike) -> float:
    """Return the signed volume enclosed by the triangle mesh (V (n, 3), F (m, 3)), by the divergence theorem.

    Positive for a closed mesh whose faces are wound with outward normals (as
    :func:`genie_inr.mesh.marching_cubes_mesh` winds them); for an open mesh the number depends
    on the origin.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> round(enclosed_volume(V, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]), 12)
    0.166666666667
    """
    P = np.asarray(V, dtype=np.float64)
    T = np.asarray(F, dtype=np.int64)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return float(np.sum(a * np.cross(b, c)) / 6.0)


def vertex_areas(V: ArrayLike, F: ArrayLike) -> NDArray[np.float64]:
    """Return each vertex's share (n,) of the surface area: a third of every incident triangle's area.

    The shares sum to the mesh's area, so ``sum(vertex_areas(V, F) * g(V))`` integrates a smooth g
    over the surface (the barycentric lumped quadrature).
    """
    P = np.asarray(V, dtype=np.float64)
    T = np.asarray(F, dtype=np.int64)
    area = 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1)
    out = np.zeros(len(P))
    for k in range(3):
        np.add.at(out, T[:, k], area / 3.0)
    return out
