"""The keep region of a lifted drag: samples beyond a distance from the handles weigh more, with few new sums.

The plain drag weighs the samples farther than ``keep_beyond`` from every handle by ``keep_weight``
(:meth:`~genie_inr.edit.StrokeTargets.keep_weights`), asking harder that the field not change there. The
weighted Gram is G'(w) = G'_near + kw G'_keep, with G'_near the Gram of the samples within ``keep_beyond``
(weight 1). Since G'_keep = G' - G'_near,

    G'(w) = kw G' - (kw - 1) G'_near,

so a new handle needs the Gram of its near samples only (a ball of the keep distance, a small share of N),
on the free functions' block, and one factorization of that block (:func:`keep_region_solve`). The
weights depend on the handle, not on its target, so every drag from the same handle reuses it.

The ridge. gamma = ridge kw lambda_max(G'): kw G' bounds G'(w) from above, and when the keep region holds
most samples their largest eigenvalues are close, so a ridge means nearly what it means without weights.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE
from genie_inr.lift.lifted_features import LiftedFeatures
from genie_inr.lift.lifted_gram import lifted_gram_block
from genie_inr.lift.lifted_ridge import LiftedRidgeSolver


@dataclass(frozen=True)
class KeepRegionSolve:
    """The factorization of kw G'_FF - (kw - 1) G'_near,FF + gamma I on the free functions F, and G'_near,FF."""

    functions: NDArray[np.int64]
    """(n,) F."""
    near: NDArray[np.int64]
    """(n_near,) the samples of weight 1; every other sample weighs ``keep_weight``."""
    keep_weight: float
    solver: LiftedRidgeSolver
    near_features: LiftedFeatures
    """The lifted features of the near samples: |H'_near dtheta|^2 splits a change into near and kept parts."""
    seconds_gram: float
    seconds_factorization: float

    def weights(self, samples: NDArray[np.int64]) -> NDArray[np.float64]:
        """Return the weights (n,) of the given samples: 1 near the handles, ``keep_weight`` beyond."""
        return np.where(np.isin(samples, self.near), 1.0, self.keep_weight)


def keep_region_solve(
    features: LiftedFeatures,
    block: NDArray[np.float64],
    functions: NDArray[np.int64],
    near: NDArray[np.int64],
    keep_weight: float,
    reference: float,
    ridge: float = DEFAULT_LIFTED_RIDGE,
    ridge_scale: str = "lambda_max",
) -> KeepRegionSolve:
    """Return the :class:`KeepRegionSolve` of the free functions F (n,) for near samples ``near`` (n_near,).

    Parameters
    ----------
    features : the session's lifted features.
    block : (n (D + 1), n (D + 1)) G'_FF, the unweighted Gram on F's columns.
    functions : F, sorted.
    near : the samples within the keep distance of a handle (weight 1).
    keep_weight : kw > 0, the weight of every other sample.
    reference : the unweighted solve's ridge reference (lambda_max of G'); the weighted one is kw times it.
    ridge, ridge_scale : as for :class:`~genie_inr.lift.LiftedRidgeSolver`.
    """
    if not (np.isfinite(keep_weight) and keep_weight > 0.0):
        raise GenieInputError(f"keep weight must be a positive number, got {keep_weight}")
    d = features.function_dim
    if block.shape != (len(functions) * d,) * 2:
        n = len(functions) * d
        raise GenieInputError(f"the Gram block has shape {block.shape}, the {len(functions)} functions need {n}")
    t0 = time.perf_counter()
    near_features = features.rows(near)
    near_gram = lifted_gram_block(near_features, functions) if len(near) else np.zeros_like(block)
    weighted = keep_weight * block - (keep_weight - 1.0) * near_gram
    del near_gram
    t1 = time.perf_counter()
    solver = LiftedRidgeSolver(weighted, d, ridge, ridge_scale, reference=keep_weight * reference)
    return KeepRegionSolve(
        functions, near, float(keep_weight), solver, near_features, t1 - t0, time.perf_counter() - t1
    )
