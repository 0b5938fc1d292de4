"""The settings of ``genie-inr fit`` beyond the training's own (:class:`~genie_inr.training.FitConfig`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from genie_inr.configs.shared_options import DeviceOption, JsonOption, OutputOption
from genie_inr.families.defaults import DEFAULT_FAMILY_AMPLITUDE
from genie_inr.model.architecture_configs import SirenConfig
from genie_inr.training.config import PRESETS, SCHEDULES

#: The quick preset's legacy schedule, which ``--schedule`` describes.
LEGACY_QUICK = PRESETS["quick"].legacy


@dataclass(frozen=True, kw_only=True)
class FitCommandConfig(OutputOption, DeviceOption, JsonOption):
    """What to fit, and how the command reports it; the training itself is a preset's ``FitConfig``."""

    shape: str
    """Mesh file (OBJ/PLY/STL/OFF) or shape name (sphere, torus, ...)."""
    output: str
    """Checkpoint to write."""
    preset: str = "quick"
    """Training preset."""
    schedule: str = SCHEDULES[0]
    """The preset's schedule (current), or its legacy one: quick's is {LEGACY_QUICK.steps:,} Adam steps of
    {LEGACY_QUICK.batch_size:,} points on every layer, no closed-form last layer."""
    arch: str = SirenConfig.name
    """Network architecture."""
    heads: list[str] = field(default_factory=list)
    """More shapes, one head each."""
    family: str | None = None
    """Add heads on deformed copies of SHAPE from this deformation family (SHAPE must be the family's base)."""
    num_heads: int = 6
    """With --family: heads in all, base included."""
    amplitude: float = DEFAULT_FAMILY_AMPLITUDE
    """With --family: mode amplitude in units of the shape's size."""
    no_progress: bool = False
    """Hide the progress bar."""
