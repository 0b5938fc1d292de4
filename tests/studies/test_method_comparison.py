"""The method comparison end to end at toy size: every method, every target, report, results.json and CLI errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.errors import GenieInputError
from genie_inr.shapes import Shape, make_shape, save_mesh
from genie_inr.studies import (
    PAPER_TABLE4,
    ComparisonConfig,
    ComparisonResult,
    ComparisonRow,
    ModelTargets,
    compare_methods,
    ear_edit_targets,
    ordering_sentences,
)
from genie_inr.training import fit_sdf, resolve_fit_config


@pytest.fixture(scope="module")
def sphere_checkpoint(tmp_path_factory):
    fit = fit_sdf(
        [make_shape("sphere")],
        resolve_fit_config("test", overrides={"steps": 120, "num_points": 4000, "seed": 0}),
        progress=False,
    )
    folder = tmp_path_factory.mktemp("compare")
    sphere = make_shape("sphere")
    (folder / "targets").mkdir()
    save_mesh(folder / "targets" / "shrunk.obj", sphere.V * (0.85 / 0.9), sphere.F)
    return save_checkpoint(folder / "sphere.safetensors", Checkpoint(fit.model)), folder / "targets"


def test_compare_runs_every_method_and_writes_the_report(sphere_checkpoint, tmp_path, capsys, assert_mesh_picture):
    ckpt, targets = sphere_checkpoint
    out = tmp_path / "out"
    args = ["study", "compare", str(ckpt), "--targets", str(targets), "--out", str(out), "--n", "1500"]
    args += ["--surface-points", "200", "--steps", "20", "--resolution", "20", "--metric-samples", "500"]
    assert main(args) == 0
    results = json.loads((out / "results.json").read_text())
    methods = [r["method"] for r in results["rows"]]
    assert methods == ["genie", "genie-warm", "bs-last", "gd-sdf-last", "gd-sdf-last-cached", "gd-bs-last", "gd-bs-all"]
    unedited = results["unedited"][str(targets / "shrunk.obj")]["chamfer"]
    genie = results["rows"][0]
    # The one-shot edit toward a sphere 0.05 smaller removes most of the offset.
    assert genie["chamfer"] < 0.5 * unedited
    for r in results["rows"]:
        assert r["seconds"] > 0 and 0 < r["chamfer"] <= r["hausdorff"]
    # The fine-tuning loop shares its learning-rate search with the cached variant (same iterates).
    assert set(results["learning_rate_trials"]) == {"gd-sdf-last-cached", "gd-bs-last", "gd-bs-all"}
    chosen = {r["method"]: r["learning_rate"] for r in results["rows"]}
    for method, trials in results["learning_rate_trials"].items():
        best = min(trials, key=lambda t: t["final_loss"])
        assert chosen[method] == best["learning_rate"]
    assert chosen["gd-sdf-last"] == chosen["gd-sdf-last-cached"]
    rows = {r["method"]: r for r in results["rows"]}
    np.testing.assert_allclose(rows["gd-sdf-last"]["final_loss"], rows["gd-sdf-last-cached"]["final_loss"], rtol=1e-3)
    report = (out / "report.md").read_text()
    assert "Table 4" in report and "Ratios to GENIE" in report and "best to worst" in report
    assert "GD-BS (all) at its chosen lr" in report
    assert ("did not fracture" in report) != ("fractured (" in report)
    assert f"{PAPER_TABLE4['gd-bs-all'][1]:.4f}" in report
    # The target, the unedited mesh, each method's result, then GD-BS (all) at the two rates not chosen.
    assert results["figure"] == "compare-first-target.png"
    panels = 2 + len(results["config"]["methods"]) + len(results["learning_rate_trials"]["gd-bs-all"]) - 1
    assert panels == 10
    assert_mesh_picture(out / results["figure"], panels, results["config"]["panel_size"], columns=5)


def test_ear_edit_targets_are_the_six_withheld_shapes():
    base = make_shape("bunny-closed")
    targets = ear_edit_targets(base)
    assert [t.name for t in targets] == [
        "ear lift interp. 1",
        "ear lift interp. 2",
        "ear lift interp. 3",
        "ear pull interp. 1",
        "ear pull interp. 2",
        "ear pull extrap.",
    ]
    assert all(np.array_equal(t.F, base.F) for t in targets)
    assert all(not np.array_equal(t.V, base.V) for t in targets)


def test_compare_refuses_bad_input(sphere_checkpoint, tmp_path, capsys):
    ckpt, targets = sphere_checkpoint
    assert main(["study", "compare", str(ckpt), "--targets", str(tmp_path / "none.obj")]) == 2
    assert "target not found" in capsys.readouterr().err
    assert main(["study", "compare", str(ckpt), "--targets", str(targets), "--methods", "genie,sgd"]) == 2
    assert "unknown method" in capsys.readouterr().err
    assert main(["study", "compare", str(tmp_path / "missing.safetensors"), "--targets", str(targets)]) == 2
    with pytest.raises(GenieInputError, match="unknown method"):
        ComparisonConfig(methods=("adamw",))


def test_compare_edits_each_group_toward_its_own_targets(sphere_checkpoint):
    ckpt, _ = sphere_checkpoint
    model = load_checkpoint(ckpt).model
    sphere = make_shape("sphere")
    small = Shape("small", sphere.V * (0.85 / 0.9), sphere.F)
    large = Shape("large", sphere.V * (0.95 / 0.9), sphere.F)
    config = ComparisonConfig(
        methods=("genie", "gd-sdf-last-cached"),
        edit_samples=1500,
        steps=20,
        resolution=20,
        metric_samples=500,
    )
    result = compare_methods([ModelTargets("a", model, [small]), ModelTargets("b", model, [large])], config)
    assert [(r.model, r.target, r.method) for r in result.rows] == [
        ("a", "small", "genie"),
        ("a", "small", "genie-warm"),
        ("a", "small", "gd-sdf-last-cached"),
        ("b", "large", "genie"),
        ("b", "large", "genie-warm"),
        ("b", "large", "gd-sdf-last-cached"),
    ]
    # One learning-rate search, on the very first target, kept for the second group.
    assert list(result.learning_rate_trials) == ["gd-sdf-last-cached"]
    assert result.num_targets == 2 and set(result.unedited) == {"small", "large"}
    with pytest.raises(GenieInputError, match="distinct"):
        compare_methods([ModelTargets("a", model, [small]), ModelTargets("b", model, [small])], config)


def test_compare_ear_models_refuses_bad_input(tmp_path, capsys):
    assert main(["study", "compare", "ear-models", "--targets", "x.obj", "--out", str(tmp_path / "o")]) == 2
    assert "leave out --targets" in capsys.readouterr().err
    assert main(["study", "compare", "ear-models", "--fit-steps", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--fit-steps" in capsys.readouterr().err
    assert main(["study", "compare", "bunny", "--out", str(tmp_path / "o")]) == 2
    assert "give --targets" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("cd", "verdict"), [(0.3, "fractured (CD 0.3000, 60x"), (0.004, "did not fracture")])
def test_report_says_whether_the_whole_network_fractured(cd, verdict):
    result = ComparisonResult(ComparisonConfig(), "cpu", 1)
    result.rows = [
        ComparisonRow("t", "genie", "GENIE", 0.1, 0.004, 0.05),
        ComparisonRow("t", "gd-bs-all", "GD-BS (all)", 5.0, cd, 1.0, learning_rate=1e-3),
    ]
    result.unedited = {"t": {"chamfer": 0.005, "hausdorff": 0.1}}
    result.learning_rate_trials = {"gd-bs-all": [{"learning_rate": 1e-3, "final_loss": 1e-9, "chamfer": cd}]}
    text = "\n".join(ordering_sentences(result))
    assert f"GD-BS (all) at its chosen lr 0.001 {verdict}" in text


def test_every_timed_run_follows_an_untimed_one_on_the_same_model(sphere_checkpoint, monkeypatch):
    import genie_inr.studies.method_comparison as comparison

    model = load_checkpoint(sphere_checkpoint[0]).model
    sphere = make_shape("sphere")
    calls: list[tuple[str, str, int, bool]] = []  # (model, method, steps, timed)
    timing = [False]
    real_edit, real_timed = comparison.edit_with_method, comparison._timed

    def edit(method, net, X, values, sdf, settings, lr=None):
        calls.append((str(id(net)), method, settings.steps, timing[0]))
        return real_edit(method, net, X, values, sdf, settings, lr)

    def timed(fn, device):
        timing[0] = True
        try:
            return real_timed(fn, device)
        finally:
            timing[0] = False

    monkeypatch.setattr(comparison, "edit_with_method", edit)
    monkeypatch.setattr(comparison, "_timed", timed)
    other = load_checkpoint(sphere_checkpoint[0]).model
    groups = [
        ModelTargets("a", model, [Shape("s1", sphere.V * 0.95, sphere.F), Shape("s2", sphere.V * 0.9, sphere.F)]),
        ModelTargets("b", other, [Shape("s3", sphere.V * 1.05, sphere.F)]),
    ]
    config = ComparisonConfig(edit_samples=1000, surface_points=100, steps=12, resolution=16, metric_samples=300)
    result = compare_methods(groups, config)
    timed_calls = [c for c in calls if c[3]]
    # Every method is timed once per target, with the full step count.
    assert len(timed_calls) == len(config.methods) * 3
    assert all(steps == 12 for _, _, steps, _ in timed_calls)
    for net, method, _, _ in timed_calls:
        first = calls.index(next(c for c in calls if c[0] == net and c[1] == method))
        first_timed = calls.index(next(c for c in calls if c[0] == net and c[1] == method and c[3]))
        assert first < first_timed, f"{method} was timed cold on a model"
    # The loop was warmed up with a short run, since its learning rate came from the cached variant.
    assert ("gd-sdf-last", comparison.WARMUP_STEPS) in {(m, s) for _, m, s, t in calls if not t}
    assert {r.model for r in result.rows} == {"a", "b"}


def test_partial_results_are_reported_after_each_target(sphere_checkpoint, tmp_path):
    model = load_checkpoint(sphere_checkpoint[0]).model
    sphere = make_shape("sphere")
    targets = [Shape("s1", sphere.V * 0.95, sphere.F), Shape("s2", sphere.V * 1.05, sphere.F)]
    config = ComparisonConfig(methods=("genie",), edit_samples=1000, resolution=16, metric_samples=300)
    seen: list[tuple[int, str]] = []

    def save(result: ComparisonResult) -> None:
        from genie_inr.studies import write_comparison_report

        text = write_comparison_report(tmp_path / "report.md", result, "cmd", "machine").read_text()
        seen.append((len(result.unedited), text))

    compare_methods([ModelTargets("m", model, targets)], config, on_target=save)
    assert [n for n, _ in seen] == [1, 2]
    assert "**Partial results**: 1 of 2 targets" in seen[0][1]
    assert "Partial" not in seen[1][1]


def test_compare_refuses_bad_sizes_without_leaving_an_output_folder(sphere_checkpoint, tmp_path, capsys):
    ckpt, targets = sphere_checkpoint
    (tmp_path / "notamesh.txt").write_text("hello")
    cases = [
        (["--targets", str(tmp_path / "notamesh.txt")], "unsupported mesh type '.txt'"),
        (["--targets", str(targets / "shrunk.obj"), str(targets / "shrunk.obj")], "distinct"),
        (["--targets", str(targets), "--metric-samples", "0"], "argument --metric-samples: must be in 1.."),
        (["--targets", str(targets), "--seed", "-1"], "argument --seed: must be in 0.."),
    ]
    for extra, message in cases:
        out = tmp_path / "out"
        assert main(["study", "compare", str(ckpt), "--out", str(out), *extra]) == 2
        assert message in capsys.readouterr().err
        assert not out.exists()
