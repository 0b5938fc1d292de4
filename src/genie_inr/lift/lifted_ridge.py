"""The lifted ridge solve dtheta = (G' + gamma I)^-1 H'^T y, by one cached Cholesky factorization, in float64.

The ridge means what it means in :mod:`genie_inr.edit.ridge_solver`: gamma = ridge * lambda_max(G')
(``ridge_scale="lambda_max"``) or ridge times the mean eigenvalue (``"trace"``), both of the block of
functions with samples. Only the way it is solved differs, because :class:`~genie_inr.edit.RidgeSolver`
takes G's full eigendecomposition, which at K (D + 1) unknowns costs many times the Cholesky
factorization: here lambda_max comes from a few Lanczos steps and the solve from the factor alone.

Functions with no samples (zero blocks of G' and of H'^T y) are left out of the factorization and
get exactly zero change; that is also what the full system gives, since their rows decouple and
their right-hand side is zero. So they neither cost anything nor spoil the conditioning.

Repeated solves. A back-substitution reads the factor twice, at a fraction of the memory bandwidth; a
symmetric matrix-vector product with the explicit inverse reads half of it once. So a caller that will
solve with one solver many times (an editor's drags from one handle) asks it to :meth:`~LiftedRidgeSolver.invert`:
the solver forms (G' + gamma I)^-1 from its factor in place, once, and answers few right-hand sides from
then on by ``dsymv``. The inverse costs about twice the factorization, which a one-off edit never pays.
Its error is of the order of cond(G' + gamma I) times the rounding unit, as for the triangular solves
of an ill-conditioned system.

Default ridge. :data:`DEFAULT_LIFTED_RIDGE` is relative to lambda_max(G'), which is far below
lambda_max of the plain Gram, and it is larger than the plain default: with K times the unknowns a
lifted edit can fit noise between the samples, and the ridge trades a little training error for a
lower held-out error and a much smaller update. It was chosen by held-out samples: of the relative
ridges 1e-12 to 1e-4, the one whose held-out error was closest to each case's best, at worst and on
average, over degree 2 at m = 3 and 4 and degree 3 at m = 4, on the bundled bunny and double torus,
for a squeeze to 90% height and a drag of the topmost point (N = 50,000 samples of the edit mixture,
held-out samples from the same mixture). Larger m may want a larger ridge.
"""

from __future__ import annotations

import hashlib
import logging
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.linalg.blas
import scipy.linalg.lapack
import scipy.sparse.linalg
from numpy.typing import NDArray

from genie_inr.edit.ridge_solver import RIDGE_SCALES
from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE

log = logging.getLogger(__name__)


LANCZOS_TOLERANCE = 1e-6
"""Relative accuracy of the Lanczos estimate of lambda_max(G'), which sets gamma."""

INVERSE_MIN_DIM = 1024
"""Smaller systems keep their factor when asked to invert: their back-substitutions cost little."""

ROW_SOLUTIONS = 8
"""Constraint rows whose solutions a solver keeps (:meth:`LiftedRidgeSolver.solve_rows`)."""

CONDITION_TOLERANCE = 1e-3
"""Relative accuracy of the smallest eigenvalue of G' + gamma I behind the condition numbers (diagnostics only:
the bottom of the spectrum is clustered near gamma, where Lanczos needs many steps for more digits)."""


def active_columns(G: NDArray[np.float64], function_dim: int) -> NDArray[np.int64]:
    """Return the columns of G' (n,) that belong to functions with samples: those whose diagonal block is nonzero."""
    n = len(G)
    if n % function_dim:
        raise GenieInputError(f"the Gram has {n} columns, not a multiple of {function_dim} per function")
    diagonal = np.diagonal(G).reshape(-1, function_dim)
    functions = np.flatnonzero(np.any(diagonal > 0.0, axis=1))
    return (functions[:, None] * function_dim + np.arange(function_dim)).ravel()


