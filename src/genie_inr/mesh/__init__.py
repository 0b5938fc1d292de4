"""Mesh extraction: marching cubes of a model's zero level set."""

from genie_inr.mesh.block_marching import MARCHING_CUBES_METHODS, crossing_blocks_mesh, flying_edges_mesh
from genie_inr.mesh.extraction import (
    GRID_HIGH,
    GRID_LOW,
    MIN_RESOLUTION,
    extract_field_mesh,
    extract_mesh,
    grid_points,
    marching_cubes_mesh,
)
from genie_inr.mesh.grid_features import GridFeatures, grid_features
from genie_inr.mesh.mesh_measures import enclosed_volume, vertex_areas
from genie_inr.mesh.mode_meshes import MODE_AMPLITUDE, DisplacedMode, clean_mode_meshes, displaced_mode_title
from genie_inr.mesh.model_surface import (
    MIN_SURFACE_EXTENT,
    SURFACE_RESOLUTION,
    NoSurfaceError,
    inside_extent,
    model_surface_shape,
    require_model_surface,
)
from genie_inr.mesh.narrow_band import DEFAULT_MEMORY_BUDGET, NarrowBandMesher, RemeshStats
from genie_inr.mesh.pieces import HALVINGS, CleanStep, connected_pieces, largest_clean_step
from genie_inr.mesh.reachable_band import ParameterBox, corner_value_bounds, reachable_blocks
from genie_inr.mesh.validity import MeshValidity, count_self_intersections, edge_face_counts, mesh_validity

__all__ = [
    "MeshValidity",
    "MARCHING_CUBES_METHODS",
    "crossing_blocks_mesh",
    "flying_edges_mesh",
    "count_self_intersections",
    "edge_face_counts",
    "mesh_validity",
    "CleanStep",
    "connected_pieces",
    "largest_clean_step",
    "HALVINGS",
    "MODE_AMPLITUDE",
    "DisplacedMode",
    "clean_mode_meshes",
    "displaced_mode_title",
    "DEFAULT_MEMORY_BUDGET",
    "GRID_HIGH",
    "GRID_LOW",
    "NarrowBandMesher",
    "ParameterBox",
    "corner_value_bounds",
    "reachable_blocks",
    "RemeshStats",
    "GridFeatures",
    "grid_features",
    "MIN_RESOLUTION",
    "SURFACE_RESOLUTION",
    "model_surface_shape",
    "MIN_SURFACE_EXTENT",
    "NoSurfaceError",
    "inside_extent",
    "require_model_surface",
    "enclosed_volume",
    "extract_field_mesh",
    "extract_mesh",
    "grid_points",
    "marching_cubes_mesh",
    "vertex_areas",
]
