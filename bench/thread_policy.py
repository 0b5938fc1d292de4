"""Benchmark: the CLI's thread policy against fixed thread counts, side by side, alternating runs.

    python bench/thread_policy.py loaded [--repeats 3] [--json loaded.json]
    python bench/thread_policy.py idle [--repeats 3] [--max-load 0.5] [--wait 600] [--json idle.json]

``loaded``: starts one CPU-bound competing job (a Python busy loop, in its own process), then alternates
``genie-inr fit sphere --preset test`` with the default policy (no thread variable set) and with
``OMP_NUM_THREADS=1`` and with torch's own default thread count (what every command used before the policy).
The target: the policy is no more than 15% slower than one thread.

``idle``: waits until the one-minute load average is below ``--max-load`` (gives up after ``--wait`` seconds
and says so), then alternates the quick-preset bunny fit and a 128^3 mesh of the bundled bunny model with the
default policy and with torch's own default (``GENIE_INR_THREADS`` = torch's default thread count, which is what
every command used before the policy). Acceptance: the policy is no slower.

Each run is a fresh ``python -m genie_inr`` process (imports included); wall time from the parent, CPU time
from ``getrusage`` of the children, the load average before each run. Prints one JSON line per run and a
Markdown table of medians.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from genie_inr.checkpoint import bundled_checkpoint

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "GENIE_INR_THREADS")


def environment(**variables: str) -> dict[str, str]:
    """Return this process's environment without any thread variable, plus ``variables``."""
    env = {k: v for k, v in os.environ.items() if k not in _THREAD_VARIABLES}
    env.update(variables)
    return env


def timed_run(command: list[str], env: dict[str, str]) -> dict[str, float]:
    """Run ``python -m genie_inr -v COMMAND``; return its wall and CPU seconds, the load before it, its threads."""
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-m", "genie_inr", "-v", *command], env=env, check=True, capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    threads = re.search(r"torch threads: (\d+)", run.stderr)  # the CLI logs its choice with -v
    return {
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "load_before": load,
        "threads": int(threads.group(1)) if threads else -1,
    }


def alternate(jobs: dict[str, list[str]], settings: dict[str, dict[str, str]], repeats: int) -> list[dict[str, object]]:
    """Run every job under every setting ``repeats`` times, the settings alternating within each round."""
    rows: list[dict[str, object]] = []
    for job, command in jobs.items():
        for round_index in range(repeats):
            order = list(settings) if round_index % 2 == 0 else list(reversed(settings))
            for setting in order:
                row = {"job": job, "setting": setting, "round": round_index, **timed_run(command, settings[setting])}
                print(json.dumps(row), flush=True)
                rows.append(row)
    return rows


def wait_for_idle(max_load: float, wait: float) -> bool:
    """Return True once the one-minute load average is below ``max_load``, False after ``wait`` seconds."""
    deadline = time.monotonic() + wait
    while os.getloadavg()[0] >= max_load:
        if time.monotonic() > deadline:
            return False
        time.sleep(10)
    return True


def median_table(rows: list[dict[str, object]], baseline: str) -> str:
    """Return a Markdown table of median wall and CPU seconds per job and setting, with the ratio to ``baseline``."""
    lines = ["| job | setting | threads | runs | median wall (s) | median CPU (s) | wall / baseline | load before |"]
    lines.append("|---|---|---|---|---|---|---|---|")
    for job in dict.fromkeys(str(r["job"]) for r in rows):
        medians = {}
        for setting in dict.fromkeys(str(r["setting"]) for r in rows if r["job"] == job):
            runs = [r for r in rows if r["job"] == job and r["setting"] == setting]
            medians[setting] = {
                key: statistics.median(float(r[key]) for r in runs)  # type: ignore[arg-type]
                for key in ("wall_seconds", "cpu_seconds", "load_before", "threads")
            } | {"runs": len(runs)}
        for setting, m in medians.items():
            ratio = m["wall_seconds"] / medians[baseline]["wall_seconds"]
            lines.append(
                f"| {job} | {setting} | {m['threads']:g} | {m['runs']} | {m['wall_seconds']:.2f} | "
                f"{m['cpu_seconds']:.2f} | {ratio:.2f} | {m['load_before']:.2f} |"
            )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("part", choices=("loaded", "idle"))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--max-load", type=float, default=0.5, help="idle: the load average to wait for")
    parser.add_argument("--wait", type=float, default=600.0, help="idle: most seconds to wait for it")
    parser.add_argument("--json")
    args = parser.parse_args()

    machine = (
        f"{platform.machine()}, {len(os.sched_getaffinity(0))} usable cores, torch {torch.__version__} "
        f"(default {torch.get_num_threads()} threads), python {platform.python_version()}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        if args.part == "loaded":
            jobs = {"fit sphere --preset test": ["fit", "sphere", "--preset", "test", "--no-progress", "-o"]}
            jobs = {k: [*v, str(out / "sphere.safetensors")] for k, v in jobs.items()}
            today = str(torch.get_num_threads())
            settings = {
                "policy": environment(),
                "OMP_NUM_THREADS=1": environment(OMP_NUM_THREADS="1"),
                f"torch default ({today} threads)": environment(GENIE_INR_THREADS=today),
            }
            baseline = "OMP_NUM_THREADS=1"
            competitor = subprocess.Popen([sys.executable, "-c", "while True: pass"])
            try:
                time.sleep(5)  # let the competitor show in the load average
                rows = alternate(jobs, settings, args.repeats)
            finally:
                competitor.terminate()
                competitor.wait()
            condition = "one competing CPU-bound job (a Python busy loop) started by the bench"
        else:
            if not wait_for_idle(args.max_load, args.wait):
                sys.exit(f"not idle: load average {os.getloadavg()[0]:.2f} >= {args.max_load} after {args.wait:.0f} s")
            model = str(bundled_checkpoint("bunny"))
            jobs = {
                "fit bunny --preset quick": ["fit", "bunny", "--preset", "quick", "--no-progress", "-o"]
                + [str(out / "bunny.safetensors")],
                "mesh bunny 128^3": ["mesh", model, "--resolution", "128", "-o", str(out / "bunny.ply")],
            }
            today = str(torch.get_num_threads())
            settings = {
                "policy": environment(),
                f"torch default ({today} threads)": environment(GENIE_INR_THREADS=today),
            }
            baseline = f"torch default ({today} threads)"
            rows = alternate(jobs, settings, args.repeats)
            condition = f"idle (load average below {args.max_load} before starting)"
    table = median_table(rows, baseline)
    print(f"\nmachine: {machine}; {condition}\n\n{table}")
    if args.json:
        Path(args.json).write_text(
            json.dumps({"machine": machine, "condition": condition, "runs": rows}, indent=2), encoding="utf-8"
        )


if __name__ == "__main__":
    main()
