"""Absurd magnitudes, requests larger than the machine and unwritable outputs: exit 2 and one line, never exit 1.

Each case is a real CLI run under the memory, CPU and wall-clock limits of ``bounded_cli`` (3 GB beyond the
parent's address space, 60 CPU seconds): a refusal that tried the allocation first, or a result that
overflowed to inf and was written, fails. Generated: numbers near the float64 limits given to every brush
option and every count option. Then hand-made cases: thread counts, brush moves and radii, huge
weights, batch sizes and architecture options, point counts, mixture weights, devices, a missing
``view --root``, an output name longer than the file system allows and a full standard output.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import hypothesis.strategies as st
import numpy as np
import pytest
import torch
from bounded_cli import assert_refused, run_bounded
from conftest import scratch_folder
from hypothesis import HealthCheck, given, settings

from genie_inr.checkpoint import load_checkpoint, save_checkpoint

FUZZ = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

#: Numbers at and near the float64 limits, and the powers whose squares, cubes or sums leave its range.
NEAR_LIMITS = (
    st.sampled_from(
        [1e308, -1e308, sys.float_info.max, 1e300, 1e200, 1e155, 1e103, 1e-300, 5e-324, -5e-324, 1e-200, 1e-155]
    )
    | st.floats(min_value=1e100, max_value=sys.float_info.max)
    | st.floats(min_value=5e-324, max_value=1e-100)
)


@pytest.fixture()
def sphere_mesh_file(tmp_path_factory) -> Path:
    import trimesh

    path = tmp_path_factory.mktemp("magnitudes") / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2, radius=0.8).export(path)
    return path


def _mesh_is_finite(folder: Path) -> bool:
    import trimesh

    meshes = sorted(folder.rglob("*.ply"))
    return bool(meshes) and all(np.isfinite(trimesh.load(m, process=False).vertices).all() for m in meshes)


BRUSHES = {
    "grab": lambda v: ["--brush", "grab", "--center", "0.8,0,0", "--radius", "0.5", "--move", f"{v!r},0,0"],
    "grab radius": lambda v: ["--brush", "grab", "--center", "0.8,0,0", "--radius", repr(v), "--move", "0.1,0,0"],
    "scale": lambda v: ["--brush", "scale", "--center", "0.8,0,0", "--radius", "0.5", "--factor", repr(v)],
    "scale radius": lambda v: ["--brush", "scale", "--center", "0.8,0,0", "--radius", repr(v), "--factor", "1e6"],
    "twist": lambda v: ["--brush", "twist", "--center", "0.8,0,0", "--radius", "0.5", "--angle", repr(v)],
    "centre": lambda v: ["--brush", "grab", "--center", f"{v!r},0,0", "--radius", "0.5", "--move", "0.1,0,0"],
}


@FUZZ
@given(brush=st.sampled_from(sorted(BRUSHES)), value=NEAR_LIMITS)
def test_a_brush_near_the_float_limits_is_refused_or_gives_a_finite_mesh(sphere_mesh_file, brush, value):
    with scratch_folder() as folder:
        (folder / "ball.obj").write_bytes(sphere_mesh_file.read_bytes())
        argv = ["deform", "ball.obj", *BRUSHES[brush](value), "--out", "d"]
        result = run_bounded(argv, folder)
        assert result.code in (0, 2), result.stderr
        assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) <= 2, result.stderr
        if result.code == 0:
            assert _mesh_is_finite(folder / "d"), argv
        else:
            assert not (folder / "d").exists()


#: Count options of the commands that allocate by them, as argv from a number written as text.
COUNTS = {
    "threads": lambda n: ["mesh", "A.safetensors", "--resolution", "16", "--threads", n, "-o", "m.ply"],
    "space --n": lambda n: ["space", "A.safetensors", "--n", n, "-o", "s.safetensors"],
    "explore --n": lambda n: ["explore", "A.safetensors", "--n", n, "--out", "ex"],
    "modes --n": lambda n: ["modes", "A.safetensors", "--n", n],
    "edit --n": lambda n: ["edit", "A.safetensors", "--amplitudes", "1=0.01", "--n", n, "-o", "e.safetensors"],
    "fit --batch-size": lambda n: ["fit", "sphere", "--preset", "test", "--batch-size", n, "-o", "f.safetensors"],
    "mesh --resolution": lambda n: ["mesh", "A.safetensors", "--resolution", n, "-o", "m.ply"],
}


@FUZZ
@given(option=st.sampled_from(sorted(COUNTS)), exponent=st.integers(min_value=9, max_value=400))
def test_a_count_beyond_the_machine_is_refused_before_any_allocation(valid_checkpoint, option, exponent):
    with scratch_folder() as folder:
        (folder / "A.safetensors").write_bytes(valid_checkpoint.read_bytes())
        result = assert_refused(COUNTS[option](str(10**exponent)), folder)
        assert "failed:" not in result.stderr


# -- hand-made cases ---------------------------------------------------------------------------------------------


@pytest.fixture()
def work(tmp_path, valid_checkpoint) -> Path:
    import trimesh

    (tmp_path / "A.safetensors").write_bytes(valid_checkpoint.read_bytes())
    trimesh.creation.icosphere(subdivisions=2, radius=0.8).export(tmp_path / "ball.obj")
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["mesh", "A.safetensors", "--threads", "100000", "-o", "m.ply"], "--threads: threads must be at most"),
        (["mesh", "A.safetensors", "--threads", "99999999999999999999", "-o", "m.ply"], "threads must be at most"),
        (
            ["deform", "ball.obj", "--brush", "grab", "--center", "0.8,0,0", "--radius", "0.5"]
            + ["--move", "1e308,0,0", "--out", "d"],
            "--move",
        ),
        (
            ["deform", "ball.obj", "--brush", "scale", "--center", "0.8,0,0", "--factor", "1e6"]
            + ["--radius", "1e300", "--out", "d"],
            "--radius",
        ),
        (["fit", "sphere", "--batch-size", "1000000000", "-o", "f.safetensors"], "--batch-size 1000000000"),
        (
            ["fit", "sphere", "--arch", "deepsdf", "--latent-dim", "65536", "--batch-size", "1000000"]
            + ["-o", "f.safetensors"],
            "of memory, more than",
        ),
        (["space", "A.safetensors", "--n", "1000000000", "-o", "s.safetensors"], "--n"),
        (["explore", "A.safetensors", "--n", "1000000000", "--out", "ex"], "--n"),
        (["edit", "A.safetensors", "--amplitudes", "1=0.01", "--n", "99000000", "-o", "e.safetensors"], "memory"),
        (
            [
                "space",
                "A.safetensors",
                "--num-modes",
                "3",
                "--sampling",
                "0.5*band:0.05+0.6*volumetric",
                "-o",
                "s.safetensors",
            ],
            "sum to 1",
        ),
        (
            ["space", "A.safetensors", "--num-modes", "3", "--sampling", "1e308*surface", "-o", "s.safetensors"],
            "sum to 1",
        ),
        (["mesh", "A.safetensors", "--device", "meta", "-o", "m.ply"], "unknown device 'meta'"),
        (["mesh", "A.safetensors", "--device", "xla", "-o", "m.ply"], "unknown device 'xla'"),
        (["view", "A.safetensors", "--root", "/nonexistent/genie"], "--root /nonexistent/genie does not exist"),
        (["mesh", "A.safetensors", "--resolution", "16", "-o", "a" * 300 + ".ply"], "bytes per name"),
        (
            ["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "e.safetensors", "--json", "j" * 300 + ".json"],
            "bytes per name",
        ),
    ],
)
def test_reported_magnitudes_and_requests_are_refused_in_one_line(work, argv, message):
    result = assert_refused(argv, work, message)
    assert "failed:" not in result.stderr


def test_modes_of_huge_finite_weights_refuses_to_write_non_finite_numbers(work):
    checkpoint = load_checkpoint(work / "A.safetensors")
    with torch.no_grad():
        checkpoint.model.final.weight.fill_(3e38)  # finite in float32; the features times them are not
    save_checkpoint(work / "huge.safetensors", checkpoint)
    result = assert_refused(["modes", "huge.safetensors", "--n", "500", "--json", "modes.json"], work)
    assert "finite" in result.stderr or "overflow" in result.stderr


def test_a_full_standard_output_is_one_line_and_exit_2(work):
    with open("/dev/full", "w") as full:
        run = subprocess.run(
            [sys.executable, "-m", "genie_inr", "metrics", "ball.obj", "sphere", "--metric-samples", "200"],
            cwd=work,
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "OMP_NUM_THREADS": "1"},
            check=False,
        )
    assert run.returncode == 2, run.stderr
    assert run.stderr.strip().splitlines() == [
        "genie-inr: error: cannot write to standard output (/dev/full): No space left on device"
    ]
