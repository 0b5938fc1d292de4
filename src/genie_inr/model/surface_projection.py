"""Spatial gradients of a model's SDF by autograd, and Newton projection of points onto its zero level set.

Each Newton step moves a point along the gradient onto the linearized zero level set,
x <- x - f(x) grad f(x) / |grad f(x)|^2.
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.model.evaluation import model_device
from genie_inr.model.last_layer import EditableModel


def sdf_and_gradient(
    model: EditableModel, X: ArrayLike, head: int = 0, batch_size: int = 32768
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return head ``head``'s SDF (n,) and its spatial gradient (n, 3) at points X (n, 3), by autograd."""
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    values = np.empty(len(P))
    grads = np.empty((len(P), 3))
    for start in range(0, len(P), batch_size):
        x = torch.from_numpy(np.ascontiguousarray(P[start : start + batch_size])).to(device).requires_grad_(True)
        f = model(x)[:, head]
        (g,) = torch.autograd.grad(f.sum(), x)
        values[start : start + len(x)] = f.detach().double().cpu().numpy()
        grads[start : start + len(x)] = g.double().cpu().numpy()
    return values, grads


def newton_projection(
    model: EditableModel,
    X: ArrayLike,
    head: int = 0,
    newton_steps: int = 5,
    start: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return points X (n, 3) after ``newton_steps`` Newton steps onto head ``head``'s zero level set.

    Returns the moved points (n, 3), the SDF there (n,) and its gradient there (n, 3); the caller
    decides which |f| counts as converged. ``start`` gives f and grad f at X when already known.
    """
    P = np.asarray(X, dtype=np.float64)
    f, g = sdf_and_gradient(model, P, head) if start is None else start
    for _ in range(newton_steps):
        P = P - (f / np.maximum(np.sum(g * g, axis=1), 1e-12))[:, None] * g
        f, g = sdf_and_gradient(model, P, head)
    return P, f, g
