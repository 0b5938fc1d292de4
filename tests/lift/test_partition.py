"""The B-spline partition of unity: it sums to 1, is nonnegative, and matches SciPy's B-splines."""

import numpy as np
import pytest
import torch
from scipy.interpolate import BSpline

from genie_inr.errors import GenieInputError
from genie_inr.lift import BSplinePartition

CASES = [(2, 3), (2, 4), (2, 6), (3, 4), (3, 5), (3, 7)]


def _points(n: int, seed: int) -> np.ndarray:
    """Random points in [-1.3, 1.3]^3 (some outside the cube), plus corners, faces and knot planes."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1.3, 1.3, (n, 3))
    corners = np.array(np.meshgrid(*([[-1.0, 0.0, 1.0]] * 3), indexing="ij")).reshape(3, -1).T
    return np.concatenate([X, corners, [[1 / 3, -1 / 3, 0.5], [1.0, 0.999999, -1.0]]])


@pytest.mark.parametrize(("degree", "m"), CASES)
def test_partition_sums_to_one_and_is_nonnegative(degree, m):
    psi = BSplinePartition(m, degree).dense_values(_points(3000, m))
    assert psi.shape == (3029, m**3)
    assert np.abs(psi.sum(axis=1) - 1.0).max() <= 1e-14
    assert psi.min() >= 0.0


@pytest.mark.parametrize(("degree", "m"), CASES)
def test_partition_equals_scipy_tensor_product_bsplines(degree, m):
    p = BSplinePartition(m, degree)
    X = np.random.default_rng(1).uniform(-1, 1, (500, 3))
    axis = [
        np.stack([BSpline(p.knots, np.eye(m)[a], degree, extrapolate=False)(X[:, j]) for a in range(m)], axis=1)
        for j in range(3)
    ]
    expected = np.einsum("na,nb,nc->nabc", *axis).reshape(len(X), -1)
    assert np.abs(p.dense_values(X) - expected).max() <= 1e-14


@pytest.mark.parametrize(("degree", "m"), CASES)
def test_each_point_touches_degree_plus_one_cubed_functions_of_its_cell(degree, m):
    p = BSplinePartition(m, degree)
    s = p.sparse_values(_points(2000, 2))
    assert s.indices.shape == (2029, (degree + 1) ** 3) == s.values.shape
    assert all(len(set(row)) == p.support_size for row in s.indices.tolist())
    for cell in np.unique(s.cells):
        rows = s.indices[s.cells == cell]
        assert (rows == rows[0]).all()
    assert s.cells.min() >= 0 and s.cells.max() < p.spans_per_axis**3


@pytest.mark.parametrize(("degree", "m"), [(2, 4), (3, 5)])
def test_functions_vanish_outside_their_support_boxes(degree, m):
    p = BSplinePartition(m, degree)
    X = np.random.default_rng(3).uniform(-1, 1, (4000, 3))
    psi = p.dense_values(X)
    boxes = p.function_boxes()
    inside = np.all((X[:, None, :] >= boxes[None, :, :, 0]) & (X[:, None, :] <= boxes[None, :, :, 1]), axis=2)
    assert np.all(psi[~inside] == 0.0)
    assert (psi > 0).sum() >= 0.99 * inside.sum()


def test_points_outside_the_cube_take_the_values_of_the_clamped_point():
    p = BSplinePartition(5, 3)
    X = np.array([[1.7, -2.0, 0.3], [-1.01, 0.5, 3.0]])
    assert np.array_equal(p.dense_values(X), p.dense_values(np.clip(X, -1, 1)))


def test_single_span_partition_is_the_bernstein_basis():
    x = np.linspace(-1, 1, 11)
    X = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    psi = BSplinePartition(3, 2).dense_values(X).reshape(-1, 3, 3, 3)
    u = (x + 1) / 2
    bernstein = np.stack([(1 - u) ** 2, 2 * u * (1 - u), u**2], axis=1)
    # at x_2 = x_3 = 0 the other two factors are the Bernstein values at u = 1/2: (1/4, 1/2, 1/4)
    half = np.array([0.25, 0.5, 0.25])
    assert np.abs(psi - np.einsum("na,b,c->nabc", bernstein, half, half)).max() <= 1e-15


def test_torch_values_are_differentiable_and_match_finite_differences():
    p = BSplinePartition(4, 2)
    x = torch.tensor([[0.3, -0.45, 0.71], [-0.9, 0.2, 0.05]], dtype=torch.float64, requires_grad=True)
    _, values = p.partition_values(x)
    weights = torch.linspace(0.1, 1.0, values.shape[1], dtype=torch.float64)
    (values * weights).sum().backward()
    eps = 1e-6
    numeric = np.zeros((2, 3))
    for j in range(3):
        step = torch.zeros_like(x)
        step[:, j] = eps
        with torch.no_grad():
            up = (p.partition_values(x + step)[1] * weights).sum(dim=1)
            down = (p.partition_values(x - step)[1] * weights).sum(dim=1)
        numeric[:, j] = ((up - down) / (2 * eps)).numpy()
    assert x.grad is not None
    assert np.abs(x.grad.numpy() - numeric).max() <= 1e-7


@pytest.mark.parametrize(("m", "degree"), [(2, 2), (3, 3), (4, 1), (4, 4), (0, 2)])
def test_too_few_functions_or_an_unknown_degree_are_refused(m, degree):
    with pytest.raises(GenieInputError):
        BSplinePartition(m, degree)
