"""Benchmark: milliseconds a training step on 1 and on 2 torch threads, by preset network and batch size.

    python bench/fit_step_threads.py [--presets test quick] [--batches 512 1024 2048 4096] [--threads 1 2]
        [--steps 150] [--rounds 2] [--json out.json]

Each setting is a short :func:`genie_inr.training.fit_sdf` of the bundled bunny (Adam on every layer, no
closed-form solves, no held-out checks, 20,000 training points), and its loop's seconds over its steps are one
sample; the settings take turns within each round, so a change of the machine's load falls on all of them.
Reported: the median milliseconds a step per setting and, per preset and batch, the ratio of one thread's to two
threads' (above 1: the second thread pays). This is what :data:`genie_inr.threads.POINTS_PER_THREAD` is chosen by.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
from collections import defaultdict

import torch
from startup import machine

from genie_inr.shapes import make_shape
from genie_inr.training import fit_sdf, resolve_fit_config

#: Every step at the batch size asked for (no coarse phase), Adam on every layer, no checks.
PLAIN_STEPS = {"coarse_fraction": 0.0, "check_every": 0, "solve_points": 0, "num_points": 20_000}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="+", default=["test", "quick"])
    parser.add_argument("--batches", nargs="+", type=int, default=[512, 1024, 2048, 4096])
    parser.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--steps", type=int, default=150, help="steps of each timed fit (default %(default)s)")
    parser.add_argument("--rounds", type=int, default=2, help="times each setting is run (default %(default)s)")
    parser.add_argument("--json", default=None, help="write the samples and medians here")
    args = parser.parse_args()
    shapes = [make_shape("bunny")]
    samples: dict[tuple[str, int, int], list[float]] = defaultdict(list)
    for _ in range(args.rounds):
        for preset, batch, threads in itertools.product(args.presets, args.batches, args.threads):
            torch.set_num_threads(threads)
            config = resolve_fit_config(preset, "siren", {"steps": args.steps, "batch_size": batch, **PLAIN_STEPS})
            if config.batch_at(0) != batch:
                raise SystemExit(f"{preset}: the timed steps would not all run at {batch} points")
            result = fit_sdf(shapes, config, progress=False)
            samples[(preset, batch, threads)].append(1000.0 * result.seconds / args.steps)
    medians = {key: statistics.median(values) for key, values in samples.items()}
    print(f"machine: {machine()}; command: {' '.join(sys.argv)}")
    print("| preset | batch | " + " | ".join(f"{t} thread(s) ms" for t in args.threads) + " | 1 / 2 threads |")
    print("| --- | --- | " + " | ".join("---" for _ in args.threads) + " | --- |")
    for preset, batch in itertools.product(args.presets, args.batches):
        cells = [f"{medians[(preset, batch, t)]:.1f}" for t in args.threads]
        ratio = medians[(preset, batch, 1)] / medians[(preset, batch, 2)] if {1, 2} <= set(args.threads) else None
        print(f"| {preset} | {batch} | " + " | ".join(cells) + f" | {'' if ratio is None else f'{ratio:.2f}'} |")
    if args.json:
        record = {
            "command": " ".join(sys.argv),
            "machine": machine(),
            "samples_ms": [{"preset": p, "batch": b, "threads": t, "ms": v} for (p, b, t), v in samples.items()],
        }
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump(record, out, indent=1)


if __name__ == "__main__":
    main()
