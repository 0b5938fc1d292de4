"""One-shot last-layer edits (Eq. 6-8): features, Gram and factorization once, then any number of edits.

For one model trunk and one set of sample points X, an :class:`EditSession` computes the
features H, the Gram G = H^T H and the factorization of G + gamma I once. Each edit then costs
H^T y, a back-substitution and H dtheta for the diagnostics.
"""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import NamedTuple, Protocol, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.distributed import ProcessGroup, current_group
from genie_inr.edit.ridge_solver import DEFAULT_RIDGE, RidgeSolver
from genie_inr.edit.targets import check_raw_target
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator, feature_dim, feature_matrix
from genie_inr.model import EditableModel, head_parameters, last_layer, with_head_parameters
from genie_inr.modes import DeformationModes, deformation_modes

log = logging.getLogger(__name__)


#: Warn when ||dtheta|| exceeds this multiple of ||theta_head||.
LARGE_UPDATE = 1.0
#: Warn when eta is below this.
LOW_ETA = 0.5


class SolverNumbers(Protocol):
    """What an edit's diagnostics read of the solver: the plain :class:`RidgeSolver` or the lifted one."""

    @property
    def gamma(self) -> float: ...

    @property
    def method(self) -> str: ...

    @property
    def condition_number(self) -> float: ...

    @property
    def gram_condition_number(self) -> float: ...


class FitNorms(NamedTuple):
    """The squared norms over the samples that an edit's eta and relative residual come from."""

    target_sq: float
    """||y||^2."""
    span_sq: float
    """||y_hat||^2 of the paper's unweighted projection y_hat of y (eta = span_sq / target_sq)."""
    misfit_sq: float
    """||H dtheta - y||^2 over the samples the edit's relative residual is measured on."""
    change_sq: float
    """||H dtheta||^2 over all samples."""


@dataclass(frozen=True)
class EditDiagnostics:
    """What an edit achieved, and what it cost."""

    eta: float
    """Editability ratio ||y_hat||^2 / ||y||^2 with y_hat = H dtheta, the regularized projection (Eq. 8)."""
    relative_residual: float
    """||H dtheta - y|| / ||y||."""
    eta_deformation: float | None
    """eta of the deformation alone, y_def = sdf_target - sdf_base, when the base shape is known."""
    condition_number: float
    """cond(G + gamma I)."""
    gram_condition_number: float
    """cond(G); inf when G is singular."""
    gamma: float
    """The absolute ridge added to G's diagonal."""
    update_norm: float
    """||dtheta||."""
    update_relative: float
    """||dtheta|| / ||theta_head||."""
    rms_change: float
    """rms over the samples of the SDF change H dtheta."""
    target_rms: float
    """rms of y over the samples."""
    num_points: int
    """N."""
    dim: int
    """D, the number of edited parameters (with the bias column when used)."""
    method: str
    """eigh, cholesky or pinv."""
    seconds_features: float
    """Time for H (shared by every edit of the session)."""
    seconds_gram: float
    """Time for G = H^T H (shared)."""
    seconds_factorization: float
    """Time for the eigendecomposition and factorization (shared)."""
    seconds_solve: float
    """Time for this edit's update: H^T y and the back-substitution."""
    seconds_diagnostics: float
    """Time for eta and the residual (O(D^2), plus one pass over H when the residual is tiny)."""

    @classmethod
    def of_update(
        cls,
        delta: NDArray[np.float64],
        theta: NDArray[np.float64],
        solver: SolverNumbers,
        norms: FitNorms,
        *,
        num_points: int,
        eta_deformation: float | None = None,
        seconds: tuple[float, float, float, float, float],
        condition_numbers: bool = True,
    ) -> EditDiagnostics:
        """Return the diagnostics of update ``delta`` (D,) of head parameters ``theta`` (D,), solved by ``solver``.

        ``norms`` give eta and the relative residual; a zero target has eta 1 and residual 0 (nothing asked for:
        trivially realized). ``seconds`` holds
        (features, Gram, factorization, solve, diagnostics). The norms and the solver's numbers are read here,
        so every kind of edit reports them the same way. Without ``condition_numbers`` both condition numbers are
        NaN: a lifted solver's cost a Lanczos run over its factor (once per factorization), more than a drag.
        """
        norm = float(np.linalg.norm(delta))
        yy = norms.target_sq
        return cls(
            eta=eta_of(norms.span_sq, yy),
            relative_residual=float(np.sqrt(max(norms.misfit_sq, 0.0) / yy)) if yy > 0.0 else 0.0,
            eta_deformation=eta_deformation,
            condition_number=solver.condition_number if condition_numbers else float("nan"),
            gram_condition_number=solver.gram_condition_number if condition_numbers else float("nan"),
            gamma=solver.gamma,
            update_norm=norm,
            update_relative=norm / max(float(np.linalg.norm(theta)), 1e-300),
            rms_change=float(np.sqrt(max(norms.change_sq, 0.0) / num_points)),
            target_rms=float(np.sqrt(max(yy, 0.0) / num_points)),
            num_points=num_points,
            dim=int(len(delta)),
            method=solver.method,
            seconds_features=seconds[0],
            seconds_gram=seconds[1],
            seconds_factorization=seconds[2],
            seconds_solve=seconds[3],
            seconds_diagnostics=seconds[4],
        )

    @property
    def seconds_total(self) -> float:
        """Features + Gram + factorization + solve + diagnostics: the cold cost of a first edit."""
        return (
            self.seconds_features
            + self.seconds_gram
            + self.seconds_factorization
            + self.seconds_solve
            + self.seconds_diagnostics
        )

    def warnings(self) -> list[str]:
        """Return one-line warnings about this edit: an update larger than the head itself, a target mostly out of span.

        An update of more than :data:`LARGE_UPDATE` times the head's norm is a large change of the
        field: a large target, or a solve leaning on weak modes of an ill-conditioned Gram (seen on
        ReLU networks, whose Grams are singular). The mesh may show it away from the samples; a
        larger ridge damps the weak modes.
        """
        out = []
        if self.update_relative > LARGE_UPDATE:
            out.append(
                f"the update is {self.update_relative:.2%} of the head's own norm (cond(G) = "
                f"{self.gram_condition_number:.3g}): check the mesh away from the samples; a larger ridge "
                "(say 1e-6) damps the Gram's weak modes"
            )
        if self.eta < LOW_ETA:
            out.append(
                f"eta = {self.eta:.3f}: most of the target is outside the span of the last layer; the edit realizes "
                "only its projection"
            )
        return out

    def to_dict(self) -> dict[str, float | int | str | None]:
        """Return a JSON-ready dict, with ``seconds_total``."""
        d: dict[str, float | int | str | None] = asdict(self)
        d["seconds_total"] = self.seconds_total
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in d.items()}


