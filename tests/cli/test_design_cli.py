"""The command line of the design space: ``space``, ``edit --points`` and ``explore``, and their bad input."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
import torch

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.mesh import extract_mesh
from genie_inr.model import Siren, SirenConfig
from genie_inr.sampling import surface_points_with_normals


@pytest.fixture(scope="module")
def model_file(closed_form_model, tmp_path_factory):
    return save_checkpoint(tmp_path_factory.mktemp("design-cli") / "model.safetensors", Checkpoint(closed_form_model))


@pytest.fixture(scope="module")
def scan(closed_form_model, tmp_path_factory):
    V, F = extract_mesh(closed_form_model, 48, head=1)
    P, N = surface_points_with_normals(V, F, 2000, 0)
    path = tmp_path_factory.mktemp("scan") / "scan.npy"
    np.save(path, np.concatenate([P, N], axis=1))
    return path


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("genie-inr: error: ")
    return err


def test_space_writes_a_file_that_loads(model_file, tmp_path, capsys):
    out, report = tmp_path / "space.safetensors", tmp_path / "space.json"
    args = [
        "space",
        str(model_file),
        "--num-modes",
        "5",
        "--n",
        "3000",
        "--head",
        "1",
        "-o",
        str(out),
        "--json",
        str(report),
    ]
    assert main(args) == 0
    data = json.loads(report.read_text())
    assert len(data["scaling"]) == 5 and len(data["eigenvalues"]) == 65 and out.stat().st_size > 1000
    assert "top-5 modes hold" in capsys.readouterr().out


def test_edit_points_moves_the_surface_through_the_scan(model_file, scan, tmp_path):
    out, report = tmp_path / "edited.safetensors", tmp_path / "edit.json"
    args = ["edit", str(model_file), "--points", str(scan), "--head", "1", "-o", str(out), "--json", str(report)]
    assert main(args + ["--normals", "--robust", "--num-modes", "8", "--n", "3000"]) == 0
    d = json.loads(report.read_text())["diagnostics"]
    assert d["num_points"] == 2000 and d["num_rows"] == 6000 and len(d["coordinates"]) == 8
    assert 0.0 <= d["fraction_within"] <= 1.0 and 0.0 <= d["eta"] <= 1.0 + 1e-9
    record = load_checkpoint(out).edits[-1]
    assert record["tool"] == "edit --points" and record["robust"] is True
    assert json.loads(report.read_text())["output_sha256"] == hashlib.sha256(out.read_bytes()).hexdigest()


def test_explore_writes_gallery_sensitivities_and_table(model_file, tmp_path, capsys):
    out = tmp_path / "explore"
    args = ["explore", str(model_file), "--head", "1", "--num-modes", "3", "--samples", "2", "--n", "3000"]
    assert main(args + ["--resolution", "32", "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    assert len(results["designs"]) == 2 and {"pieces", "closed", "self_intersections", "valid"} <= set(
        results["designs"][0]
    )
    assert len(results["gradients_at_zero"]["volume"]) == 3
    assert (out / "gallery.png").stat().st_size > 1000 and (out / "sensitivity.png").stat().st_size > 1000
    assert "| design | pieces |" in (out / "report.md").read_text()


def test_bad_input_is_one_line_and_exit_2(model_file, scan, tmp_path, capsys):
    out = tmp_path / "x.safetensors"
    assert main(["space", str(tmp_path / "nope.safetensors"), "-o", str(out)]) == 2
    assert "not found" in one_line_error(capsys)
    assert main(["space", str(model_file), "--num-modes", "66", "-o", str(out)]) == 2
    assert "k = 66" in one_line_error(capsys)
    assert main(["explore", str(model_file), "--num-modes", "0", "--out", str(tmp_path / "e")]) == 2
    assert "argument --num-modes: must be in 1..1000000, got 0" in one_line_error(capsys)  # refused at parse time
    assert main(["explore", str(model_file), "--num-modes", "66", "--out", str(tmp_path / "e")]) == 2
    assert "k = 66" in one_line_error(capsys)
    assert not (tmp_path / "e").exists()
    # A space from another trunk.
    torch.manual_seed(9)
    other = save_checkpoint(
        tmp_path / "other.safetensors", Checkpoint(Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=())))
    )
    space = tmp_path / "other-space.safetensors"
    assert main(["space", str(other), "--num-modes", "3", "--n", "500", "-o", str(space)]) == 0
    capsys.readouterr()
    assert main(["explore", str(model_file), "--space", str(space), "--out", str(tmp_path / "e")]) == 2
    assert "another network trunk" in one_line_error(capsys)
    assert not (tmp_path / "e").exists()
    # Point files with NaN, with no points; k out of range for --num-modes.
    bad = np.load(scan)
    bad[5, 0] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    np.save(tmp_path / "empty.npy", np.zeros((0, 3)))
    for points, message in (("nan.npy", "NaN"), ("empty.npy", "no points"), ("missing.npy", "not found")):
        assert main(["edit", str(model_file), "--points", str(tmp_path / points), "-o", str(out)]) == 2
        assert message in one_line_error(capsys)
    assert main(["edit", str(model_file), "--points", str(scan), "--num-modes", "100", "-o", str(out)]) == 2
    assert "k = 100" in one_line_error(capsys)
    assert not out.exists()
