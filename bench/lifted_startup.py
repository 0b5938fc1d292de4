"""Benchmark: what a user of a lifted drag editor waits for: its start-up, a new grab, and a sweep of slider moves.

    python bench/lifted_startup.py [--rounds 3] [--n 50000] [--cells 4] [--threads 2] [--moves 30]
        [--json docs/benchmarks/lifted-startup.json]

Each round is a fresh process (``--child``), so no cache, allocation or thread pool outlives a round. It loads
the bundled bunny, lifts it onto ``--cells``^3 degree-2 B-splines and draws N samples of the edit mixture
(``EDIT_SAMPLING``, seed = the round) around the model's 128^3 zero level set; the handle is that mesh's
topmost vertex, Newton-projected. Then, timed:

- start-up, forming and factoring: the lifted features and Gram G' (:class:`~genie_inr.lift.LiftedEditSession`),
  lambda_max of G' (the ridge's reference), and the first drag's factorizations (the free functions' block and
  the keep region's weighted block), as the drag reports them;
- the first drag as a whole: the editor's gradients at the samples and its 64^3 base surface, the ear drag
  (+0.05 in x, radius 0.15, keep-beyond 0.45, the default keep weights and local solve);
- a slider sweep: ``--moves`` drags from the same handle to targets drawn uniformly within 0.05 of the first
  target (seeded), each with ``keep_volume``. Per move: target + constraint rows + solve (what the drag reports
  as ``seconds_target`` and ``seconds_solve``) and the whole call with its diagnostics. The third solve on one
  factor forms its explicit inverse once (:mod:`genie_inr.lift.lifted_ridge`): that move is in the sweep;
- new grabs: ``--grabs`` drags from handles on the mesh within 0.3 of the first (seeded), each a new keep region;
  per grab its free functions and whether it needed a new unweighted factorization (a new set of free functions).

Reported: each round's numbers, and over rounds the medians (and the sweep's median and 90th percentile of its
moves), with the machine, the threads and the load average before and after every round.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from startup import machine

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "docs" / "benchmarks" / "lifted-startup.json"


def child(n: int, cells: int, threads: int, moves: int, grabs: int, seed: int) -> dict[str, Any]:
    """Run one round in this process and return its numbers."""
    import numpy as np
    import torch

    from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
    from genie_inr.edit import DEFAULT_KEEP_WEIGHT, Drag
    from genie_inr.lift import LiftedDragEditor, LiftedEditSession, lift
    from genie_inr.mesh import extract_mesh
    from genie_inr.model import newton_projection
    from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
    from genie_inr.shapes import Shape

    torch.set_num_threads(threads)  # numpy's BLAS threads come from OPENBLAS_NUM_THREADS, set by the parent
    model = load_checkpoint(bundled_bunny_checkpoint()).model
    V, F = extract_mesh(model, 128, 0)
    X = sample_points(Shape("head 0", V, F), parse_distribution(EDIT_SAMPLING), n, seed)
    lifted = lift(model, cells)
    p = newton_projection(model, V[np.argmax(V[:, 1])][None])[0][0]
    q = p + np.array([0.05, 0.0, 0.0])
    keep = {"keep_beyond": 0.45, "keep_weight": DEFAULT_KEEP_WEIGHT}

    t0 = time.perf_counter()
    session = LiftedEditSession(lifted, X)
    _ = session.ridge_reference
    t1 = time.perf_counter()
    editor = LiftedDragEditor(session)
    _ = editor.gradients
    _ = editor.surface
    t2 = time.perf_counter()
    first = editor.drag([Drag(tuple(p), tuple(q))], 0.15, **keep)
    t3 = time.perf_counter()
    factorization = first.diagnostics.seconds_factorization - session.seconds_reference
    record: dict[str, Any] = {
        "torch_threads": torch.get_num_threads(),
        "seconds_features": session.seconds_features,
        "seconds_gram": session.seconds_gram,
        "seconds_lambda_max": session.seconds_reference,
        "seconds_first_drag_factorizations": factorization,
        "seconds_startup_forming_and_factoring": t1 - t0 + factorization,
        "seconds_gradients_and_base_surface": t2 - t1,
        "seconds_first_drag_call": t3 - t2,
        "seconds_startup_to_first_drag": t3 - t0,
        "free_functions": len(first.functions),
        "handle_miss": first.locality.handle_miss[0],
    }

    rng = np.random.default_rng(seed)
    solve_times, call_times = [], []
    for _ in range(moves):
        target = q + rng.uniform(-0.05, 0.05, 3)
        t = time.perf_counter()
        result = editor.drag([Drag(tuple(p), tuple(target))], 0.15, keep_volume=True, **keep)
        call_times.append(time.perf_counter() - t)
        solve_times.append(result.seconds_target + result.diagnostics.seconds_solve)
    record["sweep_seconds_target_rows_and_solve"] = solve_times
    record["sweep_seconds_whole_call"] = call_times

    near = V[np.linalg.norm(V - p, axis=1) < 0.3]
    grab_times, grab_free, grab_new_blocks = [], [], []
    for point in near[rng.choice(len(near), size=min(grabs, len(near)), replace=False)]:
        handle = newton_projection(model, point[None])[0][0]
        before = session.local_factorizations
        t = time.perf_counter()
        grab = editor.drag([Drag(tuple(handle), tuple(handle + [0.0, 0.03, 0.0]))], 0.15, **keep)
        grab_times.append(time.perf_counter() - t)
        grab_free.append(len(grab.functions))
        grab_new_blocks.append(session.local_factorizations - before)
    record["grab_seconds_whole_call"] = grab_times
    record["grab_free_functions"] = grab_free
    record["grab_new_unweighted_factorizations"] = grab_new_blocks
    return record


def percentile(values: list[float], share: float) -> float:
    """Return the nearest-rank ``share`` percentile of ``values``."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(share * len(ordered)) - 1))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--n", type=int, default=50_000)
    parser.add_argument("--cells", type=int, default=4)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--moves", type=int, default=30)
    parser.add_argument("--grabs", type=int, default=5)
    parser.add_argument("--json", type=Path, default=None, help=f"write the record here (e.g. {DEFAULT_OUT})")
    parser.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(child(args.n, args.cells, args.threads, args.moves, args.grabs, args.child)))
        return
    rounds = []
    for seed in range(args.rounds):
        load_before = os.getloadavg()
        command = [sys.executable, __file__, "--child", str(seed), "--n", str(args.n), "--cells", str(args.cells)]
        command += ["--threads", str(args.threads), "--moves", str(args.moves), "--grabs", str(args.grabs)]
        env = dict(os.environ, OPENBLAS_NUM_THREADS=str(args.threads), OMP_NUM_THREADS=str(args.threads))
        done = subprocess.run(command, capture_output=True, text=True, check=True, env=env)
        result = json.loads(done.stdout.strip().splitlines()[-1])
        result.update(load_before=load_before, load_after=os.getloadavg())
        rounds.append(result)
        print(f"round {seed}: " + ", ".join(f"{k} {v:.3g}" for k, v in result.items() if isinstance(v, float)))
    scalars = [k for k, v in rounds[0].items() if isinstance(v, float)]
    medians: dict[str, float] = {k: statistics.median(r[k] for r in rounds) for k in scalars}
    for key in ("sweep_seconds_target_rows_and_solve", "sweep_seconds_whole_call", "grab_seconds_whole_call"):
        values = [v for r in rounds for v in r[key]]
        medians[f"{key}_median"] = statistics.median(values)
        medians[f"{key}_p90"] = percentile(values, 0.9)
    argv = f"--rounds {args.rounds} --n {args.n} --cells {args.cells} --threads {args.threads} --moves {args.moves}"
    record = {
        "command": f"python bench/lifted_startup.py {argv} --grabs {args.grabs}",
        "machine": machine(),
        "medians": medians,
        "rounds": rounds,
    }
    print(json.dumps(medians, indent=1))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
