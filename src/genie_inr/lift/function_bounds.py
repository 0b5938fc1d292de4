"""How far each partition function of a lifted update can move the field: |dw_k| max|[h; 1]|.

A lifted update changes the field by df(x) = sum_k psi_k(x) dw_k^T a(x), a(x) = [h(x); 1]. Since
psi_k >= 0, sum_k psi_k = 1 and |dw_k^T a| <= |dw_k| |a|, at every x where |a(x)| <= A

    |df(x)| <= sum_k psi_k(x) |dw_k| A <= max over the functions nonzero at x of |dw_k| A.

So b_k = |dw_k| A bounds what function k can move (in SDF units, and in surface motion up to
1 / |grad f|): a function whose bound is below a tolerance changes the field by less than that
wherever it is nonzero, and a point whose functions all have small bounds does not move. A is
the largest |a| over the samples the update was fitted on (:meth:`~genie_inr.lift.LiftedFeatures.largest_feature_norm`),
or any larger number (for sine features, |a| <= sqrt(D + 1) everywhere).

The large-update warning in lifted terms. The plain edit warns when |dtheta| exceeds the head's
own norm. A lifted parameter vector stacks K copies of the head, so its norm is sqrt(K) times the
head's, and one norm over all of it hides where the update is large. Here each function is
compared with its own weights: function k is a large update when |dw_k| > :data:`LIFTED_LARGE_UPDATE`
times |w_k| (b_k against |w_k| A, the bound of the field it carries). A function acts on part of the
domain only, so for the same change of the surface its weights move further than a global head's:
the threshold sits above the ratios of well-behaved lifted edits (docs/lifted-edits.md), not at 1.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit import EditDiagnostics
from genie_inr.errors import GenieInputError
from genie_inr.lift.partition import SparsePartition

LIFTED_LARGE_UPDATE = 30.0
"""Warn when some function's update |dw_k| exceeds this multiple of its own weights |w_k|."""


@dataclass(frozen=True)
class FunctionChangeBounds:
    """Per partition function k: the size of its update dw_k, and the bound b_k = |dw_k| A of what it can move."""

    change_norms: NDArray[np.float64]
    """(K,) |dw_k|."""
    weight_norms: NDArray[np.float64]
    """(K,) |w_k| of the weights the update applies to."""
    feature_bound: float
    """A, a bound of |[h(x); 1]| at the points the bounds are meant for."""

    @property
    def bounds(self) -> NDArray[np.float64]:
        """(K,) b_k = |dw_k| A: function k changes the SDF by at most b_k psi_k(x) wherever |[h(x); 1]| <= A."""
        return self.change_norms * self.feature_bound

    @property
    def relative(self) -> NDArray[np.float64]:
        """(K,) |dw_k| / |w_k| (inf where w_k = 0 and dw_k != 0, 0 where both are 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            r = self.change_norms / self.weight_norms
        return np.where(self.change_norms == 0.0, 0.0, r)

    @property
    def largest_bound(self) -> float:
        """max_k b_k: no point moves the field by more (where |[h; 1]| <= A)."""
        return float(self.bounds.max(initial=0.0))

    def moving_functions(self, tolerance: float) -> NDArray[np.int64]:
        """Return the functions (n,) whose bound b_k exceeds ``tolerance``: outside their supports df < tolerance."""
        if not (np.isfinite(tolerance) and tolerance >= 0.0):
            raise GenieInputError(f"the tolerance must be a non-negative number, got {tolerance}")
        return np.flatnonzero(self.bounds > tolerance)

    def field_change_bound(self, psi: SparsePartition) -> NDArray[np.float64]:
        """Return sum_k psi_k(x) b_k (n,) at the points of ``psi``: a bound of |df(x)| where |[h(x); 1]| <= A."""
        return np.einsum("ij,ij->i", psi.values, self.bounds[psi.indices])

    def warnings(self) -> list[str]:
        """Return a one-line warning when some function's update is larger than its own weights."""
        relative = self.relative
        k = int(np.argmax(relative)) if len(relative) else 0
        if not len(relative) or relative[k] <= LIFTED_LARGE_UPDATE:
            return []
        large = int(np.sum(relative > LIFTED_LARGE_UPDATE))
        return [
            f"the update of partition function {k} is {relative[k]:.3g} times its own weights (|dw_k| = "
            f"{self.change_norms[k]:.3g}, |w_k| = {self.weight_norms[k]:.3g}; {large} of {len(relative)} functions "
            f"exceed {LIFTED_LARGE_UPDATE:g}x): it can change the SDF by up to {self.bounds[k]:.3g} inside its "
            "support; check the mesh there, away from the samples; a larger ridge damps it"
        ]

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready summary: the largest bound and ratio, and the function they belong to."""
        relative, bounds = self.relative, self.bounds
        return {
            "feature_bound": self.feature_bound,
            "largest_bound": self.largest_bound,
            "largest_bound_function": int(np.argmax(bounds)) if len(bounds) else None,
            "largest_relative": float(relative.max(initial=0.0)),
            "changed_functions": int(np.count_nonzero(self.change_norms)),
            "functions": len(bounds),
        }


def function_change_bounds(
    delta: ArrayLike, weights: ArrayLike, function_dim: int, feature_bound: float
) -> FunctionChangeBounds:
    """Return the :class:`FunctionChangeBounds` of a lifted update ``delta`` (K (D + 1),) of ``weights`` (K (D + 1),).

    Parameters
    ----------
    delta, weights : one head's lifted update and parameters, function after function (``bias=False`` order).
    function_dim : D + 1, the parameters per function.
    feature_bound : A, a bound of |[h(x); 1]| where the bounds are to hold.

    Examples
    --------
    >>> b = function_change_bounds([0.0, 0.0, 3.0, 4.0], [1.0, 0.0, 1.0, 0.0], 2, feature_bound=2.0)
    >>> b.bounds.tolist(), b.relative.tolist(), b.moving_functions(1.0).tolist()
    ([0.0, 10.0], [0.0, 5.0], [1])
    """
    d = np.asarray(delta, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if function_dim < 1 or d.ndim != 1 or d.shape != w.shape or len(d) % function_dim:
        raise GenieInputError(
            f"update {d.shape} and weights {w.shape} must be one vector of K x {function_dim} entries each"
        )
    if not (np.isfinite(feature_bound) and feature_bound >= 0.0):
        raise GenieInputError(f"the feature bound must be a non-negative number, got {feature_bound}")
    norms = np.linalg.norm(d.reshape(-1, function_dim), axis=1)
    return FunctionChangeBounds(norms, np.linalg.norm(w.reshape(-1, function_dim), axis=1), float(feature_bound))


def lifted_edit_warnings(diagnostics: EditDiagnostics, bounds: FunctionChangeBounds) -> list[str]:
    """Return a lifted edit's warnings: per function a change larger than its weights, then the edit's own.

    The plain large-update warning (|dtheta| against the whole head) is left out: the per-function bound is
    its lifted meaning.
    """
    return bounds.warnings() + replace(diagnostics, update_relative=0.0).warnings()
