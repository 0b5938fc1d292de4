"""Training: fitting SDF heads (any built-in architecture) to shapes, with presets."""

from genie_inr.training.config import PRESETS, FitConfig, preset_architecture, preset_config, preset_learning_rate
from genie_inr.training.fit import FitResult, fit_sdf, training_samples

__all__ = [
    "PRESETS",
    "FitConfig",
    "FitResult",
    "fit_sdf",
    "preset_architecture",
    "preset_config",
    "preset_learning_rate",
    "training_samples",
]
