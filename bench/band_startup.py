"""Benchmark: what the editor's start-up at 128³ evaluates, and what a grid node costs, before and now.

    python bench/band_startup.py [--resolution 128] [--sample-blocks 2048] [--threads 1 2] [--rounds 3]
        [--block-sizes 4 2 8] [--startup] [--out FILE.json]

On the bundled bunny with 10 mode sliders at ±0.05 (``ShapeEditor``'s defaults):

- **Nodes** (deterministic): the blocks the reachable band stores, piece by piece: the blocks the coarse test
  can activate for some slider setting (with the Lipschitz margin, and with a zero margin: what the bound
  alone asks for), then the upper neighbours, then the repair layer (``reachable_blocks``), for each
  ``--block-sizes`` (the editor meshes with block 4).
- **Per-node cost**, side by side in one run: ``--sample-blocks`` of the reachable blocks through the
  network as the mesher did before (``feature_matrix`` in chunks of 65,536 points with torch's intra-op
  threads, SIREN layers out of place, then float32) and as it does now (``host_features``: chunks of
  ``HOST_CHUNK`` points, one worker thread per core, sine layers in place), for each ``--threads``, the
  variants interleaved over ``--rounds`` (best and median wall time, and CPU time, per node; the two give the
  same features bit for bit, checked first). Nodes times the
  per-node cost estimates the band's share of the start-up on idle cores.
- ``--startup``: the whole ``ShapeEditor`` start-up (Gram and modes, coarse corners, the reachable band),
  with the band's own seconds, on torch's thread count (``--threads``' last entry).

Every row carries the load average when it ran: on the shared 2-core VM timings move with the other jobs.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import torch

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.gram import feature_matrix
from genie_inr.mesh import NarrowBandMesher
from genie_inr.mesh.block_classification import block_corner_range, blocks_with_upper_neighbours
from genie_inr.mesh.reachable_band import ROUNDING_SLACK, ParameterBox, corner_value_bounds, reachable_blocks
from genie_inr.model.siren import SineLayer
from genie_inr.view import ShapeEditor

BEFORE_CHUNK = 65536
"""Points per network call of the mesher before (its ``batch_size``)."""


def _out_of_place_sine(layer: SineLayer, x: torch.Tensor) -> torch.Tensor:
    """The sine layer as it ran before: three (n, width) tensors per layer."""
    return torch.sin(layer.w0 * layer.linear(x))


@contextmanager
def _before() -> Iterator[None]:
    with mock.patch.object(SineLayer, "forward", _out_of_place_sine):
        yield


def band_pieces(mesher: NarrowBandMesher, box: ParameterBox) -> dict[str, Any]:
    """Return the reachable band's blocks and nodes, piece by piece, for one mesher (block size)."""
    lo, hi = corner_value_bounds(mesher.corner_features, box)
    reach = mesher.blocks_near_zero(lo - ROUNDING_SLACK, hi + ROUNDING_SLACK)
    block_lo, block_hi = block_corner_range(lo, hi, mesher.num_blocks)
    bound_only = ~((block_lo > ROUNDING_SLACK) | (block_hi < -ROUNDING_SLACK))
    stored = reachable_blocks(mesher, box)
    per_block = mesher.block**3
    counts = {
        "coarse test, no margin (the bound alone)": int(bound_only.sum()),
        "coarse test with the Lipschitz margin": int(reach.sum()),
        "+ upper neighbours": int(blocks_with_upper_neighbours(reach).sum()),
        "+ repair layer (stored)": len(stored),
    }
    return {
        "block": mesher.block,
        "margin": mesher.margin,
        "grid_blocks": mesher.num_blocks**3,
        "blocks": counts,
        "nodes": {k: v * per_block for k, v in counts.items()},
    }


def _timed(evaluate: Callable[[], object], nodes: int) -> tuple[float, float]:
    c0, t0 = time.process_time(), time.perf_counter()
    evaluate()
    return (time.perf_counter() - t0) / nodes * 1e6, (time.process_time() - c0) / nodes * 1e6


