"""Batched, memory-bounded evaluation of a model at many points."""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.model.last_layer import EditableModel


def model_device(model: nn.Module | EditableModel) -> torch.device:
    """Return the device the model's parameters live on."""
    return next(model.parameters()).device


@torch.no_grad()
def evaluate_sdf(model: nn.Module | EditableModel, X: ArrayLike, batch_size: int = 65536) -> NDArray[np.float64]:
    """Return the model's output at points X (n, 3) as an (n, K) float64 array.

    Points go through the model in batches of ``batch_size`` on the model's device, so
    memory is bounded by the batch size, not by n.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    out = []
    for start in range(0, len(P), batch_size):
        xb = torch.from_numpy(np.ascontiguousarray(P[start : start + batch_size])).to(device)
        out.append(model(xb).double().cpu().numpy())
    if not out:
        return np.zeros((0, 1))
    return np.concatenate(out, axis=0)
