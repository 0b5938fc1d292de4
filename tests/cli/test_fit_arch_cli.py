"""``genie-inr fit --arch``: every architecture trains, saves, meshes and edits from the command line."""

import json

import pytest
import torch
from safetensors import safe_open

from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli import main
from genie_inr.model import DeepSDF, ReluPE


def test_fit_relu_pe_with_the_test_preset_then_mesh(tmp_path):
    model = tmp_path / "relu.safetensors"
    args = ["fit", "sphere", "-o", str(model), "--preset", "test", "--arch", "relu-pe", "--frequencies", "4"]
    assert main([*args, "--no-progress", "--json", str(tmp_path / "fit.json")]) == 0
    fit = json.loads((tmp_path / "fit.json").read_text())
    assert fit["architecture"] == "relu-pe" and fit["final_loss"] < 1e-3
    assert fit["config"]["architecture"]["num_frequencies"] == 4
    loaded = load_checkpoint(model).model
    assert isinstance(loaded, ReluPE) and (loaded.config.hidden_dim, loaded.config.hidden_layers) == (64, 4)
    report = tmp_path / "metrics.json"
    assert main(["mesh", str(model), "-o", str(tmp_path / "s.ply"), "--resolution", "40"]) == 0
    assert main(["metrics", "sphere", str(tmp_path / "s.ply"), "--metric-samples", "5000", "--json", str(report)]) == 0
    assert json.loads(report.read_text())["chamfer"] < 0.05


def test_fit_deepsdf_then_edit_keeps_its_code(tmp_path, capsys):
    model = tmp_path / "deep.safetensors"
    args = ["fit", "sphere", "-o", str(model), "--preset", "test", "--arch", "deepsdf", "--latent-dim", "4"]
    assert main([*args, "--steps", "100", "--no-progress"]) == 0
    base = load_checkpoint(model).model
    assert isinstance(base, DeepSDF) and base.latent.shape == (4,)
    edited_path = tmp_path / "edited.safetensors"
    assert main(["edit", str(model), "--amplitudes", "1=0.01", "--n", "4000", "-o", str(edited_path)]) == 0
    edited = load_checkpoint(edited_path).model
    assert torch.equal(edited.latent, base.latent)
    assert not torch.equal(edited.final.weight, base.final.weight)
    with safe_open(str(edited_path), framework="pt") as f:
        assert json.loads(f.metadata()["architecture"])["name"] == "deepsdf"
    assert "eta" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--frequencies", "4"], "--frequencies applies to --arch relu-pe only"),
        (["--arch", "relu-pe", "--latent-dim", "4"], "--latent-dim applies to --arch deepsdf only"),
        (["--arch", "relu-pe", "--frequencies", "-1"], "argument --frequencies: must be in 0..32"),
    ],
)
def test_options_of_another_architecture_are_one_line_errors(tmp_path, capsys, extra, message):
    out = tmp_path / "m.safetensors"
    assert main(["fit", "sphere", "-o", str(out), "--preset", "test", "--no-progress", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_an_unknown_architecture_is_refused_by_argparse(tmp_path, capsys):
    assert main(["fit", "sphere", "-o", str(tmp_path / "m.safetensors"), "--arch", "nerf"]) == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'nerf'" in err and err.count("\n") == 1
