"""Edit methods compared (paper Sec. 4.6, Table 4): GENIE, BS-L, GD-SDF, GD-BS (last, all) on the same targets."""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import sys
from pathlib import Path

import torch

from genie_inr.baselines import EDIT_METHODS
from genie_inr.checkpoint import load_checkpoint
from genie_inr.cli.arguments import resolution, resolve_device
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_memory, require_study_memory, surface_samples_bytes
from genie_inr.demo import bundled_bunny_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.io import check_output_folder, write_json
from genie_inr.shapes import Shape, make_shape
from genie_inr.studies import (
    ComparisonConfig,
    ComparisonResult,
    ModelTargets,
    compare_methods,
    ear_edit_models,
    ear_edit_targets,
    write_comparison_report,
)

#: ``--targets ear-edits``: the six bunny shapes of Table 4 (needs a model of the closed bunny).
EAR_EDITS = "ear-edits"
#: MODEL ``ear-models``: the span-enriched ear-lift and ear-pull models, each edited toward its own targets.
EAR_MODELS = "ear-models"
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")


HELP = "every edit method (GENIE and the baselines) on every target, timed side by side (Table 4)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "model",
        metavar="MODEL",
        help=f"checkpoint to edit, 'bunny' for the bundled quick bunny fit, or '{EAR_MODELS}': the ear-lift and "
        "ear-pull multi-head models of the external-edit study, fitted once into --models-dir, each edited toward "
        "its own three Table 4 targets",
    )
    p.add_argument(
        "--targets",
        nargs="+",
        metavar="DIR|MESH",
        help=f"target meshes, folders of meshes, or '{EAR_EDITS}' (the six bunny ear edits of Table 4); "
        f"implied by {EAR_MODELS}",
    )
    p.add_argument(
        "--models-dir",
        metavar="DIR",
        help=f"where {EAR_MODELS} keeps its checkpoints (default OUT/models; reused when there)",
    )
    p.add_argument(
        "--fit-steps", type=int, default=1500, help=f"Adam steps of each {EAR_MODELS} fit (default %(default)s)"
    )
    p.add_argument(
        "--methods",
        default=",".join(EDIT_METHODS),
        help="comma-separated subset of %(default)s",
    )
    p.add_argument("--out", default="genie-study-compare", metavar="DIR", help="output folder (default %(default)s)")
    p.add_argument("--head", type=int, default=0, help="head to edit (default 0)")
    p.add_argument("--samples", type=int, default=50_000, help="N shared sample points (default %(default)s)")
    p.add_argument("--surface-points", type=int, default=4_000, help="M for boundary sensitivity (default %(default)s)")
    p.add_argument("--steps", type=int, default=400, help="Adam steps of the gradient methods (default %(default)s)")
    p.add_argument("--resolution", type=resolution, default=128, help="mesh grid per axis (default %(default)s)")
    p.add_argument("--metric-samples", type=int, default=100_000, help="points per surface for CD/HD")
    p.add_argument("--device", default="cpu", help="cpu, cuda or auto (default cpu)")
    p.add_argument("--seed", type=int, default=0, help="seed of samples and metrics (default 0)")
    declare_paths(p, inputs=("model", "targets"), folders=("out", "models_dir"))


def _target_files(items: list[str]) -> list[Path]:
    files: list[Path] = []
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = sorted(f for f in path.iterdir() if f.suffix.lower() in MESH_SUFFIXES)
            if not found:
                raise GenieInputError(f"no mesh files ({', '.join(MESH_SUFFIXES)}) in folder {path}")
            files += found
        elif path.is_file():
            files.append(path)
        else:
            raise GenieInputError(f"target not found: {item}")
    return files


def machine_description(device: torch.device) -> str:
    """Return a one-line description of this machine and the torch device."""
    cpu = platform.processor() or platform.machine()
    text = f"{platform.system()} {cpu}, {os.cpu_count()} logical cores, torch {torch.__version__}"
    if device.type == "cuda":
        text += f", {torch.cuda.get_device_name(device)}"
    return text