def node_costs(mesher: NarrowBandMesher, blocks: np.ndarray, threads: list[int], rounds: int) -> list[dict[str, Any]]:
    """Return µs per node, before and now, for each thread count, on the same blocks (interleaved rounds)."""
    points = mesher.grid.block_points(blocks)
    nodes = len(points)
    model, bias = mesher.model, mesher.bias

    def before() -> object:
        with _before():
            return feature_matrix(model, points, bias, chunk_size=BEFORE_CHUNK).astype(np.float32)

    def now() -> object:
        return mesher._evaluate_blocks(blocks)

    if not np.array_equal(np.asarray(before()).reshape(-1), np.asarray(now()).reshape(-1)):
        raise AssertionError("the features differ from the mesher's before")
    variants = [
        (f"{name}, {t} thread{'s' * (t > 1)}", t, f) for t in threads for name, f in (("before", before), ("now", now))
    ]
    wall: dict[str, list[float]] = {v[0]: [] for v in variants}
    cpu: dict[str, list[float]] = {v[0]: [] for v in variants}
    load: dict[str, list[float]] = {v[0]: [] for v in variants}
    previous = torch.get_num_threads()
    try:
        for _ in range(rounds):
            for name, t, f in variants:
                torch.set_num_threads(t)
                load[name].append(os.getloadavg()[0])
                w, c = _timed(f, nodes)
                wall[name].append(w)
                cpu[name].append(c)
    finally:
        torch.set_num_threads(previous)
    return [
        {
            "variant": name,
            "nodes": nodes,
            "wall_us_best": min(wall[name]),
            "wall_us_median": statistics.median(wall[name]),
            "cpu_us_best": min(cpu[name]),
            "load": statistics.median(load[name]),
        }
        for name, _, _ in variants
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--sample-blocks", type=int, default=2048)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--block-sizes", type=int, nargs="+", default=[4])
    parser.add_argument("--startup", action="store_true")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()

    bunny = load_checkpoint(bundled_bunny_checkpoint())
    editor = ShapeEditor(bunny, args.resolution, reachable_band=False, progress=False)
    box = editor.parameter_box()
    pieces = [band_pieces(editor.mesher, box)]
    for b in args.block_sizes:
        if b != editor.mesher.block:
            pieces.append(band_pieces(NarrowBandMesher(bunny.model, args.resolution, block=b), box))
    stored = reachable_blocks(editor.mesher, box)
    sample = np.random.default_rng(0).choice(stored, size=min(args.sample_blocks, len(stored)), replace=False)
    costs = node_costs(editor.mesher, np.sort(sample), args.threads, args.rounds)
    stored_nodes = len(stored) * editor.mesher.block**3
    for row in costs:
        row["band_seconds_estimate"] = stored_nodes * row["wall_us_best"] * 1e-6
    result: dict[str, Any] = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}",
        "resolution": args.resolution,
        "pieces": pieces,
        "node_costs": costs,
    }
    if args.startup:
        torch.set_num_threads(args.threads[-1])
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        started = ShapeEditor(bunny, args.resolution, progress=False)
        result["startup"] = {
            "threads": args.threads[-1],
            "seconds": time.perf_counter() - t0,
            "band_seconds": started.band.seconds,
            "band_blocks": started.band.blocks,
            "band_mib": started.band.nbytes / 1024**2,
            "load_at_start": load0,
            "load_at_end": os.getloadavg()[0],
        }
    print(f"{result['machine']}, {args.resolution}^3")
    for p in pieces:
        print(f"block {p['block']} (margin {p['margin']:.4f}), {p['grid_blocks']:,} blocks in the grid:")
        for k, v in p["blocks"].items():
            print(f"  {k:45s} {v:8,} blocks {p['nodes'][k]:>11,} nodes")
    print("| variant | wall µs/node best | median | CPU µs/node best | band of the stored nodes (s, est.) | load |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in costs:
        print(
            f"| {r['variant']} | {r['wall_us_best']:.2f} | {r['wall_us_median']:.2f} | {r['cpu_us_best']:.2f} | "
            f"{r['band_seconds_estimate']:.1f} | {r['load']:.1f} |"
        )
    if "startup" in result:
        s = result["startup"]
        print(
            f"start-up: {s['seconds']:.1f} s on {s['threads']} thread(s), band {s['band_seconds']:.1f} s "
            f"({s['band_blocks']:,} blocks, {s['band_mib']:.0f} MiB), "
            f"load {s['load_at_start']:.1f} -> {s['load_at_end']:.1f}"
        )
    if args.out:
        args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
