"""The one-shot closed-form last-layer edit (Eq. 6-8), its targets and diagnostics; constrained and direct edits."""

from genie_inr.edit.constrained_editor import (
    DEFAULT_KEEP_WEIGHT,
    TARGET_ORDERS,
    ConstrainedEditor,
    ConstrainedEditResult,
    Drag,
)
from genie_inr.edit.constraints import (
    LinearConstraints,
    check_constraints,
    combined_constraints,
    constrained_solve,
    domain_points,
    fixed_point_constraints,
    handle_constraints,
    no_constraints,
)
from genie_inr.edit.displacement import brush_displacement, drag_displacement, drag_falloff
from genie_inr.edit.locality import BaseSurface, LocalityDiagnostics, base_surface, nearest_distance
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
    displacement_target,
    mode_parameters,
    mode_target,
    parse_blend,
    parse_mode_coefficients,
    shape_target,
    transported_target,
)
from genie_inr.edit.weighted import WeightedRidge, WeightedRidgeCache, check_weights

__all__ = [
    "DEFAULT_KEEP_WEIGHT",
    "DEFAULT_RIDGE",
    "RIDGE_SCALES",
    "SOLVE_METHODS",
    "TARGET_ORDERS",
    "BaseSurface",
    "ConstrainedEditResult",
    "ConstrainedEditor",
    "Drag",
    "EditDiagnostics",
    "EditResult",
    "EditSession",
    "LinearConstraints",
    "LocalityDiagnostics",
    "RidgeSolver",
    "SignedDistanceField",
    "WeightedRidge",
    "WeightedRidgeCache",
    "apply_last_layer_update",
    "base_surface",
    "blend_parameters",
    "blend_target",
    "brush_displacement",
    "check_constraints",
    "check_raw_target",
    "check_weights",
    "combined_constraints",
    "constrained_solve",
    "displacement_target",
    "domain_points",
    "drag_displacement",
    "drag_falloff",
    "edited_copy",
    "fixed_point_constraints",
    "handle_constraints",
    "mode_parameters",
    "mode_target",
    "nearest_distance",
    "no_constraints",
    "parse_blend",
    "parse_mode_coefficients",
    "shape_target",
    "transported_target",
]
