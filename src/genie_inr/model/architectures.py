"""The built-in architectures by name: configs from JSON, and models from configs.

A checkpoint's ``architecture`` metadata is ``config.to_dict()``, whose ``"name"`` picks the
class here; files written before there was more than one architecture have ``"name": "siren"``
(or, older still, no name) and load as a :class:`Siren`.
"""

from __future__ import annotations

from genie_inr.errors import GenieInputError
from genie_inr.model.deepsdf import DeepSDF, DeepSDFConfig
from genie_inr.model.last_layer_model import LastLayerModel
from genie_inr.model.relu_pe import ReluPE, ReluPEConfig
from genie_inr.model.siren import Siren, SirenConfig

#: Any built-in architecture's config: a frozen dataclass with ``name``, ``out_dim``, ``to_dict`` and ``from_dict``.
ArchitectureConfig = SirenConfig | ReluPEConfig | DeepSDFConfig

#: name -> (config class, model class)
ARCHITECTURES: dict[str, tuple[type, type[LastLayerModel]]] = {
    SirenConfig.name: (SirenConfig, Siren),
    ReluPEConfig.name: (ReluPEConfig, ReluPE),
    DeepSDFConfig.name: (DeepSDFConfig, DeepSDF),
}


def _check_name(name: str) -> None:
    if name not in ARCHITECTURES:
        raise GenieInputError(f"unknown architecture '{name}': use one of {', '.join(ARCHITECTURES)}")


def architecture_config(name: str, **fields: object) -> ArchitectureConfig:
    """Return the config of architecture ``name`` with the given fields (None values are ignored)."""
    _check_name(name)
    cls = ARCHITECTURES[name][0]
    try:
        return cls(**{k: v for k, v in fields.items() if v is not None})
    except (TypeError, ValueError) as exc:
        raise GenieInputError(f"bad {name} architecture: {exc}") from exc


def architecture_from_dict(data: dict[str, object]) -> ArchitectureConfig:
    """Return the config described by ``data`` (``config.to_dict()``); no name means siren."""
    name = str(data.get("name", SirenConfig.name))
    _check_name(name)
    return ARCHITECTURES[name][0].from_dict(data)  # type: ignore[attr-defined]


def build_model(config: ArchitectureConfig) -> LastLayerModel:
    """Return a freshly initialized model of the given config (torch's global generator seeds it)."""
    _check_name(config.name)
    config_cls, model_cls = ARCHITECTURES[config.name]
    if not isinstance(config, config_cls):
        raise GenieInputError(f"config of type {type(config).__name__} does not match architecture '{config.name}'")
    return model_cls(config)


def parameter_count(model: LastLayerModel) -> int:
    """Return the number of trainable scalars of the model (weights, biases, latent code)."""
    return sum(p.numel() for p in model.parameters())
