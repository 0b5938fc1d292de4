"""Deformation modes: eigenvectors of the Gram operator, their fields, and comparisons."""

from genie_inr.modes.eigenmodes import (
    DeformationModes,
    SubspaceComparison,
    check_mode_count,
    check_mode_index,
    deformation_modes,
    explained_fraction,
    mode_field,
    subspace_similarity,
)

__all__ = [
    "DeformationModes",
    "SubspaceComparison",
    "check_mode_count",
    "check_mode_index",
    "deformation_modes",
    "explained_fraction",
    "mode_field",
    "subspace_similarity",
]
