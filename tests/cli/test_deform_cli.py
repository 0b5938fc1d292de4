"""``genie-inr deform``: the meshes and JSON it writes, and one-line errors for bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from genie_inr.cli import main
from genie_inr.shapes import load_mesh


@pytest.fixture()
def sphere_file(tmp_path, sphere_mesh):
    path = tmp_path / "sphere.ply"
    trimesh.Trimesh(*sphere_mesh, process=False).export(path)
    return path


def test_deform_writes_a_sequence_with_the_input_faces(sphere_file, tmp_path, capsys):
    out = tmp_path / "grab"
    args = ["deform", str(sphere_file), "--brush", "grab", "--center=0,0.9,0", "--radius", "0.3"]
    assert main([*args, "--move", "0.2,0,0", "--steps", "6", "--out", str(out)]) == 0
    info = json.loads((out / "deformation.json").read_text())
    assert info["files"] == [f"step-{k}.ply" for k in range(6)] and info["times"][-1] == 1.0
    V0, F0 = load_mesh(sphere_file)
    for name in info["files"]:
        V, F = load_mesh(out / name)
        assert np.array_equal(F, F0) and V.shape == V0.shape
    top = int(np.argmax(V0[:, 1]))  # (0, 0.9, 0): the brush centre is a vertex of the icosphere
    V5, _ = load_mesh(out / "step-5.ply")
    np.testing.assert_allclose(V5[top] - V0[top], [0.2, 0, 0], atol=1e-6)
    assert "wrote" in capsys.readouterr().out


def test_bend_with_a_selection_file(sphere_file, tmp_path):
    V0, _ = load_mesh(sphere_file)
    sel = tmp_path / "sel.txt"
    sel.write_text(" ".join(map(str, np.flatnonzero(V0[:, 1] > 0.7))))
    out = tmp_path / "bend"
    argv = ["deform", str(sphere_file), "--brush", "bend", "--selection", str(sel), "--hinge", "0,0.5,0"]
    assert main([*argv, "--angle", "20", "--axis", "1,0,0", "--steps", "3", "--out", str(out)]) == 0
    V2, _ = load_mesh(out / "step-2.ply")
    assert np.abs(V2[V0[:, 1] > 0.7] - V0[V0[:, 1] > 0.7]).max() > 0.05
    np.testing.assert_allclose(V2[V0[:, 1] < 0.0], V0[V0[:, 1] < 0.0], atol=1e-6)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--brush", "grab", "--center=0,0,0", "--radius", "0.1"], "needs --move"),
        (["--brush", "grab", "--center=0,0,0", "--radius", "-1", "--move", "1,0,0"], "radius"),
        (["--brush", "bend", "--center=0,0,0", "--radius", "0.1", "--angle", "5", "--axis", "0,0,0"], "axis"),
        (["--brush", "twist", "--radius", "0.1", "--angle", "5", "--axis", "0,0,1"], "--center and --radius"),
        (
            ["--brush", "scale", "--center=0,0,0", "--radius", "0.1", "--factor", "2", "--poisson-ratio", "0.5"],
            "incompr",
        ),
        (
            ["--brush", "grab", "--center=0,0,0", "--radius", "0.1", "--move", "1,0,0", "--steps", "1"],
            "must be in 2..10000",
        ),
        (
            ["--brush", "grab", "--center=0,0,0", "--radius", "0.1", "--move", "1,0,0", "--selection", "nope"],
            "not found",
        ),
    ],
)
def test_bad_input_gives_a_one_line_error_and_exit_2(sphere_file, tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    assert main(["deform", str(sphere_file), *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("genie-inr: error:") and message in err
    assert not out.exists()
