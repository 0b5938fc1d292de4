"""The settings of ``genie-inr metrics``: Chamfer and Hausdorff distances between two meshes."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import JsonOption, SeedOption
from genie_inr.metrics.defaults import DEFAULT_SAMPLES


@dataclass(frozen=True, kw_only=True)
class MetricsConfig(SeedOption, JsonOption):
    """The two meshes and how densely their surfaces are sampled."""

    reference: str
    """Reference mesh file, or a shape name (e.g. bunny-closed)."""
    other: str
    """Mesh file or shape name to measure."""
    metric_samples: int = DEFAULT_SAMPLES
    """Points per surface."""
