"""One ridge: gamma relative to the regularized matrix, one solver for the session, weighted and penalized solves."""

import numpy as np
import pytest

from genie_inr.edit import RidgeSolver, absolute_ridge, penalized_least_squares
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.modes import deformation_modes


def test_absolute_ridge_is_the_relative_ridge_times_the_chosen_scale():
    assert absolute_ridge(1e-3, "lambda_max", 400.0, 100.0) == pytest.approx(0.4, rel=1e-15)
    assert absolute_ridge(1e-3, "trace", 400.0, 100.0) == pytest.approx(0.1, rel=1e-15)
    assert absolute_ridge(1.0, "lambda_max", 0.0, 0.0) > 0.0  # a zero matrix still gets a positive gamma
    with pytest.raises(GenieInputError, match="ridge must be a non-negative number"):
        absolute_ridge(-1.0, "trace", 1.0, 1.0)
    with pytest.raises(GenieInputError, match="ridge scale must be one of"):
        absolute_ridge(1.0, "max", 1.0, 1.0)


def test_of_matrix_is_the_solver_of_the_gram_with_the_same_modes():
    G = np.diag([4.0, 1.0, 0.25])
    solver = RidgeSolver.of_matrix(G, ridge=0.25)  # gamma = 0.25 * 4 = 1
    assert solver.gamma == 1.0
    np.testing.assert_allclose(solver.solve(np.array([5.0, 2.0, 1.25])), [1.0, 1.0, 1.0], rtol=1e-14)
    modes = deformation_modes(GramOperator(G=G, num_points=1, bias=False, normalized=False))
    same = RidgeSolver(G, modes, ridge=0.25)
    assert same.gamma == solver.gamma and same.condition_number == solver.condition_number == pytest.approx(
        4.0
    )  # 5 / 1.25
    with pytest.raises(GenieInputError, match="square"):
        RidgeSolver.of_matrix(np.zeros((2, 3)))


def test_a_relative_ridge_means_the_same_at_any_scale_of_the_rows():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(200, 6)) @ np.diag([1.0, 1.0, 1e-3, 1e-4, 1e-5, 1e-6])
    y = rng.normal(size=200)
    x = penalized_least_squares(A, y, ridge=1e-6, ridge_scale="lambda_max")
    # Rows and values scaled by 1000: the solution is unchanged, since gamma scales with A^T A.
    scaled = penalized_least_squares(1e3 * A, 1e3 * y, ridge=1e-6, ridge_scale="lambda_max")
    np.testing.assert_allclose(scaled, x, rtol=1e-9)
    # ... and it equals the augmented least squares with sqrt(gamma) I rows.
    gamma = 1e-6 * np.linalg.eigvalsh(A.T @ A)[-1]
    expected = np.linalg.lstsq(np.vstack([A, np.sqrt(gamma) * np.eye(6)]), np.r_[y, np.zeros(6)], rcond=None)[0]
    np.testing.assert_allclose(x, expected, rtol=1e-8)


def test_the_penalty_is_part_of_the_matrix_and_the_default_ridge_only_keeps_it_definite():
    # Two rows see x0 only; the metric penalizes x1 only: with a penalty both are determined, x1 = 0.
    A = np.array([[1.0, 0.0], [1.0, 0.0]])
    y = np.array([1.0, 3.0])
    x = penalized_least_squares(A, y, penalty=2.0, metric=np.diag([0.0, 1.0]))
    np.testing.assert_allclose(x, [2.0, 0.0], atol=1e-11)
    # Without the penalty x1 is unseen: the 1e-12 ridge picks the minimum-norm solution instead of failing.
    np.testing.assert_allclose(penalized_least_squares(A, y), [2.0, 0.0], atol=1e-11)
    with pytest.raises(GenieInputError, match="penalty weight"):
        penalized_least_squares(A, y, penalty=-1.0)
    with pytest.raises(GenieInputError, match="metric has shape"):
        penalized_least_squares(A, y, penalty=1.0, metric=np.eye(3))
    with pytest.raises(GenieInputError, match="do not match"):
        penalized_least_squares(A, y[:1])
