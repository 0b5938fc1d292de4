"""The lifted narrow band meshes what the dense grid meshes, for any lifted theta, from base features it caches."""

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
from genie_inr.lift import lift
from genie_inr.mesh import LiftedBandMesher, NarrowBandMesher, band_mesher, extract_field_mesh, grid_features
from genie_inr.model import evaluate_sdf, head_parameters


@pytest.fixture()
def lifted(closed_form_model):
    return lift(closed_form_model, 4, 2)


def _dense_mesh(lifted, theta, resolution):
    """The dense mesh of theta: the lifted grid's field, marching cubes on every node."""
    return grid_features(lifted, resolution).mesh(theta)


@pytest.mark.parametrize("head", [0, 1])
def test_the_band_mesh_is_the_dense_mesh_after_an_edit(lifted, head):
    theta = head_parameters(lifted, head)
    rng = np.random.default_rng(head)
    edited = theta + np.r_[rng.normal(scale=2e-3, size=len(theta) - 1), 0.01]
    mesher = LiftedBandMesher(lifted, 40)
    for t in (theta, edited, theta):  # an edit and back: the stale blocks get their constants again
        V, F = mesher.mesh(t)
        Vd, Fd = _dense_mesh(lifted, t, 40)
        assert V.shape == Vd.shape and F.shape == Fd.shape
        assert np.abs(np.sort(V, axis=0) - np.sort(Vd, axis=0)).max() <= 1e-5


def test_the_band_field_is_the_model_on_the_computed_blocks(lifted):
    mesher = LiftedBandMesher(lifted, 24)
    field = mesher.field(head_parameters(lifted, 0))
    X = np.stack(np.meshgrid(*[np.linspace(-1, 1, 24)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    expected = evaluate_sdf(lifted, X)[:, 0].reshape(24, 24, 24)
    near = np.abs(expected) < mesher.margin
    assert np.abs(field[near] - expected[near]).max() <= 1e-5
    assert np.all(np.sign(field) == np.sign(expected))
    V, F = extract_field_mesh(lambda P: evaluate_sdf(lifted, P)[:, 0], 24)
    assert mesher.mesh(head_parameters(lifted, 0))[0].shape == V.shape


def test_a_remesh_reuses_the_cached_band(lifted):
    mesher = LiftedBandMesher(lifted, 32)
    theta = head_parameters(lifted, 0)
    mesher.mesh(theta)
    seconds, blocks = mesher.seconds_network, mesher.cached_blocks
    mesher.mesh(theta)
    assert blocks > 0 and mesher.seconds_network == seconds and mesher.cached_blocks == blocks
    assert mesher.cache_bytes < grid_features(lifted, 32).nbytes


def test_band_mesher_picks_the_mesher_and_refusals(lifted, closed_form_model):
    assert isinstance(band_mesher(lifted, 16), LiftedBandMesher)
    assert isinstance(band_mesher(closed_form_model, 16), NarrowBandMesher)
    with pytest.raises(GenieInputError, match="lifted models"):
        LiftedBandMesher(closed_form_model, 16)  # type: ignore[arg-type]
    with pytest.raises(GenieInputError, match="memory budget"):
        LiftedBandMesher(lifted, 64, memory_budget=1000)
    with pytest.raises(GenieInputError, match="entries"):
        LiftedBandMesher(lifted, 16).mesh(head_parameters(lifted, 0)[:-1])
    with torch.no_grad():
        lifted.final.bias.fill_(10.0)
    with pytest.raises(GenieInputError, match="no zero crossing"):
        LiftedBandMesher(lifted, 16).mesh(head_parameters(lifted, 0))
