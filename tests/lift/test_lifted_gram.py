"""The factored lifted features and the block-sparse lifted Gram equal their dense forms."""

import numpy as np
import pytest

from genie_inr.gram import feature_matrix
from genie_inr.lift import BSplinePartition, LiftedFeatures, lift, lifted_features, lifted_gram, lifted_gram_sparse


def _features(cells: int, degree: int, n: int = 1500, d: int = 5, seed: int = 0) -> LiftedFeatures:
    """Random base features (n, d) with the column of ones, at random points (some on faces and knot planes)."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (n, 3))
    X[:10, 0] = 1.0
    X[10:20, 1] = 0.0
    A = np.concatenate([rng.normal(size=(n, d - 1)), np.ones((n, 1))], axis=1)
    partition = BSplinePartition(cells, degree)
    return LiftedFeatures(A, partition.sparse_values(X), partition)


CASES = [(3, 2), (4, 2), (5, 2), (4, 3), (6, 3)]


@pytest.mark.parametrize(("cells", "degree"), CASES)
def test_block_sparse_gram_equals_the_dense_gram(cells, degree):
    f = _features(cells, degree)
    H = f.dense()
    dense = H.T @ H
    gram = lifted_gram(f, chunk_rows=300)
    assert gram.G.shape == (cells**3 * 5,) * 2 and gram.num_points == 1500 and not gram.bias
    assert np.abs(gram.G - dense).max() <= 1e-12 * np.abs(dense).max()
    assert np.array_equal(gram.G, gram.G.T)


@pytest.mark.parametrize(("cells", "degree"), [(4, 2), (6, 3)])
def test_sparse_gram_equals_the_dense_one_and_stores_only_meeting_blocks(cells, degree):
    f = _features(cells, degree)
    dense = lifted_gram(f).G
    sparse = lifted_gram_sparse(f)
    assert sparse.blocksize == (5, 5)
    assert np.abs(sparse.toarray() - dense).max() <= 1e-12 * np.abs(dense).max()
    K = cells**3
    stored = sparse.nnz // 25
    assert stored < K * K  # functions more than degree + 1 apart never share a cell
    assert stored == np.count_nonzero(np.abs(dense).reshape(K, 5, K, 5).sum(axis=(1, 3)))


def test_the_blocks_of_the_lifted_gram_sum_to_the_plain_gram():
    """sum_kl psi_k psi_l = 1, so summing G' over its blocks gives A^T A exactly."""
    f = _features(5, 3)
    K = 125
    blocks = lifted_gram(f).G.reshape(K, 5, K, 5).sum(axis=(0, 2))
    plain = f.A.T @ f.A
    assert np.abs(blocks - plain).max() <= 1e-11 * np.abs(plain).max()


@pytest.mark.parametrize(("cells", "degree"), [(3, 2), (5, 3)])
def test_factored_products_equal_the_dense_feature_matrix(cells, degree):
    f = _features(cells, degree)
    H = f.dense()
    rng = np.random.default_rng(1)
    theta, y = rng.normal(size=f.dim), rng.normal(size=f.num_points)
    assert np.abs(f.matvec(theta) - H @ theta).max() <= 1e-12 * np.abs(H @ theta).max()
    assert np.abs(f.rmatvec(y) - H.T @ y).max() <= 1e-12 * np.abs(H.T @ y).max()


def test_lifted_features_of_a_model_are_its_base_features_and_partition(tiny_model):
    lifted = lift(tiny_model, 4, 2)
    X = np.random.default_rng(2).uniform(-1, 1, (800, 3))
    f = lifted_features(lifted, X)
    assert f.A.dtype == np.float64 and f.A.shape == (800, 17)
    assert np.array_equal(f.A, feature_matrix(tiny_model, X))
    H = feature_matrix(lifted, X, bias=False)  # the model's own dense features, through the generic path
    assert np.abs(f.dense() - H).max() <= 1e-6


def test_sample_counts_mark_the_functions_without_samples():
    partition = BSplinePartition(4, 2)
    X = np.random.default_rng(3).uniform(-1, 1, (2000, 3))
    X[:, 0] = -np.abs(X[:, 0])  # no sample with x > 0: the functions of the last B-spline in x have none
    f = LiftedFeatures(np.ones((2000, 1)), partition.sparse_values(X), partition)
    counts = f.function_sample_counts().reshape(4, 4, 4)
    assert (counts[3] == 0).all() and (counts[:3] > 0).all()
    G = lifted_gram(f).G.reshape(4, 4, 4, 4, 4, 4)
    assert (G[3] == 0).all() and (G[:, :, :, 3] == 0).all()
