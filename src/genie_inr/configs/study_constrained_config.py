"""The settings of ``genie-inr study constrained`` beyond the study's own
(:class:`~genie_inr.studies.ConstrainedStudyConfig`)."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, OutFolderOption, SeedOption


@dataclass(frozen=True, kw_only=True)
class StudyConstrainedConfig(OutFolderOption, SeedOption, DeviceOption):
    """Where the study writes, and where the ear models are."""

    out: str = "genie-study-constrained"
    ear_models: str | None = None
    """Folder with (or for) the span-enriched ear models of study compare; the ear-pull model's head 0 is studied
    too (fitting them takes about 15 minutes on 2 cores when they are not there)."""
