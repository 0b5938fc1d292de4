"""Training: fitting SDF heads (any built-in architecture) to shapes, with presets."""

from genie_inr.training.config import PRESETS, FitConfig, FitPreset, preset_config, resolve_fit_config
from genie_inr.training.fit import FitResult, fit_sdf, training_samples
from genie_inr.training.fit_report import REPORT_RESOLUTION, REPORT_SAMPLES, FitReport, HeadReport, fit_report
from genie_inr.training.step_memory import step_batch, training_step_bytes

__all__ = [
    "PRESETS",
    "FitConfig",
    "FitPreset",
    "FitReport",
    "FitResult",
    "HeadReport",
    "REPORT_RESOLUTION",
    "REPORT_SAMPLES",
    "fit_report",
    "fit_sdf",
    "preset_config",
    "resolve_fit_config",
    "step_batch",
    "training_samples",
    "training_step_bytes",
]
