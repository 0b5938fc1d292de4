"""The thread policy: free cores and work size give the count; options and variables override it."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch

from genie_inr.cli.main import build_parser, main
from genie_inr.errors import GenieInputError
from genie_inr.threads import POINTS_PER_THREAD, ThreadChoice, choose_threads, policy_threads


@pytest.mark.parametrize(
    ("cores", "load", "work", "expected"),
    [
        (2, 0.0, None, 2),  # idle: every core
        (2, 0.4, None, 2),
        (2, 0.6, None, 1),  # one core's worth of other work: one thread
        (2, 5.0, None, 1),  # oversubscribed: never below one
        (16, 3.2, None, 13),
        (1, 0.0, None, 1),
        (16, 0.0, POINTS_PER_THREAD - 1, 1),  # a batch too small to split: one thread even when idle
        (2, 0.0, 1024, 2),  # the quick schedule's coarse batches: both free cores
        (16, 0.0, 3 * POINTS_PER_THREAD, 3),
        (2, 0.0, 10**6, 2),  # large work: the cores decide
    ],
)
def test_policy_threads(cores: int, load: float, work: int | None, expected: int) -> None:
    assert policy_threads(cores, load, work) == expected


def test_choose_threads_precedence(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("GENIE_INR_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr("genie_inr.threads.usable_cores", lambda: 8)
    monkeypatch.setattr("genie_inr.threads.busy_cores", lambda: (5.0, "measured over 1.00 s"))
    choice = choose_threads()
    assert (
        choice is not None
        and choice.threads == 3
        and "8 usable cores, 5.00 busy with other jobs (measured over 1.00 s)" in choice.reason
    )
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    assert choose_threads() is None  # the user's OpenMP setting stands
    monkeypatch.setenv("GENIE_INR_THREADS", "4")
    assert choose_threads() == ThreadChoice(4, "GENIE_INR_THREADS")  # over OMP_NUM_THREADS
    assert choose_threads(2) == ThreadChoice(2, "--threads")  # over both
    monkeypatch.setenv("GENIE_INR_THREADS", "0")
    with pytest.raises(GenieInputError, match="GENIE_INR_THREADS must be at least 1, got 0"):
        choose_threads()


def test_threads_option_before_or_after_the_subcommand() -> None:
    parser = build_parser()
    assert parser.parse_args(["--threads", "3", "mesh", "m.safetensors", "-o", "x.ply"]).threads == 3
    assert parser.parse_args(["mesh", "m.safetensors", "-o", "x.ply", "--threads", "2"]).threads == 2
    assert parser.parse_args(["study", "stability", "bunny", "--threads", "1"]).threads == 1
    assert parser.parse_args(["demo"]).threads is None
    args = parser.parse_args(["fit", "sphere", "-o", "s.safetensors", "--preset", "test"])
    assert args.work_points(args) == 2048


def test_importing_the_library_leaves_torch_threads_alone() -> None:
    code = (
        "import torch; torch.set_num_threads(3); import genie_inr, genie_inr.cli.main; print(torch.get_num_threads())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "3"


def test_main_restores_the_callers_thread_count(tmp_path, capsys):
    previous = torch.get_num_threads()
    try:
        torch.set_num_threads(1)
        assert main(["--threads", "2", "metrics", "sphere", "sphere", "--metric-samples", "500"]) == 0
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(previous)


def test_busy_cores_counts_other_processes_and_not_this_one(monkeypatch) -> None:
    from genie_inr import threads
    from genie_inr.threads import CpuSnapshot, busy_cores

    # Over 2 s the machine was busy for 5 CPU seconds, 1 of them this process's own: others kept 2 cores busy.
    start = CpuSnapshot(machine_busy=100.0, own=3.0, wall=50.0)
    monkeypatch.setattr(threads, "cpu_snapshot", lambda: CpuSnapshot(machine_busy=105.0, own=4.0, wall=52.0))
    assert busy_cores(start) == (2.0, "measured over 2.00 s")
    # Only this process worked: no other job, whatever its own use.
    monkeypatch.setattr(threads, "cpu_snapshot", lambda: CpuSnapshot(machine_busy=101.5, own=4.5, wall=51.0))
    assert busy_cores(start) == (0.0, "measured over 1.00 s")


def test_a_real_window_counts_a_busy_child_and_not_this_process() -> None:
    import time

    from genie_inr.threads import busy_cores, cpu_snapshot

    if cpu_snapshot() is None:
        pytest.skip("no /proc/stat: the policy falls back to the load average")
    start = cpu_snapshot()
    end = time.monotonic() + 0.3
    while time.monotonic() < end:  # this process's own work is not another job's
        pass
    own, how = busy_cores(start)
    assert how.startswith("measured over") and 0.0 <= own
    start = cpu_snapshot()
    subprocess.run(
        [sys.executable, "-c", "import time\nend = time.monotonic() + 0.3\nwhile time.monotonic() < end: pass"]
    )
    other, _ = busy_cores(start)
    assert other > 0.0  # at least the child's start-up and spin, however busy the machine's other jobs keep it
