"""Benchmark: the Gram at large N on one process against torchrun ranks, side by side.

    python bench/distributed_gram.py [--points 1000000] [--repeats 3] [--json OUT.json]

Times ``sampled_gram`` of the bundled bunny model (volumetric sampling, seed 0) in three
configurations, alternating them ``--repeats`` times so that load drifts hit all alike:

- ``1 process x 1 thread`` (OMP_NUM_THREADS=1, torch.set_num_threads(1));
- ``1 process x 2 threads``;
- ``torchrun 2 ranks x 1 thread`` (gloo; chunks shared out, one all_reduce of G).

Each run is a fresh process; the time reported is the Gram alone (after start-up and model load,
between two barriers), and the command's whole wall time beside it. The eigenvalues of every
distributed run are checked against the single-process ones (relative difference printed).
Prints medians, the speed-ups against 1 x 1, the machine and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

CONFIGS = {
    "1 process x 1 thread": (1, 1),
    "1 process x 2 threads": (1, 2),
    "torchrun 2 ranks x 1 thread": (2, 1),
}


def worker(n: int) -> None:
    """One timed Gram; rank 0 prints a JSON line."""
    import torch

    from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
    from genie_inr.distributed import init_from_environment
    from genie_inr.gram import sampled_gram
    from genie_inr.modes import deformation_modes
    from genie_inr.sampling import parse_distribution
    from genie_inr.shapes import make_shape

    torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "1")))
    group = init_from_environment("cpu")
    model = load_checkpoint(bundled_bunny_checkpoint()).model
    shape, distribution = make_shape("bunny"), parse_distribution("volumetric")
    group.barrier()
    t0 = time.perf_counter()
    gram = sampled_gram(model, shape, distribution, n, seed=0, progress=False)
    group.barrier()
    seconds = time.perf_counter() - t0
    if group.is_main:
        eigenvalues = deformation_modes(gram).eigenvalues
        print(json.dumps({"seconds_gram": seconds, "eigenvalues": eigenvalues.tolist()}), flush=True)


def run_config(ranks: int, threads: int, n: int) -> dict:
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads)}
    script = [str(Path(__file__).resolve()), "--worker", "--points", str(n)]
    if ranks == 1:
        command = [sys.executable, *script]
    else:
        command = [sys.executable, "-m", "torch.distributed.run", "--standalone", f"--nproc_per_node={ranks}", *script]
    t0 = time.perf_counter()
    proc = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    line = next(x for x in proc.stdout.splitlines() if x.startswith("{"))
    return {**json.loads(line), "seconds_command": wall}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", "--n", dest="n", type=int, default=1_000_000, help="N (default 10^6)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="also write the results here")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.n)
        return
    runs: dict[str, list[dict]] = {name: [] for name in CONFIGS}
    load_before = os.getloadavg()
    for r in range(args.repeats):
        for name, (ranks, threads) in CONFIGS.items():
            runs[name].append(run_config(ranks, threads, args.n))
            print(f"repeat {r + 1}: {name}: Gram {runs[name][-1]['seconds_gram']:.2f} s", file=sys.stderr)
    reference = np.array(runs["1 process x 1 thread"][0]["eigenvalues"])
    base = statistics.median(x["seconds_gram"] for x in runs["1 process x 1 thread"])
    table = {}
    print(f"Gram of the bundled bunny at N = {args.n:,} (volumetric), medians of {args.repeats} alternating runs")
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"load average before {load_before[0]:.2f}, after {os.getloadavg()[0]:.2f}"
    )
    print("| configuration | Gram (s) | whole command (s) | speed-up of the Gram vs 1 x 1 | max rel. eigenvalue diff |")
    print("| --- | --- | --- | --- | --- |")
    for name, rs in runs.items():
        gram = statistics.median(x["seconds_gram"] for x in rs)
        command = statistics.median(x["seconds_command"] for x in rs)
        diff = max(
            float(np.max(np.abs(np.array(x["eigenvalues"]) - reference) / np.maximum(np.abs(reference), 1e-300)))
            for x in rs
        )
        table[name] = {"seconds_gram": gram, "seconds_command": command, "speedup": base / gram, "eig_rel_diff": diff}
        print(f"| {name} | {gram:.2f} | {command:.2f} | {base / gram:.2f}x | {diff:.1e} |")
    if args.json:
        Path(args.json).write_text(json.dumps({"n": args.n, "repeats": args.repeats, "results": table}, indent=2))


if __name__ == "__main__":
    main()
