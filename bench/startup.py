"""Benchmark: how soon ``genie-inr`` prints its help, refuses bad input, and meshes the bundled model.

    python bench/startup.py [--runs 5] [--resolution 32] [--top 12] [--out docs/benchmarks/startup.json]

Every case is a fresh process, ``python -m genie_inr ...`` (wall time from the parent and CPU time of the
child, median of ``--runs``, the cases interleaved run by run), beside a bare ``python -c pass`` and a bare
``python -c "import torch"`` in the same run: ``--help``, a subcommand's ``--help``, ``--version``, an
argument error (``fit sphere --lr nan``), a bad path (``mesh missing.safetensors``) and ``mesh bunny`` at
``--resolution``. Then ``python -X importtime`` of ``--help`` and of the mesh: the imports with the largest
cumulative time, and which heavy modules each imported at all.

Every run records the load average before and after: on a shared machine timings move with the other jobs.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import Any

HEAVY = ("torch", "trimesh", "scipy", "skimage", "matplotlib", "viser", "pyvista", "vtk")
DEFAULT_OUT = Path(__file__).resolve().parent.parent / "docs" / "benchmarks" / "startup.json"


def cases(resolution: int) -> list[tuple[str, list[str], int]]:
    """Return (name, arguments after ``python``, expected exit code) of every case."""
    cli = ["-m", "genie_inr"]
    return [
        ("python -c pass", ["-c", "pass"], 0),
        ('python -c "import torch"', ["-c", "import torch"], 0),
        ("genie-inr --help", [*cli, "--help"], 0),
        ("genie-inr mesh --help", [*cli, "mesh", "--help"], 0),
        ("genie-inr --version", [*cli, "--version"], 0),
        (
            "genie-inr fit sphere --lr nan (argument error)",
            [*cli, "fit", "sphere", "-o", "m.safetensors", "--lr", "nan"],
            2,
        ),
        ("genie-inr mesh missing.safetensors (bad path)", [*cli, "mesh", "missing.safetensors", "-o", "out.ply"], 2),
        (
            f"genie-inr mesh bunny --resolution {resolution}",
            [*cli, "mesh", "bunny", "-o", "bunny.ply", "--resolution", str(resolution)],
            0,
        ),
    ]


def timed_run(args: list[str], cwd: Path) -> tuple[float, float, int]:
    """Return the wall seconds, the child's CPU seconds and the exit code of ``python ARGS``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.returncode


def import_times(args: list[str], cwd: Path, top: int) -> dict[str, Any]:
    """Return the ``-X importtime`` summary of ``python ARGS``: the top cumulative imports and the heavy ones."""
    done = subprocess.run([sys.executable, "-X", "importtime", *args], cwd=cwd, capture_output=True, text=True)
    rows = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "imported package" in line:
            continue
        self_us, cumulative_us, name = line[len("import time:") :].split("|")
        module = name[1:].rstrip()  # two spaces of indentation per level of nesting
        rows.append({"module": module, "self_ms": int(self_us) / 1e3, "cumulative_ms": int(cumulative_us) / 1e3})
    top_level = [r for r in rows if not r["module"].startswith(" ")]
    return {
        "total_ms": sum(r["cumulative_ms"] for r in top_level),
        "modules": len(rows),
        "heavy_imported": sorted({r["module"].strip().split(".")[0] for r in rows} & set(HEAVY)),
        "top_cumulative": sorted(rows, key=lambda r: -r["cumulative_ms"])[:top],
    }


def machine() -> dict[str, Any]:
    """Return the CPU model, the cores this process may use, the Python and torch versions."""
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": model or platform.processor(),
        "usable_cores": len(os.sched_getaffinity(0)),
        "python": platform.python_version(),
        "torch": metadata.version("torch"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of every case (default %(default)s)")
    parser.add_argument("--resolution", type=int, default=32, help="grid of the mesh case (default %(default)s)")
    parser.add_argument("--top", type=int, default=12, help="imports listed per -X importtime (default %(default)s)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON to write (default %(default)s)")
    args = parser.parse_args()

    load_before = os.getloadavg()
    table = cases(args.resolution)
    walls: dict[str, list[float]] = {name: [] for name, _, _ in table}
    cpus: dict[str, list[float]] = {name: [] for name, _, _ in table}
    with tempfile.TemporaryDirectory(prefix="genie-startup-") as folder:
        cwd = Path(folder)
        for _ in range(args.runs):
            for name, command, expected in table:
                wall, cpu, code = timed_run(command, cwd)
                if code != expected:
                    raise SystemExit(f"{name}: exit code {code}, expected {expected}")
                walls[name].append(wall)
                cpus[name].append(cpu)
        help_imports = import_times(["-m", "genie_inr", "--help"], cwd, args.top)
        mesh_imports = import_times(table[-1][1], cwd, args.top)
    load_after = os.getloadavg()

    torch_wall = statistics.median(walls['python -c "import torch"'])
    rows = [
        {
            "case": name,
            "command": "python " + " ".join(command),
            "median_wall_s": statistics.median(walls[name]),
            "wall_s": walls[name],
            "median_cpu_s": statistics.median(cpus[name]),
            "wall_over_import_torch": statistics.median(walls[name]) / torch_wall,
        }
        for name, command, _ in table
    ]
    result = {
        "command": "python bench/startup.py " + " ".join(sys.argv[1:]),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "machine": machine(),
        "load_average_before": load_before,
        "load_average_after": load_after,
        "runs": args.runs,
        "cases": rows,
        "importtime": {"genie-inr --help": help_imports, table[-1][0]: mesh_imports},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")

    info = result["machine"]
    print(f"{info['cpu']}, {info['usable_cores']} usable cores, Python {info['python']}, torch {info['torch']}")
    print(f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after; median of {args.runs} runs\n")
    print("| case | median wall (s) | median CPU (s) | wall / import torch |\n| --- | --- | --- | --- |")
    for r in rows:
        print(
            f"| {r['case']} | {r['median_wall_s']:.3f} | {r['median_cpu_s']:.3f} | {r['wall_over_import_torch']:.2f} |"
        )
    for name, summary in result["importtime"].items():
        heavy = ", ".join(summary["heavy_imported"]) or "none"
        print(f"\n-X importtime of {name}: {summary['modules']} modules, heavy: {heavy}")
        for r in summary["top_cumulative"]:
            print(f"  {r['cumulative_ms']:9.1f} ms  {r['module']}")
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
