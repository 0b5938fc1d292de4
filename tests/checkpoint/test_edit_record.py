"""One edit record: the same keys in the same order from every tool, appended to a checkpoint's edits."""

import pytest
import torch

from genie_inr.checkpoint import RECORD_KEYS, Checkpoint, checkpoint_with_edits, edit_record, edit_report
from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import Normalization


def _model() -> Siren:
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=8, hidden_layers=1, skip_in=(), out_dim=2))


def test_every_record_has_the_same_keys_in_order_then_the_tools_details():
    plain = edit_record(tool="design space", head=1, target="coordinates")
    assert list(plain) == list(RECORD_KEYS)
    assert plain["diagnostics"] is None and plain["warnings"] == [] and plain["ridge"] is None
    full = edit_record(
        tool="edit", head=0, target="modes 1=0.1", sampling="volumetric", n=10, seed=3, ridge=1e-12,
        ridge_scale="trace", method="eigh", diagnostics={"eta": 1.0}, warnings=["w"], drag_radius=0.15,
    )  # fmt: skip
    assert list(full) == [*RECORD_KEYS, "drag_radius"]
    assert full["diagnostics"] == {"eta": 1.0} and full["n"] == 10 and full["drag_radius"] == 0.15


def test_a_record_refuses_an_unknown_tool():
    with pytest.raises(ValueError, match="unknown edit tool 'sculpt'"):
        edit_record(tool="sculpt", head=0, target="x")


def test_records_are_appended_to_the_base_checkpoints_edits_and_the_report_names_the_file():
    model = _model()
    base = Checkpoint(model, Normalization((0.5, 0.0, 0.0), 2.0), ["a", "b"], {"steps": 3}, "0.1", [{"old": 1}])
    record = edit_record(tool="view", head=1, target="sliders")
    edited = checkpoint_with_edits(model, [record], base)
    assert edited.edits == [{"old": 1}, record] and base.edits == [{"old": 1}]  # the base is not changed
    assert edited.head_names == ["a", "b"] and edited.training == {"steps": 3}
    assert edited.normalization == base.normalization
    assert checkpoint_with_edits(model, [record]).edits == [record]
    report = edit_report(record, "out.safetensors", "ab" * 32, 1.5)
    assert list(report) == ["output", "output_sha256", *RECORD_KEYS, "seconds_command"]
    assert {k: report[k] for k in RECORD_KEYS} == record
