"""Shared inputs of the fuzz suite: one small valid checkpoint and mesh that the strategies break."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import torch
import trimesh

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import Normalization


@pytest.fixture(scope="session")
def valid_checkpoint(tmp_path_factory) -> Path:
    """A two-head 3 x 16 SIREN checkpoint with a real normalization (3.7 KB)."""
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,), out_dim=2, w0=6.0, w0_hidden=6.0))
    path = tmp_path_factory.mktemp("fuzz-inputs") / "valid.safetensors"
    save_checkpoint(path, Checkpoint(model, Normalization((0.1, 0.2, 0.3), 2.0), ["a", "b"], {"shapes": ["sphere"]}))
    return path


@pytest.fixture(scope="session")
def valid_mesh(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fuzz-inputs") / "valid.obj"
    trimesh.creation.icosphere(subdivisions=1).export(path)
    return path


@pytest.fixture()
def work(tmp_path, valid_checkpoint, valid_mesh) -> Path:
    """A fresh folder holding ``A.safetensors`` (the valid checkpoint) and ``victim.obj`` (the valid mesh)."""
    (tmp_path / "A.safetensors").write_bytes(valid_checkpoint.read_bytes())
    (tmp_path / "victim.obj").write_bytes(valid_mesh.read_bytes())
    return tmp_path


@contextmanager
def scratch_folder() -> Iterator[Path]:
    """A fresh empty folder per hypothesis example (function-scoped fixtures do not reset between examples)."""
    with tempfile.TemporaryDirectory(prefix="genie-fuzz-") as folder:
        yield Path(folder)
