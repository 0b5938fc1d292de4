"""The settings of ``genie-inr study enrichment``: single-head against multi-head edits on the families' shapes."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, OutFolderOption, ScaleOption, SeedOption


@dataclass(frozen=True, kw_only=True)
class StudyEnrichmentConfig(ScaleOption, SeedOption, OutFolderOption, DeviceOption):
    """The base shapes, and the study's size."""

    shapes: str = "ellipsoid,cylinder,sheet,sphere,torus"
    """Comma-separated base shapes, in the report's order."""
    scale: str = ScaleOption.scale
    """test (seconds), quick (minutes per shape on 2 CPU cores) or paper (GPU)."""
    out: str = "study-enrichment"
