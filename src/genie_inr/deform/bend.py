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


def bend_displacement_envelope(
    distances: ArrayLike, center: ArrayLike, reach: float, hinge: ArrayLike, angle: float
) -> NDArray[np.float64]:
    """Return a bound (n,) on |u| of a bend over the points at each distance rho (n,) from its region's centre.

    A point turned by ``weights * angle`` (weights in [0, 1]) about the hinge line moves by
    2 |sin(weights angle / 2)| times its distance to the line, at most 2 sin(min(|angle|, pi) / 2) (rho + |center -
    hinge|); outside the region's support, ``reach`` = radius + falloff of its ball weights, it does not move.

    Examples
    --------
    >>> bend_displacement_envelope([0.0, 1.0, 2.0], [0, 0, 0], 1.5, [0, 0, 0], np.pi).tolist()  # a half turn
    [0.0, 2.0, 0.0]
    """
    rho = np.asarray(distances, dtype=np.float64)
    offset = float(np.linalg.norm(np.asarray(center, dtype=np.float64) - np.asarray(hinge, dtype=np.float64)))
    chord = 2.0 * np.sin(min(abs(angle), np.pi) / 2.0)
    return np.where(rho < reach, chord * (rho + offset), 0.0)
