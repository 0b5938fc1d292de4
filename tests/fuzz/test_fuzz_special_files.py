"""Special files and crafted arrays given to the CLI: refused at once, or, as a mesh's references, never read.

Each case is a real CLI run in a forked child under a memory, CPU and wall-clock limit (``bounded_cli``), so a
regression that blocks on a FIFO or reads /dev/zero fails instead of hanging the suite. Generated: a special
file (FIFO, folder, socket, /dev/zero, /dev/null) in every input role (mesh, checkpoint, design space, user
array, authors' model, vertex selection) of every command that reads one; and the same kinds named by a mesh
as its material library or texture, which must be ignored (geometry only). Then hand-made cases (``work``).
"""

from __future__ import annotations

import json
import os
import socket
from collections.abc import Callable
from pathlib import Path

import hypothesis.strategies as st
import numpy as np
import pytest
import trimesh
from bounded_cli import assert_refused, run_bounded
from conftest import scratch_folder
from hypothesis import HealthCheck, given, settings
from zeros_archive import write_zeros_archive

from genie_inr.studies import external_edits

SPECIAL = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
REFERENCES = settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

#: What the refusal calls each kind of special file.
KINDS = {
    "fifo": "a FIFO",
    "directory": "a directory",
    "socket": "a socket",
    "/dev/zero": "a character device",
    "/dev/null": "a character device",
}

Argv = Callable[[str, str, str], list[str]]
OUT = "out.safetensors"
DRAG = "--drag=0.88,0,0:0.93,0,0"

#: Input role -> (suffix of the file, commands that read it: argv from (special path, valid model, valid mesh)).
ROLES: dict[str, tuple[str, list[Argv]]] = {
    "mesh": (
        ".obj",
        [
            lambda x, model, mesh: ["metrics", mesh, x, "--metric-samples", "100"],
            lambda x, model, mesh: ["metrics", x, "sphere", "--metric-samples", "100"],
            lambda x, model, mesh: ["render", x, "-o", "out.png", "--size", "64"],
            lambda x, model, mesh: ["fit", x, "-o", OUT, "--preset", "test", "--steps", "5", "--no-progress"],
            lambda x, model, mesh: ["edit", model, "--target", x, "-o", OUT],
            lambda x, model, mesh: ["modes", model, "--base", x],
            lambda x, model, mesh: ["deform", x, "--brush", "grab", "--radius", "1", "--move", "1,0,0", "--out", "o"],
        ],
    ),
    "checkpoint": (
        ".safetensors",
        [
            lambda x, model, mesh: ["mesh", x, "-o", "out.ply", "--resolution", "16"],
            lambda x, model, mesh: ["modes", x],
            lambda x, model, mesh: ["edit", x, "--amplitudes", "0:0.01", "-o", OUT],
            lambda x, model, mesh: ["space", x, "-o", OUT],
        ],
    ),
    "design space": (".safetensors", [lambda x, model, mesh: ["explore", model, "--space", x, "--out", "o"]]),
    "user array": (
        ".npy",
        [
            lambda x, model, mesh: ["edit", model, "--y", x, "-o", OUT],
            lambda x, model, mesh: ["edit", model, "--points", x, "-o", OUT],
            lambda x, model, mesh: ["edit", model, DRAG, "--fix-points", x, "-o", OUT],
        ],
    ),
    "authors' model": (
        ".json",
        [
            lambda x, model, mesh: ["import", x, "-o", OUT],
            lambda x, model, mesh: ["study", "external", "--authors-model", x, "--out", "o"],
        ],
    ),
    "vertex selection": (
        ".txt",
        [
            lambda x, model, mesh: [
                *("deform", mesh, "--brush", "grab", "--radius", "1", "--move", "1,0,0", "--out", "o"),
                *("--selection", x),
            ]
        ],
    ),
}
COMMANDS = [(role, i) for role, (_, commands) in ROLES.items() for i in range(len(commands))]


