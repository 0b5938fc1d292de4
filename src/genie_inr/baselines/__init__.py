"""Baselines of the comparison (Sec. 4.6): boundary sensitivity and gradient-descent fine-tuning."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.baselines.adam_fine_tuning import (
        LastLayerFit,
        NetworkFit,
        PointValues,
        fine_tune_all_parameters,
        fine_tune_last_layer,
        fine_tune_last_layer_loop,
    )
    from genie_inr.baselines.boundary_sensitivity import (
        DEFAULT_TIKHONOV,
        BoundaryTarget,
        boundary_sensitivity_update,
        boundary_target,
    )
    from genie_inr.baselines.defaults import DEFAULT_STEPS, EDIT_METHODS
    from genie_inr.baselines.methods import (
        GRADIENT_METHODS,
        METHOD_LABELS,
        SAME_ITERATES,
        EditOutcome,
        MethodSettings,
        edit_with_method,
    )
    from genie_inr.baselines.surface_points import SurfacePoints, sdf_and_gradient, zero_level_set_points
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DEFAULT_STEPS",
    "DEFAULT_TIKHONOV",
    "EDIT_METHODS",
    "GRADIENT_METHODS",
    "METHOD_LABELS",
    "SAME_ITERATES",
    "BoundaryTarget",
    "EditOutcome",
    "LastLayerFit",
    "MethodSettings",
    "NetworkFit",
    "PointValues",
    "SurfacePoints",
    "boundary_sensitivity_update",
    "boundary_target",
    "edit_with_method",
    "fine_tune_all_parameters",
    "fine_tune_last_layer",
    "fine_tune_last_layer_loop",
    "sdf_and_gradient",
    "zero_level_set_points",
]
