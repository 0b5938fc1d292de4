"""The one-shot closed-form last-layer edit (Eq. 6-8), its targets and diagnostics."""

from genie_inr.edit.ridge_solver import DEFAULT_RIDGE, RIDGE_SCALES, SOLVE_METHODS, RidgeSolver
from genie_inr.edit.session import (
    EditDiagnostics,
    EditResult,
    EditSession,
    apply_last_layer_update,
    edited_copy,
)
from genie_inr.edit.targets import (
    SignedDistanceField,
    blend_parameters,
    blend_target,
    check_raw_target,
    mode_parameters,
    mode_target,
    parse_blend,
    parse_mode_coefficients,
    shape_target,
)

__all__ = [
    "DEFAULT_RIDGE",
    "RIDGE_SCALES",
    "SOLVE_METHODS",
    "EditDiagnostics",
    "EditResult",
    "EditSession",
    "RidgeSolver",
    "SignedDistanceField",
    "apply_last_layer_update",
    "blend_parameters",
    "blend_target",
    "check_raw_target",
    "edited_copy",
    "mode_parameters",
    "mode_target",
    "parse_blend",
    "parse_mode_coefficients",
    "shape_target",
]
