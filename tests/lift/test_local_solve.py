"""The local solve's free functions, columns and cached factorizations."""

import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.lift import (
    BSplinePartition,
    LiftedFeatures,
    LiftedRidgeSolver,
    LocalSolverCache,
    function_columns,
    lifted_gram,
    local_functions,
    ridge_reference,
)


def test_free_functions_are_those_whose_support_box_meets_the_ball():
    p = BSplinePartition(
        6, 2
    )  # per axis: B_0 [-1, -0.5], B_1 [-1, 0], B_2 [-1, 0.5], B_3 [-0.5, 1], B_4 [0, 1], B_5 [0.5, 1]
    F = local_functions(p, [[0.7, 0.7, 0.7]], 0.1)  # the ball spans [0.6, 0.8] per axis: B_3, B_4, B_5 meet it
    assert F.tolist() == sorted(np.ravel_multi_index(np.meshgrid(*[[3, 4, 5]] * 3, indexing="ij"), (6, 6, 6)).ravel())
    # Reach 0.25: B_2's box is 0.2 away along one axis (in), sqrt(2) 0.2 along two (out): 27 + 3 x 9 functions.
    wider = local_functions(p, [[0.7, 0.7, 0.7]], 0.1, margin=0.15)
    assert len(wider) == 27 + 3 * 9 and set(F) < set(wider)
    boxes = p.function_boxes()
    gap = np.maximum(boxes[:, :, 0] - 0.7, 0.0) + np.maximum(0.7 - boxes[:, :, 1], 0.0)
    assert F.tolist() == np.flatnonzero(np.linalg.norm(gap, axis=1) <= 0.1).tolist()


def test_a_target_outside_the_ball_adds_its_functions():
    p = BSplinePartition(6, 2)
    F = local_functions(p, [[0.7, 0.7, 0.7]], 0.1, points=[[-0.9, 0.7, 0.7]])
    s = p.sparse_values(np.array([[-0.9, 0.7, 0.7]]))
    assert set(s.indices[0][s.values[0] > 0]) <= set(F)
    assert len(F) > 27


def test_function_columns_are_the_blocks_of_each_function():
    assert function_columns([0, 2], 3).tolist() == [0, 1, 2, 6, 7, 8]


def test_the_local_solver_is_the_block_solve_with_the_whole_gamma_and_is_cached():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (1500, 3))
    partition = BSplinePartition(4, 2)
    A = np.concatenate([rng.normal(size=(1500, 3)), np.ones((1500, 1))], axis=1)
    f = LiftedFeatures(A, partition.sparse_values(X), partition)
    G = lifted_gram(f).G
    reference = ridge_reference(G)
    cache = LocalSolverCache(G, 4, reference, ridge=1e-6, size=2)
    F = np.array([1, 5, 21, 63])
    solver = cache.get(F)
    cols = function_columns(F, 4)
    block = G[np.ix_(cols, cols)]
    gamma = 1e-6 * np.linalg.eigvalsh(G)[-1]
    b = rng.normal(size=len(cols))
    assert solver.gamma == pytest.approx(gamma, rel=1e-6)
    assert np.allclose(solver.solve(b), np.linalg.solve(block + gamma * np.eye(len(cols)), b), rtol=1e-8, atol=0)
    assert cache.get(F) is solver and cache.factorizations == 1
    cache.get(np.array([0])), cache.get(np.array([2]))
    assert len(cache) == 2 and cache.factorizations == 3
    assert cache.get(F) is not solver  # evicted, least recently used first
    with pytest.raises(GenieInputError):
        cache.get(np.array([3, 1]))
    with pytest.raises(GenieInputError):
        local_functions(partition, [[0, 0, 0]], 0.0)


def test_a_given_reference_sets_gamma_and_lambda_max_is_found_on_demand():
    G = np.diag([4.0, 1.0])
    solver = LiftedRidgeSolver(G, function_dim=1, ridge=0.5, reference=10.0)
    assert solver.gamma == 5.0 and solver.lambda_max == pytest.approx(4.0)
    with pytest.raises(GenieInputError):
        LiftedRidgeSolver(G, function_dim=1, reference=-1.0)
