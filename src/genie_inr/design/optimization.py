"""Optimization in the design space: minimize any torch function of c, with exact linear constraints and bounds.

``optimize(space, objective, c0, constraints, method, bounds)``:

- ``objective(c)`` takes c (k,) float64 with gradients and returns a scalar tensor; build it from
  :class:`~genie_inr.design.LevelSetIntegrals`, :class:`~genie_inr.design.PointDistances`, or the
  space itself (``space(x, c)``, any function of f at points).
- :class:`CoefficientConstraint` A c = b is exact with every method: c = c_p + N z over the null space
  N of A, and the optimizer moves z only. Closed-form edit constraints on the update
  A_theta dtheta = b (handle points, fixed points, the first-order volume, as the constrained
  editor builds them) become A_theta B c = b (:meth:`CoefficientConstraint.on_update`).
- ``method="lbfgs"`` (scipy's L-BFGS-B): bounds are exact when there are no linear constraints;
  with them, the box is not enforced and the result says whether it holds (``within_bounds``).
  ``method="slsqp"``: bounds, linear constraints and nonlinear equality constraints (callables
  g(c) -> tensor (r,), g = 0) are all enforced.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.design.space import DesignSpace
from genie_inr.errors import GenieInputError

METHODS = ("lbfgs", "slsqp")
Objective = Callable[[torch.Tensor], torch.Tensor]


@dataclass(frozen=True)
class CoefficientConstraint:
    """A c = b on the design coefficients c, exactly: A (r, k), b (r,). (Rows on the update dtheta are
    :class:`~genie_inr.edit.LinearConstraints`.)"""

    A: NDArray[np.float64]
    b: NDArray[np.float64]

    def __post_init__(self) -> None:
        A = np.atleast_2d(np.asarray(self.A, dtype=np.float64))
        b = np.atleast_1d(np.asarray(self.b, dtype=np.float64))
        if b.shape != (A.shape[0],) or not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            raise GenieInputError(f"a linear constraint needs finite A (r, k) and b (r,), got {A.shape} and {b.shape}")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "b", b)

    @staticmethod
    def on_update(space: DesignSpace, A: ArrayLike, b: ArrayLike) -> CoefficientConstraint:
        """Return the constraint A dtheta = b on the head's update, dtheta = B c, as (A B) c = b."""
        A_theta = np.atleast_2d(np.asarray(A, dtype=np.float64))
        if A_theta.shape[1] != space.spec.basis.shape[0]:
            raise GenieInputError(f"A has {A_theta.shape[1]} columns, the head has {space.spec.basis.shape[0]}")
        return CoefficientConstraint(A_theta @ space.spec.basis, np.asarray(b, dtype=np.float64))

    @staticmethod
    def fixed_points(space: DesignSpace, Q: ArrayLike) -> CoefficientConstraint:
        """Return f(q; c) = f(q; 0) at points Q (r, 3): P(Q) c = 0, so the base surface's points there stay on it."""
        _, P = space.field_basis(np.asarray(Q, dtype=np.float64))
        return CoefficientConstraint(P, np.zeros(len(P)))


@dataclass(frozen=True)
class OptimizationResult:
    """Where the optimizer stopped, and how it got there."""

    c: NDArray[np.float64]
    """(k,) the design coordinates found."""
    objective: float
    iterations: int
    evaluations: int
    success: bool
    message: str
    constraint_residual: float
    """max |A c - b| over the linear constraints (0 without any), and |g(c)| for nonlinear ones."""
    within_bounds: bool
    free_dimensions: int
    """k minus the rank of the linear constraints."""
    seconds: float


