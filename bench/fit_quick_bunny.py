"""Benchmark: fit time and Chamfer distance of the ``quick`` preset on the bunny.

    python bench/fit_quick_bunny.py [--seeds 0 1] [--resolution 256] [--json out.json]

For each seed: fit the bundled bunny scan with the quick preset, mesh head 0 at the given
resolution, and measure point-to-surface CD/HD against the closed bunny (100,000 points per
surface). Prints a Markdown table with the machine; medians over seeds at the bottom.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import torch

from genie_inr.mesh import extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.shapes import make_shape
from genie_inr.studies import machine_description
from genie_inr.training import fit_sdf, resolve_fit_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--resolution", type=int, default=256)
    parser.add_argument("--preset", default="quick")
    parser.add_argument("--json")
    args = parser.parse_args()

    scan, closed = make_shape("bunny"), make_shape("bunny-closed")
    rows = []
    for seed in args.seeds:
        config = resolve_fit_config(args.preset, overrides={"seed": seed})
        result = fit_sdf([scan], config, progress=False)
        t0 = time.perf_counter()
        V, F = extract_mesh(result.model, args.resolution)
        mesh_seconds = time.perf_counter() - t0
        d = surface_distances(closed.V, closed.F, V, F)
        rows.append(
            {
                "seed": seed,
                "fit_seconds": result.seconds,
                "sampling_seconds": result.sampling_seconds,
                "mesh_seconds": mesh_seconds,
                "final_loss": result.final_loss,
                "chamfer": d.chamfer,
                "hausdorff": d.hausdorff,
            }
        )
        print(json.dumps(rows[-1]), flush=True)

    machine = f"{machine_description()}, {torch.get_num_threads()} threads, python {platform.python_version()}"
    print(f"\nmachine: {machine}; preset {args.preset}; mesh {args.resolution}^3; CD/HD vs bunny-closed\n")
    print("| seed | fit (s) | sampling (s) | mesh (s) | final loss | CD | HD |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['seed']} | {r['fit_seconds']:.1f} | {r['sampling_seconds']:.1f} | {r['mesh_seconds']:.1f} | "
            f"{r['final_loss']:.2e} | {r['chamfer']:.5f} | {r['hausdorff']:.4f} |"
        )
    med = {k: statistics.median(r[k] for r in rows) for k in ("fit_seconds", "chamfer", "hausdorff")}
    print(f"| median | {med['fit_seconds']:.1f} | | | | {med['chamfer']:.5f} | {med['hausdorff']:.4f} |")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(
                {"machine": machine, "preset": args.preset, "resolution": args.resolution, "runs": rows},
                handle,
                indent=2,
            )


if __name__ == "__main__":
    main()
