"""Metrics: point-to-surface Chamfer and Hausdorff distances."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.metrics.defaults import DEFAULT_SAMPLES
    from genie_inr.metrics.sample_memory import surface_samples_bytes
    from genie_inr.metrics.surface_distance import (
        SurfaceDistances,
        chamfer_distance,
        compare_meshes,
        hausdorff_distance,
        one_sided_distances,
        surface_distances,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DEFAULT_SAMPLES",
    "SurfaceDistances",
    "chamfer_distance",
    "compare_meshes",
    "hausdorff_distance",
    "one_sided_distances",
    "surface_distances",
    "surface_samples_bytes",
]