def principal_submatrix(G: NDArray[np.float64], cols: NDArray[np.int64], copy: bool = True) -> NDArray[np.float64]:
    """Return G[cols][:, cols] for sorted columns ``cols`` (n,), copied by slices over runs of consecutive columns.

    Lifted columns come in runs (a function's D + 1 columns, and neighbouring functions), so the copy is a few
    block copies, not an element-wise gather. With every column and ``copy=False``, G itself is returned.
    """
    cols = np.asarray(cols, dtype=np.int64)
    if len(cols) == len(G) and (len(cols) == 0 or (cols[0] == 0 and cols[-1] == len(G) - 1)):
        return G.copy() if copy else G
    breaks = np.flatnonzero(np.diff(cols) != 1) + 1
    runs = list(zip(np.r_[0, breaks].tolist(), np.r_[breaks, len(cols)].tolist(), strict=True))
    out = np.empty((len(cols), len(cols)))
    for a, b in runs:
        rows = G[cols[a] : cols[b - 1] + 1]
        for c, e in runs:
            out[a:b, c:e] = rows[:, cols[c] : cols[e - 1] + 1]
    return out


def ridge_reference(G: NDArray[np.float64], ridge_scale: str = "lambda_max") -> float:
    """Return the number a relative ridge multiplies for a symmetric PSD G (n, n): lambda_max(G) or trace(G) / n.

    Pass G's sampled block (:func:`active_columns`), as :class:`LiftedRidgeSolver` does.
    """
    if ridge_scale not in RIDGE_SCALES:
        raise GenieInputError(f"ridge scale must be one of {', '.join(RIDGE_SCALES)}, got '{ridge_scale}'")
    return largest_eigenvalue(G) if ridge_scale == "lambda_max" else float(np.trace(G)) / max(len(G), 1)


def largest_eigenvalue(G: NDArray[np.float64]) -> float:
    """Return lambda_max of a symmetric positive semi-definite G (n, n) to :data:`LANCZOS_TOLERANCE`, by Lanczos."""
    if len(G) <= 256:
        return float(max(np.linalg.eigvalsh(G)[-1], 0.0))
    v0 = np.ones(len(G)) / np.sqrt(len(G))
    lam = scipy.sparse.linalg.eigsh(G, k=1, which="LA", v0=v0, tol=LANCZOS_TOLERANCE, return_eigenvectors=False)
    return float(max(lam[0], 0.0))


