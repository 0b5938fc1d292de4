"""torch.distributed runs (gloo, 2 ranks launched by torchrun): the same Gram, one writer, clean failures.

Starting torchrun and its two ranks (three interpreters importing torch) is most of the cost of a
launch, so one launch runs every scenario, each command in its own folder, the crash of a rank
last, and the tests below read their part of it.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass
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


def test_single_process_group_is_the_identity():
    group = current_group()
    assert group == ProcessGroup() and group.is_main and not group.distributed
    a = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(group.sum(a), a)
    assert list(group.owned_chunks(5)) == [0, 1, 2, 3, 4]
    assert list(ProcessGroup(rank=1, world_size=3).owned_chunks(8)) == [1, 4, 7]


MODES_ARGS = ["--n", "20000", "--num-modes", "5"]
STABILITY_ARGS = ["--scale", "test"]
FIT_ARGS = ["fit", "sphere", "--preset", "test", "--steps", "40", "-o", "ddp.safetensors", "--json", "ddp.json"]
FIT_ARGS += ["--no-progress"]
DYING_FIT_ARGS = ["fit", "sphere", "--preset", "test", "--steps", "200", "-o", "out.safetensors", "--no-progress"]

#: Run on every rank by one launch, ``torchrun ... -m two_rank_parts -- OUT BUNNY DYING_FIT_ARGS...``
#: (the documented ``-m MODULE --`` form: torchrun's parser must leave the options after ``--`` alone).
#: Each part runs in its own folder; rank 0 prints "==== NAME" before it on stdout and stderr, and every
#: rank writes the exit codes of its ``main`` calls to codes-RANK.json. The commands share one process
#: group. The launch ends with a crash: DYING_FIT_ARGS run as ``-m genie_inr -- DYING_FIT_ARGS`` would
#: (runpy, the same entry point), and rank 1 exits abruptly at its fifth optimizer step.
TWO_RANK_SCRIPT = """
import json, os, runpy, sys
from pathlib import Path
import numpy as np, torch
from genie_inr.cli.main import main
from genie_inr.distributed import ProcessGroup, init_from_environment
from genie_inr.gram import feature_matrix, sampled_gram
from genie_inr.model import Siren, SirenConfig
from genie_inr.sampling import parse_distribution
from genie_inr.shapes import make_shape

out, bunny, dying_fit_args = Path(sys.argv[1]), sys.argv[2], sys.argv[3:]
rank = int(os.environ["RANK"])
codes = {}

def part(name):
    folder = out / name
    folder.mkdir(exist_ok=True)
    os.chdir(folder)
    if rank == 0:
        print(f"==== {name}", flush=True)
        print(f"==== {name}", file=sys.stderr, flush=True)

# One process group for the whole launch: main() leaves it after each command, and joining again in the
# same process is not reliable with gloo (connectFullMesh timeouts), so the commands below keep it.
cli_main = sys.modules["genie_inr.cli.main"]
leave_group, cli_main.shutdown = cli_main.shutdown, lambda: None

part("gram")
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
    }, open("out.json", "w"))
part("modes")
codes["modes"] = main(["modes", bunny, *MODES_ARGS, "--json", "two.json"])
part("stability")
codes["stability"] = main(["study", "stability", bunny, *STABILITY_ARGS, "--out", "two"])
part("refused")
codes["metrics"] = main(["metrics", "sphere", "torus"])
part("different")
shape = "sphere" if rank == 0 else "torus"
codes["different"] = main(["fit", shape, "--preset", "test", "--steps", "20", "-o", "out.safetensors", "--no-progress"])
part("fit")
codes["fit"] = main(FIT_ARGS)
(out / f"codes-{rank}.json").write_text(json.dumps(codes))

part("dies")
cli_main.shutdown = leave_group
steps = {"n": 0}
original = torch.optim.Adam.step

def step(self, *args, **kwargs):
    steps["n"] += 1
    if rank == 1 and steps["n"] == 5:
        os._exit(3)  # a crash: no clean-up, no message
    return original(self, *args, **kwargs)

