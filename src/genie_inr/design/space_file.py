"""Design spaces on disk: one ``.safetensors`` file with the basis, spectrum, scaling and the trunk's fingerprint.

Tensors (float64): ``eigenvalues`` (D,), ``vectors`` V_k (D, k), ``basis`` B = V_k S (D, k) and
``scaling`` diag(S) (k,). Metadata (strings): ``format`` (``genie-inr-design-space``),
``format_version``, ``head``, ``k``, ``num_points``, ``sampling``, ``seed``, ``bias``, ``trunk`` (the
SHA-256 of :func:`genie_inr.model.trunk_fingerprint`) and ``head_explained_fraction``. The model
itself is not stored: loading needs it, and refuses a model with another trunk.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import save_file

from genie_inr.checkpoint import Checkpoint
from genie_inr.design.space import DesignSpace, SpaceBasis
from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path
from genie_inr.model import EditableModel

FORMAT = "genie-inr-design-space"
FORMAT_VERSION = "1"


def save_design_space(path: str | os.PathLike[str], space: DesignSpace) -> Path:
    """Write the space's basis atomically to ``path`` (.safetensors); return the path."""
    out = Path(path)
    if out.suffix != ".safetensors":
        raise GenieInputError(f"design space path must end in .safetensors, got {out.name}")
    b = space.spec
    tensors = {
        "eigenvalues": torch.from_numpy(np.ascontiguousarray(b.eigenvalues)),
        "vectors": torch.from_numpy(np.ascontiguousarray(b.vectors)),
        "basis": torch.from_numpy(np.ascontiguousarray(b.basis)),
        "scaling": torch.from_numpy(np.ascontiguousarray(b.scaling)),
    }
    metadata = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "head": str(space.head),
        "k": str(b.k),
        "num_points": str(b.num_points),
        "sampling": b.sampling,
        "seed": str(b.seed),
        "bias": "1" if b.bias else "0",
        "trunk": b.trunk,
        "head_explained_fraction": repr(b.head_explained_fraction),
    }
    with atomic_output_path(out) as tmp:
        save_file(tensors, str(tmp), metadata=metadata)
    return out


def load_design_space(
    path: str | os.PathLike[str], model: Checkpoint | EditableModel, head: int | None = None
) -> DesignSpace:
    """Read a space written by :func:`save_design_space` for ``model`` (same trunk); head defaults to the stored one.

    Raises
    ------
    GenieInputError
        If the file is missing or not a design space, or the model's trunk is not the one the
        space was computed for.
    """
    p = Path(path)
    if not p.is_file():
        raise GenieInputError(f"design space file not found: {p}")
    try:
        with safe_open(str(p), framework="pt") as handle:
            metadata = handle.metadata() or {}
            tensors = {name: handle.get_tensor(name) for name in handle.keys()}  # noqa: SIM118
    except (SafetensorError, OSError, ValueError, RuntimeError) as exc:
        raise GenieInputError(f"not a genie-inr design space (unreadable safetensors): {p}") from exc
    if metadata.get("format") != FORMAT:
        raise GenieInputError(f"not a genie-inr design space (no design-space metadata): {p}")
    if metadata.get("format_version") != FORMAT_VERSION:
        raise GenieInputError(f"unsupported design space format version {metadata.get('format_version')!r}: {p}")
    try:
        basis = SpaceBasis(
            eigenvalues=tensors["eigenvalues"].double().numpy(),
            vectors=tensors["vectors"].double().numpy(),
            basis=tensors["basis"].double().numpy(),
            num_points=int(metadata["num_points"]),
            sampling=metadata["sampling"],
            seed=int(metadata["seed"]),
            bias=metadata["bias"] == "1",
            trunk=metadata["trunk"],
            head_explained_fraction=float(metadata["head_explained_fraction"]),
        )
        stored_head = int(metadata["head"])
    except (KeyError, ValueError) as exc:
        raise GenieInputError(f"corrupt genie-inr design space {p}: {exc}") from exc
    return DesignSpace(model, stored_head if head is None else head, basis=basis)
