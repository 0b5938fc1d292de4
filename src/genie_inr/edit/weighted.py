"""Weighted ridge: minimize sum_i w_i (h_i^T dtheta - y_i)^2 + gamma |dtheta|^2 for per-sample weights w >= 0.

The normal equations are (H^T W H + gamma I) dtheta = H^T W y. For one weight vector the matrix
is formed and factorized once (:class:`WeightedRidge`); every target after that costs H^T W y over
the target's support (the samples where y != 0) and a back-substitution. An :class:`EditSession`'s
own unweighted factorization is left as it is.

Only the samples whose weight differs from 1 cost anything to form:
H^T W H = G + H_c^T diag(w_c - 1) H_c over those samples c, so a keep region of K samples costs
O(K D^2) once. The Gram of those samples, H_c^T H_c, is kept too: the rms change there (the
leakage into a keep region) is then sqrt(dtheta^T H_c^T H_c dtheta / K), an O(D^2) number.

gamma follows the session's ``ridge`` and ``ridge_scale`` relative to the weighted Gram, so a
ridge means the same thing with or without weights.

:func:`penalized_least_squares` is the same weighted solve for any rows A (a scan's, say), with a
penalty x^T M x of its own weight: it forms A^T W A + penalty M and hands it to the same
:class:`~genie_inr.edit.RidgeSolver` (the ridge relative to that matrix).
"""

from __future__ import annotations

import hashlib
import time
from collections import OrderedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit.ridge_solver import DEFAULT_RIDGE, RidgeSolver
from genie_inr.edit.session import EditSession
from genie_inr.edit.targets import check_raw_target
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.modes import deformation_modes

#: Weighted factorizations a :class:`WeightedRidgeCache` keeps by default (each is a few D x D arrays).
DEFAULT_CACHE_SIZE = 8


