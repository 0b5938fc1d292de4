"""Benchmark: the ``quick`` preset's legacy and current schedules (``--schedule legacy|current``), side by side.

    python bench/fit_speed.py [--shapes bunny spot cow fandisk torus] [--seeds 0 1 2] [--threads 2]
        [--schedules legacy current] [--resolution 128] [--samples 30000] [--json out.json] [--set FIELD=VALUE ...]
    python bench/fit_speed.py --tables out.json

For each seed and shape (every shape with the first seed, then with the next), both schedules are fitted one
after the other, their order alternating from one pair to the next, so that a change in the machine's load
falls on both. With ``--json OUT`` the record (the command, the machine, every run with the load average
after it) is rewritten after every pair, ``"finished": false`` until the last, so an interrupted run keeps
what it finished; ``--tables OUT`` prints the tables of such a record again.
During each fit the model is copied at every held-out check (every ``--legacy-check-every`` steps for the
legacy schedule, which has no checks of its own; the current schedule's own checks), outside the timed
loop. Afterwards the copies are meshed at ``--resolution``^3 and measured against the reference surface
(point-to-surface CD and HD, ``--samples`` points per surface, :mod:`genie_inr.metrics`): the bundled bunny
scan against the closed bunny, as in ``bench/fit_quick_bunny.py``, every other shape against itself.

Reported per run: the fit's wall time (sampling excluded), the steps run, the final CD/HD (after the whole
budget, or the early stop), the fit time at the first copy with CD <= ``--target`` and, for the current
schedule, at the first copy with CD <= the legacy run's final CD of the same seed ("to legacy final").
Copies are measured in order until the first one within the target, so the times are those of the first
check at or after the crossing.

``--step-times`` instead times single training steps of the quick network, the forwards (eager, fused,
compiled) and batch sizes taking turns within each round, and reports the median milliseconds a step and
the compiled forward's first call (the compile).

Shapes: names of :func:`genie_inr.shapes.make_shape`, or ``spot``, ``cow`` and ``fandisk`` for the shared
meshes in ``../shared/data`` (``--shared-data``).
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from genie_inr.mesh import extract_mesh
from genie_inr.metrics import surface_distances
from genie_inr.model import LastLayerModel
from genie_inr.shapes import Shape, make_shape
from genie_inr.studies import machine_description
from genie_inr.training import fit_sdf, resolve_fit_config

SHARED_MESHES = ("spot", "cow", "fandisk")


@dataclass
class Run:
    """One fit and what was measured of it."""

    shape: str
    schedule: str
    seed: int
    threads: int
    seconds: float
    cpu_seconds: float
    steps: int
    stop_reason: str | None
    forward: str = "eager"
    final_chamfer: float = float("inf")
    final_hausdorff: float = float("inf")
    seconds_to_target: float | None = None
    cpu_to_target: float | None = None
    seconds_to_legacy_final: float | None = None
    cpu_to_legacy_final: float | None = None
    load_average: list[float] = field(default_factory=list)
    checks: list[dict[str, float]] = field(default_factory=list)


@dataclass
class Copy:
    """The model at one check, and the fit's wall and CPU seconds until then."""

    steps: int
    seconds: float
    cpu_seconds: float
    state: dict[str, torch.Tensor]


def shape_and_reference(name: str, shared: Path) -> tuple[Shape, Shape]:
    """Return the shape to fit and the surface its CD/HD are measured against."""
    if name == "bunny":
        return make_shape("bunny"), make_shape("bunny-closed")
    shape = make_shape(shared / f"{name}.obj") if name in SHARED_MESHES else make_shape(name)
    return shape, shape


def distances(model: LastLayerModel, reference: Shape, resolution: int, samples: int) -> tuple[float, float]:
    """Return (CD, HD) of head 0's mesh against the reference; inf where the head has no surface yet."""
    try:
        V, F = extract_mesh(model, resolution)
    except Exception:  # noqa: BLE001 - an early copy may have no zero level set on the grid
        return float("inf"), float("inf")
    d = surface_distances(reference.V, reference.F, V, F, samples, seed=0)
    return d.chamfer, d.hausdorff


