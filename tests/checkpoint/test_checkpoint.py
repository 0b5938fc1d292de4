import json

import pytest
import safetensors.torch
import torch

from genie_inr import __version__
from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.shapes import Normalization


def test_round_trip_is_bit_exact(tmp_path, tiny_model):
    norm = Normalization(center=(0.1, -2.0, 3.5), scale=11.5)
    ckpt = Checkpoint(tiny_model, norm, ["base", "deformed"], {"steps": 7, "note": "x"})
    path = save_checkpoint(tmp_path / "m.safetensors", ckpt)
    back = load_checkpoint(path)
    assert back.normalization == norm
    assert back.head_names == ["base", "deformed"]
    assert back.training == {"steps": 7, "note": "x"}
    assert back.model.config == tiny_model.config
    assert back.package_version == __version__
    a, b = tiny_model.state_dict(), back.model.state_dict()
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k
    x = torch.rand(10, 3)
    assert torch.equal(tiny_model(x), back.model(x))
    assert [p.name for p in tmp_path.iterdir()] == ["m.safetensors"]


def test_loading_needs_no_pickle(tmp_path, tiny_model):
    path = save_checkpoint(tmp_path / "m.safetensors", Checkpoint(tiny_model))
    assert path.read_bytes()[:8] != b"\x80\x04\x95"[:8]  # not a pickle stream
    header_len = int.from_bytes(path.read_bytes()[:8], "little")
    header = json.loads(path.read_bytes()[8 : 8 + header_len])
    assert header["__metadata__"]["format"] == "genie-inr-checkpoint"


def test_interrupted_write_leaves_the_old_file(tmp_path, tiny_model, monkeypatch):
    path = tmp_path / "m.safetensors"
    save_checkpoint(path, Checkpoint(tiny_model))
    before = path.read_bytes()

    def crash(tensors, filename, metadata=None):
        with open(filename, "wb") as handle:
            handle.write(b"partial")
        raise KeyboardInterrupt

    monkeypatch.setattr("genie_inr.checkpoint.safetensors_file.save_file", crash)
    with pytest.raises(KeyboardInterrupt):
        save_checkpoint(path, Checkpoint(tiny_model))
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["m.safetensors"]


def test_files_that_are_not_checkpoints_are_refused(tmp_path):
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"\x00" * 100)
    with pytest.raises(GenieInputError, match="not a genie-inr checkpoint"):
        load_checkpoint(junk)
    foreign = tmp_path / "foreign.safetensors"
    safetensors.torch.save_file({"w": torch.zeros(2)}, str(foreign))
    with pytest.raises(GenieInputError, match="not a genie-inr checkpoint"):
        load_checkpoint(foreign)
    with pytest.raises(GenieInputError, match="not found"):
        load_checkpoint(tmp_path / "missing.safetensors")
