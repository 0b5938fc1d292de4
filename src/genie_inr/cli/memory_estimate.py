"""Refusing up front a request that cannot fit in memory, naming what it would need."""

from __future__ import annotations

from genie_inr.errors import GenieInputError
from genie_inr.memory import available_memory_bytes, format_bytes
from genie_inr.mesh.grid_memory import grid_features_bytes


def require_memory(nbytes: float, request: str) -> None:
    """Raise GenieInputError if ``nbytes`` exceeds the memory available, naming the ``request`` and the need."""
    available = available_memory_bytes()
    if nbytes > available:
        raise GenieInputError(
            f"{request} needs about {format_bytes(nbytes)} of memory, more than the {format_bytes(available)} available"
        )


#: Feature width assumed before a study's checkpoint is read: the authors' 128 plus the bias column.
DEFAULT_FEATURE_DIM = 129


def require_study_memory(model: object | None, n: int, resolution: int) -> None:
    """Refuse a study whose --n samples' features or --resolution grid cannot fit (model: its feature width)."""
    from genie_inr.gram import feature_dim, feature_matrix_bytes

    dim = DEFAULT_FEATURE_DIM
    if model is not None:
        dim = feature_dim(model, True)  # type: ignore[arg-type]
    require_memory(feature_matrix_bytes(n, dim), f"--n {n}")
    require_memory(grid_features_bytes(resolution, dim), f"--resolution {resolution}")
