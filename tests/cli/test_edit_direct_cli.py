"""``genie-inr edit --drag`` and ``--brush``: direct edits from the command line, and their bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli import main
from genie_inr.model import evaluate_sdf

COMMON = ["--frame", "normalized", "--n", "4000", "--sampling", "0.5*band:0.1+0.5*volumetric"]


def test_drag_with_keep_region_and_volume(short_sphere_fit, tmp_path, capsys):
    out, report = tmp_path / "drag.safetensors", tmp_path / "drag.json"
    argv = ["edit", str(short_sphere_fit), "--drag=0.88,0,0:0.93,0,0", "--radius", "0.3", "--keep-beyond", "0.8"]
    argv += ["--keep-volume", *COMMON, "-o", str(out), "--json", str(report)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "handle miss" in printed and "keep region" in printed and "volume change" in printed
    record = json.loads(report.read_text())
    L = record["locality"]
    assert L["constraint_names"] == ["handle 0", "volume"]
    assert max(abs(r) for r in L["constraint_residuals"]) < 1e-10
    assert L["handle_miss"][0] < 1e-10 and abs(L["volume_change"]) < 1e-10
    assert L["keep_samples"] > 0 and L["far_distance"] == 0.8 and L["far_surface_points"] > 0
    p = np.array(record["drags"][0]["point"])
    assert record["handle_projection_distance"][0] == pytest.approx(float(np.linalg.norm(p - [0.88, 0, 0])))
    q = np.array(record["drags"][0]["target"])
    np.testing.assert_allclose(q - p, [0.05, 0.0, 0.0], atol=1e-12)  # the move is kept, from the projected point
    edited = load_checkpoint(out).model
    assert abs(evaluate_sdf(edited, q[None])[0, 0]) < 1e-5  # float32 weights


def test_a_drag_from_a_negative_coordinate_is_given_as_written(short_sphere_fit, tmp_path):
    out, report = tmp_path / "left.safetensors", tmp_path / "left.json"
    argv = ["edit", str(short_sphere_fit), "--drag", "-0.88,0,0:-0.93,0,0", "--radius", "0.3", *COMMON]
    assert main([*argv, "-o", str(out), "--json", str(report)]) == 0
    record = json.loads(report.read_text())
    assert record["tool"] == "edit" and record["output_sha256"] and record["drag_radius"] == 0.3
    assert record["drags"][0]["point"][0] < -0.8  # projected onto the sphere on the -x side
    assert record["locality"]["far_distance"] == pytest.approx(0.9)  # three drag radii


def test_drag_in_the_original_frame_matches_the_normalized_one(short_sphere_fit, tmp_path):
    norm = load_checkpoint(short_sphere_fit).normalization
    p = norm.to_original(np.array([[0.88, 0.0, 0.0]]))[0]
    q = norm.to_original(np.array([[0.93, 0.0, 0.0]]))[0]
    drag = f"--drag={','.join(map(str, p))}:{','.join(map(str, q))}"
    reports = []
    for frame, extra in (("original", ["--radius", str(0.3 / norm.scale)]), ("normalized", ["--radius", "0.3"])):
        report = tmp_path / f"{frame}.json"
        argv = ["edit", str(short_sphere_fit), drag if frame == "original" else "--drag=0.88,0,0:0.93,0,0", *extra]
        argv += ["--frame", frame, "--n", "4000", "-o", str(tmp_path / f"{frame}.safetensors"), "--json", str(report)]
        assert main(argv) == 0
        reports.append(json.loads(report.read_text()))
    np.testing.assert_allclose(reports[0]["drags"][0]["target"], reports[1]["drags"][0]["target"], atol=1e-9)
    update_norms = [r["diagnostics"]["update_norm"] for r in reports]  # diagnostics are nested once
    assert update_norms[0] == pytest.approx(update_norms[1], rel=1e-6)


def test_brush_edit_without_a_target_mesh(short_sphere_fit, tmp_path):
    report = tmp_path / "brush.json"
    argv = ["edit", str(short_sphere_fit), "--brush", "grab", "--center=0,0.88,0", "--radius", "0.3"]
    argv += ["--move", "0,0.05,0", *COMMON, "-o", str(tmp_path / "b.safetensors"), "--json", str(report)]
    assert main(argv) == 0
    record = json.loads(report.read_text())
    assert record["brush"]["brush"] == "grab" and record["locality"]["far_distance"] == pytest.approx(0.9)
    assert record["target"] == "grab brush (displacement-field target)"
    assert 0.5 < record["diagnostics"]["eta"] <= 1.0 + 1e-9
    argv += ["--brush-target", "transported"]
    assert main(argv) == 0
    assert json.loads(report.read_text())["brush_target"] == "transported"
    argv[-1] = "pullback"
    assert main(argv) == 0
    record = json.loads(report.read_text())
    assert record["brush_target"] == "pullback" and record["inverse"]["unconverged_samples"] == 0
    assert record["inverse"]["max_residual_converged"] <= record["inverse"]["tolerance"]
    argv[-1] = "distance"
    assert main(argv) == 0
    record = json.loads(report.read_text())
    assert record["brush_target"] == "distance" and record["inverse"]["unconverged_samples"] == 0


def test_fixed_points_file(short_sphere_fit, tmp_path):
    points = tmp_path / "fixed.txt"
    points.write_text("-0.88 0 0\n0 -0.88 0\n")
    report = tmp_path / "fixed.json"
    argv = ["edit", str(short_sphere_fit), "--drag=0.88,0,0:0.93,0,0", "--fix-points", str(points), *COMMON]
    argv += ["-o", str(tmp_path / "f.safetensors"), "--json", str(report)]
    assert main(argv) == 0
    L = json.loads(report.read_text())["locality"]
    assert L["constraint_names"] == ["handle 0", "fixed point 0", "fixed point 1"]
    assert max(abs(r) for r in L["constraint_residuals"]) < 1e-10


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--drag=1.5,0,0:1.6,0,0"], "handle 0 at [1.5, 0.0, 0.0] lies outside the model's domain"),
        (["--drag=0.88,0,0:0.93,0,0", "--radius", "0"], "argument --radius: must be in (0, 1e+100], got 0"),
        (["--drag=0.88,0,0:0.93,0,0", "--radius", "1e-5"], "holds no sample point"),
        (["--drag=nan,0,0:0.93,0,0"], "NaN"),
        (["--drag=0.88,0,0"], "cannot read"),
        (["--brush", "smudge", "--center=0,0,0", "--radius", "0.2"], "unknown brush 'smudge'"),
        (
            ["--brush", "grab", "--center=0,0.88,0", "--radius", "0.2", "--move", "0,0.1,0", "--drag=0,0,0:0,0,0"],
            "exactly one",
        ),
        (["--drag=0.88,0,0:0.93,0,0", "--keep-beyond", "-1"], "argument --keep-beyond: must be positive"),
        (["--drag=0,0,0:0.1,0,0"], "did not project onto the surface"),
        (["--drag=0.88,0,0:0.93,0,0", "--move", "0,0.1,0"], "--move applies to --brush only"),
        (["--amplitudes", "1=0.01", "--keep-volume"], "--keep-volume applies to --drag and --brush only"),
    ],
)
def test_bad_direct_edits(short_sphere_fit, tmp_path, capsys, flags, message):
    out, report = tmp_path / "bad.safetensors", tmp_path / "bad.json"
    assert main(["edit", str(short_sphere_fit), *flags, *COMMON, "-o", str(out), "--json", str(report)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert not out.exists() and not report.exists()
