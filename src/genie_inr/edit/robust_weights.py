"""Outlier-robust edits: Huber weights by iteratively reweighted least squares (IRLS), over a weighted ridge.

Each iteration solves the weighted, regularized least squares
min_x sum_i w_i (a_i^T x - y_i)^2 + penalty x^T M x (M = I, or any positive semi-definite metric such as
the Gram's G / N, which measures the field's change over the domain) in float64, then sets Huber's
weights from the residuals r_i = a_i^T x - y_i: w_i = min(1, delta / |r_i|), with delta = 1.345 sigma and sigma the
residuals' robust scale (1.4826 x their median absolute deviation), floored at ``min_threshold``.
Huber's weights bound an outlier's influence but never remove it, and a rich span fits outliers
well enough that their residuals stay small; so after the Huber iterations (``redescending``) the
IRLS continues with Tukey's biweight w_i = (1 - (r_i / c)^2)^2 for |r_i| < c = 4.685 sigma, 0 beyond,
which drops points that the smooth fit leaves far away. The first iterate is the plain solve (w = 1).

Every iterate is :func:`~genie_inr.edit.penalized_least_squares`, the package's one weighted solve.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit.weighted import penalized_least_squares
from genie_inr.errors import GenieInputError

#: Huber's tuning constant: 95% efficiency for Gaussian residuals.
HUBER_CONSTANT = 1.345
#: Tukey's biweight constant: 95% efficiency for Gaussian residuals.
TUKEY_CONSTANT = 4.685
#: Median absolute deviation to standard deviation, for Gaussian residuals.
MAD_TO_SIGMA = 1.4826


def huber_weights(residuals: ArrayLike, threshold: float) -> NDArray[np.float64]:
    """Return Huber's IRLS weights min(1, threshold / |r|) (n,) for residuals r (n,)."""
    r = np.abs(np.asarray(residuals, dtype=np.float64))
    if not threshold > 0:
        raise GenieInputError(f"the Huber threshold must be positive, got {threshold}")
    return np.minimum(1.0, threshold / np.maximum(r, 1e-300))


def tukey_weights(residuals: ArrayLike, threshold: float) -> NDArray[np.float64]:
    """Return Tukey's biweights (1 - (r / c)^2)^2 for |r| < c, else 0 (n,), with c = ``threshold``."""
    r = np.abs(np.asarray(residuals, dtype=np.float64))
    if not threshold > 0:
        raise GenieInputError(f"the Tukey threshold must be positive, got {threshold}")
    return np.where(r < threshold, (1.0 - (r / threshold) ** 2) ** 2, 0.0)


def robust_scale(residuals: ArrayLike) -> float:
    """Return 1.4826 x the median absolute deviation of r: the standard deviation, were r Gaussian."""
    r = np.asarray(residuals, dtype=np.float64)
    return float(MAD_TO_SIGMA * np.median(np.abs(r - np.median(r))))


def weighted_ridge_solve(
    A: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    gamma: float,
    metric: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Deprecated name of :func:`~genie_inr.edit.penalized_least_squares` (``gamma`` is its ``penalty``)."""
    warnings.warn(
        "weighted_ridge_solve is deprecated and will be removed in 0.3: use genie_inr.edit.penalized_least_squares",
        DeprecationWarning,
        stacklevel=2,
    )
    return penalized_least_squares(A, y, weights, gamma, metric)


@dataclass(frozen=True)
class RobustFit:
    """The IRLS result."""

    delta: NDArray[np.float64]
    """(D,) the update."""
    weights: NDArray[np.float64]
    """(n,) the final Huber weights, in (0, 1]."""
    threshold: float
    """The final Huber threshold delta (SDF units)."""
    iterations: int


def huber_ridge(
    H: ArrayLike,
    y: ArrayLike,
    penalty: float,
    metric: NDArray[np.float64] | None = None,
    iterations: int = 20,
    min_threshold: float = 1e-4,
    tolerance: float = 1e-4,
    redescending: bool = True,
) -> RobustFit:
    """Return the robust fit of H x ~ y by IRLS: Huber weights, then (``redescending``) Tukey's biweight.

    ``penalty`` and ``metric`` are those of :func:`~genie_inr.edit.penalized_least_squares`, solved at every
    reweighting.

    Each stage stops after ``iterations`` reweightings or when no weight changes by more than
    ``tolerance``; the scale sigma is re-estimated from the residuals at every reweighting.
    """
    A = np.asarray(H, dtype=np.float64)
    b = np.asarray(y, dtype=np.float64)
    if A.ndim != 2 or b.shape != (A.shape[0],):
        raise GenieInputError(f"features {A.shape} and target {b.shape} do not match")
    if iterations < 1:
        raise GenieInputError(f"IRLS needs at least one iteration, got {iterations}")
    w = np.ones(len(b))
    delta = penalized_least_squares(A, b, w, penalty, metric)
    threshold = min_threshold
    done = 0
    stages = [(huber_weights, HUBER_CONSTANT)] + ([(tukey_weights, TUKEY_CONSTANT)] if redescending else [])
    for weigh, constant in stages:
        for _ in range(iterations):
            done += 1
            r = A @ delta - b
            threshold = max(constant * robust_scale(r), min_threshold)
            w_new = weigh(r, threshold)
            if not np.any(w_new > 0):
                raise GenieInputError("the robust weights rejected every row: the residuals have no inlier bulk")
            delta = penalized_least_squares(A, b, w_new, penalty, metric)
            changed = float(np.max(np.abs(w_new - w)))
            w = w_new
            if changed < tolerance:
                break
    return RobustFit(delta, w, threshold, done)
