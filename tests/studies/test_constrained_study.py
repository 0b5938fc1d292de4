"""The constrained-edit study on a small closed-form model: every case, both baselines, report and figure."""

from __future__ import annotations

from genie_inr.studies import (
    ConstrainedStudyConfig,
    constrained_report,
    run_constrained_study,
)
from genie_inr.studies.constrained_study import CASES


def test_constrained_study_runs_every_case(closed_form_model, tmp_path, assert_mesh_picture):
    config = ConstrainedStudyConfig(edit_samples=3000, resolution=48, gd_steps=20, radius=0.3, panel_size=120)
    result = run_constrained_study([("torus", closed_form_model)], tmp_path, config)
    assert [r.case for r in result.rows] == [c for c in CASES for _ in range(3)]
    genie = [r for r in result.rows if r.method == "GENIE"]
    assert [r.case for r in genie] == list(CASES)
    for r in genie:
        if r.case.startswith("drag"):  # the handle's constraint (and the volume's) hold exactly
            assert r.constraint_residual_max is not None and r.constraint_residual_max < 1e-9, r
        else:  # a brush sets no constraint: nothing to report
            assert r.constraint_residual_max is None, r
    gd = [r for r in result.rows if r.method.endswith("20 steps")]
    assert all(r.steps == 20 for r in gd)
    assert_mesh_picture(tmp_path / result.figures[0], panels=3, panel_size=120)  # base, drag, drag + keep + volume
    text = constrained_report(result, "genie-inr study constrained", "test machine")
    assert "GD-SDF (last), equal time" in text and "torus" in text
