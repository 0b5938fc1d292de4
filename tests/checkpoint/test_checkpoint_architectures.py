"""Checkpoints of every architecture: dispatch by name, old SIREN files, wrapped models refused."""

import json

import numpy as np
import pytest
import torch
from safetensors import safe_open
from safetensors.torch import load_file, save_file
from torch import nn

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.model import DeepSDF, ReluPE, Siren, SirenConfig, architecture_config, build_model, wrap


@pytest.mark.parametrize(("name", "cls"), [("siren", Siren), ("relu-pe", ReluPE), ("deepsdf", DeepSDF)])
def test_every_architecture_round_trips_bit_for_bit(tmp_path, name, cls):
    extra = {"latent_dim": 4} if name == "deepsdf" else {"num_frequencies": 3} if name == "relu-pe" else {}
    torch.manual_seed(0)
    model = build_model(architecture_config(name, hidden_dim=16, hidden_layers=6, out_dim=2, **extra))
    path = save_checkpoint(tmp_path / "m.safetensors", Checkpoint(model))
    loaded = load_checkpoint(path).model
    assert type(loaded) is cls and loaded.config == model.config
    x = torch.rand(50, 3)
    assert torch.equal(loaded(x), model(x))
    for (ka, a), (kb, b) in zip(loaded.state_dict().items(), model.state_dict().items(), strict=True):
        assert ka == kb and torch.equal(a, b)
    with safe_open(str(path), framework="pt") as f:
        assert json.loads(f.metadata()["architecture"])["name"] == name


def test_the_checkpoint_records_the_deepsdf_code(tmp_path):
    torch.manual_seed(0)
    model = build_model(architecture_config("deepsdf", hidden_dim=8, hidden_layers=2, latent_dim=3))
    model = model.with_latent([0.5, -1.0, 2.0])
    path = save_checkpoint(tmp_path / "d.safetensors", Checkpoint(model))
    assert torch.equal(load_file(str(path))["latent"], torch.tensor([0.5, -1.0, 2.0]))
    assert torch.equal(load_checkpoint(path).model.latent, torch.tensor([0.5, -1.0, 2.0]))


def test_an_old_siren_checkpoint_without_a_name_still_loads(tmp_path):
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=()))
    path = save_checkpoint(tmp_path / "s.safetensors", Checkpoint(model))
    with safe_open(str(path), framework="pt") as f:
        metadata = f.metadata()
    arch = json.loads(metadata["architecture"])
    del arch["name"]
    metadata["architecture"] = json.dumps(arch)
    old = tmp_path / "old.safetensors"
    save_file(load_file(str(path)), str(old), metadata=metadata)
    loaded = load_checkpoint(old).model
    assert isinstance(loaded, Siren)
    x = torch.rand(10, 3)
    assert torch.equal(loaded(x), model(x))


def test_the_bundled_siren_checkpoint_loads():
    from genie_inr.checkpoint import bundled_bunny_checkpoint

    model = load_checkpoint(bundled_bunny_checkpoint()).model
    assert isinstance(model, Siren) and model.config == SirenConfig()


def test_an_unknown_architecture_name_is_a_corrupt_checkpoint(tmp_path):
    model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=()))
    path = save_checkpoint(tmp_path / "s.safetensors", Checkpoint(model))
    with safe_open(str(path), framework="pt") as f:
        metadata = f.metadata()
    metadata["architecture"] = json.dumps({"name": "nerf"})
    bad = tmp_path / "bad.safetensors"
    save_file(load_file(str(path)), str(bad), metadata=metadata)
    with pytest.raises(GenieInputError, match="corrupt .*unknown architecture 'nerf'"):
        load_checkpoint(bad)


def test_a_wrapped_model_is_not_saved_as_a_checkpoint(tmp_path):
    model = wrap(nn.Sequential(nn.Linear(3, 4), nn.ReLU(), nn.Linear(4, 1)))
    with pytest.raises(GenieInputError, match="state_dict"):
        save_checkpoint(tmp_path / "w.safetensors", Checkpoint(model))
    assert not list(tmp_path.iterdir())
    assert np.isfinite(model(torch.zeros(1, 3)).item())
