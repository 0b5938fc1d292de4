"""The regularized normal-equation solve (G + gamma I)^-1 b, factorized once, in float64.

gamma is set relative to the Gram's scale, so one ``ridge`` value means the same thing for any
N, normalization or network: ``gamma = ridge * lambda_max(G)`` (``ridge_scale="lambda_max"``,
the default) or ``gamma = ridge * trace(G) / D`` (``"trace"``, the mean eigenvalue). The default
``ridge = 1e-12`` keeps G + gamma I positive definite for any positive semi-definite G, singular
ones included: its condition number is at most about 1e12, and the round-off in a float64 G
(about D * eps * lambda_max ~ 3e-14 lambda_max for D = 129) stays well below gamma. The price is
a shrinkage of mode k's component by about ridge * lambda_max / lambda_k, so an in-span target
built from modes with lambda_k >= 1e-3 lambda_max is recovered with eta >= 1 - 1e-9. Raise the
ridge to damp weak modes when the target is noisy or far out of span.

Methods: ``eigh`` (default: x = sum_k v_k v_k^T b / (lambda_k + gamma), reusing the
eigendecomposition that the modes and condition numbers need anyway; backward stable, and a
solve is two D x D mat-vecs), ``cholesky`` (a Cholesky factorization of G + gamma I with
SciPy; falls back to ``eigh`` if it breaks down), and ``pinv`` (the Moore-Penrose
pseudo-inverse of G of Eq. (7), dropping eigenvalues below ``ridge * lambda_max``; no
shrinkage of the kept modes).

Why eigh by default: on 2 cores, SciPy's and NumPy's separate OpenBLAS thread pools contend
right after a large NumPy product (the Gram), so a small Cholesky can wait far longer than its
own work; the eigendecomposition stays in NumPy.

One meaning of the ridge. Every solve of the package regularizes this way, with a ridge relative
to the matrix it regularizes (:func:`absolute_ridge`, after :func:`check_ridge`): the session's edits,
the weighted edits (:class:`~genie_inr.edit.WeightedRidge`) and the penalized fits of scans
(:func:`~genie_inr.edit.penalized_least_squares`) solve through :class:`RidgeSolver`, and the lifted
solves of :mod:`genie_inr.lift` take the ridge in the same sense. A
penalty with a meaning of its own (the point-cloud edit's ``smoothness``, a weight of the field's
mean-square change) is part of the matrix, not a ridge. :meth:`RidgeSolver.of_matrix` solves any
symmetric positive semi-definite matrix without a :class:`~genie_inr.gram.GramOperator`.

Examples
--------
>>> solver = RidgeSolver.of_matrix(np.diag([4.0, 1.0]), ridge=0.25)  # gamma = 0.25 * lambda_max = 1
>>> solver.gamma, solver.solve(np.array([5.0, 2.0])).tolist()
(1.0, [1.0, 1.0])
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from genie_inr.edit.defaults import DEFAULT_RIDGE, RIDGE_SCALES, SOLVE_METHODS
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.modes import DeformationModes, deformation_modes

log = logging.getLogger(__name__)


def check_ridge(ridge: float, ridge_scale: str) -> None:
    """Raise GenieInputError unless ``ridge`` is a finite number >= 0 and ``ridge_scale`` is in :data:`RIDGE_SCALES`."""
    if not (np.isfinite(ridge) and ridge >= 0.0):
        raise GenieInputError(f"ridge must be a non-negative number, got {ridge}")
    if ridge_scale not in RIDGE_SCALES:
        raise GenieInputError(f"ridge scale must be one of {', '.join(RIDGE_SCALES)}, got '{ridge_scale}'")


def absolute_ridge(ridge: float, ridge_scale: str, lambda_max: float, mean_eigenvalue: float) -> float:
    """Return gamma, the number added to the diagonal: ``ridge`` times lambda_max or times the mean eigenvalue.

    ``mean_eigenvalue`` is trace(G) / D. A zero scale (G = 0) is replaced by the smallest positive float64,
    so a positive ridge always gives a positive gamma.

    Examples
    --------
    >>> absolute_ridge(1e-3, "lambda_max", 400.0, 100.0), absolute_ridge(1e-3, "trace", 400.0, 100.0)
    (0.4, 0.1)
    """
    check_ridge(ridge, ridge_scale)
    scale = lambda_max if ridge_scale == "lambda_max" else mean_eigenvalue
    return ridge * max(float(scale), np.finfo(np.float64).tiny)


@dataclass
class RidgeSolver:
    """Solves (G + gamma I) x = b for many right-hand sides with one factorization.

    Parameters
    ----------
    G : (D, D) unnormalized Gram H^T H, float64.
    modes : its eigendecomposition (from :func:`deformation_modes`), reused for ``eigh``/``pinv``
        and for the condition numbers.
    ridge, ridge_scale, method : see the module docstring.
    """

    G: NDArray[np.float64]
    modes: DeformationModes
    ridge: float = DEFAULT_RIDGE
    ridge_scale: str = "lambda_max"
    method: str = "eigh"
    gamma: float = field(init=False)
    _cho: tuple[NDArray[np.float64], bool] | None = field(init=False, default=None, repr=False)

    def __post_init__(self) -> None:
        check_ridge(self.ridge, self.ridge_scale)
        if self.method not in SOLVE_METHODS:
            raise GenieInputError(f"solve method must be one of {', '.join(SOLVE_METHODS)}, got '{self.method}'")
        lam = self.modes.eigenvalues
        self.gamma = absolute_ridge(self.ridge, self.ridge_scale, float(lam[0]), float(np.trace(self.G)) / len(self.G))
        numerically_singular = lam[-1] <= len(self.G) * np.finfo(np.float64).eps * lam[0]
        if self.method != "pinv" and self.gamma <= 0.0 and numerically_singular:
            raise GenieInputError("the Gram is singular and the ridge is 0: give a positive --ridge or use pinv")
        if self.method == "cholesky":
            try:
                A = self.G + self.gamma * np.eye(len(self.G))
                self._cho = scipy.linalg.cho_factor(A, lower=True, check_finite=False)
            except np.linalg.LinAlgError:
                log.warning("Cholesky factorization failed (G + gamma I not numerically positive definite); using eigh")
                self.method = "eigh"

    @classmethod
    def of_matrix(
        cls,
        S: NDArray[np.float64],
        ridge: float = DEFAULT_RIDGE,
        ridge_scale: str = "lambda_max",
        method: str = "eigh",
        num_points: int = 1,
    ) -> RidgeSolver:
        """Return the solver of (S + gamma I) x = b for a symmetric positive semi-definite S (D, D), float64.

        The eigendecomposition is computed here (:func:`~genie_inr.modes.deformation_modes` of S);
        ``num_points`` is only recorded with it (the rows summed into S, when S is a Gram).
        """
        A = np.asarray(S, dtype=np.float64)
        if A.ndim != 2 or A.shape[0] != A.shape[1] or len(A) == 0:
            raise GenieInputError(f"the matrix to solve must be square and non-empty, got shape {A.shape}")
        A = (A + A.T) / 2.0
        modes = deformation_modes(GramOperator(G=A, num_points=num_points, bias=False, normalized=False))
        return cls(A, modes, ridge, ridge_scale, method)

    @property
    def condition_number(self) -> float:
        """cond(G + gamma I) = (lambda_max + gamma) / (lambda_min + gamma); for pinv, that of the kept modes."""
        lam = self.modes.eigenvalues
        if self.method == "pinv":
            kept = lam[lam > self._pinv_cutoff()]
            return float(kept[0] / kept[-1]) if len(kept) else float("inf")
        low = lam[-1] + self.gamma
        return float((lam[0] + self.gamma) / low) if low > 0 else float("inf")

    @property
    def gram_condition_number(self) -> float:
        """cond(G) = lambda_max / lambda_min, inf when G is singular."""
        lam = self.modes.eigenvalues
        return float(lam[0] / lam[-1]) if lam[-1] > 0 else float("inf")

    def _pinv_cutoff(self) -> float:
        return max(self.ridge, np.finfo(np.float64).eps * len(self.G)) * float(self.modes.eigenvalues[0])

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return x = (G + gamma I)^-1 b (or G^+ b for pinv), float64, for b (D,) or (D, m)."""
        if self._cho is not None:
            return scipy.linalg.cho_solve(self._cho, b, check_finite=False)
        V, lam = self.modes.vectors, self.modes.eigenvalues
        if self.method == "pinv":
            inv = np.where(lam > self._pinv_cutoff(), 1.0 / np.where(lam > 0, lam, 1.0), 0.0)
        else:
            inv = 1.0 / (lam + self.gamma)
        c = V.T @ b
        return V @ (inv[:, None] * c if c.ndim == 2 else inv * c)
