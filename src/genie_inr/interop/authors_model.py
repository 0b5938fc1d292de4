"""Reading the GENIE authors' released models: their JSON export and their PyTorch state dict.

JSON (as in their browser demo): ``meta`` {in_dim, hidden_dim, hidden_layers, out_dim, skip_in,
w0, w0_hidden}, ``layers``: one {weight, bias, w0} per sine layer, ``final``: {weight, bias}.
State dict (``.pth``/``.pt``): keys ``layers.{i}.linear.weight/bias`` and ``final.weight/bias``,
loaded with ``weights_only=True`` (no arbitrary pickle code runs). Both use the domain [-1, 1]^3
with no further normalization, so the imported checkpoint has the identity transform.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import torch

from genie_inr.errors import GenieInputError
from genie_inr.io import open_regular_file, require_regular_file
from genie_inr.model import Siren, SirenConfig, architecture_from_dict, check_state_shapes, expected_state_shapes

AUTHORS_SUFFIXES = (".json", ".pth", ".pt")


def load_authors_model(path: str | os.PathLike[str]) -> Siren:
    """Return the authors' model in ``path`` (JSON export or state dict) as a :class:`Siren`.

    Raises
    ------
    GenieInputError
        If the file is missing or not a regular file (a FIFO, a device, a folder), of another type, or
        not a well-formed model: see the module's notes. A weight or bias that is a JSON boolean is
        refused, not read as 0 or 1.
    """
    p = require_regular_file(path, "model file")
    if p.suffix.lower() == ".json":
        return _from_json(p)
    if p.suffix.lower() in (".pth", ".pt"):
        return _from_state_dict(p)
    raise GenieInputError(f"unsupported model file '{p.suffix}' for {p}; use one of {', '.join(AUTHORS_SUFFIXES)}")


def _from_json(path: Path) -> Siren:
    where = f"not a GENIE model JSON export: {path}"
    with open_regular_file(path, "model file") as handle:
        text = handle.read()
    try:
        data = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise GenieInputError(f"{where}: not JSON, or nested too deep ({type(exc).__name__})") from exc
    if not isinstance(data, dict):
        raise GenieInputError(f"{where}: expected an object with 'meta', 'layers' and 'final'")
    meta, layers, final = data.get("meta"), data.get("layers"), data.get("final")
    if not isinstance(meta, dict) or not isinstance(final, dict) or not isinstance(layers, list) or not layers:
        raise GenieInputError(f"{where}: expected 'meta' and 'final' objects and a non-empty 'layers' list")
    if not all(isinstance(layer, dict) for layer in layers):
        raise GenieInputError(f"{where}: every entry of 'layers' must be an object")
    per_layer_w0 = [_number(layer.get("w0"), f"{where}: layers[{i}].w0") for i, layer in enumerate(layers)]
    fields = {k: meta[k] for k in ("in_dim", "hidden_dim", "hidden_layers", "out_dim") if k in meta}
    if len(fields) < 4:
        raise GenieInputError(f"{where}: 'meta' needs in_dim, hidden_dim, hidden_layers and out_dim")
    architecture = {
        "name": "siren",
        **fields,
        "w0": meta.get("w0", per_layer_w0[0]),
        "w0_hidden": meta.get("w0_hidden", per_layer_w0[-1]),
        "skip_in": meta.get("skip_in", []),
    }
    config = _siren_config(architecture, f"{where}: meta")
    state = {}
    for i, layer in enumerate(layers):
        state[f"layers.{i}.linear.weight"] = _array(layer.get("weight"), 2, f"{where}: layers[{i}].weight")
        state[f"layers.{i}.linear.bias"] = _array(layer.get("bias"), 1, f"{where}: layers[{i}].bias")
    state["final.weight"] = _array(final.get("weight"), 2, f"{where}: final.weight")
    state["final.bias"] = _array(final.get("bias"), 1, f"{where}: final.bias")
    if any(abs(w - (config.w0 if i == 0 else config.w0_hidden)) > 0 for i, w in enumerate(per_layer_w0)):
        raise GenieInputError(f"{where}: per-layer w0 values differ from meta's w0/w0_hidden")
    return _build(config, state, where)


def _siren_config(architecture: dict[str, object], where: str) -> SirenConfig:
    """Return the SIREN config of ``architecture``, with every field's type checked (3.7 is no in_dim)."""
    try:
        config = architecture_from_dict({**architecture, "name": "siren"})
    except GenieInputError as exc:
        raise GenieInputError(f"{where}: {exc}") from exc
    assert isinstance(config, SirenConfig)  # the name says so
    return config


