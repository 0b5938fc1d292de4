"""What each function of a lifted update can move: the bound holds, and the large-update warning reads it."""

import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.lift import (
    LIFTED_LARGE_UPDATE,
    BSplinePartition,
    LiftedFeatures,
    function_change_bounds,
)


def _features(n=3000, d=6, seed=0):
    rng = np.random.default_rng(seed)
    partition = BSplinePartition(4, 2)
    X = rng.uniform(-1, 1, (n, 3))
    A = np.concatenate([np.sin(rng.normal(size=(n, d - 1))), np.ones((n, 1))], axis=1)
    return LiftedFeatures(A, partition.sparse_values(X), partition)


def test_the_field_change_stays_below_the_bound_at_every_point():
    f = _features()
    rng = np.random.default_rng(1)
    delta = rng.normal(size=f.dim) * rng.uniform(0, 1, f.num_functions).repeat(f.function_dim)
    bounds = function_change_bounds(delta, np.ones(f.dim), f.function_dim, f.largest_feature_norm())
    change = np.abs(f.matvec(delta))
    assert np.all(change <= bounds.field_change_bound(f.psi) * (1 + 1e-12))
    assert np.all(change <= bounds.largest_bound)
    assert f.largest_feature_norm() <= np.sqrt(f.function_dim)  # sine features and a one: |a| <= sqrt(D + 1)


def test_a_change_of_one_function_moves_nothing_outside_its_support():
    f = _features()
    delta = np.zeros(f.dim)
    delta[: f.function_dim] = 1.0  # function 0: B_0 B_0 B_0, support [-1, 0]^3
    bounds = function_change_bounds(delta, np.ones(f.dim), f.function_dim, f.largest_feature_norm())
    assert bounds.moving_functions(0.0).tolist() == [0]
    outside = bounds.field_change_bound(f.psi) == 0.0  # the samples with a coordinate > 0, about 7 in 8
    assert outside.sum() > len(outside) // 2
    assert np.all(f.matvec(delta)[outside] == 0.0)
    assert np.all(np.abs(f.matvec(delta)[~outside]) <= bounds.largest_bound)


def test_the_large_update_warning_compares_each_function_with_its_own_weights():
    weights = np.tile([1.0, 0.0], 3)  # |w_k| = 1
    small = function_change_bounds(np.r_[0.5, 0.0, 0.2, 0.0, 0.0, 0.0], weights, 2, 3.0)
    assert small.warnings() == [] and small.relative.tolist() == [0.5, 0.2, 0.0]
    at = function_change_bounds(np.r_[0.0, 0.0, LIFTED_LARGE_UPDATE, 0.0, 0.0, 0.0], weights, 2, 3.0)
    assert at.warnings() == []  # the threshold itself does not warn
    size = 1.25 * LIFTED_LARGE_UPDATE
    large = function_change_bounds(np.r_[0.0, 0.0, 0.6 * size, 0.8 * size, 0.0, 0.0], weights, 2, 3.0)
    (message,) = large.warnings()
    assert "function 1" in message and f"{size:.3g} times" in message and f"{3 * size:.3g}" in message
    record = large.to_dict()
    assert record["largest_bound"] == pytest.approx(3 * size) and record["largest_bound_function"] == 1
    assert record["changed_functions"] == 1


def test_bad_shapes_and_bounds_are_refused():
    with pytest.raises(GenieInputError):
        function_change_bounds(np.zeros(5), np.zeros(5), 2, 1.0)
    with pytest.raises(GenieInputError):
        function_change_bounds(np.zeros(4), np.zeros(4), 2, -1.0)
    with pytest.raises(GenieInputError):
        function_change_bounds(np.zeros(4), np.zeros(4), 2, 1.0).moving_functions(np.nan)
