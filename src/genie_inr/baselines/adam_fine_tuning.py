"""Gradient-descent fine-tuning baselines: Adam on the last layer, or on every parameter.

- :func:`fine_tune_last_layer_loop` is last-layer fine-tuning as a training loop runs it: the
  trunk is frozen and run forward at every step, and Adam moves the head's [w; b] to minimize
  mean_i (f(x_i) - z_i)^2. GD-SDF(last) fits the target's SDF at the edit samples; GD-BS(last)
  the boundary-sensitivity values at surface points.
- :func:`fine_tune_last_layer` runs the same Adam iterates on features H computed once
  (mean_i ((H dtheta)_i - y_i)^2 with y = z - H theta_0; Adam is invariant to the shift theta_0):
  the fastest gradient baseline we know, possible only because the problem is linear in [w; b].
- :func:`fine_tune_all_parameters` minimizes mean_i (f_theta(x_i) - z_i)^2 over every parameter of
  a copy of the model, at fixed points x_i (GD-BS(all): surface points, z_i = f(x_i) + the change).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray

from genie_inr.baselines.defaults import DEFAULT_STEPS
from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, last_layer, model_device


@dataclass(frozen=True)
class LastLayerFit:
    """The last-layer change found by Adam and its final objective."""

    delta: NDArray[np.float64]
    """(D + 1,) dtheta."""
    final_loss: float
    """mean squared residual after the last step."""
    learning_rate: float


@dataclass(frozen=True)
class NetworkFit:
    """A fine-tuned copy of the model and its final objective."""

    model: EditableModel
    final_loss: float
    learning_rate: float


def _check(steps: int, learning_rate: float) -> None:
    if steps < 1:
        raise GenieInputError(f"need at least one Adam step, got {steps}")
    if not learning_rate > 0:
        raise GenieInputError(f"the learning rate must be > 0, got {learning_rate}")


@dataclass(frozen=True)
class PointValues:
    """What a fine-tuning fits: the wanted values of one head at fixed points, checked when made.

    Examples
    --------
    >>> PointValues(np.zeros((4, 3)), np.zeros(4), head=1).points.dtype
    dtype('float32')
    """

    points: NDArray[np.floating[Any]]
    """(M, 3) fixed points (stored as float32)."""
    values: NDArray[np.floating[Any]]
    """(M,) the wanted values of head ``head`` there (stored as float32)."""
    head: int = 0

    def __post_init__(self) -> None:
        P = np.asarray(self.points, dtype=np.float32)
        z = np.asarray(self.values, dtype=np.float32)
        if P.ndim != 2 or P.shape[1] != 3 or z.shape != (len(P),):
            raise GenieInputError(f"points {P.shape} and values {z.shape} do not match")
        object.__setattr__(self, "points", P)
        object.__setattr__(self, "values", z)

    def tensors(self, device: torch.device) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the points (M, 3) and values (M,) as float32 tensors on ``device``."""
        return torch.from_numpy(self.points).to(device), torch.from_numpy(self.values).to(device)


def fine_tune_last_layer(
    H: torch.Tensor, y: torch.Tensor, learning_rate: float, steps: int = DEFAULT_STEPS
) -> LastLayerFit:
    """Return the dtheta (D + 1,) that ``steps`` full-batch Adam steps find for mean((H dtheta - y)^2).

    Parameters
    ----------
    H : (N, D + 1) features [h(x); 1] on the device the loop should run on.
    y : (N,) the wanted SDF change, same device and dtype.
    learning_rate, steps : Adam's step size and the number of steps.

    Examples
    --------
    >>> H = torch.eye(3)
    >>> fit = fine_tune_last_layer(H, torch.tensor([0.1, -0.2, 0.3]), learning_rate=1e-2, steps=300)
    >>> bool(np.allclose(fit.delta, [0.1, -0.2, 0.3], atol=1e-3))
    True
    """
    _check(steps, learning_rate)
    if H.ndim != 2 or y.shape != (H.shape[0],):
        raise GenieInputError(f"features {tuple(H.shape)} and residual {tuple(y.shape)} do not match")
    delta = torch.zeros(H.shape[1], dtype=H.dtype, device=H.device, requires_grad=True)
    optimizer = torch.optim.Adam([delta], lr=learning_rate)
    for _ in range(steps):
        optimizer.zero_grad(set_to_none=True)
        loss = torch.mean((H @ delta - y) ** 2)
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        final = float(torch.mean((H @ delta - y) ** 2))
    return LastLayerFit(delta.detach().double().cpu().numpy(), final, learning_rate)


def fine_tune_last_layer_loop(
    model: EditableModel, target: PointValues, learning_rate: float, steps: int = DEFAULT_STEPS
) -> LastLayerFit:
    """Return the change of head ``head``'s [w; b] after ``steps`` Adam steps on mean((f(X) - z)^2), trunk frozen.

    Every step evaluates the frozen trunk's features h(X) (no autograd graph through it) and the
    head's output h(X) w + b, as a fine-tuning loop with only the last layer trainable does; the
    model is not modified. The iterates are those of :func:`fine_tune_last_layer` on
    H = [h(X); 1] and y = z - H theta_0, up to float32 rounding.

    Parameters
    ----------
    model : a model with ``features(x)`` and a linear ``final`` layer.
    target : the points and the wanted values of head ``target.head`` there.
    learning_rate, steps : Adam's step size and the number of steps.
    """
    _check(steps, learning_rate)
    x, t = target.tensors(model_device(model))
    head = target.head
    final = last_layer(model)
    w0 = final.weight[head].detach().clone()
    b0 = final.bias[head].detach().clone()
    w = w0.clone().requires_grad_(True)
    b = b0.clone().requires_grad_(True)
    optimizer = torch.optim.Adam([w, b], lr=learning_rate)
    for _ in range(steps):
        optimizer.zero_grad(set_to_none=True)
        with torch.no_grad():
            h = model.features(x)
        loss = torch.mean((h @ w + b - t) ** 2)
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        final_loss = float(torch.mean((model.features(x) @ w + b - t) ** 2))
        delta = torch.cat([w - w0, (b - b0).reshape(1)])
    return LastLayerFit(delta.double().cpu().numpy(), final_loss, learning_rate)


def fine_tune_all_parameters(
    model: EditableModel, target: PointValues, learning_rate: float, steps: int = DEFAULT_STEPS
) -> NetworkFit:
    """Return a copy of ``model`` after ``steps`` Adam steps on every parameter for mean((f(X) - z)^2).

    Parameters
    ----------
    model : the SIREN; it is not modified.
    target : the fixed points and the wanted values of head ``target.head`` there.
    learning_rate, steps : Adam's step size and the step count.
    """
    _check(steps, learning_rate)
    x, t = target.tensors(model_device(model))
    head = target.head
    tuned = copy.deepcopy(model)
    optimizer = torch.optim.Adam(tuned.parameters(), lr=learning_rate)
    for _ in range(steps):
        optimizer.zero_grad(set_to_none=True)
        loss = torch.mean((tuned(x)[:, head] - t) ** 2)
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        final = float(torch.mean((tuned(x)[:, head] - t) ** 2))
    return NetworkFit(tuned, final, learning_rate)
