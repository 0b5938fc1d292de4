"""Editor latency in this process: start-up, slider moves and a blend sweep (``editor_latency.py in-process``).

The bundled bunny in a :class:`~genie_inr.view.ShapeEditor` with 10 mode sliders at
±0.05, per resolution: the start-up seconds (Gram and modes, coarse corners, the reachable band's
features) and the cache memory, then ``--moves`` random slider moves (a random mode 0-9 set to a
random amplitude in its range, the same sequence for every variant), and a blend sweep t = -0.5 ..
1.5 on the authors' two-head model (``shared/models``, read through :mod:`genie_inr.interop`) when
it is there. Each move reports the whole update (``MeshUpdate.seconds``: theta, band values,
marching cubes) and whether it evaluated the network (``RemeshStats.evaluated_blocks > 0``).
``--marching-cubes`` replays the same moves on the same editor once per method (side by side).
``--baseline`` runs the editor without the reachable band too (``reachable_band=False``, the
editor before it), side by side in the same run. Prints a markdown table, writes JSON (``--out``).
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from editor_latency_timing import summary

from genie_inr.checkpoint import Checkpoint, bundled_bunny_checkpoint, load_checkpoint
from genie_inr.view import ShapeEditor

AUTHORS_MODEL = Path(__file__).resolve().parents[2] / "shared" / "models" / "bunny_ear_movement_two_head.json"


def _moves(editor: ShapeEditor, settings: list[tuple[str, int, float]]) -> dict[str, Any]:
    seconds, networked, network_s, field, mc = [], [], [], [], []
    for what, k, value in settings:
        update = editor.set_mode(k, value) if what == "mode" else editor.set_blend(value)
        stats = editor.mesher.last_stats
        assert stats is not None
        seconds.append(update.seconds)
        networked.append(stats.evaluated_blocks > 0)
        network_s.append(update.seconds_network)
        field.append(stats.seconds_field)
        mc.append(stats.seconds_marching_cubes)
    return {
        **summary(seconds, networked),
        "network_seconds_total": sum(network_s),
        "field_median_ms": 1000 * statistics.median(field),
        "marching_cubes_median_ms": 1000 * statistics.median(mc),
        "seconds": seconds,
    }


def _editor_run(
    checkpoint: Checkpoint,
    resolution: int,
    reachable: bool,
    settings: list[tuple[str, int, float]],
    progress: bool,
    methods: tuple[str, ...] = ("flying-edges",),
) -> list[dict[str, Any]]:
    """Start one editor and replay ``settings`` once per marching-cubes method (reset in between); a record each."""
    t0 = time.perf_counter()
    editor = ShapeEditor(checkpoint, resolution, 10, reachable_band=reachable, progress=progress)
    startup = time.perf_counter() - t0
    common: dict[str, Any] = {
        "resolution": resolution,
        "variant": "reachable band" if reachable else "no reachable band (before)",
        "startup_s": startup,
        "band_seconds": editor.band.seconds,
        "band": editor.band.note,
        "band_kind": editor.band.kind,
        "band_blocks": editor.band.blocks,
        "grid_blocks": editor.band.grid_blocks,
        "cache_mib": editor.mesher.cache_bytes / 1024**2,
        "mode_range": editor.mode_range,
    }
    records = []
    for method in methods:
        editor.mesher.marching_cubes = method
        editor.reset()
        record = {**common, "marching_cubes": method, "load_at_start": os.getloadavg()[0]}
        record.update(_moves(editor, settings))
        record["off_span"] = _off_span_moves(editor, len(settings) // 3)
        record["cache_mib_after"] = editor.mesher.cache_bytes / 1024**2
        records.append(record)
    return records


def _off_span_moves(editor: ShapeEditor, count: int, rms: float = 0.01, seed: int = 1) -> dict[str, Any]:
    """Mesh theta + delta for random deltas outside the slider span (as a drag or a target edit gives).

    Each delta changes f by ``rms`` (root mean square over the editor's sample points); the time is
    ``NarrowBandMesher.mesh`` alone (no solve), so it is the full-D path's share of a drag event.
    """
    rng = np.random.default_rng(seed)
    H, theta = editor.session.H, editor.theta()
    seconds, field, networked = [], [], []
    for _ in range(count):
        d = rng.standard_normal(len(theta))
        t0 = time.perf_counter()
        editor.mesher.mesh(theta + rms * d / np.sqrt(np.mean((H @ d) ** 2)))
        seconds.append(time.perf_counter() - t0)
        stats = editor.mesher.last_stats
        assert stats is not None
        field.append(stats.seconds_field)
        networked.append(stats.evaluated_blocks > 0)
    editor.remesh()
    return {**summary(seconds, networked), "field_median_ms": 1000 * statistics.median(field)}


def in_process(
    resolutions: list[int],
    moves: int = 30,
    baseline: bool = False,
    seed: int = 0,
    blend_steps: int = 21,
    progress: bool = True,
    methods: tuple[str, ...] = ("flying-edges",),
    two_head_resolutions: list[int] | None = None,
) -> dict[str, Any]:
    """Return the in-process latency record (see the module docstring) and print its table.

    ``methods``: the marching-cubes methods replayed on each editor (the same moves, side by side);
    ``two_head_resolutions``: the grids the two-head blend sweep runs at (None: all).
    """
    bunny = load_checkpoint(bundled_bunny_checkpoint())
    rng = np.random.default_rng(seed)
    slider_moves = [("mode", int(rng.integers(10)), float(rng.uniform(-0.05, 0.05))) for _ in range(moves)]
    blends = [("blend", 0, float(t)) for t in np.linspace(-0.5, 1.5, blend_steps)]
    two_head = None
    if AUTHORS_MODEL.is_file():
        from genie_inr.interop import load_authors_model

        two_head = Checkpoint(load_authors_model(AUTHORS_MODEL), head_names=["pose 0", "pose 1"])
    runs = []
    for R in resolutions:
        for reachable in [False, True] if baseline else [True]:
            for run in _editor_run(bunny, R, reachable, slider_moves, progress, methods):
                runs.append({"model": "bundled bunny", "controls": "slider", **run})
                print(_row(runs[-1]), flush=True)
            if two_head is not None and (two_head_resolutions is None or R in two_head_resolutions):
                for run in _editor_run(two_head, R, reachable, blends, progress, methods):
                    runs.append({"model": "authors' two-head bunny", "controls": "blend sweep", **run})
                    print(_row(runs[-1]), flush=True)
    record = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, "
        f"{torch.get_num_threads()} torch threads",
        "load_average_at_start": runs[0]["load_at_start"] if runs else None,
        "load_average_at_end": os.getloadavg()[0],
        "runs": runs,
    }
    print()
    print(markdown_table(record))
    return record


HEADER = (
    "| model | controls | grid | variant | start-up | band stored | cache | moves | median | p90 | max | "
    "field / marching cubes (medians) | moves that evaluated the network | load |\n" + "| --- " * 14 + "|"
)


def _row(r: dict[str, Any]) -> str:
    band = f"{r['band_blocks']:,} of {r['grid_blocks']:,} blocks, {r['band_kind']}" if r["band_blocks"] else "none"
    return (
        f"| {r['model']} | {r['controls']} | {r['resolution']}³ | {r['variant']}, {r['marching_cubes']} | "
        f"{r['startup_s']:.1f} s | {band} | "
        f"{r['cache_mib']:,.0f} MiB | {r['moves']} | {r['median_ms']:.0f} ms | {r['p90_ms']:.0f} ms | "
        f"{r['max_ms']:.0f} ms | {r['field_median_ms']:.0f} / {r['marching_cubes_median_ms']:.0f} ms | "
        f"{r['network_moves']} of {r['moves']} | {r['load_at_start']:.1f} |"
    )


def markdown_table(record: dict[str, Any]) -> str:
    """Return the runs of an in-process record as a markdown table, with the machine and the load."""
    lines = [HEADER, *(_row(r) for r in record["runs"])]
    lines.append(
        f"\nMachine: {record['machine']}; load average {record['load_average_at_start']:.1f} at the start, "
        f"{record['load_average_at_end']:.1f} at the end."
    )
    lines += ["", "Off-span moves (theta + a random delta of rms 0.01 outside the slider span, mesher only):", ""]
    lines += ["| model | grid | variant | median | p90 | field (band values) median | evaluated the network |"]
    lines += ["| --- " * 7 + "|"]
    for r in record["runs"]:
        o = r["off_span"]
        lines.append(
            f"| {r['model']} | {r['resolution']}³ | {r['variant']} | {o['median_ms']:.0f} ms | {o['p90_ms']:.0f} ms | "
            f"{o['field_median_ms']:.0f} ms | {o['network_moves']} of {o['moves']} |"
        )
    return "\n".join(lines)
