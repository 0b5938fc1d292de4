"""Exact linear equality constraints C dtheta = d on a last-layer update, and the helpers that build them.

- handle: the edited surface passes through q, h(q)^T (theta + dtheta) = 0, i.e. h(q)^T dtheta = -f(q);
- fixed point: the SDF at p does not change, h(p)^T dtheta = 0 (a surface point stays on the surface);
- volume: the first-order change of the enclosed volume, -int_S dtheta^T h / |grad f| dA, equals a
  given dV (see :class:`genie_inr.edit.locality.BaseSurface`).

:func:`constrained_solve` minimizes the (weighted) ridge objective subject to them through the
KKT system, eliminated with the ridge factorization: with A = H^T W H + gamma I and b = H^T W y,

    dtheta = A^-1 (b - C^T lambda),   (C A^-1 C^T) lambda = C A^-1 b - d,

in float64, followed by one step of iterative refinement on the constraint residual. m
constraints cost m back-substitutions and an m x m solve. Constraints that are linearly
dependent (the same point twice, more constraints than parameters) or that contradict each other
are refused by :func:`check_constraints` before any solve.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import EditableModel

#: Singular values of the row-normalized C below this fraction of the largest mean dependent rows.
RANK_TOLERANCE = 1e-9
#: A dependent system whose least-squares residual exceeds this (relative to |d| + max |C|) contradicts itself.
CONSISTENCY_TOLERANCE = 1e-8


@dataclass(frozen=True)
class LinearConstraints:
    """m exact equality constraints ``rows @ dtheta = values`` on the update dtheta (D,)."""

    rows: NDArray[np.float64]
    """(m, D) C."""
    values: NDArray[np.float64]
    """(m,) d."""
    names: tuple[str, ...]
    """(m,) what each constraint is, for messages and diagnostics."""

    def __post_init__(self) -> None:
        C = np.asarray(self.rows, dtype=np.float64)
        d = np.asarray(self.values, dtype=np.float64)
        if C.ndim != 2 or d.shape != (len(C),) or len(self.names) != len(C):
            raise GenieInputError(f"constraints: rows {C.shape}, values {d.shape} and {len(self.names)} names differ")
        if not (np.all(np.isfinite(C)) and np.all(np.isfinite(d))):
            raise GenieInputError("constraints hold NaN or Inf values")
        object.__setattr__(self, "rows", C)
        object.__setattr__(self, "values", d)

    @property
    def count(self) -> int:
        """m."""
        return int(len(self.values))

    def residuals(self, delta: ArrayLike) -> NDArray[np.float64]:
        """Return C dtheta - d (m,)."""
        return self.rows @ np.asarray(delta, dtype=np.float64) - self.values


def no_constraints(dim: int) -> LinearConstraints:
    """Return the empty set of constraints on a (dim,) update."""
    return LinearConstraints(np.zeros((0, dim)), np.zeros(0), ())


def combined_constraints(parts: Sequence[LinearConstraints]) -> LinearConstraints:
    """Return the constraints of all ``parts`` together (at least one part)."""
    if not parts:
        raise GenieInputError("no constraints to combine")
    return LinearConstraints(
        np.concatenate([p.rows for p in parts]),
        np.concatenate([p.values for p in parts]),
        tuple(n for p in parts for n in p.names),
    )


def handle_constraints(
    model: EditableModel, Q: ArrayLike, theta: ArrayLike, bias: bool = True, name: str = "handle"
) -> LinearConstraints:
    """Return the constraints that the edited head's zero level set passes through each point of Q (k, 3).

    ``theta`` is the head's current parameters (D,): each row is h(q)^T dtheta = -h(q)^T theta.
    Q is in the model's normalized frame.
    """
    P = domain_points(Q, name)
    rows = feature_matrix(model, P, bias)
    t = np.asarray(theta, dtype=np.float64)
    if t.shape != (rows.shape[1],):
        raise GenieInputError(f"head parameters have {t.size} entries, the features {rows.shape[1]}")
    return LinearConstraints(rows, -(rows @ t), tuple(f"{name} {i}" for i in range(len(P))))


def fixed_point_constraints(model: EditableModel, P: ArrayLike, bias: bool = True) -> LinearConstraints:
    """Return the constraints that the SDF at each point of P (k, 3) does not change: h(p)^T dtheta = 0."""
    X = domain_points(P, "fixed point")
    rows = feature_matrix(model, X, bias)
    return LinearConstraints(rows, np.zeros(len(X)), tuple(f"fixed point {i}" for i in range(len(X))))


def domain_points(P: ArrayLike, what: str) -> NDArray[np.float64]:
    """Return P as float64 (k, 3), or raise unless its points are finite and inside [-1, 1]^3 (normalized frame)."""
    X = np.asarray(P, dtype=np.float64)
    if X.ndim == 1 and X.shape == (3,):
        X = X[None]
    if X.ndim != 2 or X.shape[1] != 3 or len(X) == 0:
        raise GenieInputError(f"{what} points must have shape (k, 3), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise GenieInputError(f"{what} points hold NaN or Inf coordinates")
    if np.any(np.abs(X) > 1.0):
        i = int(np.flatnonzero(np.any(np.abs(X) > 1.0, axis=1))[0])
        raise GenieInputError(
            f"{what} {i} at {np.round(X[i], 4).tolist()} lies outside the model's domain [-1, 1]^3 (normalized frame)"
        )
    return X


def check_constraints(constraints: LinearConstraints) -> None:
    """Raise GenieInputError if the constraints are linearly dependent or contradict each other.

    Rows are scaled to unit length first, so the test does not depend on how large each row is.
    Dependent but consistent constraints (the same point twice) are refused too: one of them says
    nothing, and dropping it is the caller's choice.
    """
    C, d = constraints.rows, constraints.values
    m, D = C.shape
    if m == 0:
        return
    if m > D:
        raise GenieInputError(f"{m} constraints on {D} parameters cannot all be independent: give at most {D}")
    norms = np.linalg.norm(C, axis=1)
    zero = np.flatnonzero(norms == 0.0)
    if len(zero):
        name = constraints.names[int(zero[0])]
        if d[zero[0]] != 0.0:
            raise GenieInputError(f"constraint '{name}' cannot hold: the edit cannot change anything it measures")
        raise GenieInputError(f"constraint '{name}' is empty: it does not depend on the update")
    Cn, dn = C / norms[:, None], d / norms
    U, s, Vt = np.linalg.svd(Cn, full_matrices=False)
    if s[-1] > RANK_TOLERANCE * s[0]:
        return
    involved = [constraints.names[i] for i in np.flatnonzero(np.abs(U[:, -1]) > 0.1)]
    keep = s > RANK_TOLERANCE * s[0]
    x = Vt[keep].T @ ((U[:, keep].T @ dn) / s[keep])
    misfit = float(np.linalg.norm(Cn @ x - dn))
    listed = ", ".join(involved)
    if misfit > CONSISTENCY_TOLERANCE * (1.0 + float(np.linalg.norm(dn))):
        raise GenieInputError(f"constraints contradict each other: {listed} cannot all hold (misfit {misfit:.3g})")
    raise GenieInputError(f"constraints are linearly dependent: {listed} say the same thing; drop one of them")


def constrained_solve(
    solve: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    b: NDArray[np.float64],
    constraints: LinearConstraints,
) -> NDArray[np.float64]:
    """Return the dtheta (D,) that minimizes the ridge objective with A^-1 = ``solve`` subject to C dtheta = d.

    Parameters
    ----------
    solve : x -> A^-1 x for (D,) or (D, m) arrays (a :class:`RidgeSolver`'s ``solve``).
    b : (D,) H^T W y.
    constraints : C (m, D), d (m,); checked with :func:`check_constraints` by the caller.
    """
    x0 = solve(b)
    if constraints.count == 0:
        return x0
    C, d = constraints.rows, constraints.values
    AinvCt = solve(C.T)  # (D, m)
    S = C @ AinvCt
    S = (S + S.T) / 2.0
    lam = np.linalg.solve(S, C @ x0 - d)
    delta = x0 - AinvCt @ lam
    # One step of iterative refinement: S can be ill-conditioned when a constraint leans on weak modes.
    delta = delta - AinvCt @ np.linalg.solve(S, C @ delta - d)
    return np.asarray(delta)
