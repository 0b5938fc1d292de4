"""The local lifted solve: free only the partition functions near an edit, hold every other one exactly.

A drag's target is zero outside its ball, so the functions whose supports miss the ball have no
right-hand side; in the full solve they still change a little, to share the fit of y = 0 with their
neighbours. The local solve fixes them instead: it solves the same ridge problem over the columns of
the free functions F only,

    min_{dtheta_F} |H'_F dtheta_F - y|^2 + gamma |dtheta_F|^2,    dtheta_k = 0 for k not in F,

with the whole problem's gamma (:func:`~genie_inr.lift.ridge_reference` of the whole G'), so that it is
the full solve restricted to F. The field then does not move at all outside the union of F's supports,
and the system is the block G'_FF of the cached G': a submatrix and its Cholesky factorization, cached
per set of free functions (:class:`LocalSolverCache`), so every later drag whose ball meets the same
functions needs no new factorization.

F (:func:`local_functions`) holds every function whose support box comes within the ball's radius plus
a margin of a handle, and every function that is nonzero at a handle's target (so the handle
constraint can always be met).
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE
from genie_inr.lift.lifted_ridge import LiftedRidgeSolver, principal_submatrix
from genie_inr.lift.partition import BSplinePartition

DEFAULT_LOCAL_MARGIN = 0.0
"""Distance beyond the drag's ball within which a function's support makes it free, by default (normalized frame)."""

DEFAULT_LOCAL_CACHE_SIZE = 4
"""Local factorizations kept by default (sets of free functions; each is |F| (D + 1) squared float64 values)."""


def local_functions(
    partition: BSplinePartition,
    centers: ArrayLike,
    radius: float,
    margin: float = DEFAULT_LOCAL_MARGIN,
    points: ArrayLike | None = None,
) -> NDArray[np.int64]:
    """Return the functions (n,) sorted, whose support box comes within ``radius + margin`` of a centre (k, 3).

    ``points`` (j, 3), if given, add every function nonzero at them (a drag's targets q).

    Examples
    --------
    >>> p = BSplinePartition(4, 2)  # per axis, B_0 on [-1, 0], B_1 and B_2 on [-1, 1], B_3 on [0, 1]
    >>> F = local_functions(p, [[0.5, 0.5, 0.5]], 0.2)  # the ball misses B_0 on every axis
    >>> len(F), bool(np.all(np.unravel_index(F, (4, 4, 4))[0] >= 1))
    (27, True)
    """
    C = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    reach = float(radius) + float(margin)
    if not (np.isfinite(reach) and radius > 0.0 and margin >= 0.0):
        raise GenieInputError(f"the radius must be positive and the margin non-negative, got {radius} and {margin}")
    boxes = partition.function_boxes()  # (K, 3, 2)
    gap = np.maximum(boxes[None, :, :, 0] - C[:, None, :], 0.0) + np.maximum(C[:, None, :] - boxes[None, :, :, 1], 0.0)
    near = np.any(np.sqrt(np.sum(gap**2, axis=2)) <= reach, axis=0)
    if points is not None:
        Q = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        s = partition.sparse_values(Q)
        near[s.indices[s.values > 0.0]] = True
    return np.flatnonzero(near).astype(np.int64)


def function_columns(functions: ArrayLike, function_dim: int) -> NDArray[np.int64]:
    """Return the lifted columns (n (D + 1),) of the functions (n,): k (D + 1), ..., k (D + 1) + D for each k."""
    F = np.asarray(functions, dtype=np.int64)
    return (F[:, None] * function_dim + np.arange(function_dim)).ravel()


class LocalSolverCache:
    """Factorizations of the blocks G'_FF + gamma I of one lifted Gram, per set of free functions F, LRU.

    Parameters
    ----------
    G : (K (D + 1), K (D + 1)) the whole lifted Gram, float64.
    function_dim : D + 1.
    reference : the number the relative ridge multiplies (:func:`~genie_inr.lift.ridge_reference` of G's
        sampled block), so every local gamma is the whole solve's.
    ridge, ridge_scale : as for :class:`~genie_inr.lift.LiftedRidgeSolver`.
    size : factorizations kept; the least recently used goes first.
    """

    def __init__(
        self,
        G: NDArray[np.float64],
        function_dim: int,
        reference: float,
        ridge: float = DEFAULT_LIFTED_RIDGE,
        ridge_scale: str = "lambda_max",
        size: int = DEFAULT_LOCAL_CACHE_SIZE,
    ) -> None:
        if size < 1:
            raise GenieInputError(f"the cache must hold at least one factorization, got {size}")
        self.G = G
        self.function_dim = function_dim
        self.reference = float(reference)
        self.ridge = ridge
        self.ridge_scale = ridge_scale
        self.size = size
        self._solvers: OrderedDict[bytes, LiftedRidgeSolver] = OrderedDict()
        self.factorizations = 0
        """How many factorizations this cache has made (a hit makes none)."""

    def get(self, functions: ArrayLike) -> LiftedRidgeSolver:
        """Return the solver of G'_FF + gamma I for the free functions F (n,), sorted; factorized on a miss."""
        F = np.asarray(functions, dtype=np.int64)
        if F.ndim != 1 or len(F) == 0 or np.any(np.diff(F) <= 0):
            raise GenieInputError("the free functions must be a non-empty, sorted list without repeats")
        key = F.tobytes()
        solver = self._solvers.get(key)
        if solver is not None:
            self._solvers.move_to_end(key)
            return solver
        cols = function_columns(F, self.function_dim)
        solver = LiftedRidgeSolver(
            principal_submatrix(self.G, cols), self.function_dim, self.ridge, self.ridge_scale, reference=self.reference
        )
        self.factorizations += 1
        self._solvers[key] = solver
        while len(self._solvers) > self.size:
            self._solvers.popitem(last=False)
        return solver

    def __len__(self) -> int:
        """Factorizations held now."""
        return len(self._solvers)
