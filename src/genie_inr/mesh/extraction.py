"""Zero-level-set extraction by marching cubes on a regular grid over [-1, 1]^3."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from skimage import measure

from genie_inr.errors import GenieInputError
from genie_inr.mesh.defaults import MIN_RESOLUTION
from genie_inr.model import EditableModel, evaluate_sdf

GRID_LOW, GRID_HIGH = -1.0, 1.0


def grid_points(resolution: int) -> NDArray[np.float64]:
    """Return the (resolution^3, 3) grid nodes over [-1, 1]^3, x slowest and z fastest."""
    g = np.linspace(GRID_LOW, GRID_HIGH, resolution)
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)


def marching_cubes_mesh(values: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return (V, F) of the zero level set of grid values (R, R, R) sampled on [-1, 1]^3.

    Faces are wound so that normals point towards increasing values (outward for an SDF
    that is negative inside).
    """
    R = values.shape[0]
    bad = int(np.sum(~np.isfinite(values)))
    if bad:
        raise GenieInputError(f"the field is NaN or infinite at {bad} of {values.size} grid nodes: nothing to mesh")
    if not (np.min(values) < 0.0 < np.max(values)):
        raise GenieInputError(
            "the field has no zero crossing on the grid (it is "
            f"{'positive' if np.min(values) >= 0 else 'negative'} everywhere): nothing to mesh"
        )
    step = (GRID_HIGH - GRID_LOW) / (R - 1)
    V, F, _, _ = measure.marching_cubes(values, level=0.0, spacing=(step, step, step))
    return np.asarray(V + GRID_LOW, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int64)


def extract_field_mesh(
    field: Callable[[NDArray[np.float64]], NDArray[np.float64]], resolution: int = 256, batch_size: int = 262144
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Mesh the zero level set of any field (n, 3) -> (n,), evaluated in batches on the grid."""
    if resolution < MIN_RESOLUTION:
        raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
    X = grid_points(resolution)
    values = np.concatenate([field(X[i : i + batch_size]) for i in range(0, len(X), batch_size)])
    return marching_cubes_mesh(values.reshape((resolution,) * 3))


def extract_mesh(
    model: EditableModel, resolution: int = 256, head: int = 0, batch_size: int = 65536
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return (V, F) of head ``head``'s zero level set, in the normalized frame.

    The model is evaluated on the resolution^3 grid in batches of ``batch_size`` points, so
    memory stays bounded by the batch (plus the float64 grid of values).
    """
    num_heads = getattr(model, "num_heads", None)
    if num_heads is not None and not 0 <= head < num_heads:
        raise GenieInputError(f"head {head} out of range: the model has {num_heads} heads (0..{num_heads - 1})")
    return extract_field_mesh(lambda X: evaluate_sdf(model, X, batch_size)[:, head], resolution, batch_size)
