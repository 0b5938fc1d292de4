"""Benchmark: the whole ``genie-inr edit --drag`` command, plain against lifted on the fly (``--lift M``).

    python bench/lifted_edit_command.py [--runs 3] [--cells 4] [--keep-volume] [--threads T] [--equal-n]
        [--out docs/benchmarks/lifted-edit-command.json]

Each run is a fresh process, ``python -m genie_inr edit bunny --frame normalized --drag=P:Q --radius 0.15
--keep-beyond 0.45 -o OUT --json J`` with the CLI's defaults otherwise, the plain and the lifted command taking
turns (their order alternating from run to run), so a change of the machine's load falls on both. The drag is
the ear drag of docs/lifted-edits.md: the bundled bunny's handle near its topmost vertex moved by +0.05 in x.
Reported per command: the wall time from the parent and the child's CPU time (medians), the steps the command's
``--json`` times (sampling, features, Gram, factorization, solve, diagnostics, the command as a whole), its
handle miss and far-field motion, and the lifted / plain ratio of the medians. The load average is recorded
before and after every run. Each command takes its own default N (the lifted edit's is half the plain one's);
``--equal-n`` adds a third arm, the lifted command at the plain edit's N.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from startup import machine

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "docs" / "benchmarks" / "lifted-edit-command.json"
EAR_DRAG = "-0.00789,0.887,-0.2284:0.04211,0.887,-0.2284"
STEPS = ("features", "gram", "factorization", "solve", "diagnostics")


def command(cells: int | None, keep_volume: bool, threads: int | None, out: Path, n: int | None = None) -> list[str]:
    """Return the arguments after ``python`` of the edit command, lifted onto ``cells``^3 functions unless None.

    ``n``: the command's ``--n``; None leaves its default (the plain edit's, or the lifted edit's).
    """
    args = ["-m", "genie_inr", "edit", "bunny", "--frame", "normalized", f"--drag={EAR_DRAG}"]
    args += ["--radius", "0.15", "--keep-beyond", "0.45", "-o", str(out / "edited.safetensors")]
    args += ["--json", str(out / "edit.json")]
    if keep_volume:
        args.append("--keep-volume")
    if cells is not None:
        args += ["--lift", str(cells)]
    if threads is not None:
        args += ["--threads", str(threads)]
    if n is not None:
        args += ["--n", str(n)]
    return args


def timed_command(args: list[str], cwd: Path) -> tuple[float, float]:
    """Return the wall seconds and the child's CPU seconds of ``python ARGS``; exit with its error if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)}: exit code {done.returncode}: {done.stderr.strip()[-400:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def one_run(cells: int | None, keep_volume: bool, threads: int | None, n: int | None = None) -> dict[str, Any]:
    """Run the command once in a fresh folder; return its times and what its ``--json`` says of the edit."""
    with tempfile.TemporaryDirectory(prefix="genie-lifted-edit-") as folder:
        out = Path(folder)
        load_before = os.getloadavg()
        wall, cpu = timed_command(command(cells, keep_volume, threads, out, n), out)
        record = json.loads((out / "edit.json").read_text())
    diagnostics, locality = record["diagnostics"], record["locality"]
    return {
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "seconds_command": record.get("seconds_command"),
        "steps": {step: diagnostics[f"seconds_{step}"] for step in STEPS},
        "unknowns": diagnostics["dim"],
        "num_points": diagnostics["num_points"],
        "handle_miss": locality["handle_miss"],
        "far_mean_normal_motion": locality["far_mean_normal_motion"],
        "far_max_normal_motion": locality["far_max_normal_motion"],
        "load_before": list(load_before),
        "load_after": list(os.getloadavg()),
    }


def medians(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Return the medians of the wall, CPU and step times of ``runs``."""
    return {
        "wall_seconds": statistics.median(r["wall_seconds"] for r in runs),
        "cpu_seconds": statistics.median(r["cpu_seconds"] for r in runs),
        "steps": {s: statistics.median(r["steps"][s] for r in runs) for s in STEPS},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="runs of each command (default %(default)s)")
    parser.add_argument("--cells", type=int, default=4, help="--lift M of the lifted command (default %(default)s)")
    parser.add_argument("--keep-volume", action="store_true", help="add --keep-volume to both commands")
    parser.add_argument("--threads", type=int, default=None, help="--threads of both commands (default: the CLI's)")
    parser.add_argument(
        "--equal-n",
        action="store_true",
        help="also run the lifted command at the plain edit's N (--n 100000), a third arm taking turns",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON to write (default %(default)s)")
    args = parser.parse_args()

    from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES

    arms: dict[str, tuple[int | None, int | None]] = {"plain": (None, None), "lifted": (args.cells, None)}
    if args.equal_n:
        arms["lifted at the plain N"] = (args.cells, DEFAULT_GRAM_SAMPLES)
    runs: dict[str, list[dict[str, Any]]] = {name: [] for name in arms}
    for i in range(args.runs):
        order = list(arms) if i % 2 == 0 else list(reversed(arms))
        for name in order:
            cells, n = arms[name]
            run = one_run(cells, args.keep_volume, args.threads, n)
            runs[name].append(run)
            print(f"run {i + 1} {name}: {run['wall_seconds']:.1f} s wall, {run['cpu_seconds']:.1f} s CPU", flush=True)
    summary = {name: medians(r) for name, r in runs.items()}
    ratio = summary["lifted"]["wall_seconds"] / summary["plain"]["wall_seconds"]
    record = {
        "command": " ".join(["python", *sys.argv]),
        "machine": machine(),
        "cells": args.cells,
        "keep_volume": args.keep_volume,
        "threads": args.threads,
        "runs": runs,
        "medians": summary,
        "lifted_over_plain_wall": ratio,
        "lifted_over_plain_cpu": summary["lifted"]["cpu_seconds"] / summary["plain"]["cpu_seconds"],
    }
    if args.equal_n:
        record["lifted_at_the_plain_n_over_plain_wall"] = (
            summary["lifted at the plain N"]["wall_seconds"] / summary["plain"]["wall_seconds"]
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    for name, s in summary.items():
        steps = ", ".join(f"{k} {v:.2f}" for k, v in s["steps"].items())
        print(f"{name}: median {s['wall_seconds']:.1f} s wall, {s['cpu_seconds']:.1f} s CPU ({steps})")
    print(f"lifted / plain: {ratio:.2f} wall, {record['lifted_over_plain_cpu']:.2f} CPU; wrote {args.out}")


if __name__ == "__main__":
    main()
