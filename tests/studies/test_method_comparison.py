"""The method comparison end to end at toy size: every method, every target, report, results.json and CLI errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.shapes import make_shape, save_mesh
from genie_inr.studies import PAPER_TABLE4, ComparisonConfig, ear_edit_targets
from genie_inr.training import fit_sdf, preset_config


@pytest.fixture(scope="module")
def sphere_checkpoint(tmp_path_factory):
    fit = fit_sdf([make_shape("sphere")], preset_config("test", steps=120, num_points=4000, seed=0), progress=False)
    folder = tmp_path_factory.mktemp("compare")
    sphere = make_shape("sphere")
    (folder / "targets").mkdir()
    save_mesh(folder / "targets" / "shrunk.obj", sphere.V * (0.85 / 0.9), sphere.F)
    return save_checkpoint(folder / "sphere.safetensors", Checkpoint(fit.model)), folder / "targets"


def test_compare_runs_every_method_and_writes_the_report(sphere_checkpoint, tmp_path, capsys):
    ckpt, targets = sphere_checkpoint
    out = tmp_path / "out"
    args = ["study", "compare", str(ckpt), "--targets", str(targets), "--out", str(out), "--samples", "1500"]
    args += ["--surface-points", "200", "--steps", "20", "--resolution", "20", "--metric-samples", "500"]
    assert main(args) == 0
    results = json.loads((out / "results.json").read_text())
    methods = [r["method"] for r in results["rows"]]
    assert methods == ["genie", "genie-warm", "bs-last", "gd-sdf-last", "gd-bs-last", "gd-bs-all"]
    unedited = results["unedited"][str(targets / "shrunk.obj")]["chamfer"]
    genie = results["rows"][0]
    # The one-shot edit toward a sphere 0.05 smaller removes most of the offset.
    assert genie["chamfer"] < 0.5 * unedited
    for r in results["rows"]:
        assert r["seconds"] > 0 and 0 < r["chamfer"] <= r["hausdorff"]
    assert set(results["learning_rate_trials"]) == {"gd-sdf-last", "gd-bs-last", "gd-bs-all"}
    chosen = {r["method"]: r["learning_rate"] for r in results["rows"]}
    for method, trials in results["learning_rate_trials"].items():
        best = min(trials, key=lambda t: t["final_loss"])
        assert chosen[method] == best["learning_rate"]
    report = (out / "report.md").read_text()
    assert "Table 4" in report and "Ratios to GENIE" in report and "best to worst" in report
    assert f"{PAPER_TABLE4['gd-bs-all'][1]:.4f}" in report
    assert (out / results["figure"]).stat().st_size > 0


def test_ear_edit_targets_are_the_six_withheld_shapes():
    base = make_shape("bunny-closed")
    targets = ear_edit_targets(base)
    assert [t.name for t in targets] == [
        "ear lift interp. 1",
        "ear lift interp. 2",
        "ear lift interp. 3",
        "ear pull interp. 1",
        "ear pull interp. 2",
        "ear pull extrap.",
    ]
    assert all(np.array_equal(t.F, base.F) for t in targets)
    assert all(not np.array_equal(t.V, base.V) for t in targets)


def test_compare_refuses_bad_input(sphere_checkpoint, tmp_path, capsys):
    ckpt, targets = sphere_checkpoint
    assert main(["study", "compare", str(ckpt), "--targets", str(tmp_path / "none.obj")]) == 2
    assert "target not found" in capsys.readouterr().err
    assert main(["study", "compare", str(ckpt), "--targets", str(targets), "--methods", "genie,sgd"]) == 2
    assert "unknown method" in capsys.readouterr().err
    assert main(["study", "compare", str(tmp_path / "missing.safetensors"), "--targets", str(targets)]) == 2
    with pytest.raises(Exception, match="unknown method"):
        ComparisonConfig(methods=("adamw",))