def run(args: argparse.Namespace) -> None:
    out = check_output_folder(args.out)
    require_study_memory(None, args.samples, args.resolution)
    require_memory(surface_samples_bytes(args.metric_samples), f"--metric-samples {args.metric_samples}")
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    config = ComparisonConfig(
        methods=methods,
        edit_samples=args.samples,
        surface_points=args.surface_points,
        steps=args.steps,
        resolution=args.resolution,
        metric_samples=args.metric_samples,
        head=args.head,
        seed=args.seed,
    )
    device = resolve_device(args.device)
    if args.model == EAR_MODELS:
        if args.targets not in (None, [EAR_EDITS]):
            raise GenieInputError(f"{EAR_MODELS} is edited toward its own targets: leave out --targets")
        if args.head != 0:
            raise GenieInputError(f"{EAR_MODELS} edits head 0 (each sequence's first pose); leave out --head")
        if args.fit_steps < 1:
            raise GenieInputError(f"--fit-steps must be positive, got {args.fit_steps}")
        folder = Path(args.models_dir) if args.models_dir else out / "models"
        if folder.exists() and not folder.is_dir():
            raise GenieInputError(f"models folder exists and is not a folder: {folder}")
    elif not args.targets:
        raise GenieInputError("give --targets (meshes, folders, or 'ear-edits')")
    else:
        source = bundled_bunny_checkpoint() if args.model == "bunny" else Path(args.model)
        if not Path(source).is_file():
            raise GenieInputError(f"model checkpoint not found: {args.model}")
        ckpt = load_checkpoint(source, device=device)
        if not 0 <= args.head < ckpt.model.num_heads:
            raise GenieInputError(f"head {args.head} out of range: the model has {ckpt.model.num_heads} heads")
        targets: list[Shape] = []
        if EAR_EDITS in args.targets:
            targets += ear_edit_targets(make_shape("bunny-closed"))
        targets += [
            make_shape(f, ckpt.normalization) for f in _target_files([t for t in args.targets if t != EAR_EDITS])
        ]
        names = [t.name for t in targets]
        if len(set(names)) != len(names):
            raise GenieInputError(f"target names must be distinct, got {', '.join(names)}")
        groups = [ModelTargets(Path(args.model).name, ckpt.model, targets)]
    models: list[dict[str, object]] = []
    created = not out.exists()
    out.mkdir(exist_ok=True)
    if args.model == EAR_MODELS:
        made_folder = not folder.exists()
        try:
            ear = ear_edit_models(
                make_shape("bunny-closed"), folder, steps=args.fit_steps, seed=args.seed, device=str(device)
            )
        except GenieInputError:  # a conflicting checkpoint: leave no empty folders behind (rmdir removes only those)
            for made, path in ((made_folder, folder), (created, out)):
                if made and path.is_dir() and not any(path.iterdir()):
                    path.rmdir()
            raise
        groups = [
            ModelTargets(f"{m.name} ({m.checkpoint.model.num_heads} heads)", m.checkpoint.model, m.targets) for m in ear
        ]
        models = [
            {"name": g.name, "path": str(m.path), "fit_seconds": m.fit_seconds, "training": m.checkpoint.training}
            for g, m in zip(groups, ear, strict=True)
        ]
    command = "genie-inr " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "genie-inr study"
    machine = machine_description(device)

    def save(result: ComparisonResult) -> Path:
        record = {"command": command, "machine": machine, "models": models, **result.to_dict()}
        write_json(out / "results.json", record)
        return write_comparison_report(out / "report.md", result, command, machine)

    result = compare_methods(groups, config, out, on_target=save)  # partial results after each target
    report = save(result)
    for method, a in result.averages().items():
        print(f"{method:12s} {a['seconds']:9.4f} s  CD {a['chamfer']:.4f}  HD {a['hausdorff']:.4f}")
    print(f"wrote {report}, results.json and {result.figure} in {out} ({result.seconds:.0f} s)")
