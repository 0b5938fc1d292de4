"""A shape: a surface mesh in the normalized frame plus its ground-truth signed distance."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.shapes.mesh_sdf import mesh_signed_distance
from genie_inr.shapes.normalization import Normalization

SDFFunction = Callable[[ArrayLike], NDArray[np.float64]]


@dataclass(frozen=True, eq=False)
class Shape:
    """A shape to fit or measure against.

    Attributes
    ----------
    name : str
        A primitive or bundled name, or the file it came from.
    V : (n, 3) float64 array
        Surface vertices in the normalized frame.
    F : (m, 3) int64 array
        Triangles.
    normalization : Normalization
        Map from the shape's original frame to the normalized frame.
    exact_sdf : callable or None
        The analytic SDF in the normalized frame, for primitives. When None the ground
        truth is the signed distance to (V, F), see :func:`mesh_signed_distance`.
    repairs : tuple of str
        What was fixed in the mesh as loaded (its orientation, say), one line each; empty when nothing was.
    """

    name: str
    V: NDArray[np.float64]
    F: NDArray[np.int64]
    normalization: Normalization = field(default_factory=Normalization.identity)
    exact_sdf: SDFFunction | None = None
    repairs: tuple[str, ...] = ()

    def signed_distance(self, X: ArrayLike) -> NDArray[np.float64]:
        """Return the ground-truth SDF (n,) at points X (n, 3) of the normalized frame."""
        if self.exact_sdf is not None:
            return self.exact_sdf(X)
        return mesh_signed_distance(self.V, self.F, X)

    @property
    def is_analytic(self) -> bool:
        """True when the ground truth is a closed-form SDF, not a mesh distance."""
        return self.exact_sdf is not None
