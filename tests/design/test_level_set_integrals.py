"""Volume, area and centroid through the smoothed level set: analytic sphere values, gradients, meshed FDs."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from genie_inr.design import LevelSetIntegrals
from genie_inr.errors import GenieInputError
from genie_inr.mesh import extract_field_mesh

RADIUS = 0.5


def sphere_basis(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(x; c) = |x - x0| - r + c0 + c1 x + c2 y + c3 z (x^2 + y^2): c0 shrinks the sphere, c1..c3 deform it."""
    X = np.asarray(X, dtype=np.float64)
    f0 = np.linalg.norm(X - [0.05, -0.02, 0.0], axis=1) - RADIUS
    P = np.stack([np.ones(len(X)), X[:, 0], X[:, 1], X[:, 2] * (X[:, 0] ** 2 + X[:, 1] ** 2)], axis=1)
    return f0, P


@pytest.fixture(scope="module")
def integrals() -> LevelSetIntegrals:
    return LevelSetIntegrals(sphere_basis, resolution=64)


def c_of(*values: float) -> torch.Tensor:
    c = torch.zeros(4, dtype=torch.float64)
    c[: len(values)] = torch.tensor(values, dtype=torch.float64)
    return c


@pytest.mark.parametrize("shrink", [0.0, 0.03, -0.04])
def test_volume_area_centroid_of_spheres(integrals, shrink):
    r = RADIUS - shrink
    c = c_of(shrink)
    # Measured at 64^3: volume within 2e-5, area within 1e-3 (the tolerances are 5x and 3x that).
    assert float(integrals.volume(c)) == pytest.approx(4 / 3 * np.pi * r**3, rel=1e-4)
    assert float(integrals.area(c)) == pytest.approx(4 * np.pi * r**2, rel=3e-3)
    assert integrals.centroid(c).numpy() == pytest.approx([0.05, -0.02, 0.0], abs=1e-5)


def test_batched_designs_equal_single_ones(integrals):
    C = torch.tensor([[0.01, 0.02, -0.01, 0.1], [0.0, -0.03, 0.0, -0.2]], dtype=torch.float64)
    for fn in (integrals.volume, integrals.area, integrals.centroid):
        batched = fn(C)
        for i in range(2):
            assert torch.allclose(batched[i], fn(C[i]), rtol=1e-12, atol=0)


@pytest.mark.parametrize("quantity", ["volume", "area", "centroid"])
def test_gradients_match_finite_differences(integrals, quantity):
    c0 = c_of(0.01, 0.03, -0.02, 0.15)
    fn = getattr(integrals, quantity)
    c = c0.clone().requires_grad_(True)
    outputs = fn(c).reshape(-1)
    step = 1e-6
    for o in range(len(outputs)):
        (grad,) = torch.autograd.grad(outputs[o], c, retain_graph=True)
        fd = torch.zeros(4, dtype=torch.float64)
        for j in range(4):
            e = torch.zeros(4, dtype=torch.float64)
            e[j] = step
            fd[j] = (fn(c0 + e).reshape(-1)[o] - fn(c0 - e).reshape(-1)[o]) / (2 * step)
        assert torch.allclose(grad, fd, rtol=1e-3, atol=1e-3 * float(fd.abs().max()))


def meshed(c: np.ndarray, resolution: int = 96) -> trimesh.Trimesh:
    def field(X: np.ndarray) -> np.ndarray:
        f0, P = sphere_basis(X)
        return f0 + P @ c

    V, F = extract_field_mesh(field, resolution)
    return trimesh.Trimesh(V, F)


def test_gradients_match_finite_differences_of_the_meshed_quantities(integrals):
    """d/dc of the smooth V, A, centroid against central differences of marching-cubes meshes (96^3)."""
    c0 = np.array([0.01, 0.03, -0.02, 0.15])
    c = torch.from_numpy(c0).requires_grad_(True)
    step = 0.01
    for j in (0, 1, 3):
        e = np.zeros(4)
        e[j] = step
        hi, lo = meshed(c0 + e), meshed(c0 - e)
        (dV,) = torch.autograd.grad(integrals.volume(c), c)
        (dA,) = torch.autograd.grad(integrals.area(c), c)
        assert float(dV[j]) == pytest.approx((hi.volume - lo.volume) / (2 * step), rel=1e-2)
        assert float(dA[j]) == pytest.approx((hi.area - lo.area) / (2 * step), rel=3e-2)
    e = np.zeros(4)
    e[1] = step
    (dx,) = torch.autograd.grad(integrals.centroid(c)[0], c)
    fd = (meshed(c0 + e).center_mass[0] - meshed(c0 - e).center_mass[0]) / (2 * step)
    assert float(dx[1]) == pytest.approx(fd, rel=1e-2)


def test_max_change_and_bad_arguments(integrals):
    assert integrals.max_change(c_of(0.02)) == pytest.approx(0.02)
    with pytest.raises(GenieInputError, match="resolution"):
        LevelSetIntegrals(sphere_basis, resolution=4)
    with pytest.raises(GenieInputError, match="smoothing"):
        LevelSetIntegrals(sphere_basis, resolution=16, smoothing=0.1)