def make_special(kind: str, folder: Path, name: str) -> str:
    """Make a special file of ``kind`` named ``name`` in ``folder`` and return the path to give (devices: theirs)."""
    path = folder / name
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    elif kind == "socket":
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
            s.bind(str(path))
    else:
        return kind
    return name


@st.composite
def special_inputs(draw) -> tuple[str, str, int]:
    """A kind of special file and one (role, command) that reads an input of that role."""
    kind = draw(st.sampled_from(sorted(KINDS)))
    role, command = draw(st.sampled_from(COMMANDS))
    return kind, role, command


@SPECIAL
@given(case=special_inputs())
def test_a_special_file_in_any_input_role_is_refused_naming_it(case, valid_checkpoint, valid_mesh):
    kind, role, command = case
    suffix, commands = ROLES[role]
    with scratch_folder() as folder:
        given_path = make_special(kind, folder, "input" + suffix)
        argv = commands[command](given_path, str(valid_checkpoint), str(valid_mesh))
        assert_refused(argv, folder, message=f"{given_path} is {KINDS[kind]}, not a regular file")


def _obj_referring_to(name: str) -> str:
    mesh = trimesh.creation.icosphere(subdivisions=1)
    faces = "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in mesh.faces)
    vertices = "".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in mesh.vertices)
    return f"mtllib {name}\nusemtl skin\n" + vertices + faces


def _ply_referring_to(name: str) -> bytes:
    ply = trimesh.exchange.ply.export_ply(trimesh.creation.icosphere(subdivisions=1), encoding="binary")
    return ply.replace(b"end_header", f"comment TextureFile {name}\nend_header".encode(), 1)


def _reference(kind: str, folder: Path, name: str) -> None:
    if kind.startswith("/dev/"):
        (folder / name).symlink_to(kind)  # a relative name, as meshes hold them; the link leads to the device
    else:
        make_special(kind, folder, name)


@REFERENCES
@given(kind=st.sampled_from(sorted(KINDS)), container=st.sampled_from(["obj", "ply"]), side=st.sampled_from([0, 1]))
def test_a_special_file_named_by_a_mesh_as_material_or_texture_is_never_read(kind, container, side):
    with scratch_folder() as folder:
        if container == "obj":
            (folder / "scan.obj").write_text(_obj_referring_to("skin.mtl"))
            _reference(kind, folder, "skin.mtl")
        else:
            (folder / "scan.ply").write_bytes(_ply_referring_to("skin.png"))
            _reference(kind, folder, "skin.png")
        meshes = [f"scan.{container}", "sphere"][:: 1 - 2 * side]
        result = run_bounded(["metrics", *meshes, "--metric-samples", "200"], folder)
    assert result.code == 0, result.stderr
    assert result.stderr == "" and result.stdout.startswith("chamfer "), (result.stdout, result.stderr)


# -- hand-made cases ---------------------------------------------------------------------------------------------


def test_metrics_of_an_obj_whose_mtllib_is_a_fifo_finishes(work):
    (work / "scan.obj").write_text(_obj_referring_to("scan.mtl"))
    os.mkfifo(work / "scan.mtl")
    result = run_bounded(["metrics", "scan.obj", "victim.obj", "--metric-samples", "200"], work)
    assert (result.code, result.stderr) == (0, ""), result.stderr
    assert result.stdout.startswith("chamfer 0.000000 ")  # the same sphere, read from the geometry alone


def test_a_ply_whose_texture_is_a_fifo_loads_without_a_traceback(work):
    (work / "scan.ply").write_bytes(_ply_referring_to("scan.png"))
    os.mkfifo(work / "scan.png")
    result = run_bounded(["metrics", "scan.ply", "victim.obj", "--metric-samples", "200"], work)
    assert (result.code, result.stderr) == (0, ""), result.stderr
    assert "unable to load image" not in result.stdout + result.stderr


def test_text_given_to_fix_points_is_refused_as_text(work):
    np.save(work / "fixed.npy", np.array([["0.5", "0", "0"]]))
    assert_refused(
        ["edit", "A.safetensors", DRAG, "--fix-points", "fixed.npy", "-o", OUT],
        work,
        "points file fixed.npy holds text (<U3), not real numbers",
    )


