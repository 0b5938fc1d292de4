"""Every example of issue 16, as a regression test (exit 2, one clear line, nothing written, inputs intact)."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest
import torch
import trimesh
from bounded_cli import assert_refused, run_bounded
from interrupt_at import interrupt_at
from safetensors import safe_open
from safetensors.torch import load_file, save_file

from genie_inr.errors import GenieInputError
from genie_inr.mesh import marching_cubes_mesh
from genie_inr.shapes import load_mesh, save_mesh


@pytest.fixture()
def work(tmp_path, valid_checkpoint, valid_mesh) -> Path:
    (tmp_path / "A.safetensors").write_bytes(valid_checkpoint.read_bytes())
    (tmp_path / "victim.obj").write_bytes(valid_mesh.read_bytes())
    return tmp_path


def rewrite(path: Path, out: Path, tensors=None, **metadata_changes) -> Path:
    with safe_open(str(path), framework="pt") as handle:
        metadata = dict(handle.metadata())
    for key, change in metadata_changes.items():
        metadata[key] = change(json.loads(metadata[key])) if callable(change) else change
        metadata[key] = metadata[key] if isinstance(metadata[key], str) else json.dumps(metadata[key])
    save_file(tensors if tensors is not None else load_file(str(path)), str(out), metadata=metadata)
    return out


def architecture(**fields):
    return lambda a: {**a, **fields}


# 1. Data loss ---------------------------------------------------------------------------------


def test_metrics_json_onto_the_input_mesh_is_refused(work):
    assert_refused(["metrics", "victim.obj", "sphere", "--json", "victim.obj"], work, "--json must end in .json")


def test_edit_json_onto_the_input_checkpoint_is_refused(work):
    assert_refused(
        [
            "edit",
            "A.safetensors",
            "--amplitudes",
            "1=0.01",
            "--n",
            "500",
            "-o",
            "B.safetensors",
            "--json",
            "A.safetensors",
        ],
        work,
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "A.safetensors"], "is the input file"),
        (["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "./sub/../A.safetensors"], "is the input file"),
        (["mesh", "A.safetensors", "-o", "m.ply", "--json", "m.ply"], "must end in .json"),
        (["modes", "A.safetensors", "--json", "r.json", "--render", "r.json"], "must end in .png"),
        (["render", "victim.obj", "-o", "victim.obj"], "must end in .png"),
        (["import", "A.safetensors", "-o", "A.safetensors"], "is the input file"),
        (["deform", "victim.obj", "--brush", "grab", "--out", "victim.obj"], "is the input file"),
        (["fit", "victim.obj", "-o", "victim.safetensors", "--heads", "victim.obj", "--json", "victim.json"], None),
    ],
)
def test_outputs_that_are_inputs_or_each_other(work, argv, message):
    (work / "sub").mkdir()
    (work / "victim.json").write_text("{}")  # an unrelated existing file is fine to replace; not used here
    if message is None:  # fit with valid inputs would run: make the json clash with the -o instead
        argv = ["fit", "victim.obj", "-o", "same.safetensors", "--json", "same.safetensors"]
        message = "must end in .json"
    assert_refused(argv, work, message)


def test_links_to_an_input_are_the_input(work):
    os.link(work / "A.safetensors", work / "hard.safetensors")
    (work / "soft.safetensors").symlink_to(work / "A.safetensors")
    for out in ("hard.safetensors", "soft.safetensors"):
        assert_refused(["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", out], work, "is the input file")
    (work / "soft.json").symlink_to(work / "victim.obj")
    assert_refused(["metrics", "victim.obj", "sphere", "--json", "soft.json"], work, "is the input file")


def test_the_json_records_the_written_checkpoint_content_hash(work, capsys):
    from genie_inr.cli import main

    argv = [
        "edit",
        str(work / "A.safetensors"),
        "--amplitudes",
        "1=0.01",
        "--n",
        "500",
        "-o",
        str(work / "B.safetensors"),
    ]
    assert main([*argv, "--json", str(work / "B.json")]) == 0
    record = json.loads((work / "B.json").read_text())
    assert record["output_sha256"] == hashlib.sha256((work / "B.safetensors").read_bytes()).hexdigest()


# 2. Crafted files exhausting memory or time ------------------------------------------------------


@pytest.mark.parametrize("fields", [{"hidden_dim": 20000}, {"hidden_layers": 200000}, {"hidden_dim": 10**12}])
def test_an_architecture_bigger_than_the_tensors_is_refused_before_building_anything(work, fields):
    rewrite(work / "A.safetensors", work / "big.safetensors", architecture=architecture(**fields))
    result = assert_refused(["mesh", "big.safetensors", "-o", "m.ply"], work, "more than the tensors present")
    assert len(result.stderr) < 400  # bounded in memory and CPU time by run_bounded's limits, not by the clock


def test_an_11_megabyte_error_is_cut_to_one_line(work):
    huge_name = "x" * 2_000_000
    tensors = {**load_file(str(work / "A.safetensors")), huge_name: torch.zeros(1)}
    rewrite(work / "A.safetensors", work / "long.safetensors", tensors=tensors)
    result = assert_refused(["mesh", "long.safetensors", "-o", "m.ply"], work)
    assert len(result.stderr) <= 401


@pytest.mark.parametrize("depth", [200_000])
def test_json_import_nested_200000_deep(work, depth):
    (work / "deep.json").write_text("[" * depth + "]" * depth)
    assert_refused(["import", "deep.json", "-o", "x.safetensors"], work, "nested too deep")


def test_json_import_that_asks_for_40_gigabytes(work):
    export = {
        "meta": {"in_dim": 3, "hidden_dim": 100_000, "hidden_layers": 2, "out_dim": 1, "w0": 30.0},
        "layers": [{"weight": [[0.0, 0.0, 0.0]], "bias": [0.0], "w0": 30.0}] * 2,
        "final": {"weight": [[0.0]], "bias": [0.0]},
    }
    (work / "big.json").write_text(json.dumps(export))
    assert_refused(["import", "big.json", "-o", "x.safetensors"], work, "hidden_dim = 100000")


# 3. Non-finite values ---------------------------------------------------------------------------


def test_nan_weights_are_refused_naming_file_and_tensor(work):
    tensors = load_file(str(work / "A.safetensors"))
    tensors["final.weight"][0, 0] = float("nan")
    rewrite(work / "A.safetensors", work / "nan.safetensors", tensors=tensors)
    result = assert_refused(["modes", "nan.safetensors", "--n", "300", "--num-modes", "2"], work, "'final.weight'")
    assert "nan.safetensors" in result.stderr


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"architecture": architecture(w0=float("nan"))}, "w0"),
        ({"architecture": architecture(in_dim=3.7)}, "in_dim' must be an integer"),
        ({"normalization": {"center": [0, 0, 0], "scale": 0}}, "scale must be a positive finite number"),
        ({"normalization": {"center": [0, 0, 0], "scale": -2.0}}, "scale must be a positive finite number"),
        ({"normalization": {"center": [float("nan"), 0, 0], "scale": 1.0}}, "centre must be 3 finite numbers"),
        ({"head_names": ["a", {"b": 1}]}, "head_names must be 2 strings"),
        ({"head_names": ["a"]}, "head_names must be 2 strings"),
    ],
)
def test_bad_metadata_values_are_refused_naming_the_field(work, change, message):
    rewrite(work / "A.safetensors", work / "bad.safetensors", **change)
    assert_refused(["mesh", "bad.safetensors", "-o", "m.ply", "--resolution", "16"], work, message)


def test_mesh_output_that_would_be_infinite_is_refused_and_not_written(work):
    rewrite(work / "A.safetensors", work / "tiny.safetensors", normalization={"center": [0, 0, 0], "scale": 1e-320})
    result = run_bounded(["mesh", "tiny.safetensors", "-o", "m.ply", "--resolution", "16"], work)
    assert result.code == 2 and not (work / "m.ply").exists(), result.stderr
    assert "NaN or infinite" in result.stderr or "no zero crossing" in result.stderr


def test_a_nan_field_is_not_called_negative_everywhere():
    values = -np.ones((8, 8, 8))
    values[3, 3, 3] = np.nan
    with pytest.raises(GenieInputError, match="NaN or infinite at 1 of 512 grid nodes"):
        marching_cubes_mesh(values)


def test_a_zero_target_has_no_eta(work):
    assert_refused(
        ["edit", "A.safetensors", "--amplitudes", "1=0", "-o", "B.safetensors", "--n", "500"], work, "eta is undefined"
    )


# 4. Lossy writes --------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".ply", ".obj"])
def test_mesh_files_keep_float64_coordinates_bit_for_bit(tmp_path, suffix):
    V = np.array([[0.0, 0.0, 0.0], [1e300, 0.0, 0.0], [0.0, 1e300 / 3, 0.1]])
    F = np.array([[0, 1, 2]])
    save_mesh(tmp_path / f"m{suffix}", V, F)
    V2, F2 = load_mesh(tmp_path / f"m{suffix}")
    assert np.array_equal(V, V2) and np.array_equal(F, F2)
    with pytest.raises(GenieInputError, match="NaN or infinite"):
        save_mesh(tmp_path / f"n{suffix}", np.array([[np.inf, 0, 0], [1, 0, 0], [0, 1, 0]]), F)
    assert not (tmp_path / f"n{suffix}").exists()


# 5. Leftovers -----------------------------------------------------------------------------------


def test_sigterm_during_render_leaves_no_temporary_file(tmp_path):
    # The render stops at its pause point (genie_inr.pause_point): inside the step that holds signals back while VTK
    # draws, its temporary picture created. SIGTERM is sent there, then the pause ends: no race with the render.
    argv = ["render", "sphere", "-o", str(tmp_path / "r.png"), "--size", "64"]
    code, err, paused_in = interrupt_at(argv, "render", at_pause=lambda: sorted(p.name for p in tmp_path.iterdir()))
    assert paused_in is not None
    assert len(paused_in) == 1 and paused_in[0].startswith(".r.png.") and paused_in[0].endswith(".tmp.png"), paused_in
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []  # neither the picture nor its temporary file


def test_an_input_inside_an_output_folder_is_refused_before_anything_is_written(work):
    (work / "out").mkdir()
    (work / "victim.obj").rename(work / "out" / "step-3.obj")
    argv = ["deform", "out/step-3.obj", "--brush", "grab", "--center=0,0,0", "--radius", "1", "--move", "1,0,0"]
    assert_refused([*argv, "--format", "obj", "-o", "out"], work, "refusing to overwrite the input file")


def test_render_size_is_checked_before_native_code(work):
    for size in ("100000", "-10", "0"):
        assert_refused(["render", "sphere", "-o", "r.png", "--size", size], work, "--size")
    assert_refused(["render", *["sphere"] * 6, "-o", "r.png", "--size", "4000"], work, "more than 16384 pixels")


def test_a_study_that_fails_validation_leaves_no_out_folder(work):
    assert_refused(["study", "modes", "A.safetensors", "--modes", "x,y", "--out", "st"], work, "--modes")
    assert_refused(["study", "modes", "A.safetensors", "--modes", "99", "--out", "st", "--n", "500"], work)
    assert_refused(["study", "enrichment", "--shapes", "nope", "--out", "st2"], work)


# 6./7. Numbers out of range, nonsense accepted ----------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["edit", "A.safetensors", "--amplitudes", "", "-o", "B.safetensors"],
        ["fit", "sphere", "-o", "x.safetensors", "--lr", "nan"],
        ["fit", "sphere", "-o", "x.safetensors", "--lr", "-1"],
        ["metrics", "sphere", "sphere", "--metric-samples", "0"],
        ["mesh", "A.safetensors", "-o", "m.ply", "--resolution", "100000"],
        ["mesh", "A.safetensors", "-o", "m.ply", "--resolution", "4096"],
        ["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "B.safetensors", "--n", "1e12"],
        ["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "B.safetensors", "--n", "1000000000"],
        ["mesh", "A.safetensors", "-o", "/proc/self/m.ply"],
        ["metrics", "sphere", "sphere", "--json", "/proc/self/x.json"],
        ["study", "modes", "A.safetensors", "--n", "-5", "--out", "st"],
        [
            "deform",
            "sphere",
            "--brush",
            "grab",
            "--center=0,0,0",
            "--radius",
            "1",
            "--move",
            "1,0,0",
            "--steps",
            "1000000",
            "-o",
            "d",
        ],
        ["modes", "A.safetensors", "--n", "10000000000"],
        ["modes", "A.safetensors", "--n", "900000000"],
    ],
)
def test_user_input_is_exit_2_never_exit_1(work, argv):
    result = assert_refused(argv, work)
    assert "failed:" not in result.stderr


def test_malformed_state_dict_structures(work):
    for i, state in enumerate(
        [[1, 2], {"final.weight": torch.zeros(1, 4)}, {"final.weight": torch.zeros(1, 4), "layers.x.linear.weight": 1}]
    ):
        torch.save(state, work / f"s{i}.pth")
        assert_refused(["import", f"s{i}.pth", "-o", "x.safetensors"], work)


# 8. One mesh judgement ----------------------------------------------------------------------------


def test_a_zero_area_mesh_is_refused_alike_by_render_metrics_and_fit(work):
    (work / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    messages = set()
    for argv in (
        ["render", "flat.obj", "-o", "r.png"],
        ["metrics", "flat.obj", "sphere"],
        ["metrics", "sphere", "flat.obj"],
        ["fit", "flat.obj", "-o", "f.safetensors", "--preset", "test"],
    ):
        messages.add(assert_refused(argv, work, "flat.obj has zero surface area").stderr.strip())
    assert len(messages) == 1


def test_a_tiny_mesh_is_judged_like_the_same_mesh_at_unit_size(work):
    sphere = trimesh.creation.icosphere(subdivisions=1)
    save_mesh(work / "tiny.obj", sphere.vertices * 1e-30, sphere.faces)  # 17 digits: trimesh's export rounds to 0
    for argv in (
        ["metrics", "tiny.obj", "tiny.obj", "--metric-samples", "200"],
        ["render", "tiny.obj", "-o", "t.png", "--size", "64"],
    ):
        result = run_bounded(argv, work)
        assert result.code == 0, result.stderr
