"""Rewriting a checkpoint with changed metadata or tensors: how the crafted-checkpoint cases are made."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from safetensors import safe_open
from safetensors.torch import load_file, save_file


def rewrite(path: Path, out: Path, tensors=None, **metadata_changes) -> Path:
    """Write ``path`` to ``out`` with ``tensors`` and its metadata fields changed (to a value, or by a function)."""
    with safe_open(str(path), framework="pt") as handle:
        metadata = dict(handle.metadata())
    for key, change in metadata_changes.items():
        metadata[key] = change(json.loads(metadata[key])) if callable(change) else change
        metadata[key] = metadata[key] if isinstance(metadata[key], str) else json.dumps(metadata[key])
    save_file(tensors if tensors is not None else load_file(str(path)), str(out), metadata=metadata)
    return out


def architecture(**fields) -> Callable[[dict[str, Any]], dict[str, Any]]:
    """Return a change of the ``architecture`` metadata that sets ``fields``, for :func:`rewrite`."""
    return lambda a: {**a, **fields}
