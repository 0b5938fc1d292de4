"""The command line for modes, edits and imports."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import torch
import trimesh

from genie_inr.checkpoint import RECORD_KEYS, bundled_checkpoint, load_checkpoint
from genie_inr.cli import main
from genie_inr.demo import edit_demo
from genie_inr.shapes import load_mesh, make_shape, shape_mesh_in_original_frame


@pytest.fixture(scope="module")
def two_head_model(tmp_path_factory):
    folder = tmp_path_factory.mktemp("edit-cli")
    model = folder / "two.safetensors"
    args = [
        "fit",
        "sphere",
        "--heads",
        "torus",
        "-o",
        str(model),
        "--preset",
        "test",
        "--no-progress",
        "--steps",
        "100",
    ]
    assert main(args) == 0
    return model


def test_modes_reports_spectrum_and_explained_fractions(two_head_model, tmp_path, capsys, assert_mesh_picture):
    report = tmp_path / "modes.json"
    picture = tmp_path / "modes.png"
    args = ["modes", str(two_head_model), "--n", "3000", "--num-modes", "10", "--json", str(report)]
    capsys.readouterr()
    assert main(args + ["--render", str(picture), "--resolution", "32", "--modes", "0,5"]) == 0
    # Each mode drawn at the amplitude `study modes` would pick (0.03 halved until clean), and printed.
    drawn = re.findall(r"^mode (\d+) drawn at rms displacement ([0-9.e-]+)", capsys.readouterr().out, re.M)
    assert [k for k, _ in drawn] == ["0", "5"]
    assert all(float(a) in [0.03 / 2**i for i in range(5)] for _, a in drawn), drawn
    m = json.loads(report.read_text())
    assert len(m["eigenvalues"]) == 10 and m["dim"] == 65
    assert all(a >= b for a, b in zip(m["eigenvalues"], m["eigenvalues"][1:], strict=False))
    assert len(m["explained_fraction"]) == 2 and all(0 <= f <= 1 for f in m["explained_fraction"])
    assert_mesh_picture(picture, panels=3, panel_size=400)  # the head, modes 0 and 5
    assert (
        main(["modes", str(two_head_model), "--n", "3000", "--num-modes", "64", "--no-bias", "--sampling", "band:0.05"])
        == 0
    )


def test_edit_by_modes_then_mesh(two_head_model, tmp_path, capsys):
    out, report = tmp_path / "edited.safetensors", tmp_path / "edit.json"
    args = [
        "edit",
        str(two_head_model),
        "--amplitudes",
        "0=0.02,4=-0.01",
        "--n",
        "5000",
        "-o",
        str(out),
        "--json",
        str(report),
    ]
    assert main(args) == 0
    report_json = json.loads(report.read_text())
    r = report_json["diagnostics"]  # nested once, as in the checkpoint's record; not repeated at the top level
    assert "eta" not in report_json and "seconds_solve" not in report_json
    assert r["eta"] >= 1 - 1e-6 and r["relative_residual"] <= 1e-3
    assert r["seconds_solve"] > 0 and r["seconds_total"] >= r["seconds_solve"]
    before, after = load_checkpoint(two_head_model), load_checkpoint(out)
    record = {k: v for k, v in report_json.items() if k not in ("output", "output_sha256", "seconds_command")}
    assert record == after.edits[-1] and report_json["seconds_command"] > 0
    assert torch.equal(after.model.final.weight[1], before.model.final.weight[1])  # head 1 untouched
    assert not torch.equal(after.model.final.weight[0], before.model.final.weight[0])
    assert after.edits[-1]["target"] == "modes 0=0.02,4=-0.01" and after.head_names == before.head_names
    assert list(record)[: len(RECORD_KEYS)] == list(RECORD_KEYS) and record["tool"] == "edit"
    assert main(["mesh", str(out), "-o", str(tmp_path / "edited.ply"), "--resolution", "32"]) == 0
    assert "eta = " in capsys.readouterr().out


def test_edit_by_blend_reproduces_the_other_head(two_head_model, tmp_path):
    out = tmp_path / "blend.safetensors"
    assert main(["edit", str(two_head_model), "--blend", "1:1", "--n", "4000", "-o", str(out)]) == 0
    edited = load_checkpoint(out).model
    x = torch.rand(500, 3) * 2 - 1
    torch.testing.assert_close(edited(x)[:, 0], edited(x)[:, 1], rtol=0, atol=1e-4)


def test_edit_toward_a_mesh_reports_the_deformation_eta(two_head_model, tmp_path, capsys):
    target = trimesh.creation.icosphere(subdivisions=4, radius=0.8)
    path = tmp_path / "smaller.ply"
    target.export(path)
    out, report = tmp_path / "mesh-edit.safetensors", tmp_path / "r.json"
    assert (
        main(["edit", str(two_head_model), "--target", str(path), "--n", "5000", "-o", str(out), "--json", str(report)])
        == 0
    )
    r = json.loads(report.read_text())["diagnostics"]
    assert 0 < r["eta"] < 1  # the target residual includes the (short) fit's own error...
    # ...but shrinking a sphere changes its SDF by a constant (up to the target mesh tessellation): in span.
    assert r["eta_deformation"] == pytest.approx(1.0, abs=1e-4)
    # The edited head's zero level set moved from radius 0.9 to about 0.8.
    u = np.random.default_rng(0).normal(size=(300, 3))
    on_target = torch.from_numpy((0.8 * u / np.linalg.norm(u, axis=1, keepdims=True)).astype(np.float32))
    before = load_checkpoint(two_head_model).model(on_target)[:, 0].abs().mean()
    after = load_checkpoint(out).model(on_target)[:, 0].abs().mean()
    assert after < 0.03 < 0.08 < before


def test_edit_from_raw_y(two_head_model, tmp_path):
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, size=(3000, 3))
    np.savez(tmp_path / "y.npz", points=points, y=np.full(3000, 0.01))
    out = tmp_path / "raw.safetensors"
    assert main(["edit", str(two_head_model), "--y", str(tmp_path / "y.npz"), "-o", str(out)]) == 0
    before = load_checkpoint(two_head_model).model(torch.from_numpy(points[:5].astype(np.float32)))[:, 0]
    after = load_checkpoint(out).model(torch.from_numpy(points[:5].astype(np.float32)))[:, 0]
    torch.testing.assert_close(after - before, torch.full((5,), 0.01), rtol=0, atol=1e-5)  # a constant: the bias
    np.save(tmp_path / "y.npy", np.full(2000, 0.01))
    assert main(["edit", str(two_head_model), "--y", str(tmp_path / "y.npy"), "--n", "2000", "-o", str(out)]) == 0


def test_edit_warns_on_a_noise_target_and_records_it(two_head_model, tmp_path, capsys):
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, size=(3000, 3))
    np.savez(tmp_path / "noise.npz", points=points, y=rng.normal(size=3000))
    out = tmp_path / "noise.safetensors"
    capsys.readouterr()
    assert main(["edit", str(two_head_model), "--y", str(tmp_path / "noise.npz"), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    err = captured.err
    assert "genie-inr: warning: eta = " in err and "outside the span" in err
    # The large-update warning states the update's size exactly as stdout does.
    size = re.search(r"\(([0-9.]+%) of the head\)", captured.out).group(1)  # type: ignore[union-attr]
    assert f"the update is {size} of the head's own norm" in err
    record = load_checkpoint(out).edits[-1]
    assert any(w.startswith("eta = ") for w in record["warnings"])
    # An in-span edit (the constant of the bias) warns of nothing.
    np.savez(tmp_path / "y.npz", points=points, y=np.full(3000, 0.01))
    assert main(["edit", str(two_head_model), "--y", str(tmp_path / "y.npz"), "-o", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err
    assert load_checkpoint(out).edits[-1]["warnings"] == []


def test_import_authors_style_state_dict(two_head_model, tmp_path):
    state = load_checkpoint(two_head_model).model.state_dict()
    torch.save(state, tmp_path / "theirs.pth")
    out = tmp_path / "imported.safetensors"
    assert main(["import", str(tmp_path / "theirs.pth"), "-o", str(out)]) == 0
    ckpt = load_checkpoint(out)
    for k, v in state.items():
        assert torch.equal(ckpt.model.state_dict()[k], v)


def run_bad(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code != 0, argv
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_bad_edit_inputs(two_head_model, tmp_path, capsys):
    m, out = str(two_head_model), str(tmp_path / "o.safetensors")
    np.save(tmp_path / "short.npy", np.ones(10))
    nan = np.ones(1000)
    nan[3] = np.nan
    np.save(tmp_path / "nan.npy", nan)
    (tmp_path / "broken.obj").write_text("v 0 0 0\n")
    cases = [
        (["edit", m, "--amplitudes", "65=0.01", "-o", out], "mode index 65 out of range"),
        (["edit", m, "--blend", "0:0.5,2:0.5", "-o", out], "names head 2"),
        (["edit", m, "--target", str(tmp_path / "missing.obj"), "-o", out], "not found"),
        (["edit", m, "--target", str(tmp_path / "broken.obj"), "-o", out], "empty"),
        (["edit", m, "--y", str(tmp_path / "short.npy"), "--n", "1000", "-o", out], "10 values"),
        (["edit", m, "--y", str(tmp_path / "nan.npy"), "--n", "1000", "-o", out], "NaN"),
        (["edit", m, "--amplitudes", "1=0.01", "--n", "20", "--ridge", "0", "-o", out], "rank-deficient"),
        (["edit", m, "--amplitudes", "1=0.01", "--head", "2", "-o", out], "out of range"),
        (["modes", m, "--num-modes", "66"], "k = 66"),
        (["modes", m, "--render", str(tmp_path / "x.png"), "--modes", "70"], "mode index 70"),
        (["import", str(tmp_path / "short.npy"), "-o", out], "unsupported"),
    ]
    for argv, message in cases:
        assert message in run_bad(argv, capsys), argv
    assert not (tmp_path / "o.safetensors").exists()


def test_too_few_samples_warn_and_continue_with_the_ridge(two_head_model, tmp_path, capsys):
    out = tmp_path / "few.safetensors"
    assert main(["edit", str(two_head_model), "--amplitudes", "1=0.01", "--n", "20", "-o", str(out)]) == 0
    assert "rank-deficient" in capsys.readouterr().err
    assert out.exists()


def test_demo_with_edits(tmp_path, capsys, monkeypatch):
    # The demo's own edits and assertions, on fewer samples and a coarser edit grid (8x fewer grid features).
    monkeypatch.setattr(edit_demo, "EDIT_SAMPLES", 30_000)
    monkeypatch.setattr(edit_demo, "EDIT_RESOLUTION", 64)
    assert main(["demo", "--out", str(tmp_path), "--resolution", "48"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [
        "bunny.ply",
        "bunny.png",
        "bunny.safetensors",
        "edit-in-span.png",
        "edit-squeeze.png",
        "metrics.json",
        "modes.png",
        "squeezed.ply",
    ]
    # The model it used, byte for byte, and the squeeze target in the model's original frame: 90% of the height.
    assert (tmp_path / "bunny.safetensors").read_bytes() == bundled_checkpoint("bunny").read_bytes()
    V_closed, _ = shape_mesh_in_original_frame(make_shape("bunny-closed"))
    V_squeezed, _ = load_mesh(tmp_path / "squeezed.ply")
    extent = np.ptp(V_squeezed, axis=0) / np.ptp(V_closed, axis=0)
    np.testing.assert_allclose(extent, [1.0, 0.9, 1.0], rtol=1e-5)
    report = json.loads((tmp_path / "metrics.json").read_text())
    in_span, squeeze = report["in_span_edit"], report["squeeze_edit"]
    assert in_span["eta"] >= 1 - 1e-9 and in_span["relative_residual"] <= 1e-6
    assert in_span["chamfer_to_target"] < 1e-6  # the same field, meshed on the same grid
    assert 0.2 < squeeze["eta"] < 0.9  # out of span: partly realizable, and said so
    assert squeeze["chamfer_to_target"] < squeeze["unedited_chamfer_to_target"]
    captured = capsys.readouterr()
    assert "squeeze edit (out of span)" in captured.out
    # The same warnings as `genie-inr edit`, naming the edit.
    assert ("genie-inr: warning: squeeze edit: eta = " in captured.err) == (squeeze["eta"] < 0.5)
    assert "in-span edit:" not in captured.err
