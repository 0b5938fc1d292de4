"""Which surface point a click in the browser means: the first hit of the click's ray on the shown mesh."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.mesh.ray_triangle import ray_triangle_hits


def first_ray_hit(
    origin: ArrayLike, direction: ArrayLike, V: NDArray[np.float64], F: NDArray[np.int64]
) -> NDArray[np.float64] | None:
    """Return the nearest point (3,) where the ray origin + s direction (s > 0) meets the mesh, or None.

    :func:`~genie_inr.mesh.ray_triangle.ray_triangle_hits` over every face at once; edges and corners count.

    Parameters
    ----------
    origin, direction : (3,) the ray; ``direction`` need not be unit length.
    V : (n, 3) vertices; F : (m, 3) faces.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]); F = np.array([[0, 1, 2]])
    >>> first_ray_hit([0.2, 0.2, 1.0], [0, 0, -1], V, F).tolist()
    [0.2, 0.2, 0.0]
    >>> first_ray_hit([2.0, 2.0, 1.0], [0, 0, -1], V, F) is None
    True
    """
    o = np.asarray(origin, dtype=np.float64).reshape(-1)
    d = np.asarray(direction, dtype=np.float64).reshape(-1)
    if o.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))):
        raise GenieInputError(f"a ray needs a finite 3D origin and direction, got {o.tolist()} and {d.tolist()}")
    if not np.any(d):
        raise GenieInputError("the ray's direction is zero")
    if len(F) == 0:
        return None
    hits = ray_triangle_hits(o, d, V[F[:, 0]], V[F[:, 1]], V[F[:, 2]])
    hit = hits.inside() & (hits.t > 0.0)
    if not np.any(hit):
        return None
    s_first = float(hits.t[hit].min())
    return np.asarray(o + s_first * d, dtype=np.float64)
