"""torch.distributed runs (gloo, 2 ranks launched by torchrun): the same Gram, one writer, clean failures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import torch

from genie_inr.cli.main import main
from genie_inr.distributed import ProcessGroup, current_group
from genie_inr.errors import GenieInputError

pytestmark = pytest.mark.skipif(not torch.distributed.is_available(), reason="torch.distributed is not available")


def torchrun(args: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``torchrun --standalone --nproc_per_node 2 ARGS`` (torch.distributed.run: the same launcher)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "GENIE_INR_DIST_TIMEOUT": "60"}
    src = str(Path(__file__).resolve().parents[2] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    command = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2", *args]
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def bundled_bunny_path() -> Path:
    from genie_inr.checkpoint import model_path

    return model_path("bunny")


def write_script(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "rank_script.py"
    path.write_text(textwrap.dedent(body))
    return path


def test_single_process_group_is_the_identity():
    group = current_group()
    assert group == ProcessGroup() and group.is_main and not group.distributed
    a = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(group.sum(a), a)
    assert list(group.owned_chunks(5)) == [0, 1, 2, 3, 4]
    assert list(ProcessGroup(rank=1, world_size=3).owned_chunks(8)) == [1, 4, 7]


def test_gram_and_features_over_two_ranks_equal_one_process(tmp_path):
    script = write_script(
        tmp_path,
        """
        import json, sys
        import numpy as np, torch
        from genie_inr.distributed import ProcessGroup, init_from_environment
        from genie_inr.gram import feature_matrix, sampled_gram
        from genie_inr.model import Siren, SirenConfig
        from genie_inr.sampling import parse_distribution
        from genie_inr.shapes import make_shape

        group = init_from_environment("cpu")
        torch.manual_seed(0)
        model = Siren(SirenConfig(hidden_dim=32, hidden_layers=3, skip_in=(2,)))
        shape, dist = make_shape("sphere"), parse_distribution("0.5*band:0.05+0.5*volumetric")
        both = sampled_gram(model, shape, dist, 5000, seed=3, chunk_size=512, progress=False)
        alone = sampled_gram(model, shape, dist, 5000, seed=3, chunk_size=512, progress=False, group=ProcessGroup())
        X = np.random.default_rng(0).uniform(-1, 1, size=(3000, 3))
        H_both = feature_matrix(model, X, chunk_size=256, group=group)
        H_alone = feature_matrix(model, X, chunk_size=256)
        if group.rank == 0:
            json.dump({
                "world": group.world_size, "backend": group.backend,
                "gram_rel": float(np.abs(both.G - alone.G).max() / np.abs(alone.G).max()),
                "gram_identical": bool(np.array_equal(both.G, alone.G)),
                "features_identical": bool(np.array_equal(H_both, H_alone)),
                "n": both.num_points,
            }, open(sys.argv[1], "w"))
        """,
    )
    proc = torchrun([str(script), str(tmp_path / "out.json")], tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads((tmp_path / "out.json").read_text())
    assert result["world"] == 2 and result["backend"] == "gloo" and result["n"] == 5000
    assert result["gram_rel"] <= 1e-12  # the same points; only the summation order differs
    assert result["features_identical"]  # disjoint rows summed with exact zeros


def test_modes_under_torchrun_match_one_process(tmp_path, bundled_bunny_path):
    args = ["modes", str(bundled_bunny_path), "--n", "20000", "--num-modes", "5"]
    proc = torchrun(["-m", "genie_inr", "--", *args, "--json", "two.json"], tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.count("top eigenvalues") == 1  # rank 0 alone prints
    assert main([*args, "--json", str(tmp_path / "one.json")]) == 0
    two = np.array(json.loads((tmp_path / "two.json").read_text())["all_eigenvalues"])
    one = np.array(json.loads((tmp_path / "one.json").read_text())["all_eigenvalues"])
    np.testing.assert_allclose(two, one, rtol=1e-9, atol=1e-9 * one[0])


def test_fit_under_torchrun_writes_one_checkpoint_from_rank_0(tmp_path):
    proc = torchrun(
        [
            "-m",
            "genie_inr",
            "fit",
            "sphere",
            "--preset",
            "test",
            "--steps",
            "40",
            "-o",
            "ddp.safetensors",
            "--json",
            "ddp.json",
            "--no-progress",
        ],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ddp.json", "ddp.safetensors"]  # no temporary files
    assert proc.stdout.count("wrote ddp.safetensors") == 1
    record = json.loads((tmp_path / "ddp.json").read_text())
    assert (record["world_size"], record["backend"]) == (2, "gloo")
    from genie_inr.checkpoint import load_checkpoint

    training = load_checkpoint(tmp_path / "ddp.safetensors").training
    assert (training["world_size"], training["backend"]) == (2, "gloo")
    assert training["config"]["batch_size"] == 2048  # the global batch


def test_a_rank_that_dies_mid_fit_leaves_no_checkpoint(tmp_path):
    script = write_script(
        tmp_path,
        """
        import os, sys
        import torch
        from genie_inr.cli.main import main

        steps = {"n": 0}
        original = torch.optim.Adam.step

        def step(self, *args, **kwargs):
            steps["n"] += 1
            if os.environ["RANK"] == "1" and steps["n"] == 5:
                os._exit(3)  # a crash: no clean-up, no message
            return original(self, *args, **kwargs)

        torch.optim.Adam.step = step
        args = ["fit", "sphere", "--preset", "test", "--steps", "200", "-o", "out.safetensors", "--no-progress"]
        sys.exit(main(args))
        """,
    )
    proc = torchrun([str(script)], tmp_path)
    assert proc.returncode != 0
    assert not any(tmp_path.glob("*.safetensors")) and not any(tmp_path.glob(".*tmp*"))
    output = proc.stdout + proc.stderr
    assert "exitcode  : 3" in output or "a peer rank stopped" in output, output[-2000:]


def test_ranks_with_different_data_refuse_to_start(tmp_path):
    script = write_script(
        tmp_path,
        """
        import os, sys
        from genie_inr.cli.main import main

        shape = "sphere" if os.environ["RANK"] == "0" else "torus"
        sys.exit(main(["fit", shape, "--preset", "test", "--steps", "20", "-o", "out.safetensors", "--no-progress"]))
        """,
    )
    proc = torchrun([str(script)], tmp_path)
    assert proc.returncode != 0
    assert "the ranks were given different training data (ranks [1] differ from rank 0)" in proc.stderr
    assert not any(tmp_path.glob("*.safetensors"))


def test_commands_that_do_not_distribute_are_refused_under_torchrun(tmp_path):
    proc = torchrun(["-m", "genie_inr", "--", "metrics", "sphere", "torus"], tmp_path)
    assert proc.returncode != 0
    assert "'genie-inr metrics' does not run under torchrun" in proc.stderr


def test_study_stability_under_torchrun_matches_one_process(tmp_path, bundled_bunny_path):
    args = ["study", "stability", str(bundled_bunny_path), "--scale", "test"]
    proc = torchrun(["-m", "genie_inr", "--", *args, "--out", "two"], tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert main([*args, "--out", str(tmp_path / "one")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one", "two"]
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == sorted(p.name for p in (tmp_path / "one").iterdir())
    two, one = (json.loads((tmp_path / d / "results.json").read_text()) for d in ("two", "one"))
    for setting, agreement in one["agreement"].items():
        assert two["agreement"][setting]["similarity"] == pytest.approx(agreement["similarity"], abs=1e-9)
    assert two["recommended_n"] == one["recommended_n"]


def test_bad_torchrun_environment_values_are_one_line_input_errors(monkeypatch, capsys):
    monkeypatch.setenv("WORLD_SIZE", "two")
    assert main(["fit", "sphere", "--preset", "test", "-o", "never.safetensors"]) == 2
    assert "environment variable WORLD_SIZE must be a number, got 'two'" in capsys.readouterr().err
    from genie_inr.distributed import init_from_environment

    monkeypatch.setenv("WORLD_SIZE", "2")
    for bad, message in (("soon", "must be a number"), ("-5", "positive number of seconds"), ("nan", "positive")):
        monkeypatch.setenv("GENIE_INR_DIST_TIMEOUT", bad)
        with pytest.raises(GenieInputError, match=message):
            init_from_environment("cpu")
    assert not torch.distributed.is_initialized()
