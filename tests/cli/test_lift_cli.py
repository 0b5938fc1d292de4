"""``genie-inr lift``, ``edit --lift`` and ``modes`` of a lifted checkpoint, and their bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli import main
from genie_inr.lift import LiftedModel, lift
from genie_inr.model import evaluate_sdf


@pytest.fixture(scope="module")
def lifted_sphere(short_sphere_fit):
    out = short_sphere_fit.parent / "lifted.safetensors"
    report = short_sphere_fit.parent / "lifted.json"
    assert main(["lift", str(short_sphere_fit), "--cells", "3", "-o", str(out), "--json", str(report)]) == 0
    return out, json.loads(report.read_text())


COMMON = ["--frame", "normalized", "--n", "4000", "--sampling", "0.5*band:0.1+0.5*volumetric"]
DRAG = ["--drag=0.88,0,0:0.93,0,0", "--radius", "0.3"]


def test_lift_writes_the_same_field_with_its_partition(short_sphere_fit, lifted_sphere):
    out, report = lifted_sphere
    assert report["functions_per_axis"] == 3 and report["degree"] == 2 and report["functions"] == 27
    assert report["lift_error"] < 1e-6 and report["lift_error_points"] == 100_000
    plain, lifted = load_checkpoint(short_sphere_fit), load_checkpoint(out)
    assert isinstance(lifted.model, LiftedModel) and lifted.model.final.in_features == report["unknowns_per_head"]
    assert lifted.normalization == plain.normalization and lifted.head_names == plain.head_names
    X = np.random.default_rng(1).uniform(-1, 1, (5000, 3))
    assert np.abs(evaluate_sdf(lifted.model, X) - evaluate_sdf(plain.model, X)).max() < 1e-6


def test_a_lifted_drag_moves_only_the_free_functions(short_sphere_fit, tmp_path):
    out, report = tmp_path / "drag.safetensors", tmp_path / "drag.json"
    argv = ["edit", str(short_sphere_fit), "--lift", "4", *DRAG, "--keep-beyond", "0.8", *COMMON]
    assert main([*argv, "-o", str(out), "--json", str(report)]) == 0
    record = json.loads(report.read_text())
    assert record["lift"] == {"functions_per_axis": 4, "degree": 2} and record["lifted_on_the_fly"]
    free = record["lifted_drag"]["free_functions"]
    assert record["lifted_drag"]["solve"] == "local" and 0 < len(free) < 64
    assert record["locality"]["handle_miss"][0] < 1e-10
    edited = load_checkpoint(out).model
    assert isinstance(edited, LiftedModel)
    q = np.array(record["drags"][0]["target"])
    assert abs(evaluate_sdf(edited, q[None])[0, 0]) < 1e-5  # float32 weights
    # The held functions keep the trained weights bit for bit; the free ones moved.
    before = lift(load_checkpoint(short_sphere_fit).model, cells=4).final.weight.detach().numpy().reshape(64, -1)
    after = edited.final.weight.detach().numpy().reshape(64, -1)
    held = np.setdiff1d(np.arange(64), free)
    assert np.array_equal(after[held], before[held])
    assert np.abs(after[free] - before[free]).max() > 1e-3


def test_a_lifted_checkpoint_is_edited_lifted(lifted_sphere, tmp_path, capsys):
    lifted, _ = lifted_sphere
    out, report = tmp_path / "toward.safetensors", tmp_path / "toward.json"
    argv = ["edit", str(lifted), "--target", "sphere", *COMMON, "-o", str(out), "--json", str(report)]
    assert main(argv) == 0
    assert "lifted onto 3^3 degree-2 B-splines" in capsys.readouterr().out
    record = json.loads(report.read_text())
    assert record["lift"] == {"functions_per_axis": 3, "degree": 2} and not record["lifted_on_the_fly"]
    assert 0.0 <= record["diagnostics"]["eta"] <= 1.0 and record["ridge"] == 1e-8
    assert isinstance(load_checkpoint(out).model, LiftedModel)


def test_modes_of_a_lifted_model_sit_on_the_plain_bound(lifted_sphere, tmp_path, capsys):
    lifted, _ = lifted_sphere
    report = tmp_path / "modes.json"
    assert main(["modes", str(lifted), "--n", "3000", "--num-modes", "6", "--json", str(report)]) == 0
    assert "lambda'_j >= lambda_j / 27: holds" in capsys.readouterr().out
    record = json.loads(report.read_text())
    lam, plain = np.array(record["eigenvalues"]), np.array(record["plain_eigenvalues"])
    assert record["plain_bound_holds"] and np.all(lam >= plain / 27 * (1 - 1e-9)) and np.all(np.diff(lam) <= 0)
    assert all(1.0 <= p <= 27.0 for p in record["participation"])
    assert 0.0 <= record["explained_fraction"][0] <= 1.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--amplitudes", "1=0.01"], "--amplitudes does not apply to a lifted model"),
        (["--brush", "grab", "--center", "0.9,0,0", "--move", "0.05,0,0"], "--brush does not apply to a lifted model"),
        (["--lift", "3", *DRAG], "is lifted already"),
        (["--solver", "pinv", *DRAG], "--solver does not apply to a lifted model"),
    ],
)
def test_what_a_lifted_edit_refuses(lifted_sphere, tmp_path, capsys, extra, message):
    lifted, _ = lifted_sphere
    out = tmp_path / "out.safetensors"
    assert main(["edit", str(lifted), *extra, *COMMON, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["lift", "{lifted}", "--cells", "4", "-o", "{out}"], "already lifted"),
        (["lift", "{plain}", "--cells", "2", "-o", "{out}"], "--cells: must be in 3..16"),
        (["lift", "{plain}", "--cells", "3", "--degree", "3", "-o", "{out}"], "at least 4 functions per axis"),
        (["modes", "{lifted}", "--n", "2000", "--render", "{out}.png"], "--render draws plain modes"),
    ],
)
def test_what_lift_and_lifted_modes_refuse(short_sphere_fit, lifted_sphere, tmp_path, capsys, argv, message):
    paths = {"lifted": str(lifted_sphere[0]), "plain": str(short_sphere_fit), "out": str(tmp_path / "out.safetensors")}
    assert main([a.format(**paths) for a in argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())


def test_study_lifted_writes_its_tables_and_motion_maps(short_sphere_fit, tmp_path, assert_mesh_picture, capsys):
    out = tmp_path / "study"
    argv = ["study", "lifted", str(short_sphere_fit), "--scale", "test", "--cells", "3", "--target", "sphere"]
    assert main([*argv, "--out", str(out)]) == 0
    data = json.loads((out / "results.json").read_text())
    methods = ["plain", "lifted m=3"]
    edits = ["ear drag", "ear drag + keep-volume", "squeeze"]
    expected = [(m, e) for m in methods for e in edits]
    assert [(r["method"], r["edit"]) for r in data["rows"]] == [
        *expected[:3],
        ("GD-SDF (last)", "squeeze"),
        *expected[3:],
    ]
    assert all(0.0 <= r["eta"] <= 1.0 + 1e-9 for r in data["rows"])
    report = (out / "report.md").read_text()
    assert "| lifted m=3 | ear drag |" in report and "log10" in report
    assert_mesh_picture(out / "motion-ear-drag.png", panels=2, panel_size=360)
    assert "wrote" in capsys.readouterr().out
