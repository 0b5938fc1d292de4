"""The networks: the authors' SIREN, a NeRF-style ReLU MLP, a DeepSDF decoder, your own module; evaluation."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.model.architecture_configs import (
        ARCHITECTURE_CONFIGS,
        ArchitectureConfig,
        DeepSDFConfig,
        ReluPEConfig,
        SirenConfig,
        architecture_config,
    )
    from genie_inr.model.architectures import (
        ARCHITECTURES,
        architecture_from_dict,
        build_model,
        check_state_shapes,
        expected_state_shapes,
        parameter_count,
    )
    from genie_inr.model.deepsdf import DeepSDF, WeightNormLinear
    from genie_inr.model.evaluation import evaluate_sdf, model_device
    from genie_inr.model.last_layer import (
        AnyModel,
        EditableModel,
        check_head,
        head_parameters,
        last_layer,
        trunk_fingerprint,
        with_head_parameters,
    )
    from genie_inr.model.last_layer_model import LastLayerModel
    from genie_inr.model.relu_pe import ReluPE, positional_encoding
    from genie_inr.model.siren import SineLayer, Siren
    from genie_inr.model.surface_projection import newton_projection, sdf_and_gradient
    from genie_inr.model.wrapped import WrappedModel, wrap
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "ARCHITECTURES",
    "ARCHITECTURE_CONFIGS",
    "AnyModel",
    "ArchitectureConfig",
    "DeepSDF",
    "DeepSDFConfig",
    "EditableModel",
    "LastLayerModel",
    "ReluPE",
    "ReluPEConfig",
    "SineLayer",
    "Siren",
    "SirenConfig",
    "WeightNormLinear",
    "WrappedModel",
    "architecture_config",
    "architecture_from_dict",
    "expected_state_shapes",
    "build_model",
    "check_head",
    "check_state_shapes",
    "evaluate_sdf",
    "head_parameters",
    "last_layer",
    "model_device",
    "parameter_count",
    "newton_projection",
    "positional_encoding",
    "sdf_and_gradient",
    "trunk_fingerprint",
    "with_head_parameters",
    "wrap",
]