def _number(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise GenieInputError(f"{what} must be a finite number, got {str(value)[:40]}")
    return float(value)


def _array(value: object, ndim: int, what: str) -> torch.Tensor:
    """Return a JSON nested list as a float32 tensor of ``ndim`` dimensions, checked finite."""
    if not isinstance(value, list):
        raise GenieInputError(f"{what} must be a {'matrix' if ndim == 2 else 'vector'} of numbers")
    try:  # no dtype first: "0" or true must be refused, not converted
        raw = np.asarray(value)
    except (ValueError, TypeError, RecursionError) as exc:
        raise GenieInputError(f"{what} must be a rectangular array of numbers") from exc
    # true/false are Python bools, and bool is an int: [true, 0.5] would become [1.0, 0.5] unnoticed.
    if raw.dtype.kind not in "fiu" or any(type(x) is bool for x in _leaves(value)):
        raise GenieInputError(f"{what} must be a rectangular array of numbers (no strings, booleans or nulls)")
    arr = raw.astype(np.float64)
    if arr.ndim != ndim:
        raise GenieInputError(f"{what} must have {ndim} dimensions, has {arr.ndim}")
    if not np.all(np.isfinite(arr)):
        raise GenieInputError(f"{what} holds NaN or infinite values")
    return torch.from_numpy(arr.astype(np.float32))


def _leaves(value: list) -> Iterator[object]:
    """Yield the non-list entries of a nested list, depth first, without recursion."""
    stack = [iter(value)]
    while stack:
        for item in stack[-1]:
            if isinstance(item, list):
                stack.append(iter(item))
                break
            yield item
        else:
            stack.pop()


_STATE_KEY = re.compile(r"^(layers\.(\d+)\.linear\.(weight|bias)|final\.(weight|bias))$")


def _from_state_dict(path: Path) -> Siren:
    where = f"state dict {path}"
    try:
        with open_regular_file(path, "model file") as handle:
            state = torch.load(handle, map_location="cpu", weights_only=True)
    except GenieInputError:  # not a regular file
        raise
    except Exception as exc:  # torch raises UnpicklingError, RuntimeError, EOFError...
        raise GenieInputError(f"not a PyTorch state dict that loads with weights_only=True: {path}") from exc
    if isinstance(state, dict) and "state_dict" in state and isinstance(state["state_dict"], dict):
        state = state["state_dict"]
    if not isinstance(state, dict) or "final.weight" not in state:
        raise GenieInputError(f"state dict has no 'final.weight': not a GENIE SIREN: {path}")
    layer_ids = set()
    for key, value in state.items():
        match = _STATE_KEY.match(key) if isinstance(key, str) else None
        if match is None:
            raise GenieInputError(f"{where}: unexpected entry {str(key)[:60]!r}: not a GENIE SIREN")
        if not isinstance(value, torch.Tensor) or not value.is_floating_point():
            raise GenieInputError(f"{where}: entry '{key}' is not a floating-point tensor")
        if match.group(2) is not None:
            layer_ids.add(int(match.group(2)))
    if layer_ids != set(range(len(layer_ids))) or not layer_ids:
        raise GenieInputError(f"{where}: sine layers must be numbered 0..L-1")
    first = state.get("layers.0.linear.weight")
    final = state["final.weight"]
    if first is None or first.ndim != 2 or final.ndim != 2:
        raise GenieInputError(f"{where}: 'layers.0.linear.weight' and 'final.weight' must be matrices")
    hidden, in_dim = int(first.shape[0]), int(first.shape[1])
    skip = tuple(
        i
        for i in sorted(layer_ids)
        if i > 0
        and state.get(f"layers.{i}.linear.weight") is not None
        and state[f"layers.{i}.linear.weight"].ndim == 2
        and state[f"layers.{i}.linear.weight"].shape[1] == hidden + in_dim
    )
    # The authors' code fixes w0 = w0_hidden = 30; the state dict does not store it.
    architecture = {
        "name": "siren",
        "in_dim": in_dim,
        "hidden_dim": hidden,
        "hidden_layers": len(layer_ids),
        "out_dim": int(final.shape[0]),
        "skip_in": list(skip),
    }
    config = _siren_config(architecture, where)
    state = {k: v.float() for k, v in state.items()}
    for key, value in state.items():
        if not bool(torch.isfinite(value).all()):
            raise GenieInputError(f"{where}: tensor '{key}' holds NaN or infinite values")
    return _build(config, state, where)


def _build(config: SirenConfig, state: dict[str, torch.Tensor], where: str) -> Siren:
    """Check the tensors' shapes against the architecture (no allocation), then build and load the model."""
    shapes = {k: tuple(v.shape) for k, v in state.items()}
    bound = max([len(shapes), *(d for shape in shapes.values() for d in shape)])
    expected = expected_state_shapes(config, bound)
    check_state_shapes(expected, shapes, where)
    model = Siren(config)
    model.load_state_dict(state, strict=True)
    return model.eval()
