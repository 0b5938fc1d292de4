"""Penultimate features H (N x D, or N x (D + 1) with the bias column) of a model."""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.model import EditableModel, last_layer, model_device

DEFAULT_CHUNK = 65536


def feature_dim(model: nn.Module | EditableModel, bias: bool = True) -> int:
    """Return the number of columns of H: the feature width D, plus one with the bias column."""
    return last_layer(model).in_features + (1 if bias else 0)


@torch.no_grad()
def feature_matrix(
    model: EditableModel, X: ArrayLike, bias: bool = True, chunk_size: int = DEFAULT_CHUNK, order: str = "C"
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
        h = model.features(xb).double().cpu().numpy()
        H[start : start + len(h), : h.shape[1]] = h
    if bias:
        H[:, -1] = 1.0
    return H