def _null_space(
    constraints: Sequence[CoefficientConstraint], k: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return (c_p (k,), N (k, k - r)): every c = c_p + N z satisfies the constraints, r their rank."""
    if not constraints:
        return np.zeros(k), np.eye(k)
    A = np.concatenate([con.A for con in constraints])
    b = np.concatenate([con.b for con in constraints])
    if A.shape[1] != k:
        raise GenieInputError(f"a linear constraint has {A.shape[1]} columns, the space has k = {k}")
    U, s, Vt = np.linalg.svd(A)
    rank = int(np.sum(s > max(A.shape) * np.finfo(np.float64).eps * (s[0] if len(s) else 0.0)))
    c_p = Vt[:rank].T @ ((U[:, :rank].T @ b) / s[:rank])
    residual = float(np.max(np.abs(A @ c_p - b))) if len(b) else 0.0
    if residual > 1e-9 * max(1.0, float(np.max(np.abs(b)))):
        raise GenieInputError(
            f"the linear constraints cannot all hold (least-squares residual {residual:.3g}): they contradict "
            "each other"
        )
    if rank == k:
        raise GenieInputError(f"the linear constraints have rank {rank} = k: they fix c completely, nothing is free")
    return c_p, Vt[rank:].T


def optimize(
    space: DesignSpace,
    objective: Objective,
    c0: ArrayLike | None = None,
    constraints: Sequence[CoefficientConstraint | Callable[[torch.Tensor], torch.Tensor]] = (),
    method: str = "lbfgs",
    bounds: ArrayLike | str | None = "auto",
    max_iter: int = 50,
    tolerance: float = 1e-12,
) -> OptimizationResult:
    """Minimize ``objective(c)`` over the design space; see the module docstring.

    Parameters
    ----------
    space : the design space (its ``k`` fixes the size of c).
    objective : c (k,) float64 tensor -> scalar tensor, differentiable.
    c0 : the start (default 0, the model itself); projected onto the linear constraints.
    constraints : :class:`CoefficientConstraint` (exact) and, for ``slsqp``, callables g(c) = 0.
    method : ``lbfgs`` or ``slsqp``.
    bounds : ``"auto"`` (:meth:`DesignSpace.bounds`), None (unbounded) or a (k, 2) array.
    max_iter, tolerance : the optimizer's iteration limit and its tolerance on the objective.
    """
    if method not in METHODS:
        raise GenieInputError(f"method must be one of {', '.join(METHODS)}, got '{method}'")
    if max_iter < 1:
        raise GenieInputError(f"max_iter must be at least 1, got {max_iter}")
    k = space.k
    linear = [con for con in constraints if isinstance(con, CoefficientConstraint)]
    nonlinear = [con for con in constraints if not isinstance(con, CoefficientConstraint)]
    if nonlinear and method != "slsqp":
        raise GenieInputError("nonlinear constraints need method='slsqp' (lbfgs takes linear constraints only)")
    if isinstance(bounds, str):
        if bounds != "auto":
            raise GenieInputError(f"bounds must be 'auto', None or a (k, 2) array, got '{bounds}'")
        box: NDArray[np.float64] | None = space.bounds()
    else:
        box = None if bounds is None else np.asarray(bounds, dtype=np.float64)
    if box is not None and box.shape != (k, 2):
        raise GenieInputError(f"bounds must have shape ({k}, 2), got {box.shape}")
    start = np.zeros(k) if c0 is None else space.check_coordinates(c0)
    if start.shape != (k,):
        raise GenieInputError(f"c0 must have shape ({k},), got {start.shape}")
    c_p, N = _null_space(linear, k)
    Nt = torch.from_numpy(N)
    cpt = torch.from_numpy(c_p)

    def value_and_grad(fn: Callable[[torch.Tensor], torch.Tensor], z: NDArray[np.float64]) -> tuple[float, NDArray]:
        zt = torch.from_numpy(np.asarray(z, dtype=np.float64)).requires_grad_(True)
        out = fn(cpt + Nt @ zt)
        (g,) = torch.autograd.grad(out, zt)
        return float(out.detach()), g.numpy().astype(np.float64)

    def fun(z: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        return value_and_grad(objective, z)

    z0 = N.T @ (start - c_p)
    t0 = time.perf_counter()
    if method == "lbfgs":
        zbounds = list(map(tuple, box)) if (box is not None and not linear) else None
        res = scipy.optimize.minimize(
            fun,
            z0,
            jac=True,
            method="L-BFGS-B",
            bounds=zbounds,
            options={"maxiter": max_iter, "ftol": tolerance, "gtol": 1e-12, "maxls": 40},
        )
    else:
        cons = []
        for g in nonlinear:
            cons.append(
                {
                    "type": "eq",
                    "fun": lambda z, g=g: g(cpt + Nt @ torch.from_numpy(z)).detach().numpy().reshape(-1),
                    "jac": lambda z, g=g: torch.autograd.functional.jacobian(
                        lambda zz: g(cpt + Nt @ zz).reshape(-1), torch.from_numpy(z)
                    ).numpy(),
                }
            )
        if box is not None:
            # l <= c_p + N z <= u as two inequality blocks on z.
            cons.append({"type": "ineq", "fun": lambda z: c_p + N @ z - box[:, 0], "jac": lambda z: N})
            cons.append({"type": "ineq", "fun": lambda z: box[:, 1] - c_p - N @ z, "jac": lambda z: -N})
        res = scipy.optimize.minimize(
            fun, z0, jac=True, method="SLSQP", constraints=cons, options={"maxiter": max_iter, "ftol": tolerance}
        )
    seconds = time.perf_counter() - t0
    c = c_p + N @ res.x
    residual = max((float(np.max(np.abs(con.A @ c - con.b))) for con in linear), default=0.0)
    for g in nonlinear:
        residual = max(residual, float(g(torch.from_numpy(c)).detach().abs().max()))
    inside = box is None or bool(np.all(c >= box[:, 0] - 1e-9) and np.all(c <= box[:, 1] + 1e-9))
    return OptimizationResult(
        c=c,
        objective=float(res.fun),
        iterations=int(res.nit),
        evaluations=int(res.nfev),
        success=bool(res.success),
        message=str(res.message),
        constraint_residual=residual,
        within_bounds=inside,
        free_dimensions=int(N.shape[1]),
        seconds=seconds,
    )
