"""Metrics: point-to-surface Chamfer and Hausdorff distances."""

from genie_inr.metrics.surface_distance import (
    DEFAULT_SAMPLES,
    SurfaceDistances,
    chamfer_distance,
    compare_meshes,
    hausdorff_distance,
    one_sided_distances,
    surface_distances,
)

__all__ = [
    "DEFAULT_SAMPLES",
    "SurfaceDistances",
    "chamfer_distance",
    "compare_meshes",
    "hausdorff_distance",
    "one_sided_distances",
    "surface_distances",
]
