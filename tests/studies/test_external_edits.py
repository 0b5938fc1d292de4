"""The external-edit study end to end at toy size: sequences, rows, report, and the authors' blends."""

from __future__ import annotations

import numpy as np
import pytest

from genie_inr.cli import main
from genie_inr.shapes import make_shape
from genie_inr.studies import (
    PAPER_TABLE3_EXTERNAL,
    ExternalScale,
    ear_lift_sequence,
    ear_pull_sequence,
    run_external_study,
    write_external_report,
)


def test_ear_sequences_keep_faces_and_end_where_they_should():
    base = make_shape("bunny-closed")
    lift = ear_lift_sequence(base, 5)
    pull = ear_pull_sequence(base, 6)
    assert len(lift) == 5 and len(pull) == 6
    assert all(np.array_equal(s.F, base.F) for s in lift + pull)
    assert np.array_equal(lift[-1].V, base.V) and np.array_equal(pull[0].V, base.V)
    ears = base.V[:, 1] > 0.65
    feet = base.V[:, 1] < -0.5
    for seq in (lift, pull):
        moved = np.abs(seq[-1].V - seq[0].V).max(axis=1)
        assert moved[ears].max() > 0.1 and moved[feet].max() < 0.05 * moved[ears].max()


def test_external_study_at_toy_size(tmp_path, authors_model, assert_mesh_picture):
    config = ExternalScale(
        preset="test",
        fit_steps=40,
        fit_points=3000,
        ear_lift_steps=3,
        ear_pull_steps=4,
        ear_pull_trained=(0, 1),
        edit_samples=2000,
        resolution=20,
        metric_samples=1000,
        panel_size=80,
    )
    authors = None if authors_model is None else str(authors_model)
    result = run_external_study(tmp_path, config, authors_model=authors)
    names = [(r.row, r.model) for r in result.rows]
    assert names == [
        ("ear lift interp. 1", "two-head"),
        ("ear lift interp. 1", "single-head"),
        ("ear pull extrap. step 2", "multi-head"),
        ("ear pull extrap. step 2", "single-head"),
        ("ear pull extrap.", "multi-head"),
        ("ear pull extrap.", "single-head"),
    ]
    for r in result.rows:
        assert 0 < r.chamfer <= r.hausdorff and 0 < r.chamfer_unedited <= r.hausdorff_unedited
        assert 0 <= r.eta <= 1 + 1e-9
    assert set(result.fits) == {"single", "ear lift", "ear pull"}
    panels = {
        "ear-lift-targets.png": 3,  # every step
        "ear-lift-recovered.png": 3,  # head 0, the edit toward step 1, head 1
        "ear-pull-targets.png": 4,
        "ear-pull-recovered.png": 3,  # head 0 and the edits toward the withheld steps 2 and 3
    }
    if authors_model is not None:
        panels["authors-blends.png"] = 6  # t = 0, 0.25, ..., 1.25
    assert result.figures == list(panels)
    for figure, count in panels.items():
        assert_mesh_picture(tmp_path / figure, count, config.panel_size)
    report = write_external_report(tmp_path / "report.md", result, "pytest").read_text()
    assert "ear pull extrap." in report and "point-to-surface" in report and "does not define" in report
    assert f"{PAPER_TABLE3_EXTERNAL['ear lift interp. 1'][0]:.2e}" in report
    if authors is None:
        pytest.skip("the authors' model is not in ../shared/models")
    # Head blends lie in the span of the features: the one-shot edit reproduces them.
    assert [a["t"] for a in result.authors] == [0.0, 0.25, 0.5, 0.75, 1.0, 1.25]
    for a in result.authors:
        assert a["eta"] == pytest.approx(1.0, abs=1e-6) and a["hausdorff_to_blend"] < 1e-4


def test_study_external_refuses_a_bad_output_folder(tmp_path, capsys):
    assert main(["study", "external", "--out", str(tmp_path / "missing" / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not exist" in err
