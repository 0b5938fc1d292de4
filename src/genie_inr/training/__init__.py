"""Training: fitting SDF heads (any built-in architecture) to shapes, with presets."""

from genie_inr.training.config import PRESETS, FitConfig, FitPreset, preset_config, resolve_fit_config
from genie_inr.training.fit import FitResult, fit_sdf, training_samples

__all__ = [
    "PRESETS",
    "FitConfig",
    "FitPreset",
    "FitResult",
    "fit_sdf",
    "preset_config",
    "resolve_fit_config",
    "training_samples",
]