@dataclass(frozen=True)
class EditResult:
    """The parameter update and its diagnostics."""

    delta: NDArray[np.float64]
    """(D,) dtheta for [w; b] (or w without the bias column)."""
    diagnostics: EditDiagnostics


class EditSession:
    """Features, Gram and factorization of one model trunk at fixed sample points.

    Parameters
    ----------
    model : a model with ``features(x)`` and a linear ``final`` layer (a :class:`Siren`).
    X : (N, 3) sample points in the model's normalized frame.
    bias : include the constant bias column (default), so edits may change the head's bias.
    ridge, ridge_scale, method : the solve, see :mod:`genie_inr.edit.ridge_solver`.
    features : optional precomputed H = feature_matrix(model, X, bias) (N, D), reused as is
        (column-major is fastest); then the session's feature time is 0.
    group : the ``torchrun`` process group (default: :func:`genie_inr.distributed.current_group`): every
        rank passes the same X, evaluates its share of the feature chunks, and holds the whole H.
    """

    def __init__(
        self,
        model: EditableModel,
        X: ArrayLike,
        bias: bool = True,
        ridge: float = DEFAULT_RIDGE,
        ridge_scale: str = "lambda_max",
        method: str = "eigh",
        features: NDArray[np.float64] | None = None,
        group: ProcessGroup | None = None,
    ) -> None:
        self.model = model
        self.X = np.asarray(X, dtype=np.float64)
        if self.X.ndim != 2 or self.X.shape[1] != 3 or len(self.X) == 0:
            raise GenieInputError(f"sample points must have shape (N, 3), got {self.X.shape}")
        self.bias = bias
        t0 = time.perf_counter()
        if features is None:
            group = current_group() if group is None else group
            self.H = feature_matrix(model, self.X, bias, order="F", group=group)
        else:
            expected = (len(self.X), feature_dim(model, bias))
            if features.shape != expected:
                raise GenieInputError(f"precomputed features have shape {features.shape}, expected {expected}")
            self.H = np.asarray(features, dtype=np.float64)
        t1 = time.perf_counter()
        G = self.H.T @ self.H
        t2 = time.perf_counter()
        N, D = self.H.shape
        if N < D:
            if ridge <= 0.0 and method != "pinv":
                raise GenieInputError(
                    f"N = {N} sample points < D = {D} features: the Gram is rank-deficient; give a ridge > 0"
                )
            log.warning(
                "N = %d sample points < D = %d features: the Gram is rank-deficient; solving with the ridge", N, D
            )
        self.gram = GramOperator(
            G=G, num_points=N, bias=bias, normalized=False, seconds_features=t1 - t0, seconds_gram=t2 - t1
        )
        self.modes: DeformationModes = deformation_modes(self.gram)
        self.solver = RidgeSolver(G, self.modes, ridge, ridge_scale, method)
        self.seconds_factorization = time.perf_counter() - t2

    @property
    def num_points(self) -> int:
        """N."""
        return int(self.H.shape[0])

    def head_output(self, head: int) -> NDArray[np.float64]:
        """Return head ``head``'s SDF at the samples, H theta_head (float64, (N,))."""
        return self.H @ head_parameters(self.model, head, self.bias)

    def solve(self, y: ArrayLike, head: int, y_deformation: ArrayLike | None = None) -> EditResult:
        """Return the one-shot update dtheta = (G + gamma I)^-1 H^T y for head ``head``, with diagnostics."""
        y = check_raw_target(y, self.num_points)
        t0 = time.perf_counter()
        b = self.H.T @ y
        delta = self.solver.solve(b)
        t1 = time.perf_counter()
        yy = float(y @ y)
        yhat_sq, residual_sq = fit_and_residual_sq(y, b, delta, self.gram.G, self.H.__matmul__)
        seconds_diagnostics = time.perf_counter() - t1
        eta_def = None
        if y_deformation is not None:
            y_def = check_raw_target(y_deformation, self.num_points)
            b_def = self.H.T @ y_def
            span_def, _ = fit_and_residual_sq(y_def, b_def, self.solver.solve(b_def), self.gram.G, self.H.__matmul__)
            eta_def = eta_of(span_def, float(y_def @ y_def))
        g = self.gram
        diagnostics = EditDiagnostics.of_update(
            delta,
            head_parameters(self.model, head, self.bias),
            self.solver,
            FitNorms(yy, yhat_sq, residual_sq, yhat_sq),
            num_points=self.num_points,
            eta_deformation=eta_def,
            seconds=(g.seconds_features, g.seconds_gram, self.seconds_factorization, t1 - t0, seconds_diagnostics),
        )
        return EditResult(delta, diagnostics)


