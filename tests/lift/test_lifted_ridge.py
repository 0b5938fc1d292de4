"""The lifted ridge solve equals a dense least-squares solve, and functions without samples do not change."""

import numpy as np
import pytest

from genie_inr.edit import RidgeSolver
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.lift import (
    DEFAULT_LIFTED_RIDGE,
    BSplinePartition,
    LiftedFeatures,
    LiftedRidgeSolver,
    active_columns,
    largest_eigenvalue,
    lifted_gram,
    principal_submatrix,
)
from genie_inr.modes import deformation_modes


def _features(cells: int, degree: int, X: np.ndarray, d: int = 4, seed: int = 0) -> LiftedFeatures:
    rng = np.random.default_rng(seed)
    A = np.concatenate([rng.normal(size=(len(X), d - 1)), np.ones((len(X), 1))], axis=1)
    partition = BSplinePartition(cells, degree)
    return LiftedFeatures(A, partition.sparse_values(X), partition)


@pytest.mark.parametrize(("cells", "degree", "ridge"), [(3, 2, 1e-7), (4, 2, 1e-4), (4, 3, 1e-9)])
def test_lifted_solve_equals_dense_least_squares_on_the_augmented_system(cells, degree, ridge):
    X = np.random.default_rng(1).uniform(-1, 1, (1200, 3))
    f = _features(cells, degree, X)
    y = np.sin(3 * X[:, 0]) * X[:, 1] + 0.1
    solver = LiftedRidgeSolver(lifted_gram(f).G, f.function_dim, ridge)
    delta = solver.solve(f.rmatvec(y))
    H = f.dense()
    gamma = ridge * np.linalg.eigvalsh(H.T @ H)[-1]
    augmented = np.vstack([H, np.sqrt(gamma) * np.eye(f.dim)])
    expected = np.linalg.lstsq(augmented, np.r_[y, np.zeros(f.dim)], rcond=None)[0]
    assert solver.gamma == pytest.approx(gamma, rel=1e-6)
    assert np.linalg.norm(delta - expected) <= 1e-6 * np.linalg.norm(expected)


def test_lifted_solver_agrees_with_the_plain_ridge_solver_given_the_lifted_gram():
    X = np.random.default_rng(2).uniform(-1, 1, (900, 3))
    f = _features(3, 2, X)
    G = lifted_gram(f).G
    b = f.rmatvec(np.cos(2 * X[:, 2]))
    plain = RidgeSolver(
        G,
        deformation_modes(
            GramOperator(G=G, num_points=900, bias=False, normalized=False, seconds_features=0.0, seconds_gram=0.0)
        ),
        1e-8,
        method="cholesky",
    )
    lifted = LiftedRidgeSolver(G, f.function_dim, 1e-8)
    assert lifted.gamma == pytest.approx(plain.gamma, rel=1e-6)
    assert np.linalg.norm(lifted.solve(b) - plain.solve(b)) <= 1e-6 * np.linalg.norm(plain.solve(b))
    assert lifted.condition_number == pytest.approx(plain.condition_number, rel=1e-2)
    assert lifted.gram_condition_number == pytest.approx(plain.gram_condition_number, rel=1e-2)


def test_functions_without_samples_get_exactly_zero_change():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (3000, 3))
    X[:, 0] = -np.abs(X[:, 0])  # nothing at x > 0, the support of the last B-spline in x (m = 4, degree 2)
    f = _features(4, 2, X)
    solver = LiftedRidgeSolver(lifted_gram(f).G, f.function_dim)
    delta = solver.solve(f.rmatvec(rng.normal(size=len(X)))).reshape(4, 4, 4, f.function_dim)
    assert np.all(delta[3] == 0.0)
    assert np.all(np.abs(delta[:3]).max(axis=-1) > 0.0)
    assert len(solver.active) == 48 * f.function_dim
    assert solver.gram_condition_number == float("inf")
    assert solver.condition_number <= 1.01 * (1.0 + 1.0 / DEFAULT_LIFTED_RIDGE)


def test_largest_eigenvalue_and_the_active_columns():
    rng = np.random.default_rng(4)
    B = rng.normal(size=(400, 300))
    G = B.T @ B
    assert largest_eigenvalue(G) == pytest.approx(np.linalg.eigvalsh(G)[-1], rel=1e-6)
    G[:, 3:6] = G[3:6, :] = 0.0
    assert active_columns(G, 3).tolist() == [0, 1, 2, *range(6, 300)]
    with pytest.raises(GenieInputError):
        active_columns(G, 7)


