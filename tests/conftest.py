"""Shared fixtures: small meshes and a tiny trained model."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from genie_inr.model import Siren, SirenConfig


@pytest.fixture(scope="session")
def sphere_mesh() -> tuple[np.ndarray, np.ndarray]:
    m = trimesh.creation.icosphere(subdivisions=5, radius=0.9)
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.fixture()
def tiny_model() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2))