@dataclass
class LiftedRidgeSolver:
    """Solves (G' + gamma I) x = b for many right-hand sides with one Cholesky factorization of the sampled block.

    Parameters
    ----------
    G : (n, n) lifted Gram H'^T H', float64, n = K (D + 1).
    function_dim : D + 1, the columns per function.
    ridge, ridge_scale : gamma = ridge * lambda_max(G') or ridge * trace(G'_s) / n_s, of the sampled block G'_s.
    reference : the number the ridge multiplies, when it is known already (:func:`ridge_reference` of a larger
        Gram): a local solve on a block of G' passes the whole Gram's, so that its gamma is the whole solve's.
        None: computed from G as above.

    The attributes ``gamma``, ``ridge``, ``ridge_scale``, ``method``, ``condition_number`` and
    ``gram_condition_number`` mean what they mean on :class:`~genie_inr.edit.RidgeSolver`.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> H = rng.normal(size=(50, 6)); H[:, 3:] = 0.0  # the second function (columns 3..5) has no samples
    >>> solver = LiftedRidgeSolver(H.T @ H, function_dim=3)
    >>> x = solver.solve(H.T @ rng.normal(size=50))
    >>> solver.active.tolist(), x[3:].tolist()
    ([0, 1, 2], [0.0, 0.0, 0.0])
    """

    G: NDArray[np.float64]
    function_dim: int
    ridge: float = DEFAULT_LIFTED_RIDGE
    ridge_scale: str = "lambda_max"
    reference: float | None = None
    method: str = field(init=False, default="cholesky")
    gamma: float = field(init=False)
    active: NDArray[np.int64] = field(init=False, repr=False)
    _cho: tuple[NDArray[np.float64], bool] | None = field(init=False, default=None, repr=False)
    _eigh: tuple[NDArray[np.float64], NDArray[np.float64]] | None = field(init=False, default=None, repr=False)
    _lowest: float | None = field(init=False, default=None, repr=False)
    _lambda_max: float | None = field(init=False, default=None, repr=False)
    _inverse: NDArray[np.float64] | None = field(init=False, default=None, repr=False)
    _seconds_inverse: float = field(init=False, default=0.0, repr=False)
    _row_solutions: OrderedDict[bytes, NDArray[np.float64]] = field(init=False, default_factory=OrderedDict, repr=False)
    seconds: float = field(init=False, default=0.0)
    """Time to make the solver: the ridge's reference (unless given) and the factorization."""

    def __post_init__(self) -> None:
        t0 = time.perf_counter()
        self._factorize()
        self.seconds = time.perf_counter() - t0

    def _factorize(self) -> None:
        if not (np.isfinite(self.ridge) and self.ridge >= 0.0):
            raise GenieInputError(f"ridge must be a non-negative number, got {self.ridge}")
        if self.ridge_scale not in RIDGE_SCALES:
            raise GenieInputError(f"ridge scale must be one of {', '.join(RIDGE_SCALES)}, got '{self.ridge_scale}'")
        if self.G.ndim != 2 or self.G.shape[0] != self.G.shape[1]:
            raise GenieInputError(f"the Gram must be square, got shape {self.G.shape}")
        self.active = active_columns(self.G, self.function_dim)
        if len(self.active) == 0:
            raise GenieInputError("no partition function holds a sample: the lifted edit has no data")
        if self.reference is not None and not (np.isfinite(self.reference) and self.reference >= 0.0):
            raise GenieInputError(f"the ridge's reference must be a non-negative number, got {self.reference}")
        A = principal_submatrix(self.G, self.active)
        if self.reference is None:
            scale = ridge_reference(A, self.ridge_scale)
            if self.ridge_scale == "lambda_max":
                self._lambda_max = scale
        else:
            scale = float(self.reference)
        self.gamma = self.ridge * max(scale, np.finfo(np.float64).tiny)
        A[np.diag_indices_from(A)] += self.gamma
        try:
            self._cho = scipy.linalg.cho_factor(A, lower=True, overwrite_a=True, check_finite=False)
        except np.linalg.LinAlgError:
            if self.gamma <= 0.0:
                raise GenieInputError("the lifted Gram is singular and the ridge is 0: give a positive ridge") from None
            log.warning("Cholesky factorization of G' + gamma I failed (not numerically positive definite); using eigh")
            A = principal_submatrix(self.G, self.active)
            lam, V = np.linalg.eigh(A)
            self._eigh = (np.clip(lam, 0.0, None) + self.gamma, V)
            self.method = "eigh"

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return x = (G' + gamma I)^-1 b, float64, for b (n,) or (n, r); zero on the functions with no samples."""
        rhs = np.asarray(b, dtype=np.float64)
        if rhs.shape[0] != len(self.G):
            raise GenieInputError(f"right-hand side has {rhs.shape[0]} rows, the lifted Gram {len(self.G)}")
        x = np.zeros_like(rhs)
        x[self.active] = self.solve_active(rhs[self.active])
        return x

    @property
    def lambda_max(self) -> float:
        """lambda_max of the sampled block of G' (by Lanczos, on first use when the ridge's reference was given)."""
        if self._lambda_max is None:
            self._lambda_max = largest_eigenvalue(principal_submatrix(self.G, self.active, copy=False))
        return self._lambda_max

    @property
    def dim(self) -> int:
        """n, the unknowns (columns of G')."""
        return len(self.G)

    def _smallest_regularized_eigenvalue(self) -> float:
        """Return lambda_min of the sampled block of G' + gamma I (Lanczos on its inverse through the factor)."""
        if self._lowest is None:
            if self._eigh is not None:
                self._lowest = float(self._eigh[0][0])
            else:
                n = len(self.active)
                inverse = scipy.sparse.linalg.LinearOperator((n, n), matvec=self.solve_active, dtype=np.float64)
                mu = scipy.sparse.linalg.eigsh(
                    inverse, k=1, which="LA", v0=np.ones(n), tol=CONDITION_TOLERANCE, return_eigenvectors=False
                )
                self._lowest = 1.0 / float(mu[0])
        return self._lowest

    def solve_active(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return (G'_s + gamma I)^-1 b on the sampled block G'_s only: b and the result have len(active) rows."""
        if self._inverse is not None:
            return _symmetric_product(self._inverse, b)
        if self._cho is not None:
            return scipy.linalg.cho_solve(self._cho, b, check_finite=False)
        assert self._eigh is not None
        lam, V = self._eigh
        c = V.T @ b
        return V @ (c / lam[:, None] if c.ndim == 2 else c / lam)

    def solve_rows(self, C: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return (G' + gamma I)^-1 C^T (n, m) for constraint rows C (m, n), each row's solution kept for later calls.

        A drag's volume and fixed-point rows stay the same from one slider move to the next, while its handle
        rows change: only rows not seen before (the last :data:`ROW_SOLUTIONS` kept) are solved for.
        """
        rows = np.asarray(C, dtype=np.float64)
        if rows.ndim != 2 or rows.shape[1] != len(self.G):
            raise GenieInputError(f"constraint rows have shape {rows.shape}, the lifted Gram {len(self.G)} columns")
        keys = [hashlib.blake2b(np.ascontiguousarray(row).tobytes(), digest_size=16).digest() for row in rows]
        new = [i for i, key in enumerate(keys) if key not in self._row_solutions]
        Z = np.empty((len(self.G), len(rows)))
        if new:
            Z[:, new] = self.solve(rows[new].T)
        for i, key in enumerate(keys):
            if i in new:
                self._row_solutions[key] = Z[:, i].copy()
            else:
                Z[:, i] = self._row_solutions[key]
            self._row_solutions.move_to_end(key)
        while len(self._row_solutions) > ROW_SOLUTIONS:
            self._row_solutions.popitem(last=False)
        return Z

    @property
    def seconds_inverse(self) -> float:
        """Time the explicit inverse took (0 while the solver still solves through its factor)."""
        return self._seconds_inverse

    def invert(self) -> None:
        """Replace the Cholesky factor by the inverse of G'_s + gamma I, in place, for many solves to come.

        Does nothing when the inverse is there already, for systems under :data:`INVERSE_MIN_DIM` unknowns,
        and for a solver that fell back to eigh.
        """
        if self._cho is None or len(self.active) < INVERSE_MIN_DIM:
            return
        t0 = time.perf_counter()
        factor, lower = self._cho
        assert lower, "the solver factorizes with lower=True"
        inverse, info = scipy.linalg.lapack.dpotri(factor, lower=1, overwrite_c=True)
        if info != 0:  # a factor that potrf accepted has a nonzero diagonal: LAPACK refused its arguments
            raise RuntimeError(f"dpotri failed on a Cholesky factor (LAPACK info {info})")
        self._inverse = np.asfortranarray(inverse)
        self._cho = None
        self._row_solutions.clear()  # later answers come from the inverse: keep every answer from one of the two
        self._seconds_inverse = time.perf_counter() - t0

    @property
    def condition_number(self) -> float:
        """cond(G' + gamma I) on the functions with samples, (lambda_max + gamma) / (lambda_min + gamma)."""
        return float((self.lambda_max + self.gamma) / self._smallest_regularized_eigenvalue())

    @property
    def gram_condition_number(self) -> float:
        """cond(G') over all functions: inf when a function has no samples or G' is numerically singular."""
        if len(self.active) < len(self.G):
            return float("inf")
        lowest = self._smallest_regularized_eigenvalue() - self.gamma
        floor = len(self.G) * np.finfo(np.float64).eps * self.lambda_max
        return float(self.lambda_max / lowest) if lowest > floor else float("inf")


def _symmetric_product(inverse: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return S b for the symmetric S whose lower triangle ``inverse`` holds (Fortran order), b (n,) or (n, r).

    One ``dsymv`` a column: it reads the triangle at the memory bandwidth, where a product with few columns
    does not, and it needs no full copy of S.
    """
    if b.ndim == 1:
        return scipy.linalg.blas.dsymv(1.0, inverse, b, lower=1)
    return np.column_stack([scipy.linalg.blas.dsymv(1.0, inverse, b[:, j], lower=1) for j in range(b.shape[1])])
