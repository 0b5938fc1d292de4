"""genie-inr: edit neural implicit shapes (SIREN, NeRF-style, DeepSDF or your own SDF network) without retraining.

The public API, along the data flow: shapes -> sampling -> model -> training ->
checkpoint -> mesh -> metrics -> pictures.
"""

__version__ = "0.1.0"

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.mesh import extract_mesh
from genie_inr.metrics import SurfaceDistances, chamfer_distance, compare_meshes, hausdorff_distance, surface_distances
from genie_inr.model import (
    DeepSDF,
    DeepSDFConfig,
    ReluPE,
    ReluPEConfig,
    Siren,
    SirenConfig,
    WrappedModel,
    evaluate_sdf,
    wrap,
)
from genie_inr.render import render_meshes
from genie_inr.sampling import (
    Band,
    Mixture,
    Surface,
    Volumetric,
    parse_distribution,
    sample_points,
    sample_points_with_sdf,
)
from genie_inr.shapes import Normalization, Shape, load_mesh, make_shape, mesh_signed_distance, save_mesh
from genie_inr.training import FitConfig, FitResult, fit_sdf, preset_config

__all__ = [
    "Band",
    "Checkpoint",
    "DeepSDF",
    "DeepSDFConfig",
    "FitConfig",
    "FitResult",
    "GenieInputError",
    "Mixture",
    "Normalization",
    "ReluPE",
    "ReluPEConfig",
    "Shape",
    "Siren",
    "SirenConfig",
    "Surface",
    "SurfaceDistances",
    "Volumetric",
    "WrappedModel",
    "__version__",
    "chamfer_distance",
    "compare_meshes",
    "evaluate_sdf",
    "extract_mesh",
    "fit_sdf",
    "hausdorff_distance",
    "load_checkpoint",
    "load_mesh",
    "make_shape",
    "mesh_signed_distance",
    "parse_distribution",
    "preset_config",
    "render_meshes",
    "sample_points",
    "sample_points_with_sdf",
    "save_checkpoint",
    "save_mesh",
    "surface_distances",
    "wrap",
]
