"""The keep-weighted lifted Gram from the near samples only: kw G' - (kw - 1) G'_near is the weighted Gram."""

import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.lift import (
    BSplinePartition,
    LiftedFeatures,
    function_columns,
    keep_region_solve,
    lifted_gram,
    lifted_gram_block,
    ridge_reference,
)


def _features(n=2000, seed=0):
    rng = np.random.default_rng(seed)
    partition = BSplinePartition(4, 2)
    X = rng.uniform(-1, 1, (n, 3))
    A = np.concatenate([rng.normal(size=(n, 3)), np.ones((n, 1))], axis=1)
    return X, LiftedFeatures(A, partition.sparse_values(X), partition)


def test_the_gram_block_equals_the_block_of_the_whole_gram():
    _, f = _features()
    F = np.array([0, 7, 21, 22, 40, 63])
    cols = function_columns(F, 4)
    assert np.array_equal(lifted_gram_block(f, F), lifted_gram(f).G[np.ix_(cols, cols)])


def test_the_keep_weighted_block_is_the_weighted_gram():
    X, f = _features()
    F = np.arange(10, 40)
    cols = function_columns(F, 4)
    near = np.flatnonzero(np.linalg.norm(X - [0.5, 0.5, 0.5], axis=1) <= 0.6)
    G = lifted_gram(f).G
    keep = keep_region_solve(f, G[np.ix_(cols, cols)], F, near, 30.0, ridge_reference(G), ridge=1e-7)
    H = f.dense()[:, cols]
    w = np.full(len(X), 30.0)
    w[near] = 1.0
    expected = H.T @ (w[:, None] * H)
    assert np.abs(keep.solver.G - expected).max() <= 1e-12 * np.abs(expected).max()
    assert keep.solver.gamma == pytest.approx(1e-7 * 30.0 * np.linalg.eigvalsh(G)[-1], rel=1e-6)
    assert keep.weights(np.array([near[0], np.setdiff1d(np.arange(len(X)), near)[0]])).tolist() == [1.0, 30.0]
    assert np.array_equal(keep.near_features.A, f.A[near])
    assert np.array_equal(keep.near_features.psi.values, f.psi.values[near])
    with pytest.raises(GenieInputError):
        keep_region_solve(f, G[np.ix_(cols, cols)], F, near, 0.0, 1.0)
