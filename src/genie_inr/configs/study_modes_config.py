"""The settings of ``genie-inr study modes``: the mode gallery."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import (
    DeviceOption,
    HeadOption,
    ModelOption,
    OutFolderOption,
    SeedOption,
    UpOption,
)
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES
from genie_inr.studies.scales import DEFAULT_GALLERY_AMPLITUDE


@dataclass(frozen=True, kw_only=True)
class StudyModesConfig(ModelOption, OutFolderOption, HeadOption, UpOption, SeedOption, DeviceOption):
    """Which modes to draw, how far, and on which Gram and grid."""

    modes: str = "0,10,39"
    """Comma-separated mode indices."""
    amplitude: float = DEFAULT_GALLERY_AMPLITUDE
    """RMS normal displacement of the surface, SDF units."""
    out: str = "study-modes"
    head: int = HeadOption.head
    """Head to deform."""
    n: int = DEFAULT_GRAM_SAMPLES
    """Volumetric sample points N of the Gram."""
    resolution: int = 128
    """Grid resolution."""
