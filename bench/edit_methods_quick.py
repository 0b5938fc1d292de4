"""Benchmark: the one-shot edit against GD-SDF (last) and the other baselines, side by side, quickest form.

    python bench/edit_methods_quick.py [--n 50000] [--repeats 3]
        [--methods genie,gd-sdf-last,gd-sdf-last-cached] [--target "ear pull extrap."] [--device cpu] [--json out.json]

On the bundled bunny model (`quick` preset) or ``--model CKPT`` (say the ear-pull model that
``genie-inr study compare ear-models`` fits into OUT/models), toward one of the six Table 4 targets, from the same N
samples (`0.5*band:0.05+0.5*volumetric` around the model's zero level set) and the target's SDF there:

- every method runs end to end through :func:`genie_inr.baselines.edit_with_method` (GENIE cold: features,
  Gram, eigendecomposition and solve, nothing cached; GD-SDF (last): 400 Adam steps of a fine-tuning
  loop, the frozen trunk forward at every step; GD-SDF (last, cached features): features once, then
  the same 400 Adam iterates);
- gradient methods pick their learning rate from the grid of ``genie-inr study compare`` by their own
  final objective, the loop from its cached variant (same iterates); these runs are the warm-up, with
  a 5-step run of the loop; GENIE gets one untimed warm-up run;
- then the methods run interleaved, ``--repeats`` rounds, so all see the same machine load; the
  table gives median seconds, the speed-up against GENIE, and CD / HD of the result (meshed at
  96^3 from grid features; 50,000 points per surface).

The goal: GENIE >= 50x faster than GD-SDF (last) at equal or lower CD.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import replace

import torch

from genie_inr.baselines import GRADIENT_METHODS, METHOD_LABELS, SAME_ITERATES, MethodSettings, edit_with_method
from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.mesh import extract_mesh, grid_features, model_surface_shape
from genie_inr.metrics import surface_distances
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.studies import ear_edit_targets, machine_description
from genie_inr.studies.method_comparison import (
    ALL_PARAMETER_LEARNING_RATES,
    LAST_LAYER_LEARNING_RATES,
    best_learning_rate,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", help="checkpoint to edit (default: the bundled quick bunny)")
    parser.add_argument("--n", type=int, default=50_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--methods", default="genie,gd-sdf-last,gd-sdf-last-cached")
    parser.add_argument("--target", default="ear pull extrap.")
    parser.add_argument("--surface-points", type=int, default=2_000)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--json")
    args = parser.parse_args()
    device = torch.device(args.device)
    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)

    model = load_checkpoint(args.model or bundled_bunny_checkpoint(), device=device).model
    target = {t.name: t for t in ear_edit_targets(make_shape("bunny-closed"))}[args.target]
    X = sample_points(model_surface_shape(model), parse_distribution(EDIT_SAMPLING), args.n, 0)
    values = target.signed_distance(X)
    settings = MethodSettings(surface_points=args.surface_points)
    methods = [m.strip() for m in args.methods.split(",")]

    def run(method: str, lr: float | None):
        return edit_with_method(method, model, X, values, target.signed_distance, settings, lr)

    rates: dict[str, float | None] = {}
    for method in methods:  # learning-rate grid or one untimed run: the warm-up
        searched = SAME_ITERATES.get(method, method)
        if method in GRADIENT_METHODS and searched not in rates:
            grid = ALL_PARAMETER_LEARNING_RATES if method == "gd-bs-all" else LAST_LAYER_LEARNING_RATES
            fits = {lr: run(searched, lr) for lr in grid}
            rates[searched] = best_learning_rate(
                [{"learning_rate": lr, "final_loss": float(fits[lr].final_loss)} for lr in fits]  # type: ignore[arg-type]
            )
        if method in GRADIENT_METHODS:
            rates[method] = rates[searched]
            short = replace(settings, steps=5)
            edit_with_method(method, model, X, values, target.signed_distance, short, rates[method])
        else:
            run(method, None)
            rates[method] = None
    times: dict[str, list[float]] = {m: [] for m in methods}
    outcomes = {}
    for _ in range(args.repeats):
        for method in methods:
            sync()
            t0 = time.perf_counter()
            outcomes[method] = run(method, rates[method])
            sync()
            times[method].append(time.perf_counter() - t0)
    grid96 = grid_features(model, 96)
    rows = []
    for method in methods:
        o = outcomes[method]
        mesh = grid96.mesh(o.theta) if o.theta is not None else extract_mesh(o.model, 96)  # type: ignore[arg-type]
        d = surface_distances(target.V, target.F, *mesh, n=50_000, seed=0)
        rows.append(
            {
                "method": method,
                "seconds": statistics.median(times[method]),
                "all_seconds": times[method],
                "learning_rate": rates[method],
                "chamfer": d.chamfer,
                "hausdorff": d.hausdorff,
            }
        )
    machine = machine_description(device)
    genie = next((r for r in rows if r["method"] == "genie"), rows[0])
    name = args.model or "bundled bunny"
    print(f"machine: {machine}; device {device}; model {name}; N = {args.n}; target '{args.target}'; ")
    print(f"medians of {args.repeats} interleaved rounds")
    print("| method | lr | time (s), median | x GENIE time | CD | HD |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        lr = "" if r["learning_rate"] is None else f"{r['learning_rate']:g}"
        ratio = r["seconds"] / genie["seconds"]
        label = METHOD_LABELS[r["method"]]
        print(f"| {label} | {lr} | {r['seconds']:.3f} | {ratio:.1f}x | {r['chamfer']:.4f} | {r['hausdorff']:.4f} |")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            record = {"machine": machine, "model": name, "n": args.n, "target": args.target, "rows": rows}
            json.dump(record, handle, indent=2)


if __name__ == "__main__":
    main()