def fit_once(shape: Shape, schedule: str, seed: int, threads: int, args: argparse.Namespace):
    """Fit one schedule; return the result and the copies of the model taken at its checks."""
    changes = dict(args.set) if schedule == "current" else {}
    config = resolve_fit_config("quick", overrides={"seed": seed, **changes}, schedule=schedule)
    if config.check_every == 0:
        config = replace(config, check_every=args.legacy_check_every)
    copies: list[Copy] = []

    def keep(steps: int, seconds: float, cpu_seconds: float, model: LastLayerModel) -> None:
        copies.append(Copy(steps, seconds, cpu_seconds, {k: v.detach().clone() for k, v in model.state_dict().items()}))

    torch.set_num_threads(threads)
    result = fit_sdf([shape], config, progress=False, on_check=keep)
    return result, copies


Cache = dict[int | str, tuple[float, float]]


def first_within(fitted, reference: Shape, bound: float, cache: Cache, args) -> tuple[float, float] | None:
    """Return (wall, CPU) seconds of the first copy with CD <= ``bound`` (measured in order, cached), or None.

    The fitted model itself (after any final solve) counts as the last copy, at the fit's own seconds.
    """
    result, copies = fitted
    probe = copy.deepcopy(result.model)
    for c in copies:
        if c.steps not in cache:
            probe.load_state_dict(c.state)
            cache[c.steps] = distances(probe, reference, args.resolution, args.samples)
        if cache[c.steps][0] <= bound:
            return c.seconds, c.cpu_seconds
    return (result.seconds, result.cpu_seconds) if cache["final"][0] <= bound else None


def measure(name: str, schedule: str, seed: int, threads: int, fitted, reference: Shape, args) -> tuple[Run, dict]:
    result, copies = fitted
    cd, hd = distances(result.model, reference, args.resolution, args.samples)
    run = Run(name, schedule, seed, threads, result.seconds, result.cpu_seconds, result.steps_run, result.stop_reason)
    run.forward, run.final_chamfer, run.final_hausdorff = result.forward, cd, hd
    cache: Cache = {"final": (cd, hd)}
    run.seconds_to_target, run.cpu_to_target = first_within(fitted, reference, args.target, cache, args) or (None, None)
    return run, cache


