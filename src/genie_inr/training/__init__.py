"""Training: fitting SDF heads (any built-in architecture) to shapes, with presets."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.training.config import (
        PRESETS,
        SCHEDULES,
        FitConfig,
        FitPreset,
        preset_config,
        resolve_fit_config,
    )
    from genie_inr.training.early_stopping import EarlyStopping
    from genie_inr.training.fit import FitResult, fit_sdf, training_samples
    from genie_inr.training.fit_report import REPORT_RESOLUTION, REPORT_SAMPLES, FitReport, HeadReport, fit_report
    from genie_inr.training.last_layer_fit import fit_last_layer, least_squares_last_layer
    from genie_inr.training.step_memory import step_batch, training_step_bytes
    from genie_inr.training.surface_error import held_out_surface_errors, held_out_surface_points
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "PRESETS",
    "SCHEDULES",
    "EarlyStopping",
    "FitConfig",
    "FitPreset",
    "FitReport",
    "FitResult",
    "HeadReport",
    "REPORT_RESOLUTION",
    "REPORT_SAMPLES",
    "fit_last_layer",
    "fit_report",
    "fit_sdf",
    "held_out_surface_errors",
    "held_out_surface_points",
    "least_squares_last_layer",
    "preset_config",
    "resolve_fit_config",
    "step_batch",
    "training_samples",
    "training_step_bytes",
]
