import numpy as np
import pytest
import torch
import trimesh

from genie_inr.errors import GenieInputError
from genie_inr.mesh import extract_field_mesh, extract_mesh, grid_points
from genie_inr.shapes import sphere_sdf


class SphereModule(torch.nn.Module):
    """An exact sphere SDF dressed as a one-head model."""

    num_heads = 1

    def __init__(self, radius: float) -> None:
        super().__init__()
        self.radius = torch.nn.Parameter(torch.tensor(radius))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x.norm(dim=1) - self.radius)[:, None]


def test_marching_cubes_round_trip_on_a_sphere():
    V, F = extract_field_mesh(lambda X: sphere_sdf(X, 0.6), resolution=64)
    step = 2.0 / 63
    r = np.linalg.norm(V, axis=1)
    assert np.max(np.abs(r - 0.6)) < 0.05 * step  # linear interpolation error of a smooth field
    m = trimesh.Trimesh(V, F, process=False)
    assert m.is_watertight
    assert m.volume == pytest.approx(4.0 / 3.0 * np.pi * 0.6**3, rel=2e-3)  # positive: outward normals


def test_extract_mesh_from_a_model_matches_the_field(tiny_model):
    Vm, Fm = extract_mesh(SphereModule(0.5), resolution=40, batch_size=1000)
    Vf, Ff = extract_field_mesh(lambda X: sphere_sdf(X, 0.5), resolution=40)
    np.testing.assert_allclose(Vm, Vf, atol=1e-5)  # float32 model evaluation
    np.testing.assert_array_equal(Fm, Ff)


def test_grid_covers_the_box():
    G = grid_points(9)
    assert G.shape == (729, 3)
    np.testing.assert_array_equal(G[0], [-1, -1, -1])
    np.testing.assert_array_equal(G[-1], [1, 1, 1])


def test_no_zero_crossing_and_low_resolution_are_errors(tiny_model):
    with pytest.raises(GenieInputError, match="no zero crossing"):
        extract_field_mesh(lambda X: sphere_sdf(X, 5.0), resolution=16)
    with pytest.raises(GenieInputError, match="at least 8"):
        extract_field_mesh(lambda X: sphere_sdf(X, 0.5), resolution=7)
    with pytest.raises(GenieInputError, match="out of range"):
        extract_mesh(tiny_model, resolution=16, head=2)
