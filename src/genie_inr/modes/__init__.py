"""Deformation modes: eigenvectors of the Gram operator, their fields, and comparisons."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.modes.eigenmodes import (
        DeformationModes,
        SubspaceComparison,
        canonical_signs,
        check_mode_count,
        check_mode_index,
        deformation_modes,
        explained_fraction,
        mode_field,
        subspace_similarity,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DeformationModes",
    "SubspaceComparison",
    "canonical_signs",
    "check_mode_count",
    "check_mode_index",
    "deformation_modes",
    "explained_fraction",
    "mode_field",
    "subspace_similarity",
]
