"""One-shot edits of a lifted model: lifted features, block-sparse Gram and factorization once, then any edits.

The lifted counterpart of :class:`~genie_inr.edit.EditSession`: the same target, the same
:class:`~genie_inr.edit.EditResult` and diagnostics, with H' held factored
(:class:`~genie_inr.lift.LiftedFeatures`), G' accumulated by knot cell and solved by
:class:`~genie_inr.lift.LiftedRidgeSolver`. Apply an update with
``edited_copy(model, head, delta, bias=False)``.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit.session import EditDiagnostics, EditResult, gram_residual_sq
from genie_inr.edit.targets import check_raw_target
from genie_inr.lift.lifted_features import lifted_features
from genie_inr.lift.lifted_gram import lifted_gram
from genie_inr.lift.lifted_model import LIFTED_EDIT_BIAS, LiftedModel
from genie_inr.lift.lifted_ridge import DEFAULT_LIFTED_RIDGE, LiftedRidgeSolver
from genie_inr.model import head_parameters


class LiftedEditSession:
    """Lifted features, Gram G' and its factorization for one lifted model at fixed sample points X (N, 3).

    Parameters
    ----------
    model : the lifted model.
    X : (N, 3) sample points in the model's normalized frame.
    ridge, ridge_scale : the solve, see :mod:`genie_inr.lift.lifted_ridge`.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.edit import edited_copy
    >>> from genie_inr.lift import lift
    >>> from genie_inr.model import Siren, SirenConfig, evaluate_sdf
    >>> model = lift(Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=())), cells=3)
    >>> X = np.random.default_rng(0).uniform(-1, 1, (2000, 3))
    >>> session = LiftedEditSession(model, X)
    >>> y = 0.01 * np.ones(len(X))  # raise the field by 0.01 everywhere: inside the lifted span
    >>> result = session.solve(y, head=0)
    >>> change = evaluate_sdf(edited_copy(model, 0, result.delta, bias=False), X) - evaluate_sdf(model, X)
    >>> bool(np.abs(change - 0.01).max() < 1e-4)
    True
    """

    def __init__(
        self, model: LiftedModel, X: ArrayLike, ridge: float = DEFAULT_LIFTED_RIDGE, ridge_scale: str = "lambda_max"
    ) -> None:
        self.model = model
        t0 = time.perf_counter()
        self.features = lifted_features(model, X)
        t1 = time.perf_counter()
        self.gram = lifted_gram(self.features)
        t2 = time.perf_counter()
        self.solver = LiftedRidgeSolver(self.gram.G, self.features.function_dim, ridge, ridge_scale)
        self.seconds_features = t1 - t0
        self.seconds_gram = t2 - t1
        self.seconds_factorization = time.perf_counter() - t2

    @property
    def num_points(self) -> int:
        """N."""
        return self.features.num_points

    def head_output(self, head: int) -> NDArray[np.float64]:
        """Return head ``head``'s lifted SDF at the samples, H' theta_head (float64, (N,))."""
        return self.features.matvec(head_parameters(self.model, head, LIFTED_EDIT_BIAS))

    def solve(self, y: ArrayLike, head: int) -> EditResult:
        """Return the lifted update dtheta = (G' + gamma I)^-1 H'^T y (K (D + 1),) of head ``head``, and diagnostics."""
        yv = check_raw_target(y, self.num_points)
        theta = head_parameters(self.model, head, LIFTED_EDIT_BIAS)
        t0 = time.perf_counter()
        b = self.features.rmatvec(yv)
        delta = self.solver.solve(b)
        t1 = time.perf_counter()
        yy = float(yv @ yv)
        fit_sq = float(delta @ (self.gram.G @ delta))
        residual_sq = gram_residual_sq(yy, b, delta, fit_sq) if yy > 0.0 else 0.0
        if residual_sq is None:
            y_hat = self.features.matvec(delta)
            fit_sq = float(y_hat @ y_hat)
            residual_sq = float(np.sum((y_hat - yv) ** 2))
        eta = fit_sq / yy if yy > 0.0 else 1.0
        residual = float(np.sqrt(max(residual_sq, 0.0) / yy)) if yy > 0.0 else 0.0
        seconds_diagnostics = time.perf_counter() - t1
        diagnostics = EditDiagnostics.of_update(
            delta,
            theta,
            self.solver,  # type: ignore[arg-type]  # of_update reads gamma, method and the condition numbers only
            eta=eta,
            relative_residual=residual,
            change_sq=fit_sq,
            target_rms=float(np.sqrt(np.mean(yv**2))),
            num_points=self.num_points,
            seconds=(
                self.seconds_features,
                self.seconds_gram,
                self.seconds_factorization,
                t1 - t0,
                seconds_diagnostics,
            ),
        )
        return EditResult(delta, diagnostics)
