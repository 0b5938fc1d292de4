"""Mesh extraction: marching cubes of a model's zero level set."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.mesh.block_marching import crossing_blocks_mesh, flying_edges_mesh
    from genie_inr.mesh.defaults import (
        DEFAULT_MEMORY_BUDGET,
        HALVINGS,
        MARCHING_CUBES_METHODS,
        MIN_RESOLUTION,
        MODE_AMPLITUDE,
    )
    from genie_inr.mesh.extraction import (
        GRID_HIGH,
        GRID_LOW,
        extract_field_mesh,
        extract_mesh,
        grid_points,
        marching_cubes_mesh,
    )
    from genie_inr.mesh.grid_features import GridFeatures, grid_features
    from genie_inr.mesh.grid_memory import GRID_NODE_BYTES, grid_bytes, grid_features_bytes
    from genie_inr.mesh.lifted_band_mesher import LiftedBandMesher, band_mesher
    from genie_inr.mesh.lifted_grid_features import LiftedGridFeatures, lifted_grid_features
    from genie_inr.mesh.mesh_measures import enclosed_volume, vertex_areas
    from genie_inr.mesh.mode_meshes import DisplacedMode, clean_mode_meshes, displaced_mode_title
    from genie_inr.mesh.model_surface import (
        MIN_SURFACE_EXTENT,
        SURFACE_RESOLUTION,
        NoSurfaceError,
        inside_extent,
        model_surface_shape,
        require_model_surface,
    )
    from genie_inr.mesh.narrow_band import NarrowBandMesher, RemeshStats
    from genie_inr.mesh.pieces import CleanStep, connected_pieces, largest_clean_step
    from genie_inr.mesh.ray_triangle import PARALLEL_TOLERANCE, RayTriangleHits, ray_triangle_hits
    from genie_inr.mesh.reachable_band import ParameterBox, corner_value_bounds, reachable_blocks
    from genie_inr.mesh.validity import MeshValidity, count_self_intersections, edge_face_counts, mesh_validity
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "CleanStep",
    "DEFAULT_MEMORY_BUDGET",
    "DisplacedMode",
    "GRID_HIGH",
    "GRID_LOW",
    "GRID_NODE_BYTES",
    "GridFeatures",
    "HALVINGS",
    "LiftedBandMesher",
    "LiftedGridFeatures",
    "MARCHING_CUBES_METHODS",
    "MIN_RESOLUTION",
    "MIN_SURFACE_EXTENT",
    "MODE_AMPLITUDE",
    "MeshValidity",
    "NarrowBandMesher",
    "NoSurfaceError",
    "PARALLEL_TOLERANCE",
    "ParameterBox",
    "RayTriangleHits",
    "RemeshStats",
    "SURFACE_RESOLUTION",
    "band_mesher",
    "clean_mode_meshes",
    "connected_pieces",
    "corner_value_bounds",
    "count_self_intersections",
    "crossing_blocks_mesh",
    "displaced_mode_title",
    "edge_face_counts",
    "enclosed_volume",
    "extract_field_mesh",
    "extract_mesh",
    "flying_edges_mesh",
    "grid_bytes",
    "grid_features",
    "grid_features_bytes",
    "grid_points",
    "inside_extent",
    "largest_clean_step",
    "lifted_grid_features",
    "marching_cubes_mesh",
    "mesh_validity",
    "model_surface_shape",
    "ray_triangle_hits",
    "reachable_blocks",
    "require_model_surface",
    "vertex_areas",
]
