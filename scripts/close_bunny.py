"""Build the closed (hole-filled) bunny that fit metrics are measured against.

Run once, from the repository root, after ``pip install -e '.[dev]'``:

    python scripts/close_bunny.py

It reads the bundled open scan ``src/genie_inr/shapes/data/stanford-bunny.obj`` and fills its
five boundary loops (holes in the base) with MeshFix's hole filler (``pymeshfix``,
``MeshFix.fill_holes(refine=True)``). Only triangles and vertices inside the holes are added:
every original vertex and triangle is kept, nothing is moved. The result is watertight and is
written as ``stanford-bunny-closed.ply``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pymeshfix
import trimesh

DATA = Path(__file__).resolve().parents[1] / "src" / "genie_inr" / "shapes" / "data"


def main() -> None:
    scan = trimesh.load(DATA / "stanford-bunny.obj", force="mesh", process=False)
    fixer = pymeshfix.MeshFix(np.asarray(scan.vertices, dtype=np.float64), np.asarray(scan.faces))
    holes = fixer.n_boundaries
    fixer.fill_holes(refine=True)
    closed = trimesh.Trimesh(fixer.points, fixer.faces, process=False)
    if not closed.is_watertight or not closed.is_winding_consistent:
        raise SystemExit("hole filling did not give a watertight, consistently wound mesh")
    closed.export(DATA / "stanford-bunny-closed.ply")
    print(
        f"filled {holes} holes: {len(scan.vertices)} -> {len(closed.vertices)} vertices, "
        f"{len(scan.faces)} -> {len(closed.faces)} faces; volume {closed.volume:.6g}"
    )


if __name__ == "__main__":
    main()
