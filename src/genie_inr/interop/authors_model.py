"""Reading the GENIE authors' released models: their JSON export and their PyTorch state dict.

JSON (as in their browser demo): ``meta`` {in_dim, hidden_dim, hidden_layers, out_dim, skip_in,
w0, w0_hidden}, ``layers``: one {weight, bias, w0} per sine layer, ``final``: {weight, bias}.
State dict (``.pth``/``.pt``): keys ``layers.{i}.linear.weight/bias`` and ``final.weight/bias``,
loaded with ``weights_only=True`` (no arbitrary pickle code runs). Both use the domain [-1, 1]^3
with no further normalization, so the imported checkpoint has the identity transform.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch

from genie_inr.errors import GenieInputError
from genie_inr.model import Siren, SirenConfig

AUTHORS_SUFFIXES = (".json", ".pth", ".pt")


def load_authors_model(path: str | os.PathLike[str]) -> Siren:
    """Return the authors' model in ``path`` (JSON export or state dict) as a :class:`Siren`."""
    p = Path(path)
    if not p.is_file():
        raise GenieInputError(f"model file not found: {p}")
    if p.suffix.lower() == ".json":
        return _from_json(p)
    if p.suffix.lower() in (".pth", ".pt"):
        return _from_state_dict(p)
    raise GenieInputError(f"unsupported model file '{p.suffix}' for {p}; use one of {', '.join(AUTHORS_SUFFIXES)}")


def _from_json(path: Path) -> Siren:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        meta = data["meta"]
        per_layer_w0 = [float(layer["w0"]) for layer in data["layers"]]
        config = SirenConfig(
            in_dim=int(meta["in_dim"]),
            hidden_dim=int(meta["hidden_dim"]),
            hidden_layers=int(meta["hidden_layers"]),
            out_dim=int(meta["out_dim"]),
            w0=float(meta.get("w0", per_layer_w0[0])),
            w0_hidden=float(meta.get("w0_hidden", per_layer_w0[-1])),
            skip_in=tuple(int(i) for i in meta.get("skip_in", ())),
        )
        state = {}
        for i, layer in enumerate(data["layers"]):
            state[f"layers.{i}.linear.weight"] = torch.tensor(layer["weight"], dtype=torch.float32)
            state[f"layers.{i}.linear.bias"] = torch.tensor(layer["bias"], dtype=torch.float32)
        state["final.weight"] = torch.tensor(data["final"]["weight"], dtype=torch.float32)
        state["final.bias"] = torch.tensor(data["final"]["bias"], dtype=torch.float32)
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise GenieInputError(f"not a GENIE model JSON export ({type(exc).__name__}: {exc}): {path}") from exc
    if any(abs(w - (config.w0 if i == 0 else config.w0_hidden)) > 0 for i, w in enumerate(per_layer_w0)):
        raise GenieInputError(f"per-layer w0 values {per_layer_w0} differ from meta's w0/w0_hidden: {path}")
    return _build(config, state, path)


def _from_state_dict(path: Path) -> Siren:
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises UnpicklingError, RuntimeError, EOFError...
        raise GenieInputError(f"not a PyTorch state dict that loads with weights_only=True: {path}") from exc
    if isinstance(state, dict) and "state_dict" in state and isinstance(state["state_dict"], dict):
        state = state["state_dict"]
    if not isinstance(state, dict) or "final.weight" not in state:
        raise GenieInputError(f"state dict has no 'final.weight': not a GENIE SIREN: {path}")
    layer_ids = sorted({int(k.split(".")[1]) for k in state if k.startswith("layers.")})
    first = state["layers.0.linear.weight"]
    hidden, in_dim = int(first.shape[0]), int(first.shape[1])
    skip = tuple(i for i in layer_ids if i > 0 and state[f"layers.{i}.linear.weight"].shape[1] == hidden + in_dim)
    # The authors' code fixes w0 = w0_hidden = 30; the state dict does not store it.
    config = SirenConfig(
        in_dim=in_dim,
        hidden_dim=hidden,
        hidden_layers=len(layer_ids),
        out_dim=int(state["final.weight"].shape[0]),
        skip_in=skip,
    )
    return _build(config, {k: v.float() for k, v in state.items()}, path)


def _build(config: SirenConfig, state: dict[str, torch.Tensor], path: Path) -> Siren:
    model = Siren(config)
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        first_line = str(exc).splitlines()[0]
        raise GenieInputError(f"weights do not match the architecture in {path}: {first_line}") from exc
    return model.eval()