def check_weights(weights: ArrayLike, num_points: int) -> NDArray[np.float64]:
    """Return the weights as a float64 (N,) vector, or raise unless they are N finite numbers >= 0, not all 0."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (num_points,):
        raise GenieInputError(f"weights have shape {w.shape}, expected ({num_points},): one per sample point")
    if not np.all(np.isfinite(w)) or np.any(w < 0.0):
        raise GenieInputError("weights must be finite and non-negative")
    if not np.any(w > 0.0):
        raise GenieInputError("every weight is 0: the weighted edit has no data")
    return w


def weights_key(weights: NDArray[np.float64]) -> str:
    """Return a digest of a weight vector, the key of its cached factorization."""
    return hashlib.blake2b(np.ascontiguousarray(weights).tobytes(), digest_size=16).hexdigest()


def penalized_least_squares(
    A: ArrayLike,
    y: ArrayLike,
    weights: ArrayLike | None = None,
    penalty: float = 0.0,
    metric: ArrayLike | None = None,
    ridge: float = DEFAULT_RIDGE,
    ridge_scale: str = "trace",
) -> NDArray[np.float64]:
    """Return x (D,) minimizing sum_i w_i (a_i^T x - y_i)^2 + penalty x^T M x, in float64.

    The normal equations (A^T W A + penalty M) x = A^T W y are solved by
    :meth:`RidgeSolver.of_matrix`, whose relative ridge (by default 1e-12 of the mean eigenvalue of
    A^T W A + penalty M) keeps the system positive definite where M is singular in a direction the
    rows do not see either.

    Parameters
    ----------
    A : (n, D) the rows; y : (n,) their wanted values.
    weights : (n,) w_i >= 0, not all 0; None: all 1.
    penalty : the penalty's weight, >= 0 (an absolute number: it weighs the penalty against the sum of
        squares; divide by n for a weight against the mean square).
    metric : (D, D) M, symmetric positive semi-definite; None: the identity.
    ridge, ridge_scale : see :mod:`genie_inr.edit.ridge_solver`.

    Examples
    --------
    >>> A = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    >>> penalized_least_squares(A, [2.0, 1.0, 3.0], penalty=2.0).round(9).tolist()  # (2 / 3, 4 / 4)
    [0.666666667, 1.0]
    """
    Av = np.asarray(A, dtype=np.float64)
    yv = np.asarray(y, dtype=np.float64)
    if Av.ndim != 2 or yv.shape != (Av.shape[0],):
        raise GenieInputError(f"rows {Av.shape} and values {yv.shape} do not match: expected (n, D) and (n,)")
    w = np.ones(len(yv)) if weights is None else check_weights(weights, len(yv))
    if not (np.isfinite(penalty) and penalty >= 0.0):
        raise GenieInputError(f"the penalty weight must be a non-negative number, got {penalty}")
    Aw = Av * w[:, None]
    S = Av.T @ Aw
    if penalty:
        M = np.eye(len(S)) if metric is None else np.asarray(metric, dtype=np.float64)
        if M.shape != S.shape:
            raise GenieInputError(f"the penalty's metric has shape {M.shape}, expected {S.shape}")
        S = S + penalty * M
    solver = RidgeSolver.of_matrix(S, ridge, ridge_scale, num_points=len(yv))
    return solver.solve(Aw.T @ yv)


class WeightedRidge:
    """H^T W H + gamma I for one weight vector, factorized once, on top of a session's H and G.

    Parameters
    ----------
    session : the edit session (features H (N, D) and Gram G).
    weights : (N,) w_i >= 0.
    """

    def __init__(self, session: EditSession, weights: ArrayLike) -> None:
        t0 = time.perf_counter()
        self.session = session
        self.weights = check_weights(weights, session.num_points)
        self.reweighted = np.flatnonzero(self.weights != 1.0)
        """(K,) indices of the samples whose weight is not 1 (a keep region, say)."""
        H = session.H
        G = session.gram.G
        if len(self.reweighted):
            Hc = H[self.reweighted]
            self.reweighted_gram = Hc.T @ Hc
            scale = self.weights[self.reweighted] - 1.0
            if np.all(scale == scale[0]):
                Gw = G + scale[0] * self.reweighted_gram
            else:
                Gw = G + Hc.T @ (scale[:, None] * Hc)
        else:
            self.reweighted_gram = np.zeros_like(G)
            Gw = G.copy()
        Gw = (Gw + Gw.T) / 2.0
        t1 = time.perf_counter()
        self.gram = GramOperator(
            G=Gw, num_points=session.num_points, bias=session.bias, normalized=False, seconds_gram=t1 - t0
        )
        self.modes = deformation_modes(self.gram)
        base = session.solver
        method = "eigh" if base.method == "cholesky" else base.method  # eigh: see ridge_solver's docstring
        self.solver = RidgeSolver(Gw, self.modes, base.ridge, base.ridge_scale, method)
        self.seconds_gram = t1 - t0
        self.seconds_factorization = time.perf_counter() - t1

    @property
    def G(self) -> NDArray[np.float64]:
        """(D, D) the weighted Gram H^T W H."""
        return self.gram.G

    def right_hand_side(self, y: ArrayLike, support: NDArray[np.int64] | None = None) -> NDArray[np.float64]:
        """Return H^T W y (D,), summed over the samples where y != 0 only (``support``, when known)."""
        yv = check_raw_target(y, self.session.num_points)
        if support is None:
            support = np.flatnonzero(yv)
        if len(support) >= len(yv) // 4:  # a copy of most rows of H would cost more than H itself
            return self.session.H.T @ (self.weights * yv)
        return self.session.H[support].T @ (self.weights[support] * yv[support])

    def reweighted_right_hand_side(self, plain: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return H^T W y (D,) from the unweighted H^T y (``plain``, D) and y (N,): plus H_c^T ((w_c - 1) y_c).

        Only the reweighted rows c are read, so with few of them (samples left out of a fit) this
        costs far less than another pass over H; equal to :meth:`right_hand_side` up to rounding.
        """
        c = self.reweighted
        if len(c) == 0:
            return plain
        return plain + self.session.H[c].T @ ((self.weights[c] - 1.0) * y[c])

    def solve(self, y: ArrayLike) -> NDArray[np.float64]:
        """Return the weighted ridge update dtheta = (H^T W H + gamma I)^-1 H^T W y (D,)."""
        return self.solver.solve(self.right_hand_side(y))

    def reweighted_rms(self, delta: ArrayLike) -> float:
        """Return the rms of the SDF change H dtheta over the reweighted samples (0 when there are none)."""
        if len(self.reweighted) == 0:
            return 0.0
        d = np.asarray(delta, dtype=np.float64)
        return float(np.sqrt(max(float(d @ self.reweighted_gram @ d), 0.0) / len(self.reweighted)))


class WeightedRidgeCache:
    """The most recently used weighted factorizations of one session, by weight vector.

    ``get(weights)`` returns the cached :class:`WeightedRidge` for an equal weight vector (found by
    a digest of its bytes, cheap beside a factorization) or builds one, dropping the least recently
    used beyond ``size``.
    """

    def __init__(self, session: EditSession, size: int = DEFAULT_CACHE_SIZE) -> None:
        if size < 1:
            raise GenieInputError(f"cache size must be at least 1, got {size}")
        self.session = session
        self.size = size
        self._entries: OrderedDict[str, WeightedRidge] = OrderedDict()

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        """Drop every cached factorization (the next edit of each weight vector builds its own again)."""
        self._entries.clear()

    def get(self, weights: ArrayLike) -> WeightedRidge:
        """Return the factorization for ``weights`` (N,), cached."""
        w = check_weights(weights, self.session.num_points)
        key = weights_key(w)
        found = self._entries.get(key)
        if found is not None:
            self._entries.move_to_end(key)
            return found
        made = WeightedRidge(self.session, w)
        self._entries[key] = made
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)
        return made
