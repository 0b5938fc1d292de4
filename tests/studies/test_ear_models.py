"""The ear-edit models of Table 4: fitted once, reused, and never overwritten when something else is there."""

from __future__ import annotations

import pytest
import torch

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.shapes import make_shape
from genie_inr.studies import ear_edit_models, ear_edit_targets

FIT = {"preset": "test", "steps": 2, "num_points": 300, "progress": False}


def test_ear_edit_models_are_fitted_once_then_reused(tmp_path):
    base = make_shape("bunny-closed")
    first = ear_edit_models(base, tmp_path, **FIT)
    assert [m.name for m in first] == ["ear lift", "ear pull"]
    assert [m.checkpoint.model.num_heads for m in first] == [2, 4]
    assert [len(m.targets) for m in first] == [3, 3]
    assert [t.name for t in first[0].targets + first[1].targets] == [t.name for t in ear_edit_targets(base)]
    assert all(m.fit_seconds is not None and m.path.is_file() for m in first)
    again = ear_edit_models(base, tmp_path, **FIT)
    assert all(m.fit_seconds is None for m in again)
    w0 = first[1].checkpoint.model.final.weight.detach()
    assert torch.equal(again[1].checkpoint.model.final.weight.detach(), w0)
    # A checkpoint of something else under the expected name is refused, not overwritten.
    save_checkpoint(tmp_path / "ear-lift.safetensors", Checkpoint(first[1].checkpoint.model))
    before = (tmp_path / "ear-lift.safetensors").read_bytes()
    with pytest.raises(GenieInputError, match="holds heads"):
        ear_edit_models(base, tmp_path, **FIT)
    assert (tmp_path / "ear-lift.safetensors").read_bytes() == before


def test_ear_edit_models_refuse_a_model_fitted_with_other_settings(tmp_path):
    base = make_shape("bunny-closed")
    ear_edit_models(base, tmp_path, **FIT)
    before = (tmp_path / "ear-pull.safetensors").read_bytes()
    with pytest.raises(GenieInputError, match="other settings"):
        ear_edit_models(base, tmp_path, **{**FIT, "steps": 3})
    assert (tmp_path / "ear-pull.safetensors").read_bytes() == before
