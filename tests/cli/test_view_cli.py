"""``genie-inr mesh --method band`` and ``genie-inr view``'s bad input."""

from __future__ import annotations

import json

import pytest

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.metrics import surface_distances
from genie_inr.shapes import load_mesh


@pytest.fixture()
def edited_model(closed_form_model, tmp_path):
    path = tmp_path / "edited.safetensors"
    save_checkpoint(path, Checkpoint(closed_form_model, edits=[{"head": 0, "target": "a recorded edit"}]))
    return path


def test_edited_checkpoints_mesh_through_the_band_and_match_dense(edited_model, tmp_path):
    band, dense = tmp_path / "band.ply", tmp_path / "dense.ply"
    assert (
        main(["mesh", str(edited_model), "-o", str(band), "--resolution", "40", "--json", str(tmp_path / "b.json")])
        == 0
    )
    assert json.loads((tmp_path / "b.json").read_text())["method"] == "band"  # auto: the checkpoint has edits
    assert main(["mesh", str(edited_model), "-o", str(dense), "--resolution", "40", "--method", "dense"]) == 0
    (Vb, Fb), (Vd, Fd) = load_mesh(band), load_mesh(dense)
    assert (len(Vb), len(Fb)) == (len(Vd), len(Fd))
    assert surface_distances(Vb, Fb, Vd, Fd, n=5000).chamfer < 1e-6


def run_bad(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_view_bad_input_gives_one_line_errors(edited_model, tmp_path, capsys):
    assert "not found" in run_bad(["view", str(tmp_path / "missing.safetensors")], capsys)
    assert "--port" in run_bad(["view", str(edited_model), "--port", "70000"], capsys)
    assert "--memory-budget" in run_bad(["view", str(edited_model), "--memory-budget", "0"], capsys)
    assert "--memory-budget" in run_bad(
        ["mesh", str(edited_model), "-o", str(tmp_path / "m.ply"), "--memory-budget", "-1"], capsys
    )
