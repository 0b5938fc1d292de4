"""Benchmark: the narrow band's re-mesh at a git ref (before) and in this tree (after), alternating, same band store.

    python bench/field_pass_ab.py --ref REF [--resolution 128] [--rounds 3] [--threads 1] [--out FILE.json]

On the bundled bunny, one :class:`~genie_inr.view.ShapeEditor` (10 mode sliders at ±0.05, the
reachable band stored) gives two sequences of last-layer parameters: the 20 events of a handle drag
(the surface point nearest the editor's camera moved along +x to the longest move, as
``bench/editor_latency.py drag-events``) and 30 random slider moves (seed 0, as ``in-process``).
A :class:`~genie_inr.mesh.NarrowBandMesher` of this tree and one of ``REF``'s
narrow-band mesh modules (``MODULES``: ``mesh/narrow_band.py``, ``band_store.py``, ``block_marching.py``
and those split out of ``narrow_band.py``, read with ``git show`` into a
temporary folder) share the editor's band store and basis; each round meshes every parameter
vector with one, then the other, so the machine's load hits both alike. Reports the medians of the
re-mesh (``RemeshStats.seconds_total``), the field pass and marching cubes per sequence, their
ratios, and whether the two meshes and grids are bit for bit the same (flying edges, as the editor).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import torch
from vtkmodules.vtkCommonCore import vtkSMPTools

from genie_inr.checkpoint import bundled_checkpoint, load_checkpoint
from genie_inr.mesh import NarrowBandMesher
from genie_inr.mesh.band_store import BandFeatureStore
from genie_inr.mesh.block_marching import use_vtk_threads
from genie_inr.view import MODE_RANGE, ShapeEditor
from genie_inr.view.strokes import MAX_MOVE

ROOT = Path(__file__).resolve().parents[1]
MODULES = ("block_grid", "block_classification", "band_store", "block_marching", "field_pass", "narrow_band")
"""The narrow band's mesh modules, each after those it imports; a ref older than the split lacks the first two and
``field_pass`` (its ``narrow_band`` held them)."""


def modules_at(ref: str, folder: Path) -> dict[str, ModuleType]:
    """Import ``REF``'s mesh modules (:data:`MODULES`, those it has) under private names."""
    loaded: dict[str, ModuleType] = {}
    for name in MODULES:
        shown = subprocess.run(
            ["git", "show", f"{ref}:src/genie_inr/mesh/{name}.py"], cwd=ROOT, capture_output=True, text=True
        )
        if shown.returncode != 0 and name != "narrow_band":
            continue  # not at REF: its narrow_band does not import it
        shown.check_returncode()
        text = shown.stdout
        for other in MODULES:
            text = text.replace(f"from genie_inr.mesh.{other} import", f"from ab_{other} import")
        path = folder / f"ab_{name}.py"
        path.write_text(text)
        spec = importlib.util.spec_from_file_location(f"ab_{name}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[f"ab_{name}"] = module
        spec.loader.exec_module(module)
        loaded[name] = module
    return loaded


def sequences(
    editor: ShapeEditor, moves: int = 20, sliders: int = 30, with_drag: bool = True
) -> dict[str, list[np.ndarray]]:
    """Return the parameter vectors of a handle drag and of random slider moves (the editor is left as it was)."""
    out: dict[str, list[np.ndarray]] = {}
    if with_drag:
        out["drag"] = drag_sequence(editor, moves)
    rng = np.random.default_rng(0)
    slider = []
    for _ in range(sliders):
        editor.set_mode(int(rng.integers(editor.num_modes)), float(rng.uniform(-MODE_RANGE, MODE_RANGE)))
        slider.append(editor.theta())
    editor.undo()
    out["slider"] = slider
    return out


def drag_sequence(editor: ShapeEditor, moves: int) -> list[np.ndarray]:
    """Return the parameter vectors of ``moves`` handle-drag events (the stroke is undone after)."""
    camera = np.array([0.6, 0.5, 2.4])  # EditorServer's initial camera
    V = editor.last_update.V
    p = editor.pick(camera, V[np.argmin(np.linalg.norm(V - camera, axis=1))] - camera)
    assert p is not None
    editor.begin_stroke(p)
    drag = []
    for i in range(1, moves + 1):
        editor.move_stroke(p + np.array([MAX_MOVE * i / moves, 0.0, 0.0]))
        drag.append(editor.theta())
    editor.undo()
    return drag


def twin(editor: ShapeEditor, before: dict[str, ModuleType]) -> Any:
    """Return ``REF``'s mesher on the editor's model, basis and band store (the same arrays, not copies)."""
    mine = editor.mesher
    other = before["narrow_band"].NarrowBandMesher(
        editor.checkpoint.model, mine.resolution, memory_budget=mine.memory_budget, marching_cubes="flying-edges"
    )
    other.set_basis(mine.basis)
    store = mine._store
    assert store is not None
    other._store = before["band_store"].BandFeatureStore(
        mine.num_blocks**3, store.blocks, store.nodes, store.full, store.projected
    )
    return other


def compare(meshers: dict[str, Any], thetas: list[np.ndarray], rounds: int) -> dict[str, Any]:
    """Mesh every theta with each mesher in turn, ``rounds`` times; return medians, ratios and sameness."""
    times: dict[str, dict[str, list[float]]] = {w: {"total": [], "field": [], "mc": []} for w in meshers}
    same = True
    for _ in range(rounds):
        for theta in thetas:
            out = {}
            for w, m in meshers.items():
                if w == "before":  # REF's flying edges ran sequentially; VTK's thread count is global
                    vtkSMPTools.Initialize(1)
                    use_vtk_threads.cache_clear()
                t0 = time.perf_counter()
                V, F = m.mesh(theta)
                wall = time.perf_counter() - t0
                s = m.last_stats
                times[w]["total"].append(wall)
                times[w]["field"].append(s.seconds_field)
                times[w]["mc"].append(s.seconds_marching_cubes)
                out[w] = (V, F, m._volume)
            (Va, Fa, ga), (Vb, Fb, gb) = out.values()
            same &= Va.shape == Vb.shape and bool(np.array_equal(Va, Vb) and np.array_equal(Fa, Fb))
            same &= bool(np.array_equal(ga, gb))
    med = {w: {k: 1000 * statistics.median(v) for k, v in t.items()} for w, t in times.items()}
    a, b = med
    return {
        "median_ms": med,
        "ratio_after_over_before": {k: med[b][k] / med[a][k] for k in med[a]},
        "bit_for_bit_same_meshes_and_grids": same,
        "meshes": len(thetas) * rounds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ref", required=True, help="git ref of the 'before' mesh modules")
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="torch threads (flying edges follows them)")
    parser.add_argument("--sequences", nargs="+", default=["drag", "slider"], choices=["drag", "slider"])
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as folder:
        before = modules_at(args.ref, Path(folder))
        t0 = time.perf_counter()
        editor = ShapeEditor(load_checkpoint(bundled_checkpoint("bunny")), args.resolution, 10, progress=False)
        record: dict[str, Any] = {
            "ref": args.ref,
            "resolution": args.resolution,
            "threads": args.threads,
            "startup_s": time.perf_counter() - t0,
            "band": editor.band.note,
            "load_before": os.getloadavg(),
        }
        assert isinstance(editor.mesher, NarrowBandMesher) and isinstance(editor.mesher._store, BandFeatureStore)
        meshers = {"before": twin(editor, before), "after": editor.mesher}
        for name, thetas in sequences(editor, with_drag="drag" in args.sequences).items():
            if name not in args.sequences:
                continue
            record[name] = compare(meshers, thetas, args.rounds)
            print(name, json.dumps(record[name]), flush=True)
        record["load_after"] = os.getloadavg()
    text = json.dumps(record, indent=2)
    print(text)
    if args.out is not None:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