def test_a_singular_gram_without_ridge_and_an_empty_gram_are_refused():
    X = np.random.default_rng(5).uniform(-1, 1, (30, 3))  # 30 samples, 108 unknowns: singular
    f = _features(3, 2, X)
    with pytest.raises(GenieInputError, match="singular"):
        LiftedRidgeSolver(lifted_gram(f).G, f.function_dim, ridge=0.0)
    with pytest.raises(GenieInputError, match="no data"):
        LiftedRidgeSolver(np.zeros((8, 8)), 4)
    with pytest.raises(GenieInputError):
        LiftedRidgeSolver(np.eye(8), 4, ridge=-1.0)


def test_a_failed_cholesky_falls_back_to_the_clipped_eigendecomposition(caplog):
    G = np.array([[1.0, 2.0], [2.0, 1.0]])  # indefinite: eigenvalues 3 and -1, clipped to 0
    solver = LiftedRidgeSolver(G, 2, ridge=0.1)
    assert solver.method == "eigh" and "Cholesky" in caplog.text
    v = np.array([1.0, 1.0]) / np.sqrt(2.0)
    w = np.array([1.0, -1.0]) / np.sqrt(2.0)
    gamma = 0.1 * 3.0
    assert np.allclose(solver.solve(v + w), v / (3.0 + gamma) + w / gamma, rtol=1e-12, atol=0)


@pytest.mark.parametrize("cols", [[0, 1, 2, 5, 6, 9], [3], list(range(10)), [0, 2, 4, 6, 8]])
def test_principal_submatrix_equals_the_gather_of_its_rows_and_columns(cols):
    G = np.random.default_rng(0).normal(size=(10, 10))
    block = principal_submatrix(G, np.array(cols))
    assert np.array_equal(block, G[np.ix_(cols, cols)])
    assert not np.shares_memory(block, G)


def test_principal_submatrix_of_every_column_is_the_matrix_itself_when_no_copy_is_asked():
    G = np.random.default_rng(0).normal(size=(6, 6))
    assert principal_submatrix(G, np.arange(6), copy=False) is G


def test_an_inverted_solver_answers_as_its_factor_did():
    from genie_inr.lift.lifted_ridge import INVERSE_MIN_DIM

    rng = np.random.default_rng(0)
    n = INVERSE_MIN_DIM + 3
    H = rng.normal(size=(2 * n, n))
    G = H.T @ H
    solver = LiftedRidgeSolver(G, function_dim=1, ridge=1e-6)
    A = G + solver.gamma * np.eye(n)
    B = rng.normal(size=(n, 20))
    by_factor = solver.solve(B[:, 0])
    assert solver.seconds_inverse == 0.0
    solver.invert()
    solver.invert()  # once only
    assert solver.seconds_inverse > 0.0
    one, few, many = solver.solve(B[:, 0]), solver.solve(B[:, :3]), solver.solve(B)
    for x, b in ((by_factor, B[:, 0]), (one, B[:, 0]), (few, B[:, :3]), (many, B)):
        np.testing.assert_allclose(A @ x, b, rtol=0, atol=1e-8 * np.abs(B).max())
    np.testing.assert_allclose(one, by_factor, rtol=0, atol=1e-10 * np.abs(by_factor).max())


def test_a_small_solver_keeps_its_factor_when_asked_to_invert():
    rng = np.random.default_rng(0)
    H = rng.normal(size=(40, 12))
    solver = LiftedRidgeSolver(H.T @ H, function_dim=3)
    x = solver.solve(H.T @ np.ones(40))
    solver.invert()
    assert solver.seconds_inverse == 0.0 and np.array_equal(solver.solve(H.T @ np.ones(40)), x)


def test_constraint_rows_seen_before_are_answered_from_their_kept_solutions(monkeypatch):
    from genie_inr.lift import lifted_ridge

    rng = np.random.default_rng(1)
    H = rng.normal(size=(60, 12))
    solver = LiftedRidgeSolver(H.T @ H, function_dim=3, ridge=1e-6)
    volume, first, second = rng.normal(size=(3, 12))
    Z = solver.solve_rows(np.stack([first, volume]))
    np.testing.assert_array_equal(Z, solver.solve(np.stack([first, volume]).T))
    solved = []
    monkeypatch.setattr(solver, "solve", lambda b: solved.append(b.shape[1]) or LiftedRidgeSolver.solve(solver, b))
    again = solver.solve_rows(np.stack([second, volume]))  # a new handle row beside the same volume row
    assert solved == [1]  # only the new row is solved for
    np.testing.assert_array_equal(again[:, 1], Z[:, 1])
    np.testing.assert_array_equal(again[:, 0], LiftedRidgeSolver.solve(solver, second[:, None])[:, 0])
    for _ in range(lifted_ridge.ROW_SOLUTIONS):  # the oldest rows leave first
        solver.solve_rows(rng.normal(size=(1, 12)))
    solved.clear()
    solver.solve_rows(volume[None])
    assert solved == [1]
    with pytest.raises(GenieInputError, match="constraint rows have shape"):
        solver.solve_rows(np.ones((1, 5)))
