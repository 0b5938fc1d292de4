"""Shared fixtures: small meshes and a tiny trained model."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from genie_inr.gram import feature_matrix
from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import sphere_sdf, torus_sdf


@pytest.fixture(scope="session")
def sphere_mesh() -> tuple[np.ndarray, np.ndarray]:
    m = trimesh.creation.icosphere(subdivisions=5, radius=0.9)
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.fixture()
def tiny_model() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2))


@pytest.fixture(scope="session")
def closed_form_model() -> Siren:
    """A two-head SIREN whose last layer is fitted in closed form: head 0 a torus SDF, head 1 a sphere of radius 0.6.

    A trained-like model in milliseconds (least squares on 6,000 uniform points).
    """
    seed = 0
    torch.manual_seed(seed)
    model = Siren(SirenConfig(hidden_dim=64, hidden_layers=3, skip_in=(2,), out_dim=2, w0=6.0, w0_hidden=6.0))
    X = np.random.default_rng(seed).uniform(-1, 1, size=(6000, 3))
    H = feature_matrix(model, X)
    Y = np.stack([torus_sdf(X, 0.55, 0.25), sphere_sdf(X, 0.6)], axis=1)
    theta = np.linalg.solve(H.T @ H + 1e-8 * np.eye(H.shape[1]), H.T @ Y)
    with torch.no_grad():
        model.final.weight.copy_(torch.from_numpy(theta[:-1].T).float())
        model.final.bias.copy_(torch.from_numpy(theta[-1]).float())
    return model.eval()
