"""The report at the end of every fit: distances to the shape, and exit 3 for a fit that produced garbage."""

from __future__ import annotations

import json

import pytest
import torch

import genie_inr.training
from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli import main
from genie_inr.shapes import make_shape
from genie_inr.training import PRESETS, fit_report


def _strict(text: str) -> object:
    def refuse(name: str) -> object:
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_a_good_fit_passes_its_report_with_its_distances(sphere_test_fit):
    sphere = make_shape("sphere")
    report = fit_report(sphere_test_fit.model, [sphere], PRESETS["test"].max_chamfer)
    (head,) = report.heads
    assert report.passed and report.failure is None and head.failure is None
    assert head.chamfer is not None and head.hausdorff is not None
    # the test preset's sphere is within a few hundredths; the coarse grid adds about a cell's error
    assert 0.0 < head.chamfer < 0.01 and head.chamfer < head.hausdorff < 0.03
    assert 0.3 < head.inside_fraction < 0.4  # the ball of radius 0.9 fills 4/3 pi 0.9^3 / 8 = 0.38 of the cube
    assert _strict(json.dumps(report.to_dict()))["passed"] is True


def test_a_head_with_no_inside_fails_and_names_the_likely_cause(sphere_test_fit):
    model = _positive_everywhere(sphere_test_fit.model)
    report = fit_report(model, [make_shape("sphere")], PRESETS["test"].max_chamfer)
    (head,) = report.heads
    assert not report.passed and head.chamfer is None and head.inside_fraction == 0.0
    assert "positive everywhere" in report.failure and "inward-facing" in report.failure
    assert "no surface" in report.summary()


def test_a_fit_with_no_surface_exits_3_and_keeps_its_checkpoint_with_the_reason(
    sphere_test_fit, tmp_path, monkeypatch, capsys
):
    failed = _positive_everywhere(sphere_test_fit.model)
    monkeypatch.setattr(genie_inr.training, "fit_sdf", lambda *a, **k: _result_with(sphere_test_fit, failed))
    out, record = tmp_path / "m.safetensors", tmp_path / "fit.json"
    code = main(["fit", "sphere", "-o", str(out), "--preset", "test", "--no-progress", "--json", str(record)])
    assert code == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the fit failed its report" in err[0] and "positive everywhere" in err[0]
    training = load_checkpoint(out).training
    assert training["report"]["passed"] is False and "positive everywhere" in training["report"]["failure"]
    assert _strict(record.read_text())["report"] == training["report"]


def test_a_fit_far_from_its_shape_exits_3(tmp_path, capsys):
    out = tmp_path / "m.safetensors"
    assert main(["fit", "sphere", "-o", str(out), "--preset", "test", "--steps", "3", "--no-progress"]) == 3
    assert "far beyond" in capsys.readouterr().err
    assert load_checkpoint(out).training["report"]["heads"][0]["chamfer"] > PRESETS["test"].max_chamfer


@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_preset_states_its_report_bound(preset):
    assert 0.0 < PRESETS[preset].max_chamfer <= 0.1


def _positive_everywhere(model):
    import copy

    broken = copy.deepcopy(model)
    with torch.no_grad():
        broken.final.weight.zero_()
        broken.final.bias.fill_(0.5)
    return broken


def _result_with(template, model):
    from dataclasses import replace

    return replace(template, model=model)
