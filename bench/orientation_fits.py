"""Benchmark: reversed and mixed-orientation meshes fit to the same Chamfer distance as the originals.

    python bench/orientation_fits.py [--data ../shared/data] [--preset test] [--out FILE.json]

For each of the shared meshes (bunny, spot, cow, fandisk) three files are written: the original, the same
triangles all reversed, and a copy with a random half of its triangles reversed (seed 0). Each is fitted
with ``genie-inr fit FILE --preset test`` as a user would run it (the whole command, in a subprocess), and
the fit report's Chamfer and Hausdorff distances (96^3 mesh, 20,000 points, to the *original* surface, as
the report measures against the oriented input) are collected with what the command said of the
orientation. The variants of one mesh run one after another, so they share the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from genie_inr.checkpoint import load_checkpoint
from genie_inr.shapes import load_mesh, save_mesh

MESHES = ("stanford-bunny", "spot", "cow", "fandisk")


def _variants(V: np.ndarray, F: np.ndarray) -> dict[str, np.ndarray]:
    mixed = F.copy()
    half = np.random.default_rng(0).random(len(F)) < 0.5
    mixed[half] = mixed[half][:, ::-1]
    return {"original": F, "reversed": F[:, ::-1].copy(), "mixed": mixed}


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as handle:
            return next(line.split(":", 1)[1].strip() for line in handle if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="../shared/data")
    parser.add_argument("--preset", default="test")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name in MESHES:
            V, F = load_mesh(Path(args.data) / f"{name}.obj")
            for variant, faces in _variants(V, F).items():
                mesh = Path(scratch) / f"{name}-{variant}.ply"
                model = Path(scratch) / f"{name}-{variant}.safetensors"
                save_mesh(mesh, V, faces)
                t0 = time.perf_counter()
                run = subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "genie_inr",
                        "fit",
                        str(mesh),
                        "-o",
                        str(model),
                        "--preset",
                        args.preset,
                        "--no-progress",
                    ],
                    capture_output=True,
                    text=True,
                    check=False,
                )
                seconds = time.perf_counter() - t0
                report = load_checkpoint(model).training["report"] if model.exists() else None
                head = report["heads"][0] if report else {}
                said = [line for line in run.stderr.splitlines() if "orientation" in line]
                rows.append(
                    {
                        "mesh": name,
                        "variant": variant,
                        "exit": run.returncode,
                        "seconds": round(seconds, 1),
                        "chamfer": head.get("chamfer"),
                        "hausdorff": head.get("hausdorff"),
                        "orientation_line": said[0].split(": ", 2)[-1] if said else None,
                        "load_average": os.getloadavg()[0],
                    }
                )
                print(json.dumps(rows[-1]), flush=True)
    for name in MESHES:
        base = next(r for r in rows if r["mesh"] == name and r["variant"] == "original")
        for r in rows:
            if r["mesh"] == name and base["chamfer"]:
                r["chamfer_ratio"] = None if r["chamfer"] is None else r["chamfer"] / base["chamfer"]
    result = {"machine": _cpu_model(), "cores": os.cpu_count(), "command": " ".join(sys.argv), "rows": rows}
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
