"""The architecture study at a tiny scale: the numbers it must get right, and the files it writes."""

import json
from dataclasses import replace

import numpy as np
import pytest

from genie_inr.cli import main
from genie_inr.errors import GenieInputError
from genie_inr.model import build_model, parameter_count
from genie_inr.studies import (
    ARCHITECTURE_SCALES,
    ArchitectureScale,
    matched_architecture,
    run_architecture_study,
    write_architecture_report,
)

TINY = ArchitectureScale(
    name="tiny",
    parameter_budget=1_500,
    hidden_layers=2,
    steps=40,
    batch_size=512,
    num_points=3_000,
    edit_samples=2_000,
    resolution=24,
    metric_samples=2_000,
    learning_rates={"siren": 5e-4, "relu-pe": 3e-3, "deepsdf": 3e-3},
    siren_w0=15.0,
)


@pytest.fixture(scope="module")
def tiny_study():
    return run_architecture_study("sphere", TINY)


def test_the_width_gives_the_nearest_parameter_count():
    for name in ("siren", "relu-pe", "deepsdf"):
        config = matched_architecture(name, 5_000, 3)
        count = parameter_count(build_model(config))
        for other in (config.hidden_dim - 1, config.hidden_dim + 1):
            neighbour = parameter_count(build_model(replace(config, hidden_dim=other)))
            assert abs(count - 5_000) <= abs(neighbour - 5_000)


def test_in_span_edits_are_realized_on_every_architecture(tiny_study):
    results, setup = tiny_study
    assert [r.name for r in results] == ["siren", "relu-pe", "deepsdf"]
    assert setup["shape"] == "sphere"
    for r in results:
        assert abs(r.parameters - 1_500) < 0.1 * 1_500
        assert [e.name for e in r.edits] == [
            "modes 1,3,6",
            "offset -0.02",
            "squeeze y 0.9",
            "shift x 0.05",
            "scale 1.1",
        ]
        for e in r.edits[:2]:
            assert e.in_span and e.eta == pytest.approx(1.0, abs=1e-6) and e.relative_residual <= 1e-6
            assert e.chamfer_to_target < 1e-3 < e.unedited_chamfer_to_target
        for e in r.edits[2:]:
            assert not e.in_span and 0.0 <= e.eta <= 1.0 + 1e-9
        assert np.all(np.diff(r.eigenvalues) <= 0.0)
        assert 1 <= r.spectrum["modes_for_99_percent"] <= r.spectrum["dim"] == r.architecture["hidden_dim"] + 1


def test_the_report_files(tiny_study, tmp_path):
    results, setup = tiny_study
    paths = write_architecture_report(results, setup, tmp_path / "study", command="test")
    data = json.loads(paths["json"].read_text())
    assert [r["architecture"]["name"] for r in data["results"]] == ["siren", "relu-pe", "deepsdf"]
    assert paths["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = paths["report"].read_text()
    assert report.count("| siren |") == 1 and "| squeeze y 0.9 | no |" in report
    assert "architectures.png" in report
    with pytest.raises(GenieInputError, match="not a folder"):
        write_architecture_report(results, setup, paths["json"])


def test_the_cli_runs_a_study_and_refuses_bad_input(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(ARCHITECTURE_SCALES, "test", TINY)
    out = tmp_path / "study"
    assert (
        main(["study", "architectures", "--shape", "sphere", "--scale", "test", "--arch", "siren", "--out", str(out)])
        == 0
    )
    assert {p.name for p in out.iterdir()} == {"report.md", "results.json", "architectures.png"}
    assert "wrote" in capsys.readouterr().out
    assert main(["study", "architectures", "--out", str(tmp_path / "missing" / "x")]) == 2
    assert "folder of --out does not exist" in capsys.readouterr().err
    (tmp_path / "file").write_text("")
    assert main(["study", "architectures", "--out", str(tmp_path / "file")]) == 2
    assert main(["study"]) == 2  # no study named: a usage error
