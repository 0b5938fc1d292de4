"""Multi-head checkpoints from a family, and the enrichment study machinery on a tiny configuration."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli import main
from genie_inr.families import deformed_shape
from genie_inr.studies.enrichment import ENRICHMENT_SCALES, run_enrichment_shape, target_combinations
from genie_inr.studies.enrichment_report import enrichment_markdown


def test_fit_family_heads_and_per_head_meshes(tmp_path):
    model = tmp_path / "torus.safetensors"
    assert (
        main(
            [
                "fit",
                "torus",
                "--family",
                "torus",
                "--num-heads",
                "3",
                "--preset",
                "test",
                "--no-progress",
                "-o",
                str(model),
            ]
        )
        == 0
    )
    ckpt = load_checkpoint(model)
    assert ckpt.head_names == ["torus", "torus+0.1*breathing", "torus+0.1*ovalize2"]
    assert ckpt.model.num_heads == 3
    meshes = []
    for head in (0, 1):
        out = tmp_path / f"head{head}.ply"
        assert main(["mesh", str(model), "--head", str(head), "--resolution", "40", "-o", str(out)]) == 0
        meshes.append(trimesh.load(out))
    # Head 1 fits the breathing torus: a fatter tube, so a larger volume than head 0.
    assert meshes[1].volume > 1.15 * meshes[0].volume
    assert main(["fit", "sphere", "--family", "torus", "--preset", "test", "-o", str(tmp_path / "x.safetensors")]) == 2


def test_enrichment_machinery_on_a_tiny_torus(tmp_path, assert_mesh_picture):
    r = run_enrichment_shape("torus", ENRICHMENT_SCALES["test"], tmp_path)
    assert len(r.single) == len(r.multi) == 4 and [row.kind for row in r.multi] == ["trained"] * 3 + ["untrained"]
    for row in r.single + r.multi:
        assert 0.0 <= row.eta_residual <= 1.0 and 0.0 <= row.eta_deformation <= 1.0
        assert row.eta_full > 0.9  # the base shape is (nearly) in span
        assert row.hausdorff > 0
    assert_mesh_picture(tmp_path / r.pictures["fig6"], panels=len(r.head_names), panel_size=300)  # one per head
    # Targets, single-head edits and multi-head edits, one row each.
    assert_mesh_picture(tmp_path / r.pictures["fig7"], panels=3 * 4, panel_size=260, columns=4)
    md = enrichment_markdown([r], "tiny")
    assert "Table 2" in md and "0.99542" in md  # the paper's torus row is printed beside ours
    # The torus targets leave the meshing box (R + r grows past 1 in x); the report says by how much.
    targets = [deformed_shape("torus", c) for c in [*target_combinations("torus")[0], target_combinations("torus")[1]]]
    expected = [max(0.0, float(np.abs(t.V).max()) - 1.0) for t in targets]
    assert r.target_outside_box == pytest.approx(expected) and max(expected) > 0.05
    assert f"beyond the meshing box [-1, 1]³ by {', '.join(f'{x:.3f}' for x in expected)}" in md


@pytest.fixture(scope="module")
def sheet_study(tmp_path_factory):
    """``study enrichment --shapes sheet --scale test``, run once: its folder and the sheet's ShapeResult."""
    import genie_inr.studies as studies  # the command imports it from there when it runs

    out, results = tmp_path_factory.mktemp("enrichment-sheet"), []
    real = studies.run_enrichment_shape

    def recorded(*args, **kwargs):
        results.append(real(*args, **kwargs))
        return results[-1]

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(studies, "run_enrichment_shape", recorded)
        code = main(["study", "enrichment", "--shapes", "sheet", "--scale", "test", "--out", str(out)])
    return code, out, results


def test_study_enrichment_command(sheet_study, tmp_path):
    code, out, results = sheet_study
    assert code == 0 and [r.shape for r in results] == ["sheet"]
    data = json.loads((out / "results.json").read_text())
    assert data["shapes"][0]["shape"] == "sheet"
    assert main(["study", "enrichment", "--shapes", "teapot", "--scale", "test", "--out", str(tmp_path)]) == 2


def test_study_enrichment_keeps_the_shapes_done_when_a_later_one_fails(sheet_study, tmp_path, monkeypatch):
    import genie_inr.studies as studies  # the command imports it from there when it runs

    (sheet,) = sheet_study[2]  # the sheet's result, computed by the command above with the same arguments

    def first_only(shape, *args, **kwargs):
        if shape != "sheet":
            raise RuntimeError("stopped")
        return sheet

    monkeypatch.setattr(studies, "run_enrichment_shape", first_only)
    args = ["study", "enrichment", "--shapes", "sheet,sphere", "--scale", "test", "--out", str(tmp_path)]
    assert main(args) != 0  # the CLI reports the failure in one line
    data = json.loads((tmp_path / "results.json").read_text())
    assert [s["shape"] for s in data["shapes"]] == ["sheet"] and data["planned"] == ["sheet", "sphere"]
    assert "Partial**: 1 of 2 shapes" in (tmp_path / "report.md").read_text()
