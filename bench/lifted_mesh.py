"""Benchmark: meshing a lifted model against the plain one (the target: at most 1.5x at 128^3).

    OPENBLAS_NUM_THREADS=1 python bench/lifted_mesh.py [--cells 4] [--resolution 128] [--band-resolution 128]

The bundled bunny and its lift (m = ``--cells``, degree 2), on one thread (torch and OpenBLAS), each route
run plain then lifted, alternating, ``--repeats`` times (the median is reported, with every run):

- ``extract_mesh``: the network on every grid node (``genie-inr mesh --method dense``); a lifted model's
  forward pass evaluates h(x)^T (sum_k psi_k(x) w_k), never its K (D + 1) features;
- ``grid_features`` then ``mesh``: the features cached on the grid (the demo's and the studies' mesher; a
  lifted model keeps its base features and partition values, :class:`~genie_inr.mesh.LiftedGridFeatures`),
  then the field of one parameter vector and marching cubes;
- the narrow band at ``--band-resolution`` (first mesh, then a re-mesh of the same theta), by
  :func:`~genie_inr.mesh.band_mesher`: :class:`~genie_inr.mesh.NarrowBandMesher` for the plain model,
  :class:`~genie_inr.mesh.LiftedBandMesher` (base features and partition values of the band) for the lifted one.

The load average is recorded before and after, with the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.lift import lift
from genie_inr.mesh import band_mesher, extract_mesh, grid_features
from genie_inr.model import head_parameters


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=4)
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--band-resolution", type=int, default=128)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    record: dict[str, object] = {
        "command": f"OPENBLAS_NUM_THREADS=1 python bench/lifted_mesh.py --cells {args.cells} --resolution "
        f"{args.resolution} --band-resolution {args.band_resolution} --repeats {args.repeats}",
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count()},
        "load_before": os.getloadavg(),
    }
    plain = load_checkpoint(bundled_bunny_checkpoint()).model
    models = {"plain": plain, "lifted": lift(plain, args.cells)}
    times: dict[str, dict[str, list[float]]] = {}
    vertices: dict[str, int] = {}
    for _ in range(args.repeats):
        for name, model in models.items():
            theta = head_parameters(model, 0)
            t = time.perf_counter()
            V, _ = extract_mesh(model, args.resolution)
            times.setdefault("extract_mesh", {}).setdefault(name, []).append(time.perf_counter() - t)
            vertices[name] = len(V)
            t = time.perf_counter()
            grid = grid_features(model, args.resolution)
            times.setdefault("grid_features", {}).setdefault(name, []).append(time.perf_counter() - t)
            t = time.perf_counter()
            grid.mesh(theta)
            times.setdefault("grid field and marching cubes", {}).setdefault(name, []).append(time.perf_counter() - t)
            del grid
            t = time.perf_counter()
            mesher = band_mesher(model, args.band_resolution)
            mesher.mesh(theta)
            times.setdefault("band first mesh", {}).setdefault(name, []).append(time.perf_counter() - t)
            t = time.perf_counter()
            mesher.mesh(theta)
            times.setdefault("band re-mesh", {}).setdefault(name, []).append(time.perf_counter() - t)
            del mesher
            print(name, {k: v[name][-1] for k, v in times.items()}, flush=True)
    summary = {
        route: {
            "plain_seconds": statistics.median(runs["plain"]),
            "lifted_seconds": statistics.median(runs["lifted"]),
            "ratio": statistics.median(runs["lifted"]) / statistics.median(runs["plain"]),
            "runs": runs,
        }
        for route, runs in times.items()
    }
    record.update({"vertices": vertices, "routes": summary, "load_after": os.getloadavg()})
    print(json.dumps({k: (v["plain_seconds"], v["lifted_seconds"], v["ratio"]) for k, v in summary.items()}, indent=1))
    assert vertices["plain"] == vertices["lifted"], "the lifted mesh should be the plain one"
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