def step_times(args: argparse.Namespace) -> None:
    """Time training steps of each forward and batch size, taking turns; print medians (see the docstring)."""
    from genie_inr.distributed import ProcessGroup
    from genie_inr.model import build_model
    from genie_inr.training.last_layer_fit import ProjectedLastLayer
    from genie_inr.training.step_forward import step_forward

    torch.set_num_threads(args.threads[0])
    variants = {}
    for forward in args.forwards:
        for batch in args.batches:
            for last_layer in ("adam", "closed-form"):
                config = replace(resolve_fit_config("quick"), forward=forward, batch_size=batch, last_layer=last_layer)
                torch.manual_seed(0)
                model = build_model(config.architecture)
                step = step_forward(model, config, ProcessGroup(), torch.device("cpu"))
                projection = ProjectedLastLayer(model.final, 1e-8) if last_layer == "closed-form" else None
                optimizer = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=1e-5)
                x, y = torch.rand(batch, 3) * 2 - 1, torch.rand(batch, 1) * 0.1
                variants[(forward, batch, last_layer)] = (step, projection, optimizer, x, y)
    times: dict[tuple[str, int, str], list[float]] = {k: [] for k in variants}
    first: dict[tuple[str, int, str], float] = {}
    for r in range(args.rounds + 1):
        for key, (step, projection, optimizer, x, y) in variants.items():
            t0 = time.perf_counter()
            out = step.call(x)
            pred = out if projection is None else projection.sdf(out, y)
            loss = ((pred - y) ** 2).mean(0).sum()
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            elapsed = time.perf_counter() - t0
            if r:
                times[key].append(elapsed)
            else:
                first[key] = elapsed
    load = os.getloadavg()
    print(f"machine: {machine_description()}; {args.threads[0]} threads; load average {load[0]:.1f} {load[1]:.1f}")
    print(_row(["forward", "batch", "last layer", "median ms a step", "first step (s)", "what ran"]))
    print(_row(["---"] * 6))
    for key, values in times.items():
        ran = variants[key][0].description
        print(_row([key[0], str(key[1]), key[2], f"{1000 * statistics.median(values):.1f}", f"{first[key]:.1f}", ran]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", nargs="+", default=["bunny", *SHARED_MESHES, "torus"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--threads", type=int, nargs="+", default=[2], help="torch threads; several: each in turn")
    parser.add_argument("--schedules", nargs="+", default=["legacy", "current"], choices=["legacy", "current"])
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--samples", type=int, default=30_000)
    parser.add_argument("--target", type=float, default=0.003)
    parser.add_argument("--legacy-check-every", type=int, default=200)
    parser.add_argument(
        "--shared-data", type=Path, default=Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
    )
    parser.add_argument("--json", help="write the record here (see the docstring)")
    parser.add_argument("--tables", metavar="JSON", help="print the tables of a record written by --json, and exit")
    parser.add_argument(
        "--set",
        nargs="+",
        default=[],
        type=_setting,
        metavar="FIELD=VALUE",
        help="change FitConfig fields of the current schedule (to try alternatives), e.g. steps=2500",
    )
    parser.add_argument("--step-times", action="store_true", help="time single steps instead (see the docstring)")
    parser.add_argument("--forwards", nargs="+", default=["eager", "fused", "compiled"])
    parser.add_argument("--batches", type=int, nargs="+", default=[2048, 8192])
    parser.add_argument("--rounds", type=int, default=20)
    args = parser.parse_args()
    if args.step_times:
        step_times(args)
        return

    if args.tables:
        record = json.loads(Path(args.tables).read_text(encoding="utf-8"))
        print(f"{record['command']}\nmachine: {record['machine']}\n")
        print_tables([Run(**r) for r in record["runs"]], record["args"]["target"])
        return

    runs: list[Run] = []
    t_start = time.time()
    machine = f"{machine_description()}, python {platform.python_version()}"
    command = "python bench/fit_speed.py " + " ".join(sys.argv[1:])
    shapes = {name: shape_and_reference(name, args.shared_data) for name in args.shapes}
    for i, seed in enumerate(args.seeds):
        for j, name in enumerate(args.shapes):
            shape, reference = shapes[name]
            for threads in args.threads:
                order = args.schedules if (i + j) % 2 == 0 else args.schedules[::-1]
                fitted = {s: fit_once(shape, s, seed, threads, args) for s in order}
                measured = {s: measure(name, s, seed, threads, fitted[s], reference, args) for s in order}
                if "legacy" in measured and "current" in measured:
                    run, cache = measured["current"]
                    bound = measured["legacy"][0].final_chamfer
                    reached = first_within(fitted["current"], reference, bound, cache, args)
                    run.seconds_to_legacy_final, run.cpu_to_legacy_final = reached or (None, None)
                for s in order:
                    run, cache = measured[s]
                    run.load_average = list(os.getloadavg())
                    run.checks = [
                        {
                            "steps": c.steps,
                            "seconds": c.seconds,
                            "cpu_seconds": c.cpu_seconds,
                            "chamfer": cache[c.steps][0],
                        }
                        for c in fitted[s][1]
                        if c.steps in cache
                    ]
                    runs.append(run)
                    print(json.dumps({k: v for k, v in asdict(run).items() if k != "checks"}), flush=True)
                if args.json:
                    write_record(args.json, command, machine, args, runs, finished=False)

    load = os.getloadavg()
    print(f"\nmachine: {machine}; load average at the end {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}; ")
    print(
        f"{(time.time() - t_start) / 60:.0f} min in all; mesh {args.resolution}^3, {args.samples:,} points a surface\n"
    )
    print_tables(runs, args.target)
    if args.json:
        write_record(args.json, command, machine, args, runs, finished=True)


def write_record(path: str, command: str, machine: str, args: argparse.Namespace, runs: list[Run], finished: bool):
    """Write the benchmark's record to ``path`` (atomically: a temporary file, then renamed)."""
    record = {
        "command": command,
        "machine": machine,
        "finished": finished,
        "load_average": os.getloadavg(),
        "args": vars(args) | {"shared_data": str(args.shared_data)},
        "runs": [asdict(r) for r in runs],
    }
    tmp = Path(path + ".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


def _setting(text: str) -> tuple[str, object]:
    """Parse FIELD=VALUE, the value as a number where it reads as one."""
    name, _, value = text.partition("=")
    for kind in (int, float):
        try:
            return name, kind(value)
        except ValueError:
            pass
    return name, value


def _fmt(x: float | None, spec: str) -> str:
    return "—" if x is None or not np.isfinite(x) else format(x, spec)


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def print_tables(runs: list[Run], target: float) -> None:
    """Print every run, then per shape the medians over seeds and the ratios the issue asks for."""
    head = ["shape", "schedule", "seed", "threads", "fit s (CPU s)", "steps", "final CD", "final HD"]
    print(_row([*head, f"to CD ≤ {target:g}: s (CPU s)", "to legacy final: s (CPU s)"]))
    print(_row(["---"] * (len(head) + 2)))
    for r in runs:
        cells = [r.shape, r.schedule, str(r.seed), str(r.threads), _pair(r.seconds, r.cpu_seconds), str(r.steps)]
        cells += [_fmt(r.final_chamfer, ".5f"), _fmt(r.final_hausdorff, ".4f")]
        cells += [_pair(r.seconds_to_target, r.cpu_to_target), _pair(r.seconds_to_legacy_final, r.cpu_to_legacy_final)]
        print(_row(cells))
    print()
    head = ["shape", "threads", "seeds", "legacy fit: s (CPU s)", "current to legacy final: s (CPU s)"]
    print(_row([*head, "ratio wall (CPU)", "legacy CD / HD", "current CD / HD"]))
    print(_row(["---"] * (len(head) + 3)))
    med = statistics.median
    for shape in dict.fromkeys(r.shape for r in runs):
        for threads in dict.fromkeys(r.threads for r in runs):
            legacy = {r.seed: r for r in runs if (r.shape, r.threads, r.schedule) == (shape, threads, "legacy")}
            current = {r.seed: r for r in runs if (r.shape, r.threads, r.schedule) == (shape, threads, "current")}
            seeds = sorted(set(legacy) & set(current))
            if not seeds:
                continue
            wall = [_or_inf(current[s].seconds_to_legacy_final) for s in seeds]
            cpu = [_or_inf(current[s].cpu_to_legacy_final) for s in seeds]
            cells = [shape, str(threads), str(len(seeds))]
            cells.append(_pair(med(legacy[s].seconds for s in seeds), med(legacy[s].cpu_seconds for s in seeds)))
            cells.append(_pair(med(wall), med(cpu)))
            ratio_wall = med(t / legacy[s].seconds for t, s in zip(wall, seeds, strict=True))
            ratio_cpu = med(t / legacy[s].cpu_seconds for t, s in zip(cpu, seeds, strict=True))
            cells.append(f"{_fmt(ratio_wall, '.2f')} ({_fmt(ratio_cpu, '.2f')})")
            for runs_of in (legacy, current):
                cd, hd = med(runs_of[s].final_chamfer for s in seeds), med(runs_of[s].final_hausdorff for s in seeds)
                cells.append(f"{cd:.5f} / {hd:.4f}")
            print(_row(cells))


def _pair(wall: float | None, cpu: float | None) -> str:
    return "—" if wall is None or cpu is None or not np.isfinite(wall) else f"{wall:.1f} ({cpu:.1f})"


def _or_inf(x: float | None) -> float:
    return float("inf") if x is None else x


if __name__ == "__main__":
    main()
