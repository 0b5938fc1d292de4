"""The bordered solve is the constrained ridge minimizer: the KKT system's, and constrained_solve's, in one solve."""

import numpy as np
import pytest

from genie_inr.edit import LinearConstraints, constrained_solve
from genie_inr.errors import GenieInputError
from genie_inr.lift import LiftedRidgeSolver, bordered_solve, constrained_fit_sq


def _problem(n=40, m=3, seed=0):
    rng = np.random.default_rng(seed)
    H = rng.normal(size=(120, n))
    G = H.T @ H
    y = rng.normal(size=120)
    C = LinearConstraints(rng.normal(size=(m, n)), rng.normal(size=m), tuple(f"c{i}" for i in range(m)))
    return H, G, y, C


def test_bordered_solve_equals_the_kkt_solution_and_holds_the_constraints():
    H, G, y, C = _problem()
    solver = LiftedRidgeSolver(G, function_dim=4, ridge=1e-6)
    b = H.T @ y
    solution = bordered_solve(solver, b, C)
    n, m = G.shape[0], C.count
    K = np.block([[G + solver.gamma * np.eye(n), C.rows.T], [C.rows, np.zeros((m, m))]])
    expected = np.linalg.solve(K, np.r_[b, C.values])
    assert np.linalg.norm(solution.delta - expected[:n]) <= 1e-10 * np.linalg.norm(expected[:n])
    assert np.abs(C.residuals(solution.delta)).max() <= 1e-12
    assert np.linalg.norm(solution.multipliers - expected[n:]) <= 1e-8 * np.linalg.norm(expected[n:])
    assert np.allclose(solution.unconstrained, solver.solve(b), rtol=0, atol=1e-14 * np.abs(solver.solve(b)).max())


def test_bordered_solve_equals_constrained_solve():
    H, G, y, C = _problem(seed=1)
    solver = LiftedRidgeSolver(G, function_dim=2, ridge=1e-8)
    b = H.T @ y
    assert np.allclose(bordered_solve(solver, b, C).delta, constrained_solve(solver.solve, b, C), rtol=1e-10, atol=0)


def test_the_fit_from_the_multipliers_equals_the_quadratic_form():
    H, G, y, C = _problem(seed=2)
    solver = LiftedRidgeSolver(G, function_dim=4, ridge=1e-6)
    b = H.T @ y
    solution = bordered_solve(solver, b, C)
    expected = float(np.sum((H @ solution.delta) ** 2))
    assert constrained_fit_sq(solution, b, C.rows, solver.gamma) == pytest.approx(expected, rel=1e-9)


def test_no_constraints_is_the_ridge_solution():
    H, G, y, C = _problem(seed=3)
    solver = LiftedRidgeSolver(G, function_dim=4)
    b = H.T @ y
    empty = LinearConstraints(np.zeros((0, G.shape[0])), np.zeros(0), ())
    solution = bordered_solve(solver, b, empty)
    assert np.array_equal(solution.delta, solver.solve(b)) and solution.multipliers.shape == (0,)


def test_a_constraint_on_functions_without_samples_is_refused():
    """Columns 4..7 (the second function) hold no samples: the solver keeps them at zero, a constraint there fails."""
    H, G, y, _ = _problem(n=8, seed=4)
    G[4:, :] = G[:, 4:] = 0.0
    row = np.zeros((1, 8))
    row[0, 5] = 1.0
    C = LinearConstraints(row, np.array([1.0]), ("empty function",))
    with pytest.raises(GenieInputError, match="without samples"):
        bordered_solve(LiftedRidgeSolver(G, function_dim=4), H.T @ y, C)
    with pytest.raises(GenieInputError, match="columns"):
        bordered_solve(LiftedRidgeSolver(G, function_dim=4), np.zeros(3), C)
