"""The design space: scaling, evaluation, meshing, checkpoints, bounds and files."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genie_inr.checkpoint import Checkpoint
from genie_inr.design import DesignSpace, load_design_space, save_design_space
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix, sampled_gram
from genie_inr.mesh import connected_pieces, extract_mesh
from genie_inr.model import Siren, SirenConfig, head_parameters
from genie_inr.sampling import VolumetricSampling
from genie_inr.shapes import make_shape

K = 6
N = 4000


@pytest.fixture(scope="module")
def space(closed_form_model) -> DesignSpace:
    return DesignSpace(Checkpoint(closed_form_model), head=1, k=K, n=N, seed=3)


def test_coordinates_are_in_sdf_units(space, closed_form_model):
    """B^T G B = N I: each c_j = 1 changes the SDF by 1 in rms over the Gram's samples, and the modes do not mix."""
    G = sampled_gram(closed_form_model, make_shape("sphere"), VolumetricSampling(), N, seed=3, progress=False).G
    B = space.spec.basis
    assert B.T @ G @ B == pytest.approx(N * np.eye(K), abs=1e-6 * N)
    assert space.spec.scaling == pytest.approx(np.linalg.norm(B, axis=0))
    assert 0 < space.explained_fraction <= 1 and 0 < space.spectrum_fraction <= 1


def test_field_is_linear_in_c_and_batched(space, closed_form_model):
    X = np.random.default_rng(0).uniform(-1, 1, size=(50, 3))
    C = np.random.default_rng(1).normal(0, 0.02, size=(3, K))
    H = feature_matrix(closed_form_model, X)
    f = space(torch.from_numpy(X).float(), torch.from_numpy(C)).detach().numpy()
    theta0 = head_parameters(closed_form_model, 1)
    expected = (H @ (theta0[:, None] + space.spec.basis @ C.T)).T
    assert f.shape == (3, 50) and f == pytest.approx(expected, abs=1e-5)
    f0, P = space.field_basis(X)
    assert f0 + P @ C[0] == pytest.approx(expected[0], abs=1e-10)
    single = space(torch.from_numpy(X).float(), torch.from_numpy(C[0])).detach().numpy()
    assert single == pytest.approx(expected[0], abs=1e-5)


def test_field_is_differentiable_in_c_and_x(space):
    X = torch.from_numpy(np.random.default_rng(2).uniform(-0.8, 0.8, size=(20, 3))).float().requires_grad_(True)
    c = torch.full((K,), 0.01, dtype=torch.float64, requires_grad=True)
    gx, gc = torch.autograd.grad(space(X, c).sum(), (X, c))
    _, P = space.field_basis(X.detach().double().numpy())
    assert gc.numpy() == pytest.approx(P.sum(axis=0), rel=1e-5)
    step = 1e-3
    for a in range(3):
        e = torch.zeros(3)
        e[a] = step
        with torch.no_grad():
            fd = (space(X + e, c) - space(X - e, c)) / (2 * step)
        assert gx[:, a].double().numpy() == pytest.approx(fd.numpy(), abs=2e-2 * float(fd.abs().max()) + 1e-3)


def test_mesh_checkpoint_and_edited_model_agree(space, closed_form_model):
    c = np.array([0.02, -0.01, 0.0, 0.01, 0.0, 0.005])
    V, F = space.mesh(c, resolution=48)
    Ve, Fe = extract_mesh(space.edited_model(c), 48, head=1)
    # Same mesh up to float32 rounding of the mat-vec (the grid step is 0.043).
    assert V.shape == Ve.shape and np.abs(V - Ve).max() < 2e-4
    ckpt = space.checkpoint(c)
    theta = head_parameters(ckpt.model, 1)
    assert theta == pytest.approx(head_parameters(closed_form_model, 1) + space.spec.basis @ c, abs=1e-6)
    assert np.array_equal(head_parameters(ckpt.model, 0), head_parameters(closed_form_model, 0))
    record = ckpt.edits[-1]
    assert record["tool"] == "design space" and record["design_space"]["c"] == c.tolist()
    assert (record["sampling"], record["n"], record["seed"]) == (space.spec.sampling, space.spec.num_points, 3)


def test_bounds_keep_the_surface_in_one_piece(space):
    b = space.bounds(amplitude=0.2, resolution=32)
    assert b.shape == (K, 2) and np.all(b[:, 0] <= 0) and np.all(b[:, 1] >= 0)
    base = connected_pieces(*space.mesh(np.zeros(K), 32))
    for j in range(K):
        for side in (0, 1):
            if b[j, side] != 0:
                c = np.zeros(K)
                c[j] = b[j, side]
                assert connected_pieces(*space.mesh(c, 32)) <= base


def test_file_round_trip_and_trunk_check(space, closed_form_model, tmp_path):
    path = save_design_space(tmp_path / "space.safetensors", space)
    loaded = load_design_space(path, closed_form_model)
    assert loaded.head == 1 and loaded.k == K
    assert np.array_equal(loaded.spec.basis, space.spec.basis)
    assert np.array_equal(loaded.eigenvalues, space.eigenvalues)
    assert loaded.spec.sampling == "volumetric" and loaded.spec.num_points == N
    torch.manual_seed(5)
    other = Siren(SirenConfig(hidden_dim=64, hidden_layers=3, skip_in=(2,), out_dim=2, w0=6.0, w0_hidden=6.0))
    with pytest.raises(GenieInputError, match="another network trunk"):
        load_design_space(path, other)
    with pytest.raises(GenieInputError, match="not found"):
        load_design_space(tmp_path / "missing.safetensors", closed_form_model)


def test_bad_arguments(closed_form_model, space):
    with pytest.raises(GenieInputError, match="k = 0"):
        DesignSpace(closed_form_model, k=0, n=100)
    with pytest.raises(GenieInputError, match="k = 66"):
        DesignSpace(closed_form_model, k=66, n=100)
    with pytest.raises(GenieInputError, match="head 2"):
        DesignSpace(closed_form_model, head=2, k=3, n=100)
    with pytest.raises(GenieInputError, match="shape"):
        space.parameters_of(np.zeros(K + 1))
    with pytest.raises(GenieInputError, match="NaN"):
        space.mesh(np.full(K, np.nan))
