"""The normalization into [-1, 1]^3 that every fit, mesh and metric uses.

Convention (written once, tested in ``tests/shapes/test_normalization.py``):

    x_normalized = (x_original - center) * scale

where ``center`` is the centre of the axis-aligned bounding box and ``scale`` maps the
longest bounding-box side to 1.8, so the shape sits in [-0.9, 0.9] along its longest axis
and inside [-1, 1]^3 with a 0.1 margin. There is no rotation. Signed distances scale by
the same factor: ``sdf_normalized = sdf_original * scale``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError

#: Length of the longest bounding-box side after normalization.
NORMALIZED_EXTENT = 1.8


@dataclass(frozen=True)
class Normalization:
    """A uniform scale and translation from a shape's original frame to [-1, 1]^3.

    Attributes
    ----------
    center : tuple of 3 floats
        Bounding-box centre in the original frame.
    scale : float
        Factor applied after centring, ``1.8 / longest side``.
    """

    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: float = 1.0

    def __post_init__(self) -> None:
        if len(self.center) != 3 or not all(np.isfinite(self.center)):
            raise GenieInputError(f"normalization centre must be 3 finite numbers, got {str(self.center)[:80]}")
        if not (np.isfinite(self.scale) and self.scale > 0.0):
            raise GenieInputError(f"normalization scale must be a positive finite number, got {self.scale}")

    @staticmethod
    def identity() -> Normalization:
        """Return the transform that leaves points unchanged."""
        return Normalization()

    @staticmethod
    def from_vertices(V: ArrayLike) -> Normalization:
        """Return the normalization of the bounding box of ``V`` (n, 3)."""
        V = np.asarray(V, dtype=np.float64)
        lo, hi = V.min(axis=0), V.max(axis=0)
        longest = float(np.max(hi - lo))
        if not np.isfinite(longest) or longest <= 0.0:
            raise GenieInputError("mesh has a degenerate bounding box (all vertices coincide)")
        if not np.isfinite(NORMALIZED_EXTENT / longest):
            raise GenieInputError(f"mesh is too small to normalize (longest side {longest:.3g})")
        c = (lo + hi) / 2.0
        return Normalization(center=(float(c[0]), float(c[1]), float(c[2])), scale=NORMALIZED_EXTENT / longest)

    def to_normalized(self, X: ArrayLike) -> NDArray[np.float64]:
        """Map points (n, 3) from the original frame into the normalized frame."""
        return (np.asarray(X, dtype=np.float64) - np.asarray(self.center)) * self.scale

    def to_original(self, X: ArrayLike) -> NDArray[np.float64]:
        """Map points (n, 3) from the normalized frame back to the original frame."""
        return np.asarray(X, dtype=np.float64) / self.scale + np.asarray(self.center)

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description."""
        return {"center": list(self.center), "scale": self.scale}

    @staticmethod
    def from_dict(data: dict[str, object]) -> Normalization:
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        GenieInputError
            Unless ``center`` is 3 finite numbers and ``scale`` a positive finite number.
        """
        c = data.get("center") if isinstance(data, dict) else None
        scale = data.get("scale") if isinstance(data, dict) else None
        numbers = (int, float)
        if not (isinstance(c, list | tuple) and len(c) == 3 and all(isinstance(v, numbers) for v in c)):
            raise GenieInputError(f"normalization centre must be a list of 3 numbers, got {str(c)[:80]}")
        if not isinstance(scale, numbers) or isinstance(scale, bool):
            raise GenieInputError(f"normalization scale must be a number, got {str(scale)[:80]}")
        return Normalization(center=(float(c[0]), float(c[1]), float(c[2])), scale=float(scale))
