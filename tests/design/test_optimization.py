"""Optimization in the design space, and distances at points."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genie_inr.design import CoefficientConstraint, DesignSpace, LevelSetIntegrals, PointDistances, optimize
from genie_inr.errors import GenieInputError

K = 5


@pytest.fixture(scope="module")
def space(closed_form_model) -> DesignSpace:
    return DesignSpace(closed_form_model, head=1, k=K, n=4000)


@pytest.fixture(scope="module")
def integrals(space) -> LevelSetIntegrals:
    return LevelSetIntegrals(space.field_basis, resolution=40, reach=0.1)


def test_volume_target_is_met_with_fixed_points_exact(space, integrals):
    v0 = integrals.volume(torch.zeros(K, dtype=torch.float64)).detach()
    Q = np.array([[0.6, 0.0, 0.0], [0.0, 0.6, 0.0]])
    fixed = CoefficientConstraint.fixed_points(space, Q)
    r = optimize(space, lambda c: (integrals.volume(c) / v0 - 1.05) ** 2, constraints=[fixed], bounds=None)
    assert r.success and r.iterations <= 50 and r.free_dimensions == K - 2
    assert float(integrals.volume(torch.from_numpy(r.c)) / v0) == pytest.approx(1.05, abs=1e-6)
    f0, P = space.field_basis(Q)
    assert np.abs(P @ r.c).max() < 1e-12 and r.constraint_residual < 1e-12


def test_bounds_are_respected_and_slsqp_takes_nonlinear_constraints(space, integrals):
    box = np.tile([-0.001, 0.001], (K, 1))
    v0 = integrals.volume(torch.zeros(K, dtype=torch.float64)).detach()
    r = optimize(space, lambda c: -integrals.volume(c), bounds=box)
    assert r.within_bounds and np.all(np.abs(r.c) <= 0.001 + 1e-12)
    assert np.sum(np.isclose(np.abs(r.c), 0.001)) >= 1  # a linear objective ends on the box
    grow = optimize(
        space,
        lambda c: (c**2).sum(),
        constraints=[lambda c: integrals.volume(c).reshape(1) / v0 - 1.02],
        method="slsqp",
        bounds=None,
    )
    assert grow.constraint_residual < 1e-6
    # The least-norm design that changes the volume follows the volume's gradient.
    c = torch.zeros(K, dtype=torch.float64, requires_grad=True)
    (g,) = torch.autograd.grad(integrals.volume(c), c)
    cosine = float(g.numpy() @ grow.c / (np.linalg.norm(g.numpy()) * np.linalg.norm(grow.c)))
    assert cosine > 0.99


def test_constraints_that_cannot_hold_are_refused(space, integrals):
    A = np.zeros((2, K))
    A[:, 0] = 1.0
    with pytest.raises(GenieInputError, match="contradict"):
        optimize(space, lambda c: (c**2).sum(), constraints=[CoefficientConstraint(A, [0.0, 1.0])], bounds=None)
    with pytest.raises(GenieInputError, match="fix c completely"):
        optimize(
            space, lambda c: (c**2).sum(), constraints=[CoefficientConstraint(np.eye(K), np.zeros(K))], bounds=None
        )
    with pytest.raises(GenieInputError, match="slsqp"):
        optimize(space, lambda c: (c**2).sum(), constraints=[lambda c: c[:1]], bounds=None)
    with pytest.raises(GenieInputError, match="method"):
        optimize(space, lambda c: (c**2).sum(), method="newton", bounds=None)


def test_update_constraints_map_through_the_basis(space):
    A = np.random.default_rng(0).normal(size=(2, space.spec.basis.shape[0]))
    con = CoefficientConstraint.on_update(space, A, [0.1, -0.2])
    assert con.A == pytest.approx(A @ space.spec.basis)


def test_point_distances_and_their_gradients(space):
    # Near the surface, where d is right to first order.
    Q = np.array([[0.7, 0.0, 0.0], [0.0, -0.55, 0.0], [0.0, 0.0, 0.63]])
    d = PointDistances(space, Q)
    c0 = torch.full((K,), 0.01, dtype=torch.float64)
    # Head 1 is a fitted sphere of radius 0.6: |q| - 0.6 up to the fit's error.
    assert d.signed_distance(torch.zeros(K, dtype=torch.float64)).numpy() == pytest.approx(
        np.linalg.norm(Q, axis=1) - 0.6, abs=0.02
    )
    for fn in (d.signed_distance, d.one_sided_distance, d.mean_squared_distance):
        c = c0.clone().requires_grad_(True)
        out = fn(c).reshape(-1)
        for o in range(len(out)):
            (grad,) = torch.autograd.grad(out[o], c, retain_graph=True)
            fd = torch.stack(
                [(fn(c0 + e).reshape(-1)[o] - fn(c0 - e).reshape(-1)[o]) / 2e-6 for e in 1e-6 * torch.eye(K).double()]
            )
            assert torch.allclose(grad, fd, rtol=1e-3, atol=1e-9)
    with pytest.raises(GenieInputError, match="NaN"):
        PointDistances(space, [[np.nan, 0.0, 0.0]])
    with pytest.raises(GenieInputError, match="n >= 1"):
        PointDistances(space, np.zeros((0, 3)))