def test_a_complex_point_cloud_is_refused_not_cast(work):
    np.save(work / "scan.npy", np.ones((20, 3), dtype=np.complex128))
    assert_refused(
        ["edit", "A.safetensors", "--points", "scan.npy", "-o", OUT],
        work,
        "point file scan.npy holds complex numbers (complex128), not real numbers",
    )


def test_a_zeros_archive_is_refused_from_its_headers_before_decompressing(work, monkeypatch):
    """3.84 GB of zeros in 4 MB (2.88 GB of points, 0.96 GB of y): refused from the headers, no data read.

    The forked child inherits a tripwire on numpy's array reader, so reading any member's data fails the run
    (exit 1) whatever the memory: a length check after loading would read all of it first.
    """

    def tripwire(*args, **kwargs):
        raise AssertionError("array data was read")

    monkeypatch.setattr(np.lib.format, "read_array", tripwire)
    N = 120_000_000
    write_zeros_archive(work / "y.npz", {"points": (N, 3), "y": (N + 1,)})
    assert (work / "y.npz").stat().st_size < 8 << 20
    assert_refused(
        ["edit", "A.safetensors", "--y", "y.npz", "-o", OUT],
        work,
        f"'y' in y.npz must hold one value per point, shape ({N},), got shape ({N + 1},)",
    )
    write_zeros_archive(work / "y.npz", {"points": (N, 3), "y": (N,)})  # consistent: the N points' features cannot fit
    result = assert_refused(["edit", "A.safetensors", "--y", "y.npz", "-o", OUT], work, f"the {N} points of y.npz")
    assert "of memory, more than the" in result.stderr


def test_the_zeros_archive_is_a_valid_npz(tmp_path):
    path = write_zeros_archive(tmp_path / "small.npz", {"points": (300_001, 3), "y": (7,)})
    with np.load(path) as data:  # decompresses every byte and checks each member's CRC-32
        assert data["points"].shape == (300_001, 3) and data["y"].shape == (7,)
        assert not data["points"].any() and not data["y"].any()


def _authors_export(heads: int, weight: object = 0.5) -> dict:
    hidden = 4
    return {
        "meta": {
            "in_dim": 3,
            "hidden_dim": hidden,
            "hidden_layers": 2,
            "out_dim": heads,
            "w0": 30.0,
            "w0_hidden": 30.0,
        },
        "layers": [
            {"weight": [[weight] + [0.1] * (cols - 1) for _ in range(hidden)], "bias": [0.0] * hidden, "w0": 30.0}
            for cols in (3, hidden)
        ],
        "final": {"weight": [[0.1] * hidden for _ in range(heads)], "bias": [0.0] * heads},
    }


@pytest.mark.parametrize("boolean", [True, False])
def test_json_booleans_are_not_weights(work, boolean):
    (work / "model.json").write_text(json.dumps(_authors_export(2, weight=boolean)))
    assert_refused(
        ["import", "model.json", "-o", OUT],
        work,
        "layers[0].weight must be a rectangular array of numbers (no strings, booleans or nulls)",
    )


@pytest.mark.parametrize(
    ("export", "message"),
    [
        (_authors_export(2, weight=True), "booleans"),
        (_authors_export(1), "model.json has 1 head: the blends need two"),
    ],
    ids=["boolean-weight", "one-head"],
)
def test_study_external_reads_the_authors_model_before_any_fit(work, monkeypatch, export, message):
    def no_fit(*args, **kwargs):
        raise AssertionError("a model was fitted before the authors' model was read")

    monkeypatch.setattr(external_edits, "_fit", no_fit)  # the forked child inherits it
    monkeypatch.setattr(external_edits, "_Editor", no_fit)
    (work / "model.json").write_text(json.dumps(export))
    assert_refused(["study", "external", "--authors-model", "model.json", "--out", "study"], work, message)
