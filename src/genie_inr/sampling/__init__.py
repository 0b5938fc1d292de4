"""Sampling distributions over the normalized domain: surface, band, volumetric, mixtures."""

from genie_inr.sampling.distributions import (
    EDIT_SAMPLING,
    Band,
    Distribution,
    Mixture,
    Surface,
    Volumetric,
    distribution_needs_surface,
    parse_distribution,
    sample_points,
    sample_points_with_sdf,
    surface_points_with_normals,
)

__all__ = [
    "EDIT_SAMPLING",
    "Band",
    "Distribution",
    "Mixture",
    "Surface",
    "Volumetric",
    "distribution_needs_surface",
    "parse_distribution",
    "sample_points",
    "sample_points_with_sdf",
    "surface_points_with_normals",
]
