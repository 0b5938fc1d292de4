"""Penultimate features H (N x D, or N x (D + 1) with the bias column) of a model."""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.distributed import ProcessGroup
from genie_inr.model import EditableModel, last_layer, model_device

DEFAULT_CHUNK = 65536


def feature_dim(model: nn.Module | EditableModel, bias: bool = True) -> int:
    """Return the number of columns of H: the feature width D, plus one with the bias column."""
    return last_layer(model).in_features + (1 if bias else 0)


@torch.no_grad()
def feature_tensor(
    model: EditableModel, X: ArrayLike, bias: bool = True, chunk_size: int = DEFAULT_CHUNK
) -> torch.Tensor:
    """Return the features H (N, D[+1]) at points X (N, 3) as a float64 tensor on the model's device.

    This is the device-resident form of :func:`feature_matrix`: on CUDA nothing is copied to the host.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    D = feature_dim(model, bias)
    H = torch.empty((len(P), D), dtype=torch.float64, device=device)
    for start in range(0, len(P), chunk_size):
        xb = torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])).to(device)
        h = model.features(xb)
        H[start : start + len(h), : h.shape[1]] = h.double()
    if bias:
        H[:, -1] = 1.0
    return H


@torch.no_grad()
def feature_matrix(
    model: EditableModel,
    X: ArrayLike,
    bias: bool = True,
    chunk_size: int = DEFAULT_CHUNK,
    order: str = "C",
    group: ProcessGroup | None = None,
) -> NDArray[np.float64]:
    """Return the features H (N, D) of ``model`` at points X (N, 3), as float64.

    With ``bias=True`` a constant column of ones is appended (N, D + 1), because the last
    layer's bias is a parameter of the edit too: then f(x) = [h(x); 1] . [w; b] exactly.
    ``order="F"`` stores H column-major, which makes H^T y about twice as fast.

    With a distributed ``group`` (every rank passing the same X), rank r evaluates the chunks
    r, r + W, ... of ``chunk_size`` rows and the rows are summed over the ranks: each row is
    computed on one rank only and the others add exact zeros, so H is bit-identical to a single
    process's and every rank holds all of it.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    D = feature_dim(model, bias)
    distributed = group is not None and group.distributed
    allocate = np.zeros if distributed else np.empty
    H = allocate((len(P), D), dtype=np.float64, order=order)  # type: ignore[call-overload]
    starts = range(0, len(P), chunk_size)
    mine = group.owned_chunks(len(starts)) if distributed and group is not None else range(len(starts))
    for i in mine:
        start = starts[i]
        xb = torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])).to(device)
        h = model.features(xb).double().cpu().numpy()
        H[start : start + len(h), : h.shape[1]] = h
    if distributed and group is not None:
        H = np.asarray(group.sum(H), order="F" if order == "F" else "C")
    if bias:
        H[:, -1] = 1.0
    return H
