"""Rotations of points about an axis through a point, one angle per point (Rodrigues' formula)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError


def unit_axis(axis: ArrayLike) -> NDArray[np.float64]:
    """Return ``axis`` (3,) scaled to unit length, or raise if it is zero or not finite."""
    a = np.asarray(axis, dtype=np.float64)
    norm = float(np.linalg.norm(a)) if a.shape == (3,) else 0.0
    if a.shape != (3,) or not np.isfinite(norm) or norm == 0.0:
        raise GenieInputError(f"axis must be 3 finite numbers, not all zero, got {a.tolist()}")
    return a / norm


def rotated_points(X: ArrayLike, pivot: ArrayLike, axis: ArrayLike, angles: ArrayLike) -> NDArray[np.float64]:
    """Return X (n, 3) rotated about the line through ``pivot`` (3,) along ``axis`` (3,).

    ``angles`` (n,) or a scalar, in radians, right-handed about ``axis``.

    Examples
    --------
    >>> rotated_points([[1.0, 0.0, 0.0]], [0, 0, 0], [0, 0, 1], np.pi / 2).round(12).tolist()
    [[0.0, 1.0, 0.0]]
    """
    P = np.asarray(X, dtype=np.float64)
    k = unit_axis(axis)
    r = P - np.asarray(pivot, dtype=np.float64)
    theta = np.broadcast_to(np.asarray(angles, dtype=np.float64), (len(P),))[:, None]
    cos, sin = np.cos(theta), np.sin(theta)
    # k x r by components, the products and differences np.cross forms, without its per-call axis handling
    across = np.stack(
        [k[1] * r[:, 2] - k[2] * r[:, 1], k[2] * r[:, 0] - k[0] * r[:, 2], k[0] * r[:, 1] - k[1] * r[:, 0]], 1
    )
    # P + (R - I) r rather than pivot + R r, so an angle of 0 returns P bit for bit.
    return P + r * (cos - 1.0) + across * sin + k * (r @ k)[:, None] * (1.0 - cos)
