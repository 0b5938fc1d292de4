"""Lift the last layer onto a smooth partition of unity: f(x) = sum_k psi_k(x) w_k^T [h(x); 1]."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.lift.bordered_solve import BorderedSolution, bordered_solve, constrained_fit_sq
    from genie_inr.lift.defaults import (
        DEFAULT_DEGREE,
        DEFAULT_DRAG_SOLVE,
        DEFAULT_LIFTED_RIDGE,
        DEFAULT_LIFTED_SAMPLES,
        DEGREES,
        DRAG_SOLVES,
        MAX_FUNCTIONS_PER_AXIS,
    )
    from genie_inr.lift.function_bounds import (
        LIFTED_LARGE_UPDATE,
        FunctionChangeBounds,
        function_change_bounds,
        lifted_edit_warnings,
    )
    from genie_inr.lift.keep_region import KeepRegionSolve, keep_region_solve
    from genie_inr.lift.lift_error import LIFT_ERROR_POINTS, lift_error
    from genie_inr.lift.lifted_checkpoint import (
        LIFT_METADATA_KEY,
        check_partition_knots,
        expected_lifted_state_shapes,
        lift_record,
        lifted_model_shell,
        partition_from_record,
        recorded_architecture_model,
    )
    from genie_inr.lift.lifted_drag import LiftedDragEditor, LiftedDragResult
    from genie_inr.lift.lifted_features import LiftedFeatures, lifted_features
    from genie_inr.lift.lifted_gram import (
        CELL_ROWS,
        CellMoments,
        cell_moments,
        lifted_gram,
        lifted_gram_block,
        lifted_gram_bytes,
        lifted_gram_sparse,
    )
    from genie_inr.lift.lifted_model import LIFTED_EDIT_BIAS, LiftedModel, lift
    from genie_inr.lift.lifted_modes import LiftedSpectrum, lifted_spectrum
    from genie_inr.lift.lifted_ridge import (
        CONDITION_TOLERANCE,
        LANCZOS_TOLERANCE,
        LiftedRidgeSolver,
        active_columns,
        largest_eigenvalue,
        principal_submatrix,
        ridge_reference,
    )
    from genie_inr.lift.lifted_session import LiftedEditSession
    from genie_inr.lift.lifted_surface import LIFTED_SURFACE_RESOLUTION, LiftedSurface, lifted_surface
    from genie_inr.lift.local_solve import (
        DEFAULT_LOCAL_CACHE_SIZE,
        DEFAULT_LOCAL_MARGIN,
        LocalSolverCache,
        function_columns,
        local_functions,
    )
    from genie_inr.lift.partition import BSplinePartition, SparsePartition
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "CELL_ROWS",
    "CONDITION_TOLERANCE",
    "DEFAULT_DEGREE",
    "DEFAULT_DRAG_SOLVE",
    "DEFAULT_LIFTED_RIDGE",
    "DEFAULT_LIFTED_SAMPLES",
    "DEFAULT_LOCAL_CACHE_SIZE",
    "DEFAULT_LOCAL_MARGIN",
    "DEGREES",
    "DRAG_SOLVES",
    "LANCZOS_TOLERANCE",
    "LIFTED_EDIT_BIAS",
    "LIFTED_LARGE_UPDATE",
    "LIFTED_SURFACE_RESOLUTION",
    "LIFT_ERROR_POINTS",
    "LIFT_METADATA_KEY",
    "MAX_FUNCTIONS_PER_AXIS",
    "BSplinePartition",
    "BorderedSolution",
    "CellMoments",
    "FunctionChangeBounds",
    "KeepRegionSolve",
    "LiftedDragEditor",
    "LiftedDragResult",
    "LiftedEditSession",
    "LiftedFeatures",
    "LiftedModel",
    "LiftedRidgeSolver",
    "LiftedSpectrum",
    "LiftedSurface",
    "LocalSolverCache",
    "SparsePartition",
    "active_columns",
    "principal_submatrix",
    "bordered_solve",
    "cell_moments",
    "check_partition_knots",
    "constrained_fit_sq",
    "expected_lifted_state_shapes",
    "function_change_bounds",
    "function_columns",
    "largest_eigenvalue",
    "keep_region_solve",
    "lift",
    "lift_error",
    "lift_record",
    "lifted_features",
    "lifted_gram",
    "lifted_gram_block",
    "lifted_gram_bytes",
    "lifted_edit_warnings",
    "lifted_gram_sparse",
    "lifted_model_shell",
    "lifted_spectrum",
    "lifted_surface",
    "local_functions",
    "partition_from_record",
    "recorded_architecture_model",
    "ridge_reference",
]
