"""Training: fitting SIREN heads to shapes, with presets."""

from genie_inr.training.config import PRESETS, FitConfig, preset_config
from genie_inr.training.fit import FitResult, fit_sdf, training_samples

__all__ = ["PRESETS", "FitConfig", "FitResult", "fit_sdf", "preset_config", "training_samples"]
