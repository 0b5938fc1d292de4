"""The study machinery on tiny models and tiny sample counts."""

from __future__ import annotations

import json

import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.gram import GramOperator
from genie_inr.modes import deformation_modes, subspace_similarity
from genie_inr.studies import STABILITY_SCALES, run_in_span_study, run_mode_gallery, run_stability_study


@pytest.fixture(scope="module")
def sphere_checkpoint(sphere_test_fit):
    return Checkpoint(sphere_test_fit.model, head_names=["sphere"], training={"shapes": ["sphere"]})


def test_two_large_draws_of_one_distribution_agree(sphere_checkpoint):
    r = run_stability_study(sphere_checkpoint, scale=STABILITY_SCALES["test"], progress=False)
    for setting in r.settings:
        assert r.reproducibility[setting][4_000]["similarity"] > 0.95
        assert 0.0 <= r.agreement[setting]["similarity"] <= 1.0
    assert r.agreement["volumetric"]["similarity"] > 0.95  # volumetric against a volumetric reference
    assert r.n_sweep[10][8_000] == pytest.approx(1.0)  # the reference against itself
    # The recommendation needs top-5 similarity >= 0.99 below the reference N: the seeded run gets
    # 0.785 at N = 300 and 0.985 at N = 1,000, so no N of the test sweep qualifies.
    assert r.n_sweep[5][1_000] == pytest.approx(0.985, abs=0.003)
    assert r.recommended_n is None


def test_similarity_is_invariant_within_a_degenerate_eigenspace():
    Q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(6, 6)))
    lam = np.array([5.0, 3.0, 3.0, 3.0, 1.0, 0.5])
    G = (Q * lam) @ Q.T
    modes = deformation_modes(GramOperator(G=G, num_points=100, bias=False, normalized=False))
    # Another orthonormal basis of the same eigenspaces: rotate inside the triple eigenvalue, flip signs.
    R, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    other = Q.copy()
    other[:, 1:4] = Q[:, 1:4] @ R
    other[:, 0] *= -1
    assert subspace_similarity(modes.top(4), other[:, :4]).similarity == pytest.approx(1.0, abs=1e-12)
    # The matched-mode correlation is not invariant to that rotation: it is the weaker measure.
    assert np.mean(subspace_similarity(modes.top(4), other[:, :4]).mode_correlations) < 1.0 - 1e-3


def test_in_span_edit_on_a_test_sphere_meets_a_cd_bound(sphere_checkpoint, tmp_path, assert_mesh_picture):
    edits, picture = run_in_span_study(sphere_checkpoint, tmp_path, edits=2, n=5_000, resolution=40, name="sphere")
    assert len(edits) == 2
    assert_mesh_picture(picture, panels=4, panel_size=360)  # target and edit, per edit
    for e in edits:
        assert e.diagnostics.eta >= 1 - 1e-6
        assert e.distances.chamfer < 1e-4
        assert e.distances.hausdorff < 1e-2


def test_mode_gallery_keeps_surfaces_clean(sphere_checkpoint, tmp_path, assert_mesh_picture):
    entries, picture = run_mode_gallery(sphere_checkpoint, [0, 3], tmp_path, n=5_000, resolution=40)
    assert [e.mode for e in entries] == [0, 3]
    assert all(e.clean and 0 < e.amplitude <= 0.03 for e in entries)
    assert_mesh_picture(picture, panels=3, panel_size=420)  # the head, then one panel per mode


def test_study_commands(sphere_checkpoint, tmp_path, assert_mesh_picture, assert_chart_picture):
    model = tmp_path / "sphere.safetensors"
    save_checkpoint(model, sphere_checkpoint)
    out = tmp_path / "stability"
    assert main(["study", "stability", str(model), "--scale", "test", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "fig4a_band_sweep.png",
        "fig4b_n_sweep.png",
        "report.md",
        "results.json",
    ]
    stability = json.loads((out / "results.json").read_text())
    assert stability["scale"] == "test" and stability["settings"] == ["band:0.01", "band:0.1", "volumetric"]
    assert {k: sorted(v, key=int) for k, v in stability["n_sweep"].items()} == {
        "5": ["300", "1000", "8000"],
        "10": ["300", "1000", "8000"],
    }
    assert stability["n_sweep"]["10"]["8000"] == pytest.approx(1.0) and stability["recommended_n"] is None
    reading = (out / "report.md").read_text().split("**Reading.**")[1]
    for setting in ("band:0.01", "band:0.1"):  # the reading quotes the agreement of the thinnest and thickest band
        assert f"{stability['agreement'][setting]['similarity']:.2f}" in reading
    assert_chart_picture(out / "fig4a_band_sweep.png", 900, 720)
    assert_chart_picture(out / "fig4b_n_sweep.png", 900, 540)
    assert (
        main(
            [
                "study",
                "modes",
                str(model),
                "--modes",
                "0,2",
                "--n",
                "3000",
                "--resolution",
                "32",
                "--out",
                str(tmp_path / "modes"),
            ]
        )
        == 0
    )
    assert json.loads((tmp_path / "modes" / "results.json").read_text())["modes"][1]["mode"] == 2
    assert (
        main(
            [
                "study",
                "in-span",
                str(model),
                "--edits",
                "1",
                "--n",
                "3000",
                "--resolution",
                "32",
                "--out",
                str(tmp_path / "span"),
            ]
        )
        == 0
    )
    (edit,) = json.loads((tmp_path / "span" / "results.json").read_text())["results"]["sphere"]
    assert len(edit["coefficients"]) == 3 and edit["eta"] >= 1 - 1e-6 and edit["distance_chamfer"] < 1e-4
    report = (tmp_path / "span" / "report.md").read_text()
    (row,) = [line for line in report.splitlines() if line.startswith("| 1 |")]  # the table row of edit 1
    assert f"{edit['distance_chamfer']:.3e}" in row and f"{edit['distance_hausdorff']:.3e}" in row
    assert_mesh_picture(tmp_path / "span" / "in_span_sphere.png", panels=2, panel_size=360)
    assert main(["study", "modes", str(model), "--modes", "0,999", "--out", str(tmp_path / "bad")]) == 2
