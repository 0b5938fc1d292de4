"""Edit methods compared (paper Sec. 4.6, Table 4): GENIE, BS-L, GD-SDF, GD-BS (last, all) on the same targets."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from genie_inr.checkpoint import model_path
from genie_inr.cli.arguments import (
    add_config_argument,
    add_config_option,
    add_device_option,
    add_head_option,
    add_out_folder_option,
    add_seed_option,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.memory_estimate import require_memory, require_study_memory
from genie_inr.configs import StudyCompareConfig
from genie_inr.configs.study_compare_config import EAR_EDITS, EAR_MODELS
from genie_inr.errors import GenieInputError
from genie_inr.io import require_regular_file
from genie_inr.metrics.sample_memory import surface_samples_bytes
from genie_inr.studies import ComparisonConfig

if TYPE_CHECKING:
    from genie_inr.shapes import Shape
    from genie_inr.studies import ComparisonResult

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")


HELP = "every edit method (GENIE and the baselines) on every target, timed side by side (Table 4)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_argument(p, StudyCompareConfig, "model", metavar="MODEL")
    add_config_option(p, "--targets", StudyCompareConfig, "targets", nargs="+", metavar="DIR|MESH")
    add_config_option(p, "--models-dir", StudyCompareConfig, "models_dir", "OUT/models", metavar="DIR")
    add_config_option(p, "--fit-steps", StudyCompareConfig, "fit_steps", type=int)
    add_config_option(p, "--methods", StudyCompareConfig, "methods")
    add_out_folder_option(p, StudyCompareConfig)
    add_head_option(p, StudyCompareConfig)
    add_config_option(p, "--n", ComparisonConfig, "edit_samples", type=int)
    add_config_option(p, "--surface-points", ComparisonConfig, "surface_points", type=int)
    add_config_option(p, "--steps", ComparisonConfig, "steps", type=int)
    add_config_option(p, "--resolution", ComparisonConfig, "resolution", type=resolution)
    add_config_option(p, "--metric-samples", ComparisonConfig, "metric_samples", type=int)
    add_device_option(p, StudyCompareConfig)
    add_seed_option(p, StudyCompareConfig)
    declare_paths(p, inputs=("model", "targets"), folders=("out", "models_dir"))


def parse_target_files(items: list[str]) -> list[Path]:
    files: list[Path] = []
    for item in items:
        path = require_regular_file(item, "target", folder_ok=True)
        if path.is_dir():
            found = sorted(f for f in path.iterdir() if f.suffix.lower() in MESH_SUFFIXES)
            if not found:
                raise GenieInputError(f"no mesh files ({', '.join(MESH_SUFFIXES)}) in folder {path}")
            files += found
        else:
            files.append(path)
    return files


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import load_checkpoint
    from genie_inr.io import check_output_folder, staged_output_folder, write_json
    from genie_inr.shapes import make_shape
    from genie_inr.studies import (
        ModelTargets,
        compare_methods,
        ear_edit_models,
        ear_edit_targets,
        run_record,
        write_comparison_report,
    )

    out = check_output_folder(args.out)
    require_study_memory(None, args.n, args.resolution)
    require_memory(surface_samples_bytes(args.metric_samples), f"--metric-samples {args.metric_samples}")
    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    config = ComparisonConfig(
        methods=methods,
        edit_samples=args.n,
        surface_points=args.surface_points,
        steps=args.steps,
        resolution=args.resolution,
        metric_samples=args.metric_samples,
        head=args.head,
        seed=args.seed,
    )
    device = args.device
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
        source = model_path(args.model)
        if not Path(source).is_file():
            raise GenieInputError(f"model checkpoint not found: {args.model}")
        ckpt = load_checkpoint(source, device=device)
        if not 0 <= args.head < ckpt.model.num_heads:
            raise GenieInputError(f"head {args.head} out of range: the model has {ckpt.model.num_heads} heads")
        targets: list[Shape] = []
        if EAR_EDITS in args.targets:
            targets += ear_edit_targets(make_shape("bunny-closed"))
        targets += [
            make_shape(f, ckpt.normalization) for f in parse_target_files([t for t in args.targets if t != EAR_EDITS])
        ]
        names = [t.name for t in targets]
        if len(set(names)) != len(names):
            raise GenieInputError(f"target names must be distinct, got {', '.join(names)}")
        groups = [ModelTargets(Path(args.model).name, ckpt.model, targets)]
    models: list[dict[str, object]] = []
    created = not out.exists()
    if args.model == EAR_MODELS:  # the models folder is a cache, written directly (fits take minutes)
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
    run = run_record(args.argv, device)
    with staged_output_folder(out) as staged:

        def save(result: ComparisonResult) -> Path:
            write_json(staged.path / "results.json", {**run.to_dict(), "models": models, **result.to_dict()})
            report = write_comparison_report(staged.path / "report.md", result, run.command, run.machine)
            staged.publish()  # the report and its data together: a stopped run keeps the targets it measured
            return staged.final(report)

        result = compare_methods(groups, config, staged.path, on_target=save)  # partial results after each target
        report = save(result)
    for method, a in result.averages().items():
        print(f"{method:12s} {a['seconds']:9.4f} s  CD {a['chamfer']:.4f}  HD {a['hausdorff']:.4f}")
    print(f"wrote {report}, results.json and {result.figure} in {out} ({result.seconds:.0f} s)")