#: Below this share of ||y||^2, ||y||^2 - 2 dtheta^T b + dtheta^T G dtheta has lost its digits to cancellation.
CANCELLATION_SHARE = 1e-8


def gram_residual_sq(yy: float, b: NDArray[np.float64], delta: NDArray[np.float64], fit_sq: float) -> float | None:
    """Return ||H dtheta - y||^2 = ||y||^2 - 2 dtheta^T H^T y + ||H dtheta||^2 in O(D), or None where it cancels.

    ``yy`` = ||y||^2, ``b`` = H^T y, ``fit_sq`` = dtheta^T G dtheta. None when the difference is below
    :data:`CANCELLATION_SHARE` of ``yy`` (a residual under 1e-4 of ||y||): then form H dtheta directly.
    """
    residual_sq = yy - 2.0 * float(delta @ b) + fit_sq
    return residual_sq if residual_sq >= CANCELLATION_SHARE * yy else None


def fit_and_residual_sq(
    y: NDArray[np.float64],
    b: NDArray[np.float64],
    delta: NDArray[np.float64],
    G: NDArray[np.float64],
    matvec: Callable[[NDArray[np.float64]], NDArray[np.float64]],
) -> tuple[float, float]:
    """Return ||y_hat||^2 and ||y_hat - y||^2 for y_hat = H delta, given b = H^T y, G = H^T H and delta -> H delta.

    Both come from G in O(D^2) instead of a pass over H, unless the residual has lost its digits to cancellation
    (:func:`gram_residual_sq`): then from y_hat = ``matvec(delta)``.
    """
    yy = float(y @ y)
    fit_sq = float(delta @ (G @ delta))
    residual_sq = gram_residual_sq(yy, b, delta, fit_sq)
    if residual_sq is None:
        y_hat = matvec(delta)
        fit_sq = float(y_hat @ y_hat)
        residual_sq = float(np.sum((y_hat - y) ** 2))
    return fit_sq, residual_sq


def eta_of(span_sq: float, target_sq: float) -> float:
    """Return the editability ratio eta = ||y_hat||^2 / ||y||^2; 1 for a zero target (trivially realized)."""
    return span_sq / target_sq if target_sq > 0.0 else 1.0


ModelT = TypeVar("ModelT", bound=nn.Module)


def edited_copy(model: ModelT, head: int, delta: ArrayLike, bias: bool = True) -> ModelT:
    """Return a copy of ``model`` whose head ``head`` has parameters theta + delta (the edit applied).

    The sum is formed in float64 and rounded once to the layer's dtype. Every other head, and
    the whole trunk, is copied bit for bit; ``model`` itself is not changed.
    """
    d = np.asarray(delta, dtype=np.float64)
    expected = last_layer(model).in_features + (1 if bias else 0)
    if d.shape != (expected,):
        raise GenieInputError(f"update has {d.size} entries, expected {expected}")
    theta = head_parameters(model, head, bias) + d
    with np.errstate(over="ignore"):  # the head is stored as float32: an overflow there is refused below
        stored = theta.astype(np.float32)
    if not np.all(np.isfinite(stored)):
        raise GenieInputError(f"the edited head {head} would hold NaN or infinite parameters: nothing applied")
    return with_head_parameters(model, head, theta, bias)


def apply_last_layer_update(model: ModelT, head: int, delta: ArrayLike, bias: bool = True) -> ModelT:
    """Deprecated name of :func:`edited_copy` (it returns a copy; nothing is applied in place)."""
    warnings.warn(
        "apply_last_layer_update is deprecated and will be removed in 0.3: use genie_inr.edited_copy",
        DeprecationWarning,
        stacklevel=2,
    )
    return edited_copy(model, head, delta, bias)