torch.optim.Adam.step = step
sys.argv = ["genie_inr", *dying_fit_args]
runpy.run_module("genie_inr", run_name="__main__", alter_sys=True)
"""


@dataclass(frozen=True)
class TwoRankRun:
    """What one torchrun launch of :data:`TWO_RANK_SCRIPT` left: its folder, exit code, output per part."""

    folder: Path
    returncode: int
    stdout: dict[str, str]
    stderr: str
    codes: list[dict[str, int]]  # per rank: the exit code of each main() call


@pytest.fixture(scope="module")
def two_ranks(tmp_path_factory, bundled_bunny_path) -> TwoRankRun:
    folder = tmp_path_factory.mktemp("two-ranks")
    constants = f"MODES_ARGS = {MODES_ARGS!r}\nSTABILITY_ARGS = {STABILITY_ARGS!r}\nFIT_ARGS = {FIT_ARGS!r}\n"
    (folder / "two_rank_parts.py").write_text(constants + TWO_RANK_SCRIPT)
    args = ["-m", "two_rank_parts", "--", str(folder), str(bundled_bunny_path), *DYING_FIT_ARGS]
    proc = torchrun(args, folder, timeout=900)
    parts = re.split(r"^==== (\S+)\n", proc.stdout, flags=re.M)
    codes = [json.loads(p.read_text()) for p in sorted(folder.glob("codes-*.json"))]
    return TwoRankRun(folder, proc.returncode, dict(zip(parts[1::2], parts[2::2], strict=True)), proc.stderr, codes)


def test_the_two_rank_launch_ran_every_part(two_ranks):
    assert list(two_ranks.stdout) == ["gram", "modes", "stability", "refused", "different", "fit", "dies"]
    assert len(two_ranks.codes) == 2, two_ranks.stderr[-3000:]  # both ranks got through every command


def test_gram_and_features_over_two_ranks_equal_one_process(two_ranks):
    result = json.loads((two_ranks.folder / "gram" / "out.json").read_text())
    assert result["world"] == 2 and result["backend"] == "gloo" and result["n"] == 5000
    assert result["gram_rel"] <= 1e-12  # the same points; only the summation order differs
    assert result["features_identical"]  # disjoint rows summed with exact zeros


def test_modes_under_torchrun_match_one_process(two_ranks, tmp_path, bundled_bunny_path):
    assert [c["modes"] for c in two_ranks.codes] == [0, 0]
    assert two_ranks.stdout["modes"].count("top eigenvalues") == 1  # rank 0 alone prints
    assert main(["modes", str(bundled_bunny_path), *MODES_ARGS, "--json", str(tmp_path / "one.json")]) == 0
    two = np.array(json.loads((two_ranks.folder / "modes" / "two.json").read_text())["all_eigenvalues"])
    one = np.array(json.loads((tmp_path / "one.json").read_text())["all_eigenvalues"])
    np.testing.assert_allclose(two, one, rtol=1e-9, atol=1e-9 * one[0])


def test_fit_under_torchrun_writes_one_checkpoint_from_rank_0(two_ranks):
    assert [c["fit"] for c in two_ranks.codes] == [0, 0]
    folder = two_ranks.folder / "fit"
    assert sorted(p.name for p in folder.iterdir()) == ["ddp.json", "ddp.safetensors"]  # no temporary files
    assert two_ranks.stdout["fit"].count("wrote ddp.safetensors") == 1
    record = json.loads((folder / "ddp.json").read_text())
    assert (record["world_size"], record["backend"]) == (2, "gloo")
    from genie_inr.checkpoint import load_checkpoint

    training = load_checkpoint(folder / "ddp.safetensors").training
    assert (training["world_size"], training["backend"]) == (2, "gloo")
    assert training["config"]["batch_size"] == 2048  # the global batch


def test_a_rank_that_dies_mid_fit_leaves_no_checkpoint(two_ranks):
    assert two_ranks.returncode != 0  # the launch ends with this crash
    folder = two_ranks.folder / "dies"
    assert not any(folder.glob("*.safetensors")) and not any(folder.glob(".*tmp*"))
    output = two_ranks.stdout["dies"] + two_ranks.stderr.split("==== dies")[-1]
    assert "exitcode  : 3" in output or "a peer rank stopped" in output, output[-2000:]


def test_ranks_with_different_data_refuse_to_start(two_ranks):
    assert [c["different"] for c in two_ranks.codes] == [2, 2]  # an input error on both ranks
    assert "the ranks were given different training data (ranks [1] differ from rank 0)" in two_ranks.stderr
    assert not any((two_ranks.folder / "different").glob("*.safetensors"))


def test_commands_that_do_not_distribute_are_refused_under_torchrun(two_ranks):
    assert [c["metrics"] for c in two_ranks.codes] == [2, 2]
    assert "'genie-inr metrics' does not run under torchrun" in two_ranks.stderr


def test_study_stability_under_torchrun_matches_one_process(two_ranks, tmp_path, bundled_bunny_path):
    assert [c["stability"] for c in two_ranks.codes] == [0, 0]
    assert main(["study", "stability", str(bundled_bunny_path), *STABILITY_ARGS, "--out", str(tmp_path / "one")]) == 0
    folder = two_ranks.folder / "stability"
    assert sorted(p.name for p in folder.iterdir()) == ["two"]
    assert sorted(p.name for p in (folder / "two").iterdir()) == sorted(p.name for p in (tmp_path / "one").iterdir())
    two, one = (json.loads((d / "results.json").read_text()) for d in (folder / "two", tmp_path / "one"))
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
