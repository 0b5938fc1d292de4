"""The settings of ``genie-inr study in-span``: one-shot edits toward in-span targets."""

from __future__ import annotations

from dataclasses import dataclass, field

from genie_inr.checkpoint.bundled import BUNDLED_MODELS
from genie_inr.configs.shared_options import DeviceOption, OutFolderOption, SeedOption
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES


@dataclass(frozen=True, kw_only=True)
class StudyInSpanConfig(SeedOption, OutFolderOption, DeviceOption):
    """The models, how many edits of how many modes, and how they are sampled and meshed."""

    models: list[str] = field(default_factory=lambda: list(BUNDLED_MODELS))
    """Checkpoints or bundled model names."""
    edits: int = 3
    """Edits per model."""
    modes_per_edit: int = 3
    """Modes combined in each target."""
    max_mode: int = 20
    """Modes are drawn among the top MAX_MODE."""
    amplitude: float = 0.01
    """Mode amplitude, SDF units."""
    n: int = DEFAULT_GRAM_SAMPLES
    """Volumetric sample points N."""
    resolution: int = 128
    """Grid resolution."""
    out: str = "study-in-span"
