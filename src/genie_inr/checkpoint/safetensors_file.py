"""Checkpoints: one ``.safetensors`` file with the weights and JSON metadata; no pickle.

Metadata keys (all strings, JSON where structured):

- ``format``: ``"genie-inr-checkpoint"``; ``format_version``: ``"1"``
- ``architecture``: the model's config (``config.to_dict()``), whose ``name`` (``siren``, ``relu-pe``,
  ``deepsdf``) picks the class on loading; a DeepSDF decoder's latent code is the tensor ``latent``
- ``normalization``: the transform from the original frame (``Normalization.to_dict``)
- ``head_names``: list of K names, one per head
- ``training``: the training configuration and figures, free-form JSON
- ``package_version``: the genie-inr version that wrote the file (:data:`genie_inr.version.__version__`)
- ``edits``: list of the closed-form edits applied since training (target, sampling, ridge,
  diagnostics), oldest first; absent in files written before any edit
- ``lift``: only in a lifted model's checkpoint, its partition ``{"functions_per_axis": m, "degree": d}``;
  ``architecture`` is then the base model's and the tensors are the lifted model's state dict
  (:mod:`genie_inr.lift.lifted_checkpoint`)

The JSON values are strict JSON (:func:`genie_inr.io.json_text`): a NaN or infinite number, such as the
condition number of a singular Gram in an edit's diagnostics, is written ``null`` with a companion field
``<key>_nonfinite`` (``"nan"``, ``"inf"``, ``"-inf"``), and :func:`load_checkpoint` puts it back.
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

from genie_inr.checkpoint.safetensors_header import FLOAT_DTYPES, read_safetensors_header
from genie_inr.devices import compute_device
from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path, file_sha256, json_text, require_regular_file, restore_nonfinite
from genie_inr.lift import lifted_checkpoint
from genie_inr.model import (
    LastLayerModel,
    architecture_from_dict,
    build_model,
    check_state_shapes,
    expected_state_shapes,
)
from genie_inr.shapes import Normalization
from genie_inr.version import __version__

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
    """The genie-inr version that wrote the file this checkpoint was loaded from ("" for a new one).

    :func:`save_checkpoint` records the running version whatever this holds, so a file's version is its writer's."""
    edits: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.head_names:
            self.head_names = [f"head{k}" for k in range(self.model.num_heads)]
        if len(self.head_names) != self.model.num_heads:
            raise ValueError(f"{len(self.head_names)} head names for {self.model.num_heads} heads")


def save_checkpoint(path: str | os.PathLike[str], checkpoint: Checkpoint) -> Path:
    """Write the checkpoint atomically (temporary file, then rename). Return the path."""
    return save_checkpoint_with_sha256(path, checkpoint)[0]


def save_checkpoint_with_sha256(path: str | os.PathLike[str], checkpoint: Checkpoint) -> tuple[Path, str]:
    """Write the checkpoint atomically; return the path and the SHA-256 of the bytes written.

    The hash is taken of the file before it is renamed into place, so a record that quotes it
    describes this checkpoint even if another process replaces ``path`` afterwards.

    Raises
    ------
    GenieInputError
        If the path does not end in .safetensors, the model has no built-in architecture, or a weight
        is NaN or infinite (nothing is written then).
    """
    out = Path(path)
    if out.suffix.lower() != ".safetensors":
        raise GenieInputError(f"checkpoint path must end in .safetensors, got {out.name}")
    lifted = lifted_checkpoint.lift_record(checkpoint.model)
    config = getattr(lifted_checkpoint.recorded_architecture_model(checkpoint.model), "config", None)
    if config is None or not hasattr(config, "to_dict"):
        raise GenieInputError(
            f"a {type(checkpoint.model).__name__} has no built-in architecture to record: only siren, relu-pe and "
            "deepsdf models are saved as genie-inr checkpoints (save a wrapped model's state_dict with torch)"
        )
    tensors = {k: v.detach().cpu().contiguous() for k, v in checkpoint.model.state_dict().items()}
    check_finite_tensors(tensors, f"the checkpoint to write to {out}")
    metadata = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "architecture": json_text(config.to_dict(), indent=None),
        "normalization": json_text(checkpoint.normalization.to_dict(), indent=None),
        "head_names": json_text(checkpoint.head_names, indent=None),
        "training": json_text(checkpoint.training, indent=None),
        "package_version": __version__,
        "edits": json_text(checkpoint.edits, indent=None),
    }
    if lifted is not None:
        metadata[lifted_checkpoint.LIFT_METADATA_KEY] = json_text(lifted, indent=None)
    with atomic_output_path(out) as tmp:
        save_file(tensors, str(tmp), metadata=metadata)
        digest = file_sha256(tmp)
    return out, digest


def check_finite_tensors(tensors: dict[str, torch.Tensor], what: str) -> None:
    """Raise GenieInputError naming the first tensor that holds a NaN or infinite value."""
    for name, t in tensors.items():
        if t.is_floating_point() and not bool(torch.isfinite(t).all()):
            bad = int((~torch.isfinite(t)).sum())
            raise GenieInputError(f"{what}: tensor '{name}' holds {bad} NaN or infinite values")


def load_checkpoint(path: str | os.PathLike[str], device: str | torch.device = "cpu") -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`; the model is put on ``device``.

    The architecture in the metadata is checked against the tensor shapes in the file's header
    before any network is built, so memory and time stay bounded by the file's size; then every
    weight must be finite, the normalization valid and the head names one string per head.

    Raises
    ------
    GenieInputError
        If the file is missing, unreadable, not a regular file (a FIFO, a device, a folder), not a
        genie-inr checkpoint, or inconsistent; the message names the file and the field.
    """
    device = compute_device(device)
    p = require_regular_file(path, "checkpoint file")
    try:
        header = read_safetensors_header(p)
    except OSError as exc:
        raise GenieInputError(f"cannot read checkpoint {p}: {exc.strerror or exc}") from exc
    except GenieInputError as exc:
        raise GenieInputError(f"not a genie-inr checkpoint: {exc}") from exc
    metadata = header.metadata
    if metadata.get("format") != FORMAT:
        raise GenieInputError(f"not a genie-inr checkpoint (no genie-inr metadata): {p}")
    if metadata.get("format_version") != FORMAT_VERSION:
        raise GenieInputError(
            f"unsupported checkpoint format version {str(metadata.get('format_version'))[:20]!r}: {p}"
        )
    architecture = _metadata_json(metadata, "architecture", p, dict)
    lifted = lifted_checkpoint.LIFT_METADATA_KEY in metadata
    try:
        config = architecture_from_dict(architecture)
        if lifted:
            partition = lifted_checkpoint.partition_from_record(
                _metadata_json(metadata, lifted_checkpoint.LIFT_METADATA_KEY, p, dict)
            )
            expected = lifted_checkpoint.expected_lifted_state_shapes(config, partition, header.size_bound)
        else:
            expected = expected_state_shapes(config, header.size_bound)
    except GenieInputError as exc:
        raise GenieInputError(f"corrupt genie-inr checkpoint {p}: {exc}") from exc
    check_state_shapes(expected, header.shapes, f"checkpoint {p}")
    for name, dtype in header.dtypes.items():
        if dtype not in FLOAT_DTYPES:
            raise GenieInputError(f"checkpoint {p}: tensor '{name}' has dtype {dtype}, not floating point")
    normalization = Normalization.from_dict(_metadata_json(metadata, "normalization", p, dict))
    head_names = _metadata_json(metadata, "head_names", p, list)
    if len(head_names) != config.out_dim or not all(isinstance(n, str) for n in head_names):
        raise GenieInputError(f"checkpoint {p}: head_names must be {config.out_dim} strings, one per head")
    training = _metadata_json(metadata, "training", p, dict, "{}")
    edits = _metadata_json(metadata, "edits", p, list, "[]")
    try:
        tensors = load_file(str(p))
    except (SafetensorError, OSError, ValueError, RuntimeError) as exc:
        raise GenieInputError(f"not a genie-inr checkpoint (unreadable safetensors): {p}") from exc
    check_finite_tensors(tensors, f"checkpoint {p}")
    model = lifted_checkpoint.lifted_model_shell(config, partition) if lifted else build_model(config)
    try:
        model.load_state_dict(tensors, strict=True)
    except RuntimeError as exc:
        raise GenieInputError(f"corrupt genie-inr checkpoint {p}: {str(exc).splitlines()[0]}") from exc
    if lifted:
        lifted_checkpoint.check_partition_knots(model, f"corrupt genie-inr checkpoint {p}")
    model.to(device).eval()
    return Checkpoint(model, normalization, head_names, training, metadata.get("package_version", ""), edits)


def _metadata_json(metadata: dict[str, str], key: str, path: Path, kind: type, default: str | None = None) -> Any:
    text = metadata.get(key, default)
    if text is None:
        raise GenieInputError(f"corrupt genie-inr checkpoint {path}: metadata has no '{key}'")
    try:
        value = restore_nonfinite(json.loads(text))  # also reads the NaN and Infinity of older files
    except (ValueError, RecursionError) as exc:
        raise GenieInputError(f"corrupt genie-inr checkpoint {path}: metadata '{key}' is not JSON") from exc
    if not isinstance(value, kind):
        raise GenieInputError(f"corrupt genie-inr checkpoint {path}: metadata '{key}' must be a JSON {kind.__name__}")
    return value
