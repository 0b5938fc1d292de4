import itertools

import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.mesh import GRID_HIGH, GRID_LOW, NarrowBandMesher, ParameterBox, corner_value_bounds, reachable_blocks
from genie_inr.mesh.band_store import run_values


class RadiusModel(nn.Module):
    """f(x) = w |x| + b: with theta = [1, -r] the exact SDF of the sphere of radius r."""

    def __init__(self) -> None:
        super().__init__()
        self.final = nn.Linear(1, 1)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        return x.norm(dim=1, keepdim=True)


def test_corner_bounds_are_the_extremes_over_the_box_vertices():
    rng = np.random.default_rng(0)
    H = rng.standard_normal((40, 6))
    box = ParameterBox(
        rng.standard_normal(6),
        rng.standard_normal(6),
        (-0.5, 1.5),
        rng.standard_normal((3, 6)),
        np.array([0.1, 0, 0.3]),
    )
    lo, hi = corner_value_bounds(H, box)
    # A linear function over a box takes its extremes at the box's vertices.
    vertices = [
        (1 - t) * box.anchor + t * box.blend_anchor + np.array(s) * box.amplitudes @ box.directions
        for t in box.blend_range
        for s in itertools.product((-1, 1), repeat=3)
    ]
    values = H @ np.stack(vertices, axis=1)
    np.testing.assert_allclose(lo, values.min(axis=1), atol=1e-12)
    np.testing.assert_allclose(hi, values.max(axis=1), atol=1e-12)


def test_reachable_blocks_of_a_sphere_whose_radius_slides_are_the_shell_the_coarse_test_allows():
    R, b, A = 40, 4, 0.1
    mesher = NarrowBandMesher(RadiusModel(), R, block=b)
    theta = np.array([1.0, -0.5])
    box = ParameterBox(theta, theta, (0.0, 0.0), np.array([[0.0, 1.0]]), np.array([A]))
    # Known answer: f = |x| - 0.5 - a with |a| <= A, so corner c has f in [|c| - 0.6, |c| - 0.4]; a block stays
    # inactive only if all 8 corners have |c| - 0.6 > margin or all have |c| - 0.4 < -margin.
    nb = mesher.num_blocks
    axis = np.linspace(GRID_LOW, GRID_HIGH, R)[np.minimum(np.arange(nb + 1) * b, R - 1)]
    radius = np.linalg.norm(np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1), axis=-1)
    corners = [radius[i : i + nb, j : j + nb, k : k + nb] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    near, far = np.minimum.reduce(corners), np.maximum.reduce(corners)
    m = mesher.margin
    expected = ~((near - 0.5 - A > m) | (far - 0.5 + A < -m))
    lo, hi = corner_value_bounds(mesher.corner_features, box)
    np.testing.assert_array_equal(mesher.blocks_near_zero(lo, hi), expected)
    # The stored reachable band serves every radius in the range without the network; the mesh is that sphere.
    blocks = reachable_blocks(mesher, box)
    assert expected.sum() < len(blocks) < nb**3
    mesher.store_band(blocks)
    for a in np.linspace(-A, A, 7):
        V, _ = mesher.mesh(theta - np.array([0.0, a]))
        assert mesher.last_stats is not None and mesher.last_stats.evaluated_blocks == 0
        np.testing.assert_allclose(np.linalg.norm(V, axis=1), 0.5 + a, atol=2e-3)
    # Outside the range the surface leaves the stored band: the network is evaluated, and the mesh is still right.
    V, _ = mesher.mesh(theta - np.array([0.0, 0.35]))
    assert mesher.last_stats is not None and mesher.last_stats.evaluated_blocks > 0
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 0.85, atol=2e-3)


def test_run_values_equal_a_gather_and_store_blocks_are_checked():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((30, 8, 5)).astype(np.float32)
    v = rng.standard_normal(5).astype(np.float32)
    slots = np.array([0, 1, 2, 7, 9, 10, 29])
    np.testing.assert_allclose(run_values(A, slots, v), A[slots] @ v, rtol=1e-5, atol=1e-5)
    assert run_values(A, slots[:0], v).shape == (0, 8)
    mesher = NarrowBandMesher(RadiusModel(), 16)
    with pytest.raises(GenieInputError, match="block indices"):
        mesher.store_band([mesher.num_blocks**3])
    with pytest.raises(GenieInputError, match="basis"):
        mesher.store_band([0], full=False)


def test_a_parameter_box_refuses_nan_entries_and_wrong_shapes():
    good = dict(anchor=[1.0, 0.0], blend_anchor=[0.0, 1.0], blend_range=(0.0, 1.0), directions=[[1.0, 0.0]])
    assert ParameterBox(**good, amplitudes=[0.1]).anchor.dtype == np.float64  # lists are taken as arrays
    for bad in (
        {**good, "anchor": [np.nan, 0.0], "amplitudes": [0.1]},
        {**good, "amplitudes": [np.inf]},
        {**good, "anchor": [[1.0, 0.0]], "amplitudes": [0.1]},
        {**good, "amplitudes": [-0.1]},
    ):
        with pytest.raises(GenieInputError, match="parameter box"):
            ParameterBox(**bad)
