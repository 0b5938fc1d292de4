"""Lift the last layer onto a smooth partition of unity: f(x) = sum_k psi_k(x) w_k^T [h(x); 1] (issue 26)."""

from genie_inr.lift.lifted_features import LiftedFeatures, lifted_features
from genie_inr.lift.lifted_gram import CELL_ROWS, CellMoments, cell_moments, lifted_gram, lifted_gram_sparse
from genie_inr.lift.lifted_model import LIFTED_EDIT_BIAS, LiftedModel, lift
from genie_inr.lift.lifted_ridge import (
    CONDITION_TOLERANCE,
    DEFAULT_LIFTED_RIDGE,
    LANCZOS_TOLERANCE,
    LiftedRidgeSolver,
    active_columns,
    largest_eigenvalue,
)
from genie_inr.lift.lifted_session import LiftedEditSession
from genie_inr.lift.partition import DEGREES, BSplinePartition, SparsePartition

__all__ = [
    "CELL_ROWS",
    "DEFAULT_LIFTED_RIDGE",
    "DEGREES",
    "CONDITION_TOLERANCE",
    "LANCZOS_TOLERANCE",
    "LIFTED_EDIT_BIAS",
    "BSplinePartition",
    "CellMoments",
    "LiftedEditSession",
    "LiftedFeatures",
    "LiftedModel",
    "LiftedRidgeSolver",
    "SparsePartition",
    "active_columns",
    "cell_moments",
    "largest_eigenvalue",
    "lift",
    "lifted_features",
    "lifted_gram",
    "lifted_gram_sparse",
]
