"""Design spaces on disk: one ``.safetensors`` file with the basis, spectrum, scaling and the trunk's fingerprint.

Tensors (float64): ``eigenvalues`` (D,), ``vectors`` V_k (D, k), ``basis`` B = V_k S (D, k) and
``scaling`` diag(S) (k,). Metadata (strings): ``format`` (``genie-inr-design-space``),
``format_version``, ``head``, ``k``, ``num_points``, ``sampling``, ``seed``, ``bias``, ``trunk`` (the
SHA-256 of :func:`genie_inr.model.trunk_fingerprint`) and ``head_explained_fraction``. The model
itself is not stored: loading needs it, and refuses a model with another trunk.

Loading checks a file like a checkpoint, against what :func:`save_design_space` writes and against
the model: the header first (exactly these four tensors, float64, shapes (D,), (D, k), (D, k), (k,)
with D the model's feature dimension (+1 with the bias) and k the metadata's, k >= 1), exactly
these metadata fields, integers written as integers and the stored head one of the model's heads;
then the values (:func:`genie_inr.design.space.check_space_basis`: finite, orthonormal modes, B =
V_k S, positive counts, fractions in [0, 1]) and the stored scaling = ||B_j||. Any failure is a
:class:`~genie_inr.errors.GenieInputError` naming the file and the field.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import save_file

from genie_inr.checkpoint import Checkpoint, read_safetensors_header
from genie_inr.design.space import SCALING_TOLERANCE, DesignSpace, SpaceBasis, require_same_trunk
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_dim
from genie_inr.io import atomic_output_path, require_regular_file
from genie_inr.model import EditableModel, check_head

FORMAT = "genie-inr-design-space"
FORMAT_VERSION = "1"
#: The tensors of a design-space file, all float64 (safetensors ``F64``).
TENSORS = ("eigenvalues", "vectors", "basis", "scaling")
#: The metadata fields :func:`save_design_space` writes, no more and no fewer.
METADATA = (
    "format",
    "format_version",
    "head",
    "k",
    "num_points",
    "sampling",
    "seed",
    "bias",
    "trunk",
    "head_explained_fraction",
)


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
        If the file is missing, not a regular file (a FIFO, a device, a folder) or not a design space,
        holds anything a written space would not (see the module docstring), or does not fit ``model``:
        another trunk, another feature dimension, a stored head the model does not have. The message
        names the file and the field.
    """
    p = require_regular_file(path, "design space file")
    try:
        header = read_safetensors_header(p)
    except OSError as exc:
        raise GenieInputError(f"cannot read design space {p}: {exc.strerror or exc}") from exc
    except GenieInputError as exc:
        raise GenieInputError(f"not a genie-inr design space: {exc}") from exc
    metadata = header.metadata
    if metadata.get("format") != FORMAT:
        raise GenieInputError(f"not a genie-inr design space (no design-space metadata): {p}")
    if metadata.get("format_version") != FORMAT_VERSION:
        raise GenieInputError(
            f"unsupported design space format version {str(metadata.get('format_version'))[:20]!r}: {p}"
        )
    net = model.model if isinstance(model, Checkpoint) else model
    try:
        bias, stored_head = _check_header(metadata, header.dtypes, header.shapes, net)
    except GenieInputError as exc:
        raise GenieInputError(f"design space {p}: {exc}") from exc
    try:
        with safe_open(str(p), framework="pt") as handle:
            arrays = {name: handle.get_tensor(name).numpy() for name in TENSORS}
    except (SafetensorError, OSError, ValueError, RuntimeError) as exc:
        raise GenieInputError(f"not a genie-inr design space (unreadable safetensors): {p}") from exc
    try:
        basis = SpaceBasis(
            eigenvalues=arrays["eigenvalues"],
            vectors=arrays["vectors"],
            basis=arrays["basis"],
            num_points=_integer(metadata, "num_points"),
            sampling=metadata["sampling"],
            seed=_integer(metadata, "seed"),
            bias=bias,
            trunk=metadata["trunk"],
            head_explained_fraction=_real(metadata, "head_explained_fraction"),
        )
        stored = arrays["scaling"]
        if not (np.all(np.isfinite(stored)) and np.allclose(stored, basis.scaling, rtol=SCALING_TOLERANCE, atol=0.0)):
            raise GenieInputError("scaling is not the norms of the basis columns")
        return DesignSpace(model, stored_head if head is None else head, basis=basis)
    except GenieInputError as exc:
        raise GenieInputError(f"design space {p}: {exc}") from exc


def _integer(metadata: dict[str, str], key: str) -> int:
    """The integer a metadata field holds, written as ``str(int)`` writes it (at most 40 digits)."""
    text = metadata[key]
    if not (re.fullmatch(r"-?[0-9]{1,40}", text) and str(int(text)) == text):
        raise GenieInputError(f"{key} must be an integer, got {text[:40]!r}")
    return int(text)


def _real(metadata: dict[str, str], key: str) -> float:
    """The finite number a metadata field holds."""
    text = metadata[key]
    try:
        value = float(text) if len(text) <= 40 else float("nan")
    except ValueError:
        value = float("nan")
    if not np.isfinite(value):
        raise GenieInputError(f"{key} must be a finite number, got {text[:40]!r}")
    return value


def _check_header(
    metadata: dict[str, str], dtypes: dict[str, str], shapes: dict[str, tuple[int, ...]], net: EditableModel
) -> tuple[bool, int]:
    """Check the fields, dtypes and shapes against a written file and ``net``; return (bias, stored head)."""
    missing = [key for key in METADATA if key not in metadata]
    unknown = sorted(key for key in metadata if key not in METADATA)
    if missing:
        raise GenieInputError(f"metadata field {missing[0]} is missing")
    if unknown:
        raise GenieInputError(f"unknown metadata field {unknown[0][:40]!r}")
    if metadata["bias"] not in ("0", "1"):
        raise GenieInputError(f"bias must be 0 or 1, got {metadata['bias'][:20]!r}")
    bias = metadata["bias"] == "1"
    head = _integer(metadata, "head")
    try:
        check_head(net, head)
    except GenieInputError as exc:
        raise GenieInputError(f"stored {exc}") from None
    require_same_trunk(metadata["trunk"], net)
    k = _integer(metadata, "k")
    D = feature_dim(net, bias)
    if not 1 <= k <= D:
        raise GenieInputError(f"k must be in 1..{D} (the model's feature dimension{' + 1' if bias else ''}), got {k}")
    for name in TENSORS:
        if name not in dtypes:
            raise GenieInputError(f"tensor {name} is missing")
    extra = sorted(name for name in dtypes if name not in TENSORS)
    if extra:
        raise GenieInputError(f"unknown tensor {extra[0][:40]!r}")
    expected = {"eigenvalues": (D,), "vectors": (D, k), "basis": (D, k), "scaling": (k,)}
    for name in TENSORS:
        if dtypes[name] != "F64":
            raise GenieInputError(f"tensor {name} has dtype {dtypes[name]}; a design space stores float64 (F64)")
        if shapes[name] != expected[name]:
            raise GenieInputError(
                f"tensor {name} has shape {list(shapes[name])[:4]}, expected {list(expected[name])} for k = {k} and "
                f"this model's D = {D}"
            )
    return bias, head
