"""Exact constraints on a lifted solve with a cached factorization: the bordered system by its Schur complement.

With A = G' + gamma I factorized once, the constrained minimizer of the ridge objective subject to
C dtheta = d (m rows: handles, fixed points, the volume) is

    dtheta = x0 - Z nu,   x0 = A^-1 b,   Z = A^-1 C^T,   (C Z) nu = C x0 - d,

the elimination :func:`genie_inr.edit.constrained_solve` uses, and the same one step of iterative refinement
on the constraint residual. Here x0 and Z come from one solve with the m + 1 right-hand sides [b, C^T]:
a back-substitution reads the factor once whatever the number of columns, and at K (D + 1) unknowns
reading the factor is the cost. No factorization changes with the constraints, so a drag that brings new
handle rows costs one multi-column solve and an m x m one.

The multipliers and x0 come back too: x0 is the unconstrained ridge solution (the editability ratio eta
needs it), and with them the fit ||H' dtheta||^2 = dtheta^T (b - C^T nu) - gamma |dtheta|^2 costs O(m n),
without a pass over G' (:func:`constrained_fit_sq`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genie_inr.edit import LinearConstraints
from genie_inr.errors import GenieInputError
from genie_inr.lift.lifted_ridge import LiftedRidgeSolver


@dataclass(frozen=True)
class BorderedSolution:
    """The constrained update and what the elimination found on the way."""

    delta: NDArray[np.float64]
    """(n,) dtheta, with C dtheta = d."""
    multipliers: NDArray[np.float64]
    """(m,) nu, so that (G' + gamma I) dtheta = b - C^T nu."""
    unconstrained: NDArray[np.float64]
    """(n,) x0 = (G' + gamma I)^-1 b, the ridge solution without the constraints."""


def bordered_solve(
    solver: LiftedRidgeSolver,
    b: NDArray[np.float64],
    constraints: LinearConstraints,
    unconstrained: NDArray[np.float64] | None = None,
) -> BorderedSolution:
    """Return the update (n,) minimizing the ridge objective of ``solver`` with right-hand side b, with C dtheta = d.

    The constraints should pass :func:`~genie_inr.edit.check_constraints` first. A constraint that only
    involves functions without samples (which the solver keeps at zero change) cannot hold and is refused.
    ``unconstrained``: x0 = A^-1 b when the caller has it already (from cached solutions), so that only
    the constraint rows are solved for, and of those only the rows the solver has not seen
    (:meth:`~genie_inr.lift.LiftedRidgeSolver.solve_rows`).

    Examples
    --------
    >>> solver = LiftedRidgeSolver(np.diag([2.0, 2.0]), function_dim=1, ridge=0.0)
    >>> C = LinearConstraints(np.array([[1.0, 1.0]]), np.array([1.0]), ("sum",))
    >>> bordered_solve(solver, np.array([4.0, 0.0]), C).delta.round(12).tolist()  # min (x-2)^2 + y^2, x + y = 1
    [1.5, -0.5]
    """
    rhs = np.asarray(b, dtype=np.float64)
    C, d = constraints.rows, constraints.values
    if rhs.shape != (solver.dim,) or C.shape[1] != solver.dim:
        raise GenieInputError(f"right-hand side {rhs.shape} and constraints {C.shape} must have {solver.dim} columns")
    if unconstrained is not None and unconstrained.shape != (solver.dim,):
        raise GenieInputError(f"the unconstrained solution has shape {unconstrained.shape}, not ({solver.dim},)")
    if unconstrained is None:
        X = solver.solve(np.column_stack([rhs, C.T]))
        x0, Z = X[:, 0], X[:, 1:]
    else:
        x0 = unconstrained
        Z = solver.solve_rows(C) if constraints.count else np.zeros((solver.dim, 0))
    if constraints.count == 0:
        return BorderedSolution(x0, np.zeros(0), x0)
    S = C @ Z
    S = (S + S.T) / 2.0
    diagonal = np.diagonal(S)
    if np.any(diagonal <= 0.0):
        name = constraints.names[int(np.argmin(diagonal))]
        raise GenieInputError(
            f"constraint '{name}' involves only partition functions without samples, which the edit leaves unchanged"
        )
    try:
        nu = np.linalg.solve(S, C @ x0 - d)
        delta = x0 - Z @ nu
        # One step of iterative refinement, as constrained_solve: S can be ill-conditioned on weak modes.
        step = np.linalg.solve(S, C @ delta - d)
    except np.linalg.LinAlgError:
        raise GenieInputError(f"the constraints {', '.join(constraints.names)} cannot all hold") from None
    return BorderedSolution(delta - Z @ step, nu + step, x0)


def constrained_fit_sq(
    solution: BorderedSolution, b: NDArray[np.float64], C: NDArray[np.float64], gamma: float
) -> float:
    """Return ||H' dtheta||^2 = dtheta^T G' dtheta of a :func:`bordered_solve` solution, in O(m n).

    (G' + gamma I) dtheta = b - C^T nu, so dtheta^T G' dtheta = dtheta^T b - (C dtheta)^T nu - gamma |dtheta|^2.
    """
    delta = solution.delta
    value = float(delta @ b) - float((C @ delta) @ solution.multipliers) - gamma * float(delta @ delta)
    return max(value, 0.0)
