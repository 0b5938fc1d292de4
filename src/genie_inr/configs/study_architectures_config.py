"""The settings of ``genie-inr study architectures``: each architecture fitted and edited at a matched budget."""

from __future__ import annotations

from dataclasses import dataclass, field

from genie_inr.configs.shared_options import DeviceOption, OutFolderOption, ScaleOption, SeedOption
from genie_inr.model.architecture_configs import ARCHITECTURE_CONFIGS
from genie_inr.studies.scales import ARCHITECTURE_SCALES

#: Each scale's parameter budget, which ``--scale`` names.
BUDGETS = {name: scale.parameter_budget for name, scale in ARCHITECTURE_SCALES.items()}


@dataclass(frozen=True, kw_only=True)
class StudyArchitecturesConfig(OutFolderOption, ScaleOption, SeedOption, DeviceOption):
    """The shape, the architectures compared, and the study's size."""

    shape: str = "bunny"
    """Shape name or mesh file to fit."""
    out: str = "study-architectures"
    scale: str = ScaleOption.scale
    """quick: ~{BUDGETS[quick]:,} parameters, a few minutes on 2 cores; paper: the 8 x 128 budget, for a GPU; test: a
    tiny run, for smoke tests."""
    arch: list[str] = field(default_factory=lambda: list(ARCHITECTURE_CONFIGS))
    """Architectures to compare."""
    progress: bool = False
    """Show training progress bars."""
