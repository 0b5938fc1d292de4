"""The settings of ``genie-inr study external``: the bunny's ear lift and ear pull edited toward held-out shapes."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, OutFolderOption, ScaleOption, SeedOption

#: The authors' released model, relative to the repository root (not shipped with the package).
AUTHORS_MODEL = "../shared/models/bunny_ear_movement_two_head.json"


@dataclass(frozen=True, kw_only=True)
class StudyExternalConfig(OutFolderOption, ScaleOption, SeedOption, DeviceOption):
    """The study's size, and the authors' model it also edits."""

    out: str = "genie-study-external"
    scale: str = ScaleOption.scale
    """quick (2 CPU cores) or paper (the paper's training, for a GPU)."""
    authors_model: str = AUTHORS_MODEL
    """The authors' two-head JSON model; skipped with a note if missing."""
