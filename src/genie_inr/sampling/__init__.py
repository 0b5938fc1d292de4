"""Sampling distributions over the normalized domain: surface, band, volumetric, mixtures."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES, EDIT_SAMPLING
    from genie_inr.sampling.distributions import (
        BandSampling,
        Distribution,
        MixtureSampling,
        SurfaceSampling,
        VolumetricSampling,
        distribution_needs_surface,
        parse_distribution,
        sample_points,
        sample_points_with_sdf,
        surface_points_with_normals,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "BandSampling",
    "DEFAULT_GRAM_SAMPLES",
    "Distribution",
    "EDIT_SAMPLING",
    "MixtureSampling",
    "SurfaceSampling",
    "VolumetricSampling",
    "distribution_needs_surface",
    "parse_distribution",
    "sample_points",
    "sample_points_with_sdf",
    "surface_points_with_normals",
]
