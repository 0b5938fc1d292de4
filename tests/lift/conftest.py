"""A small SIREN whose head is a closed-form fit of a sphere: a surface to drag, in milliseconds."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genie_inr.gram import feature_matrix
from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import sphere_sdf


@pytest.fixture(scope="session")
def sphere_model() -> Siren:
    """16 features, last layer least-squares fitted to the SDF of a sphere of radius 0.6 (its surface lies within
    0.48..0.69 of the origin). Read only."""
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=(), out_dim=1, w0=2.0, w0_hidden=2.0))
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    H = feature_matrix(model, X)
    theta = np.linalg.solve(H.T @ H + 1e-8 * np.eye(H.shape[1]), H.T @ sphere_sdf(X, 0.6))
    with torch.no_grad():
        model.final.weight.copy_(torch.from_numpy(theta[:-1][None]).float())
        model.final.bias.copy_(torch.from_numpy(theta[-1:]).float())
    return model.eval()
