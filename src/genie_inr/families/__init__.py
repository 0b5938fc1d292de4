"""Deformation families for span enrichment: spherical harmonics and low-order trigonometric modes."""

from genie_inr.families.deformation_families import (
    DEFAULT_FAMILY_AMPLITUDE,
    FAMILIES,
    SIZE,
    DeformationFamily,
    deformation_family,
    deformed_shape,
    describe_combination,
    family_training_shapes,
)
from genie_inr.families.spherical_harmonics import laplace_beltrami_eigenpairs, real_spherical_harmonic

__all__ = [
    "DEFAULT_FAMILY_AMPLITUDE",
    "FAMILIES",
    "SIZE",
    "DeformationFamily",
    "deformation_family",
    "deformed_shape",
    "describe_combination",
    "family_training_shapes",
    "laplace_beltrami_eigenpairs",
    "real_spherical_harmonic",
]
