"""The built-in architectures by name: configs from JSON, and models from configs.

A checkpoint's ``architecture`` metadata is ``config.to_dict()``, whose ``"name"`` picks the
class here; files written before there was more than one architecture have ``"name": "siren"``
(or, older still, no name) and load as a :class:`Siren`.
"""

from __future__ import annotations

import dataclasses
import math

import torch

from genie_inr.errors import GenieInputError
from genie_inr.model.architecture_configs import (
    ArchitectureConfig,
    DeepSDFConfig,
    ReluPEConfig,
    SirenConfig,
    check_architecture_name,
)
from genie_inr.model.deepsdf import DeepSDF
from genie_inr.model.last_layer_model import LastLayerModel
from genie_inr.model.relu_pe import ReluPE
from genie_inr.model.siren import Siren

#: name -> (config class, model class)
ARCHITECTURES: dict[str, tuple[type, type[LastLayerModel]]] = {
    SirenConfig.name: (SirenConfig, Siren),
    ReluPEConfig.name: (ReluPEConfig, ReluPE),
    DeepSDFConfig.name: (DeepSDFConfig, DeepSDF),
}


def architecture_from_dict(data: dict[str, object]) -> ArchitectureConfig:
    """Return the config described by ``data`` (``config.to_dict()``); no name means siren.

    Every field must have its type exactly: an integer field a JSON integer (3.7 or true is refused,
    not truncated), a float field a finite number, a skip list a list of integers. Unknown fields are
    refused.

    Raises
    ------
    GenieInputError
        If the name is unknown, a field is unknown or of the wrong type, or the config is invalid.
    """
    if not isinstance(data, dict):
        raise GenieInputError(f"architecture must be a JSON object, got {type(data).__name__}")
    name = data.get("name", SirenConfig.name)
    if not isinstance(name, str):
        raise GenieInputError("architecture name must be a string")
    check_architecture_name(name)
    cls = ARCHITECTURES[name][0]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in data.items():
        if key == "name":
            continue
        if key not in fields:
            raise GenieInputError(f"unknown {name} architecture field '{key[:40]}'")
        _check_field_type(name, key, value, fields[key].default)
    try:
        return cls.from_dict(data)  # type: ignore[attr-defined]
    except (TypeError, ValueError) as exc:
        raise GenieInputError(f"bad {name} architecture: {exc}") from exc


def _check_field_type(name: str, key: str, value: object, default: object) -> None:
    what = f"{name} architecture field '{key}'"
    if isinstance(default, bool) or isinstance(value, bool):
        raise GenieInputError(f"{what} must be a number, got {value!r:.40}")
    if isinstance(default, int):
        if not isinstance(value, int):
            raise GenieInputError(f"{what} must be an integer, got {value!r:.40}")
    elif isinstance(default, float):
        if not isinstance(value, int | float) or not math.isfinite(value):
            raise GenieInputError(f"{what} must be a finite number, got {value!r:.40}")
    elif value is not None:  # skip_in: a list of integer layer indices (None: the default)
        if not isinstance(value, list | tuple) or not all(
            isinstance(i, int) and not isinstance(i, bool) for i in value
        ):
            raise GenieInputError(f"{what} must be a list of integers, got {value!r:.40}")


def expected_state_shapes(config: ArchitectureConfig, size_bound: int) -> dict[str, tuple[int, ...]]:
    """Return the state dict's tensor shapes of a model of ``config``, allocating no weights.

    Every integer field of the config (widths, depth, number of heads, frequencies, latent length) must
    be at most ``size_bound``: the caller passes the largest of the number of tensors and the largest
    tensor dimension it holds, so a config that asks for more than the data could fill is refused
    before anything is built. The model is then built on torch's ``meta`` device (shapes only).

    Raises
    ------
    GenieInputError
        If an integer field exceeds ``size_bound``.
    """
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if isinstance(value, int) and not isinstance(value, bool) and value > size_bound:
            raise GenieInputError(
                f"{config.name} architecture says {f.name} = {value}, more than the tensors present can hold "
                f"(at most {size_bound})"
            )
        if isinstance(value, tuple) and len(value) > size_bound:
            raise GenieInputError(f"{config.name} architecture lists {len(value)} {f.name} entries")
    with torch.device("meta"):
        model = build_model(config)
    return {k: tuple(v.shape) for k, v in model.state_dict().items()}


def build_model(config: ArchitectureConfig) -> LastLayerModel:
    """Return a freshly initialized model of the given config (torch's global generator seeds it)."""
    check_architecture_name(config.name)
    config_cls, model_cls = ARCHITECTURES[config.name]
    if not isinstance(config, config_cls):
        raise GenieInputError(f"config of type {type(config).__name__} does not match architecture '{config.name}'")
    return model_cls(config)


def check_state_shapes(expected: dict[str, tuple[int, ...]], present: dict[str, tuple[int, ...]], where: str) -> None:
    """Raise GenieInputError unless the tensors present are exactly those expected, with the same shapes."""
    missing = sorted(set(expected) - set(present))
    extra = sorted(set(present) - set(expected))
    if missing:
        raise GenieInputError(
            f"{where}: the architecture needs tensor '{missing[0][:60]}', which is missing"
            + (f" ({len(missing)} missing in all)" if len(missing) > 1 else "")
        )
    if extra:
        raise GenieInputError(
            f"{where}: tensor '{extra[0][:60]}' is not part of the architecture"
            + (f" ({len(extra)} such tensors)" if len(extra) > 1 else "")
        )
    for name, shape in expected.items():
        if tuple(present[name]) != shape:
            raise GenieInputError(
                f"{where}: tensor '{name}' has shape {list(present[name])[:6]}, the architecture needs {list(shape)}"
            )


def parameter_count(model: LastLayerModel) -> int:
    """Return the number of trainable scalars of the model (weights, biases, latent code)."""
    return sum(p.numel() for p in model.parameters())
