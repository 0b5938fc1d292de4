"""Checkpoints: one ``.safetensors`` file with the weights and JSON metadata; no pickle.

Metadata keys (all strings, JSON where structured):

- ``format``: ``"genie-inr-checkpoint"``; ``format_version``: ``"1"``
- ``architecture``: the model's config (``config.to_dict()``), whose ``name`` (``siren``, ``relu-pe``,
  ``deepsdf``) picks the class on loading; a DeepSDF decoder's latent code is the tensor ``latent``
- ``normalization``: the transform from the original frame (``Normalization.to_dict``)
- ``head_names``: list of K names, one per head
- ``training``: the training configuration and figures, free-form JSON
- ``package_version``: the genie-inr version that wrote the file
- ``edits``: list of the closed-form edits applied since training (target, sampling, ridge,
  diagnostics), oldest first; absent in files written before any edit
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path
from genie_inr.model import LastLayerModel, architecture_from_dict, build_model
from genie_inr.shapes import Normalization

FORMAT = "genie-inr-checkpoint"
FORMAT_VERSION = "1"


@dataclass
class Checkpoint:
    """A model with everything needed to use it in its original frame."""

    model: LastLayerModel
    normalization: Normalization = field(default_factory=Normalization.identity)
    head_names: list[str] = field(default_factory=list)
    training: dict[str, Any] = field(default_factory=dict)
    package_version: str = ""
    edits: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.head_names:
            self.head_names = [f"head{k}" for k in range(self.model.num_heads)]
        if len(self.head_names) != self.model.num_heads:
            raise ValueError(f"{len(self.head_names)} head names for {self.model.num_heads} heads")


def _package_version() -> str:
    from genie_inr import __version__

    return __version__


def save_checkpoint(path: str | os.PathLike[str], checkpoint: Checkpoint) -> Path:
    """Write the checkpoint atomically (temporary file, then rename). Return the path."""
    out = Path(path)
    if out.suffix != ".safetensors":
        raise GenieInputError(f"checkpoint path must end in .safetensors, got {out.name}")
    config = getattr(checkpoint.model, "config", None)
    if config is None or not hasattr(config, "to_dict"):
        raise GenieInputError(
            f"a {type(checkpoint.model).__name__} has no built-in architecture to record: only siren, relu-pe and "
            "deepsdf models are saved as genie-inr checkpoints (save a wrapped model's state_dict with torch)"
        )
    tensors = {k: v.detach().cpu().contiguous() for k, v in checkpoint.model.state_dict().items()}
    metadata = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "architecture": json.dumps(config.to_dict()),
        "normalization": json.dumps(checkpoint.normalization.to_dict()),
        "head_names": json.dumps(checkpoint.head_names),
        "training": json.dumps(checkpoint.training),
        "package_version": checkpoint.package_version or _package_version(),
        "edits": json.dumps(checkpoint.edits),
    }
    with atomic_output_path(out) as tmp:
        save_file(tensors, str(tmp), metadata=metadata)
    return out


def load_checkpoint(path: str | os.PathLike[str], device: str | torch.device = "cpu") -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`; the model is put on ``device``.

    Raises
    ------
    GenieInputError
        If the file is missing, unreadable, or not a genie-inr checkpoint.
    """
    p = Path(path)
    if not p.is_file():
        raise GenieInputError(f"checkpoint file not found: {p}")
    try:
        from safetensors import safe_open

        with safe_open(str(p), framework="pt") as handle:
            metadata = handle.metadata() or {}
        tensors = load_file(str(p))
    except (SafetensorError, OSError, ValueError, RuntimeError) as exc:
        raise GenieInputError(f"not a genie-inr checkpoint (unreadable safetensors): {p}") from exc
    if metadata.get("format") != FORMAT:
        raise GenieInputError(f"not a genie-inr checkpoint (no genie-inr metadata): {p}")
    if metadata.get("format_version") != FORMAT_VERSION:
        raise GenieInputError(f"unsupported checkpoint format version {metadata.get('format_version')!r}: {p}")
    try:
        model = build_model(architecture_from_dict(json.loads(metadata["architecture"])))
        model.load_state_dict(tensors, strict=True)
        normalization = Normalization.from_dict(json.loads(metadata["normalization"]))
        head_names = list(json.loads(metadata["head_names"]))
        training = dict(json.loads(metadata.get("training", "{}")))
        edits = list(json.loads(metadata.get("edits", "[]")))
    except (KeyError, TypeError, ValueError, RuntimeError, AssertionError) as exc:
        raise GenieInputError(f"corrupt genie-inr checkpoint {p}: {exc}") from exc
    model.to(device).eval()
    return Checkpoint(model, normalization, head_names, training, metadata.get("package_version", ""), edits)
