"""Deformation families for span enrichment: spherical harmonics and low-order trigonometric modes."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.families.defaults import DEFAULT_FAMILY_AMPLITUDE, FAMILY_NAMES
    from genie_inr.families.deformation_families import (
        FAMILIES,
        SIZE,
        DeformationFamily,
        deformation_family,
        deformed_shape,
        describe_combination,
        family_training_shapes,
    )
    from genie_inr.families.spherical_harmonics import laplace_beltrami_eigenpairs, real_spherical_harmonic
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DEFAULT_FAMILY_AMPLITUDE",
    "FAMILIES",
    "FAMILY_NAMES",
    "SIZE",
    "DeformationFamily",
    "deformation_family",
    "deformed_shape",
    "describe_combination",
    "family_training_shapes",
    "laplace_beltrami_eigenpairs",
    "real_spherical_harmonic",
]
