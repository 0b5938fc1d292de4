"""The command line: the main pipeline, and every kind of bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.cli.study_command import STUDIES
from genie_inr.shapes import Normalization, load_mesh


@pytest.fixture(scope="module")
def sphere_model(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    model = folder / "sphere.safetensors"
    assert (
        main(
            ["fit", "sphere", "-o", str(model), "--preset", "test", "--no-progress", "--json", str(folder / "fit.json")]
        )
        == 0
    )
    return model


def test_fit_mesh_metrics_pipeline_on_a_sphere(sphere_model, tmp_path, capsys):
    fit = json.loads((sphere_model.parent / "fit.json").read_text())
    assert fit["final_loss"] < 1e-2 and fit["seconds"] > 0
    mesh = tmp_path / "sphere.ply"
    assert main(["mesh", str(sphere_model), "-o", str(mesh), "--resolution", "48"]) == 0
    report = tmp_path / "metrics.json"
    assert main(["metrics", "sphere", str(mesh), "--metric-samples", "20000", "--json", str(report)]) == 0
    m = json.loads(report.read_text())
    assert set(m) >= {"chamfer", "chamfer_squared", "hausdorff"}
    assert m["chamfer"] < 0.1
    out = capsys.readouterr().out
    assert "chamfer" in out and "wrote" in out


def test_mesh_frames(closed_form_model, tmp_path):
    # Head 1 is fitted to a sphere of radius 0.6 about the origin of the normalized frame (to about 0.1);
    # the checkpoint says the original frame is that one scaled by 1 / 0.02 about (100, -20, 5).
    frame = Normalization(center=(100.0, -20.0, 5.0), scale=0.02)
    center, scale = np.asarray(frame.center), frame.scale
    model = save_checkpoint(tmp_path / "m.safetensors", Checkpoint(closed_form_model, frame))
    meshes = {}
    for frame in ("normalized", "original"):
        out = tmp_path / f"{frame}.ply"
        assert main(["mesh", str(model), "-o", str(out), "--resolution", "32", "--head", "1", "--frame", frame]) == 0
        meshes[frame] = load_mesh(out)
    (V, F), (Vo, Fo) = meshes["normalized"], meshes["original"]
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 0.6, atol=0.1)
    np.testing.assert_allclose(np.linalg.norm(Vo - center, axis=1), 0.6 / scale, atol=0.1 / scale)
    # The same mesh, mapped vertex by vertex (to the float32 precision of PLY files).
    np.testing.assert_array_equal(Fo, F)
    np.testing.assert_allclose(Vo, V / scale + center, rtol=0, atol=1e-4)


def test_fit_in_the_original_frame_of_a_mesh_file(tmp_path):
    big = trimesh.creation.icosphere(subdivisions=3, radius=50.0)
    big.apply_translation([100.0, 0.0, 0.0])
    src = tmp_path / "big.stl"
    big.export(src)
    model = tmp_path / "big.safetensors"
    assert main(["fit", str(src), "-o", str(model), "--preset", "test", "--no-progress"]) == 0
    assert main(["mesh", str(model), "-o", str(tmp_path / "big.ply"), "--resolution", "32"]) == 0
    lo, hi = trimesh.load(tmp_path / "big.ply").bounds
    assert (lo + hi) / 2 == pytest.approx([100.0, 0.0, 0.0], abs=5.0)
    assert (hi - lo).max() == pytest.approx(100.0, rel=0.1)


def test_render_and_demo(tmp_path, capsys, assert_mesh_picture):
    assert main(["render", "sphere", "torus", "-o", str(tmp_path / "p.png"), "--size", "160"]) == 0
    assert_mesh_picture(tmp_path / "p.png", panels=2, panel_size=160)
    assert main(["demo", "--out", str(tmp_path / "demo"), "--resolution", "64", "--no-edits"]) == 0
    out = capsys.readouterr().out
    assert "picture:" in out
    names = sorted(p.name for p in (tmp_path / "demo").iterdir())
    assert names == ["bunny.ply", "bunny.png", "bunny.safetensors", "metrics.json"]  # the model it used, too
    assert json.loads((tmp_path / "demo" / "metrics.json").read_text())["chamfer"] < 0.02


def run_bad(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def test_bad_inputs_give_one_line_errors_and_no_output(sphere_model, tmp_path, capsys):
    out = tmp_path / "out.ply"
    empty = tmp_path / "empty.obj"
    empty.write_text("")
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"not a checkpoint")
    cases = [
        (
            ["fit", str(tmp_path / "missing.obj"), "-o", str(tmp_path / "m.safetensors"), "--preset", "test"],
            "not found",
        ),
        (["fit", "teapot", "-o", str(tmp_path / "m.safetensors"), "--preset", "test"], "unknown shape"),
        (["fit", str(empty), "-o", str(tmp_path / "m.safetensors"), "--preset", "test"], "empty"),
        (["fit", str(nan), "-o", str(tmp_path / "m.safetensors"), "--preset", "test"], "NaN"),
        (["fit", "sphere", "-o", str(tmp_path / "nope" / "m.safetensors"), "--preset", "test"], "does not exist"),
        (["mesh", str(junk), "-o", str(out)], "not a genie-inr checkpoint"),
        (["mesh", str(tmp_path / "missing.safetensors"), "-o", str(out)], "not found"),
        (["mesh", str(sphere_model), "-o", str(out), "--head", "3"], "out of range"),
        (["mesh", str(sphere_model), "-o", str(tmp_path / "nope" / "x.ply")], "does not exist"),
        (["metrics", "sphere", str(tmp_path / "missing.ply")], "not found"),
        (["metrics", "sphere", str(nan)], "NaN"),
        (["render", str(empty), "-o", str(tmp_path / "x.png")], "empty"),
        (["render", "sphere", "-o", str(tmp_path / "nope" / "x.png")], "does not exist"),
    ]
    for argv, message in cases:
        line = run_bad(argv, capsys)
        assert message in line, (argv, line)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.obj", "junk.safetensors", "nan.obj"]


def test_low_resolution_is_refused(sphere_model, tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "genie_inr",
            "mesh",
            str(sphere_model),
            "-o",
            str(tmp_path / "x.ply"),
            "--resolution",
            "4",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "must be in 8..4096" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "x.ply").exists()


def test_every_subcommand_has_help(capsys):
    # In process: a spawn per command only re-imports torch (test_low_resolution_is_refused runs the real
    # `python -m genie_inr` entry point). Every leaf parser, study subcommands included.
    commands = ["fit", "mesh", "metrics", "render", "modes", "edit", "import", "deform", "study", "view", "demo"]
    commands += [f"study {name}" for name in STUDIES]
    for command in commands:
        try:
            code = main([*command.split(), "--help"])
        except SystemExit as exit_info:  # argparse's --help exits; main may also return its code
            code = exit_info.code
        assert code == 0, command
        out = capsys.readouterr().out
        assert "usage: genie-inr " + command in out, command
        assert ("--threads N" in out) == (command != "study"), command  # on every command that runs (leaves)
        assert "the figures" not in out, command  # --json writes numbers; "figures" read as pictures


def test_commands_that_take_a_model_take_the_bundled_names(tmp_path, capsys):
    assert main(["mesh", "double-torus", "-o", str(tmp_path / "t.ply"), "--resolution", "16"]) == 0
    assert "meshed head 0 (double-torus)" in capsys.readouterr().out
    assert main(["modes", "bunny", "--n", "2000", "--k", "5"]) == 0
    assert main(["edit", "bunny", "--n", "2000", "--amplitudes", "1=0.01", "-o", str(tmp_path / "e.safetensors")]) == 0
    assert "eta = 1.0000" in capsys.readouterr().out
