"""The edit methods of the paper's comparison (Sec. 4.6, Table 4), each end to end from a model and a target.

Every method edits head ``head`` of the same model toward the same target, from the same sample
points X (n, 3) and the target's SDF values there (the shared input). Each does all its own work:

- ``genie``: features H at X, Gram, eigendecomposition, and the ridge solve of y = sdf_target - f
  (:class:`genie_inr.edit.EditSession`, nothing cached).
- ``bs-last``: surface points (Newton projection of X), closest-point queries to the target,
  features there, and the Tikhonov-regularized boundary-sensitivity solve.
- ``gd-sdf-last``: Adam on the last layer for the SDF MSE to the target at X, as a fine-tuning loop:
  the frozen trunk runs forward at every step (the paper's protocol, as far as its timings tell).
- ``gd-sdf-last-cached``: the same Adam iterates on features at X computed once: our stronger
  variant of GD-SDF (last), the fastest gradient baseline we know.
- ``gd-bs-last``: as ``bs-last`` up to the system, then Adam on the last layer for its squared
  residual at the surface points, as a fine-tuning loop.
- ``gd-bs-all``: the same objective, Adam on every parameter of a copy of the network.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.baselines.adam_fine_tuning import (
    DEFAULT_STEPS,
    PointValues,
    fine_tune_all_parameters,
    fine_tune_last_layer,
    fine_tune_last_layer_loop,
)
from genie_inr.baselines.boundary_sensitivity import (
    DEFAULT_TIKHONOV,
    SDFFunction,
    boundary_sensitivity_update,
    boundary_target,
)
from genie_inr.baselines.defaults import EDIT_METHODS
from genie_inr.edit import DEFAULT_RIDGE, EditSession, shape_target
from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, head_parameters, model_device

#: The paper's names of the methods, for tables (and ours for the cached variant).
METHOD_LABELS = {
    "genie": "GENIE",
    "bs-last": "BS-L (last)",
    "gd-sdf-last": "GD-SDF (last)",
    "gd-sdf-last-cached": "GD-SDF (last, cached features)",
    "gd-bs-last": "GD-BS (last)",
    "gd-bs-all": "GD-BS (all)",
}
GRADIENT_METHODS = ("gd-sdf-last", "gd-sdf-last-cached", "gd-bs-last", "gd-bs-all")
#: Methods whose Adam iterates are those of another, cheaper one (only the cost differs), so a
#: learning-rate search may run on the latter.
SAME_ITERATES = {"gd-sdf-last": "gd-sdf-last-cached"}


@dataclass(frozen=True)
class MethodSettings:
    """Settings shared by the methods of one comparison."""

    head: int = 0
    """The edited head."""
    ridge: float = DEFAULT_RIDGE
    """GENIE's ridge, relative to the Gram's largest eigenvalue."""
    surface_points: int = 10_000
    """M, surface points of the boundary-sensitivity methods."""
    tikhonov: float = DEFAULT_TIKHONOV
    """BS-L's Tikhonov weight (the authors' default)."""
    steps: int = DEFAULT_STEPS
    """Adam steps of the gradient methods."""
    seed: int = 0
    """Seed of the surface-point subset."""


@dataclass(frozen=True)
class EditOutcome:
    """What a method produced: new last-layer parameters of the head, or a whole new network."""

    method: str
    theta: NDArray[np.float64] | None
    """(D + 1,) the head's new [w; b] (last-layer methods), else None."""
    model: EditableModel | None
    """The fine-tuned network (``gd-bs-all``), else None."""
    final_loss: float | None
    """The gradient methods' final objective, else None."""
    learning_rate: float | None
    num_surface_points: int | None
    """M actually used by the boundary-sensitivity methods, else None."""


def _device_features(model: EditableModel, X: NDArray[np.float64]) -> torch.Tensor:
    """Return [h(X); 1] (n, D + 1) as float32 on the model's device (no host round trip)."""
    device = model_device(model)
    with torch.no_grad():
        h = model.features(torch.from_numpy(np.asarray(X, dtype=np.float32)).to(device))
    return torch.cat([h, torch.ones(len(h), 1, dtype=h.dtype, device=device)], dim=1)


def edit_with_method(
    method: str,
    model: EditableModel,
    X: ArrayLike,
    target_values: ArrayLike,
    target_sdf: SDFFunction,
    settings: MethodSettings,
    learning_rate: float | None = None,
) -> EditOutcome:
    """Run ``method`` once and return its outcome.

    Parameters
    ----------
    method : one of :data:`EDIT_METHODS`.
    model : the SIREN being edited; never modified.
    X : (n, 3) sample points; target_values : (n,) the target's SDF at X.
    target_sdf : the target's SDF (m, 3) -> (m,), for the closest-point queries at surface points.
    settings : see :class:`MethodSettings`.
    learning_rate : Adam's step size, required by the gradient methods.
    """
    if method not in EDIT_METHODS:
        raise GenieInputError(f"unknown method '{method}': use one of {', '.join(EDIT_METHODS)}")
    lr = 0.0 if learning_rate is None else float(learning_rate)
    if method in GRADIENT_METHODS and learning_rate is None:
        raise GenieInputError(f"method '{method}' needs a learning rate")
    P = np.asarray(X, dtype=np.float64)
    values = np.asarray(target_values, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or values.shape != (len(P),):
        raise GenieInputError(f"sample points {P.shape} and target values {values.shape} do not match")
    head = settings.head
    theta = head_parameters(model, head)
    if method == "genie":
        session = EditSession(model, P, ridge=settings.ridge)
        edit = session.solve(shape_target(values, P, session.head_output(head)), head=head)
        return EditOutcome(method, theta + edit.delta, None, None, None, None)
    if method == "gd-sdf-last":
        fit = fine_tune_last_layer_loop(model, PointValues(P, values, head), lr, settings.steps)
        return EditOutcome(method, theta + fit.delta, None, fit.final_loss, learning_rate, None)
    if method == "gd-sdf-last-cached":
        H = _device_features(model, P)
        t = torch.from_numpy(theta.astype(np.float32)).to(H.device)
        y = torch.from_numpy(values.astype(np.float32)).to(H.device) - H @ t
        fit = fine_tune_last_layer(H, y, lr, settings.steps)
        return EditOutcome(method, theta + fit.delta, None, fit.final_loss, learning_rate, None)
    target = boundary_target(model, target_sdf, P, settings.surface_points, head=head, seed=settings.seed)
    M = len(target.displacement)
    if method == "bs-last":
        delta = boundary_sensitivity_update(target, settings.tikhonov)
        return EditOutcome(method, theta + delta, None, None, None, M)
    z = target.surface.values + target.sdf_change
    surface_values = PointValues(target.surface.points, z, head)
    if method == "gd-bs-last":
        fit = fine_tune_last_layer_loop(model, surface_values, lr, settings.steps)
        return EditOutcome(method, theta + fit.delta, None, fit.final_loss, learning_rate, M)
    net = fine_tune_all_parameters(model, surface_values, lr, settings.steps)
    return EditOutcome(method, None, net.model, net.final_loss, learning_rate, M)
