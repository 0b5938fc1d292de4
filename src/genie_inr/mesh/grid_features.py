"""Features cached on the mesh grid: re-meshing after a last-layer change is a mat-vec.

A last-layer edit changes only a linear combination of fixed features, so once the features
of the R^3 grid nodes are stored, the SDF of any head, mode or edited head is ``H_grid @ theta``
and its mesh is marching cubes of that: no network evaluation at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_dim, feature_matrix
from genie_inr.mesh.extraction import MIN_RESOLUTION, grid_points, marching_cubes_mesh
from genie_inr.model import EditableModel


@dataclass(frozen=True)
class GridFeatures:
    """Features (R^3, D) of the grid nodes over [-1, 1]^3, stored as float32 to halve memory."""

    resolution: int
    H: NDArray[np.float32]
    bias: bool

    @property
    def nbytes(self) -> int:
        """Memory held by the cached features."""
        return int(self.H.nbytes)

    def field(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Return the SDF values (R, R, R) of last-layer parameters theta (D,) on the grid."""
        t = np.asarray(theta, dtype=np.float32)
        if t.shape != (self.H.shape[1],):
            raise GenieInputError(f"parameter vector has {t.size} entries, the grid features have {self.H.shape[1]}")
        return (self.H @ t).astype(np.float64).reshape((self.resolution,) * 3)

    def mesh(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return (V, F) of the zero level set of theta, in the normalized frame."""
        return marching_cubes_mesh(self.field(theta))


def grid_features(model: EditableModel, resolution: int = 96, bias: bool = True) -> GridFeatures:
    """Evaluate and store the model's features on the resolution^3 grid (R^3 x (D + 1) x 4 bytes).

    A lifted model (:class:`~genie_inr.lift.LiftedModel`) gets :func:`~genie_inr.mesh.lifted_grid_features`:
    its base features and partition values, not the K times wider lifted features.
    """
    from genie_inr.lift.lifted_model import LiftedModel
    from genie_inr.mesh.lifted_grid_features import lifted_grid_features

    if isinstance(model, LiftedModel):
        return lifted_grid_features(model, resolution, bias)
    if resolution < MIN_RESOLUTION:
        raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
    X = grid_points(resolution)
    H = np.empty((len(X), feature_dim(model, bias)), dtype=np.float32)
    chunk = 131072
    for start in range(0, len(X), chunk):
        H[start : start + chunk] = feature_matrix(model, X[start : start + chunk], bias)
    return GridFeatures(resolution, H, bias)
