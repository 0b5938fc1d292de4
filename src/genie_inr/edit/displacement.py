"""Displacement fields u at the sample points: drags and :mod:`genie_inr.deform` brushes.

:func:`genie_inr.edit.targets.displacement_target` turns one into an edit target. The drag is
u(x) = d phi(|x - p| / r) with the Wendland falloff phi(s) = (1 - s)^4 (4 s + 1): 1 at the handle p
with zero slope, and exactly 0 (with two continuous derivatives) from s = 1 on.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import Deformation
from genie_inr.errors import GenieInputError


def drag_falloff(s: ArrayLike) -> NDArray[np.float64]:
    """Return the Wendland C2 falloff (1 - s)^4 (4 s + 1) for s in [0, 1], and 0 beyond (s >= 0)."""
    t = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    return (1.0 - t) ** 4 * (4.0 * t + 1.0)


def check_drag(point: ArrayLike, move: ArrayLike, radius: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the handle p (3,) and the move d (3,) as float64, or raise on NaN or a radius that is not > 0."""
    p = np.asarray(point, dtype=np.float64)
    d = np.asarray(move, dtype=np.float64)
    if p.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(d))):
        raise GenieInputError(
            f"a drag needs a point and a move of 3 finite numbers each, got {p.tolist()}, {d.tolist()}"
        )
    if not (np.isfinite(radius) and radius > 0.0):
        raise GenieInputError(f"drag radius must be a positive number, got {radius}")
    return p, d


def drag_displacement(X: ArrayLike, point: ArrayLike, move: ArrayLike, radius: float) -> NDArray[np.float64]:
    """Return u (N, 3) = move * phi(|x - point| / radius) at X (N, 3): the drag's displacement field.

    Examples
    --------
    >>> drag_displacement([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [2.0, 0.0, 0.0]], [0, 0, 0], [0, 0, 1], 1.0)[:, 2]
    array([1.    , 0.1875, 0.    ])
    """
    p, d = check_drag(point, move, radius)
    P = np.asarray(X, dtype=np.float64)
    phi = drag_falloff(np.linalg.norm(P - p, axis=1) / radius)
    return phi[:, None] * d


def brush_displacement(deformation: Deformation, X: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """Return u (N, 3) = the brush's full stroke (t = 1) at X minus X, for any :class:`Deformation`.

    ``weights`` (N,) restricts the stroke to a region as in :meth:`Deformation.deformed_vertices`
    (a selection's falloff evaluated at X); None uses the brush's own region.
    """
    P = np.asarray(X, dtype=np.float64)
    return deformation.deformed_vertices(P, 1.0, weights) - P
