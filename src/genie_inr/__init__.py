"""genie-inr: edit neural implicit shapes (SIREN, NeRF-style, DeepSDF or your own SDF network) without retraining.

The public API, along the data flow: shapes -> sampling -> model -> training -> checkpoint ->
features/Gram -> modes -> edit -> mesh -> metrics -> pictures -> design space. ``import genie_inr as gi`` is all a
user needs; the subpackages hold the rest. Each name's module is imported the first time the name is used
(:mod:`genie_inr.lazy_exports`), so ``import genie_inr`` alone imports neither torch nor any viewer, rendering or
study code.
"""

from typing import TYPE_CHECKING

from genie_inr.version import __version__

if TYPE_CHECKING:
    from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
    from genie_inr.design import (
        CoefficientConstraint,
        DesignSpace,
        LevelSetIntegrals,
        PointDistances,
        load_design_space,
        optimize,
        save_design_space,
    )
    from genie_inr.edit import (
        ConstrainedEditor,
        Drag,
        EditDiagnostics,
        EditResult,
        EditSession,
        blend_parameters,
        blend_target,
        check_raw_target,
        displacement_target,
        edit_to_points,
        edited_copy,
        mode_parameters,
        mode_target,
        point_cloud_rows,
        shape_target,
    )
    from genie_inr.errors import GenieInputError
    from genie_inr.gram import GramOperator, feature_matrix, gram_operator, sampled_gram
    from genie_inr.mesh import extract_mesh
    from genie_inr.metrics import (
        SurfaceDistances,
        chamfer_distance,
        compare_meshes,
        hausdorff_distance,
        surface_distances,
    )
    from genie_inr.model import (
        DeepSDF,
        DeepSDFConfig,
        EditableModel,
        ReluPE,
        ReluPEConfig,
        Siren,
        SirenConfig,
        WrappedModel,
        evaluate_sdf,
        head_parameters,
        last_layer,
        with_head_parameters,
        wrap,
    )
    from genie_inr.modes import DeformationModes, deformation_modes
    from genie_inr.render import render_meshes
    from genie_inr.sampling import (
        BandSampling,
        MixtureSampling,
        SurfaceSampling,
        VolumetricSampling,
        parse_distribution,
        sample_points,
        sample_points_with_sdf,
    )
    from genie_inr.shapes import (
        Normalization,
        Shape,
        load_mesh,
        load_point_cloud,
        make_shape,
        mesh_signed_distance,
        orient_faces,
        save_mesh,
    )
    from genie_inr.training import FitConfig, FitResult, fit_sdf, preset_config, resolve_fit_config
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "BandSampling",
    "Checkpoint",
    "CoefficientConstraint",
    "ConstrainedEditor",
    "DeepSDF",
    "DeepSDFConfig",
    "DeformationModes",
    "DesignSpace",
    "Drag",
    "EditDiagnostics",
    "EditResult",
    "EditSession",
    "EditableModel",
    "FitConfig",
    "FitResult",
    "GenieInputError",
    "GramOperator",
    "LevelSetIntegrals",
    "MixtureSampling",
    "Normalization",
    "PointDistances",
    "ReluPE",
    "ReluPEConfig",
    "Shape",
    "Siren",
    "SirenConfig",
    "SurfaceDistances",
    "SurfaceSampling",
    "VolumetricSampling",
    "WrappedModel",
    "__version__",
    "blend_parameters",
    "blend_target",
    "chamfer_distance",
    "check_raw_target",
    "compare_meshes",
    "deformation_modes",
    "displacement_target",
    "edit_to_points",
    "edited_copy",
    "evaluate_sdf",
    "extract_mesh",
    "feature_matrix",
    "fit_sdf",
    "gram_operator",
    "hausdorff_distance",
    "head_parameters",
    "last_layer",
    "load_checkpoint",
    "load_design_space",
    "load_mesh",
    "load_point_cloud",
    "make_shape",
    "mesh_signed_distance",
    "mode_parameters",
    "mode_target",
    "optimize",
    "orient_faces",
    "parse_distribution",
    "point_cloud_rows",
    "preset_config",
    "render_meshes",
    "resolve_fit_config",
    "sample_points",
    "sample_points_with_sdf",
    "sampled_gram",
    "save_checkpoint",
    "save_design_space",
    "save_mesh",
    "shape_target",
    "surface_distances",
    "with_head_parameters",
    "wrap",
]
