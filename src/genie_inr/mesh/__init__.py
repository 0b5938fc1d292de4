"""Mesh extraction: marching cubes of a model's zero level set."""

from genie_inr.mesh.extraction import (
    MIN_RESOLUTION,
    extract_field_mesh,
    extract_mesh,
    grid_points,
    marching_cubes_mesh,
)

__all__ = ["MIN_RESOLUTION", "extract_field_mesh", "extract_mesh", "grid_points", "marching_cubes_mesh"]
