"""Penultimate features H (N x D, or N x (D + 1) with the bias column) of a model."""

from __future__ import annotations

import hashlib

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.model import model_device

DEFAULT_CHUNK = 65536


def last_layer(model: nn.Module) -> nn.Linear:
    """Return the model's linear output layer ``model.final``; raise if it has none.

    Every :class:`~genie_inr.model.LastLayerModel` has one; wrap any other module with
    :func:`genie_inr.model.wrap`.
    """
    final = getattr(model, "final", None)
    if not isinstance(final, nn.Linear):
        raise GenieInputError(
            "the model has no linear last layer 'final': wrap it with genie_inr.wrap(model, last_layer=...)"
        )
    return final


def feature_dim(model: nn.Module, bias: bool = True) -> int:
    """Return the number of columns of H: the feature width D, plus one with the bias column."""
    return last_layer(model).in_features + (1 if bias else 0)


@torch.no_grad()
def feature_matrix(
    model: nn.Module, X: ArrayLike, bias: bool = True, chunk_size: int = DEFAULT_CHUNK, order: str = "C"
) -> NDArray[np.float64]:
    """Return the features H (N, D) of ``model`` at points X (N, 3), as float64.

    With ``bias=True`` a constant column of ones is appended (N, D + 1), because the last
    layer's bias is a parameter of the edit too: then f(x) = [h(x); 1] . [w; b] exactly.
    ``order="F"`` stores H column-major, which makes H^T y about twice as fast.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    D = feature_dim(model, bias)
    H = np.empty((len(P), D), dtype=np.float64, order=order)  # type: ignore[call-overload]
    for start in range(0, len(P), chunk_size):
        xb = torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])).to(device)
        h = model.features(xb).double().cpu().numpy()  # type: ignore[operator]
        H[start : start + len(h), : h.shape[1]] = h
    if bias:
        H[:, -1] = 1.0
    return H


def head_parameters(model: nn.Module, head: int, bias: bool = True) -> NDArray[np.float64]:
    """Return head ``head``'s last-layer parameters as float64: [w; b] (D + 1,) or w (D,)."""
    final = last_layer(model)
    w = final.weight[head].detach().double().cpu().numpy()
    if not bias:
        return w
    b = final.bias[head].detach().double().cpu().numpy()
    return np.concatenate([w, [float(b)]])


def trunk_fingerprint(model: nn.Module) -> str:
    """Return a SHA-256 of every parameter except the last layer's: features depend on nothing else.

    Two models with the same fingerprint have identical features, so a Gram or a factorization
    computed for one serves the other (an edited checkpoint keeps its trunk's fingerprint).
    """
    final = last_layer(model)
    prefix = next(name for name, module in model.named_modules() if module is final) + "."
    digest = hashlib.sha256()
    for name, tensor in sorted(model.state_dict().items()):
        if name.startswith(prefix):
            continue
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return digest.hexdigest()
