"""The settings of ``genie-inr study stability``: the Gram's stability under sampling."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import (
    DeviceOption,
    HeadOption,
    ModelOption,
    OutFolderOption,
    ScaleOption,
    SeedOption,
)


@dataclass(frozen=True, kw_only=True)
class StudyStabilityConfig(ModelOption, OutFolderOption, ScaleOption, HeadOption, SeedOption, DeviceOption):
    """The model, the surface the bands follow, and the study's sample counts."""

    out: str = "study-stability"
    scale: str = ScaleOption.scale
    """Sample counts: test (seconds), quick (minutes on 2 CPU cores) or paper (GPU)."""
    head: int = HeadOption.head
    """Head whose surface the bands follow."""
    base: str | None = None
    """Base shape for the bands."""
    bias: bool = True
    """Bias column in the Gram."""
