"""Bend: rotate a region about a hinge axis, with a smooth falloff, to lift or lower a part (an ear)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform.rotation import rotated_points


def bent_points(
    X: ArrayLike, hinge: ArrayLike, axis: ArrayLike, angle: float, weights: ArrayLike
) -> NDArray[np.float64]:
    """Return X (n, 3) with each point rotated about the hinge line by ``weights * angle``.

    Parameters
    ----------
    X : (n, 3) points.
    hinge : (3,) a point of the hinge line.
    axis : (3,) its direction; the rotation is right-handed about it.
    angle : radians.
    weights : (n,) in [0, 1]: 1 turns rigidly with the region, 0 stays, values between blend
        the angle, so the surface bends smoothly across the falloff.

    Examples
    --------
    >>> bent_points([[1.0, 0.0, 0.0]], [0, 0, 0], [0, 0, 1], 0.0, [1.0]).tolist()
    [[1.0, 0.0, 0.0]]
    """
    return rotated_points(X, hinge, axis, angle * np.asarray(weights, dtype=np.float64))
