"""One-shot edits of a lifted model: lifted features and block-sparse Gram once, then any edits.

The lifted counterpart of :class:`~genie_inr.edit.EditSession`: the same target, the same
:class:`~genie_inr.edit.EditResult` and diagnostics, with H' held factored
(:class:`~genie_inr.lift.LiftedFeatures`), G' accumulated by knot cell and solved by
:class:`~genie_inr.lift.LiftedRidgeSolver`. Apply an update with
``edited_copy(model, head, delta, bias=False)``.

Two solvers share the session's G'. The whole one (:attr:`LiftedEditSession.solver`) factorizes all
of G' on first use; the local ones (:meth:`LiftedEditSession.local_solver`) factorize the blocks of the
functions an edit frees (:mod:`genie_inr.lift.local_solve`), each cached. Both take gamma from the same
reference, lambda_max of the whole G' (:attr:`LiftedEditSession.ridge_reference`), so a session that
only ever solves locally never factorizes all of G'.
"""

from __future__ import annotations

import hashlib
import time
from collections import OrderedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit import EditDiagnostics, EditResult, FitNorms, check_raw_target, fit_and_residual_sq
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE
from genie_inr.lift.function_bounds import FunctionChangeBounds, function_change_bounds
from genie_inr.lift.keep_region import KeepRegionSolve, keep_region_solve
from genie_inr.lift.lifted_features import lifted_features
from genie_inr.lift.lifted_gram import lifted_gram
from genie_inr.lift.lifted_model import LIFTED_EDIT_BIAS, LiftedModel
from genie_inr.lift.lifted_ridge import LiftedRidgeSolver, active_columns, principal_submatrix, ridge_reference
from genie_inr.lift.local_solve import DEFAULT_LOCAL_CACHE_SIZE, LocalSolverCache
from genie_inr.model import head_parameters

#: Keep-region factorizations a session keeps (each handle position has its own).
KEEP_REGION_CACHE_SIZE = 2


