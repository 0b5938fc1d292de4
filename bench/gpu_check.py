"""The GPU check behind bench/gpu_check.sh: paper-scale fit, Gram at 10^7, edits, Table 4, slider latency.

    python bench/gpu_check.py --out DIR [--budget 570] [--smoke]

Writes DIR/gpu_check.json (every number, the device's name, torch's version) and DIR/gpu_check.md (a table
for docs/benchmarks.md). ``--smoke`` runs every step at toy sizes on whatever device there is, to check the
script on a CPU. Each step is timed as a user feels it (CUDA synchronized); a step that fails records its
error and the next one runs.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time
import traceback
from pathlib import Path

import numpy as np
import torch

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.edit import EditSession, mode_parameters, mode_target
from genie_inr.gram import sampled_gram
from genie_inr.mesh import NarrowBandMesher, extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import head_parameters
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import make_shape
from genie_inr.training import fit_sdf, resolve_fit_config


def synchronized() -> float:
    if torch.cuda.is_available():
        torch.cuda.synchronize()
    return time.perf_counter()


def step_fit(ctx: dict) -> dict:
    shape = make_shape("bunny")
    overrides = {"steps": 50} if ctx["smoke"] else {}
    config = resolve_fit_config("test" if ctx["smoke"] else "paper", "siren", overrides)
    t0 = synchronized()
    result = fit_sdf([shape], config, device=ctx["device"], progress=False)
    seconds = synchronized() - t0
    model = result.model.eval()
    ctx["model"] = model
    save_checkpoint(ctx["out"] / "bunny-paper.safetensors", Checkpoint(model.cpu(), shape.normalization, ["bunny"]))
    model.to(ctx["device"])
    R = 64 if ctx["smoke"] else 256
    V, F = extract_mesh(model, R)
    closed = make_shape("bunny-closed")
    cd = surface_distances(closed.V, closed.F, V, F, n=100_000, seed=0).chamfer
    return {
        "preset": "test" if ctx["smoke"] else "paper",
        "steps": config.steps,
        "batch_size": config.batch_size,
        "seconds_fit": seconds,
        "seconds_per_step": seconds / config.steps,
        "final_loss": result.final_loss,
        "chamfer_to_closed_scan": cd,
        "resolution": R,
    }


def step_gram(ctx: dict) -> dict:
    n = 200_000 if ctx["smoke"] else 10_000_000
    model = ctx["model"]
    shape, dist = make_shape("bunny"), parse_distribution("volumetric")
    sampled_gram(model, shape, dist, 65_536, seed=1, progress=False)  # warm-up (kernels, allocator)
    t0 = synchronized()
    gram = sampled_gram(model, shape, dist, n, seed=0, progress=False)
    seconds = synchronized() - t0
    return {
        "n": n,
        "seconds": seconds,
        "points_per_second": n / seconds,
        "seconds_features": gram.seconds_features,
        "seconds_gram": gram.seconds_gram,
    }


def step_edit(ctx: dict) -> dict:
    model = ctx["model"]
    X = sample_points(make_shape("bunny"), parse_distribution("volumetric"), 100_000, seed=0)
    t0 = synchronized()
    session = EditSession(model, X)
    y = mode_target(session.H, session.modes, {1: 0.01, 3: -0.008})
    result = session.solve(y, head=0)
    cold = synchronized() - t0
    warm = []
    for _ in range(20):
        t = time.perf_counter()
        session.solve(y, head=0)
        warm.append(time.perf_counter() - t)
    ctx["session"] = session
    return {
        "n": len(X),
        "seconds_cold": cold,
        "seconds_warm_median": statistics.median(warm),
        "eta": result.diagnostics.eta,
        "seconds_features": result.diagnostics.seconds_features,
    }


def step_compare(ctx: dict) -> dict:
    remaining = ctx["deadline"] - time.perf_counter()
    full = remaining > 300 and not ctx["smoke"]
    command = [
        sys.executable,
        "-m",
        "genie_inr",
        "study",
        "compare",
        "ear-models",
        "--out",
        str(ctx["out"] / "compare"),
        "--device",
        str(ctx["device"]),
    ]
    if not full:
        command += ["--fit-steps", "200" if ctx["smoke"] else "3000", "--n", "20000" if ctx["smoke"] else "50000"]
    if ctx["smoke"]:
        command += ["--methods", "genie,bs-last"]  # the script's check, not a measurement
    t0 = time.perf_counter()
    proc = subprocess.run(command, capture_output=True, text=True, timeout=max(60.0, remaining - 90.0))
    seconds = time.perf_counter() - t0
    results = ctx["out"] / "compare" / "results.json"
    summary = json.loads(results.read_text()) if results.exists() else None
    return {
        "command": " ".join(command[2:]),
        "returncode": proc.returncode,
        "seconds": seconds,
        "stderr_tail": proc.stderr[-500:],
        "averages": (summary or {}).get("averages"),
    }


def step_sliders(ctx: dict) -> dict:
    model, session = ctx["model"], ctx["session"]
    R = 64 if ctx["smoke"] else 256
    t0 = synchronized()
    mesher = NarrowBandMesher(model, R, memory_budget=8 * 2**30)
    theta = head_parameters(model, 0)
    mesher.mesh(theta)
    start = synchronized() - t0
    rng = np.random.default_rng(0)
    times, network = [], 0
    for _ in range(30):
        k, a = int(rng.integers(0, 10)), float(rng.uniform(-0.05, 0.05))
        t = synchronized()
        mesher.mesh(theta + mode_parameters(session.modes, {k: a}))
        times.append(synchronized() - t)
        stats = mesher.last_stats
        network += int(bool(stats and stats.seconds_network > 0))
    times_ms = np.array(times) * 1e3
    return {
        "resolution": R,
        "seconds_start": start,
        "median_ms": float(np.median(times_ms)),
        "p90_ms": float(np.percentile(times_ms, 90)),
        "max_ms": float(times_ms.max()),
        "moves_needing_the_network": network,
        "moves": len(times),
        "cache_device": str(mesher.cache_device),
    }


STEPS = {"fit": step_fit, "gram": step_gram, "edit": step_edit, "compare": step_compare, "sliders": step_sliders}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--budget", type=float, default=570.0, help="seconds for all steps (default 570)")
    parser.add_argument("--smoke", action="store_true", help="toy sizes, any device: checks the script")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device.type != "cuda" and not args.smoke:
        sys.exit("bench/gpu_check.py: no CUDA device (use --smoke to check the script on a CPU)")
    ctx = {"out": out, "device": device, "smoke": args.smoke, "deadline": time.perf_counter() + args.budget}
    report = {
        "device": torch.cuda.get_device_name(0) if device.type == "cuda" else platform.processor() or "cpu",
        "torch": torch.__version__,
        "smoke": args.smoke,
        "steps": {},
    }
    order = ["fit", "gram", "edit", "sliders", "compare"]  # compare last: it takes what time is left
    for name in order:
        t0 = time.perf_counter()
        try:
            report["steps"][name] = STEPS[name](ctx)
        except Exception as exc:  # noqa: BLE001 - a failed step is recorded, the next one runs
            report["steps"][name] = {
                "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc()[-1500:],
            }
        report["steps"][name]["wall_seconds"] = time.perf_counter() - t0
        (out / "gpu_check.json").write_text(json.dumps(report, indent=2, default=str))
        print(f"{name}: {json.dumps(report['steps'][name], default=str)[:300]}", flush=True)
    (out / "gpu_check.md").write_text(markdown(report))


def markdown(report: dict) -> str:
    s = report["steps"]
    rows = [
        f"GPU check on {report['device']} (torch {report['torch']}{', smoke sizes' if report['smoke'] else ''})",
        "",
        "| step | result |",
        "| --- | --- |",
    ]
    for name, r in s.items():
        if "error" in r:
            rows.append(f"| {name} | failed: {r['error'][:200]} |")
            continue
        text = {
            "fit": lambda r: (
                f"{r['preset']} preset, {r['steps']} steps at batch {r['batch_size']}: {r['seconds_fit']:.0f} s "
                f"({1e3 * r['seconds_per_step']:.1f} ms/step), "
                f"CD {r['chamfer_to_closed_scan']:.4f} at {r['resolution']}^3"
            ),
            "gram": lambda r: f"N = {r['n']:,}: {r['seconds']:.2f} s ({r['points_per_second'] / 1e6:.1f} M points/s)",
            "edit": lambda r: (
                f"N = {r['n']:,}: cold {1e3 * r['seconds_cold']:.0f} ms, warm {1e3 * r['seconds_warm_median']:.2f} ms"
            ),
            "compare": lambda r: f"`{r['command']}`: exit {r['returncode']} in {r['seconds']:.0f} s",
            "sliders": lambda r: (
                f"{r['resolution']}^3, 30 random moves: median {r['median_ms']:.0f} ms, p90 {r['p90_ms']:.0f} ms, "
                f"max {r['max_ms']:.0f} ms, {r['moves_needing_the_network']} needed the network; "
                f"start {r['seconds_start']:.1f} s"
            ),
        }[name](r)
        rows.append(f"| {name} | {text} |")
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    main()