class LiftedEditSession:
    """Lifted features and Gram G' for one lifted model at fixed sample points X (N, 3), and their factorizations.

    Parameters
    ----------
    model : the lifted model.
    X : (N, 3) sample points in the model's normalized frame.
    ridge, ridge_scale : the solve, see :mod:`genie_inr.lift.lifted_ridge`.
    local_cache_size : local factorizations kept (:class:`~genie_inr.lift.LocalSolverCache`).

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
        self,
        model: LiftedModel,
        X: ArrayLike,
        ridge: float = DEFAULT_LIFTED_RIDGE,
        ridge_scale: str = "lambda_max",
        local_cache_size: int = DEFAULT_LOCAL_CACHE_SIZE,
    ) -> None:
        self.model = model
        self.ridge = ridge
        self.ridge_scale = ridge_scale
        self.local_cache_size = local_cache_size
        t0 = time.perf_counter()
        self.features = lifted_features(model, X)
        self.X: NDArray[np.float64] = np.asarray(X, dtype=np.float32).astype(np.float64)
        """(N, 3) the samples, rounded to float32 as the features were evaluated at them."""
        t1 = time.perf_counter()
        self.gram = lifted_gram(self.features)
        self.seconds_features = t1 - t0
        self.seconds_gram = time.perf_counter() - t1
        self.seconds_reference = 0.0
        """Time for lambda_max of G' (Lanczos), the ridge's reference."""
        self.seconds_factorization = 0.0
        """Time for the whole factorization (0 until :attr:`solver` is first used)."""
        self._reference: float | None = None
        self._solver: LiftedRidgeSolver | None = None
        self._local: LocalSolverCache | None = None
        self._keep: OrderedDict[tuple[bytes, str, float], KeepRegionSolve] = OrderedDict()

    @property
    def num_points(self) -> int:
        """N."""
        return self.features.num_points

    @property
    def ridge_reference(self) -> float:
        """The number the relative ridge multiplies: lambda_max (or the mean eigenvalue) of G''s sampled block."""
        if self._reference is None:
            t0 = time.perf_counter()
            G = self.gram.G
            active = active_columns(G, self.features.function_dim)
            self._reference = ridge_reference(principal_submatrix(G, active, copy=False), self.ridge_scale)
            self.seconds_reference = time.perf_counter() - t0
        return self._reference

    @property
    def solver(self) -> LiftedRidgeSolver:
        """The factorization of the whole G' + gamma I, made on first use."""
        if self._solver is None:
            reference = self.ridge_reference
            t0 = time.perf_counter()
            self._solver = LiftedRidgeSolver(
                self.gram.G, self.features.function_dim, self.ridge, self.ridge_scale, reference=reference
            )
            self.seconds_factorization = time.perf_counter() - t0
        return self._solver

    def local_solver(self, functions: ArrayLike) -> LiftedRidgeSolver:
        """Return the cached factorization of G'_FF + gamma I for the free functions F (n,), sorted.

        When F holds every function this is :attr:`solver`, the whole factorization.
        """
        F = np.asarray(functions, dtype=np.int64)
        if len(F) == self.features.num_functions and np.array_equal(F, np.arange(len(F))):
            return self.solver
        if self._local is None:
            self._local = LocalSolverCache(
                self.gram.G,
                self.features.function_dim,
                self.ridge_reference,
                self.ridge,
                self.ridge_scale,
                self.local_cache_size,
            )
        return self._local.get(F)

    def keep_region_solver(
        self, functions: NDArray[np.int64] | None, near: NDArray[np.int64], keep_weight: float
    ) -> KeepRegionSolve:
        """Return the keep-weighted factorization (:mod:`genie_inr.lift.keep_region`) on F (None: all functions).

        ``near`` (n,) are the samples of weight 1, every other one weighs ``keep_weight``; the last
        :data:`KEEP_REGION_CACHE_SIZE` are kept (the same handle drags again without a factorization).
        """
        F = np.arange(self.features.num_functions, dtype=np.int64) if functions is None else functions
        digest = hashlib.blake2b(np.ascontiguousarray(near, dtype=np.int64).tobytes(), digest_size=16).hexdigest()
        key = (F.tobytes(), digest, float(keep_weight))
        found = self._keep.get(key)
        if found is not None:
            self._keep.move_to_end(key)
            return found
        block = self.gram.G if functions is None else self.local_solver(F).G
        found = keep_region_solve(
            self.features, block, F, near, keep_weight, self.ridge_reference, self.ridge, self.ridge_scale
        )
        self._keep[key] = found
        while len(self._keep) > KEEP_REGION_CACHE_SIZE:
            self._keep.popitem(last=False)
        return found

    @property
    def local_factorizations(self) -> int:
        """How many local factorizations the session has made."""
        return 0 if self._local is None else self._local.factorizations

    def head_output(self, head: int) -> NDArray[np.float64]:
        """Return head ``head``'s lifted SDF at the samples, H' theta_head (float64, (N,))."""
        return self.features.matvec(head_parameters(self.model, head, LIFTED_EDIT_BIAS))

    def update_bounds(self, delta: ArrayLike, head: int) -> FunctionChangeBounds:
        """Return the per-function bounds of update ``delta`` of head ``head`` (A: the samples' largest |[h; 1]|)."""
        theta = head_parameters(self.model, head, LIFTED_EDIT_BIAS)
        return function_change_bounds(delta, theta, self.features.function_dim, self.features.largest_feature_norm())

    def solve(self, y: ArrayLike, head: int) -> EditResult:
        """Return the lifted update dtheta = (G' + gamma I)^-1 H'^T y (K (D + 1),) of head ``head``, and diagnostics.

        The diagnostics' large-update warning compares the whole lifted vector with the head's; the lifted
        meaning, function by function, is :meth:`update_bounds`.
        """
        yv = check_raw_target(y, self.num_points)
        theta = head_parameters(self.model, head, LIFTED_EDIT_BIAS)
        solver = self.solver
        t0 = time.perf_counter()
        b = self.features.rmatvec(yv)
        delta = solver.solve(b)
        t1 = time.perf_counter()
        yy = float(yv @ yv)
        fit_sq, residual_sq = fit_and_residual_sq(yv, b, delta, self.gram.G, self.features.matvec)
        diagnostics = EditDiagnostics.of_update(
            delta,
            theta,
            solver,
            FitNorms(yy, fit_sq, residual_sq, fit_sq),
            num_points=self.num_points,
            seconds=(
                self.seconds_features,
                self.seconds_gram,
                self.seconds_reference + self.seconds_factorization,
                t1 - t0,
                time.perf_counter() - t1,
            ),
        )
        return EditResult(delta, diagnostics)
