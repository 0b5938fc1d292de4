"""``genie-inr fit``: fit SDF heads (SIREN, relu-pe or deepsdf) to shapes and save a checkpoint."""

from __future__ import annotations

import argparse
import time

from genie_inr.cli.arguments import (
    add_config_argument,
    add_config_option,
    add_device_option,
    add_json_option,
    add_output_option,
    add_seed_option,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.cli.process_group import mark_distributed
from genie_inr.configs import FitCommandConfig
from genie_inr.errors import GenieInputError, ResultCheckError
from genie_inr.families import FAMILY_NAMES
from genie_inr.model import ARCHITECTURE_CONFIGS, DeepSDFConfig, ReluPEConfig, SirenConfig
from genie_inr.training import PRESETS, SCHEDULES, FitConfig, resolve_fit_config


def preset_values_help(name: str) -> str:
    """Return what field ``name`` of FitConfig is in each preset, for the help: ``test 300, quick 2000, ...``."""
    return ", ".join(f"{p} {getattr(preset.config, name):g}" for p, preset in PRESETS.items())


def learning_rates_help() -> str:
    """Return each preset's learning rate for SIREN and for the ReLU networks, for the help."""
    siren = ", ".join(f"{p} {resolve_fit_config(p, SirenConfig.name).lr:g}" for p in PRESETS)
    relu = ", ".join(f"{p} {resolve_fit_config(p, ReluPEConfig.name).lr:g}" for p in PRESETS)
    return f"the preset's: siren {siren}; relu-pe and deepsdf {relu}"


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fit",
        help=COMMAND_HELP["fit"],
        description=(
            "Fit a neural SDF to SHAPE (a mesh file or a name), one extra head per --heads shape. --arch picks the "
            "network: the authors' SIREN (default), a NeRF-style ReLU MLP on positional encodings (relu-pe), or a "
            "DeepSDF decoder (deepsdf), at the preset's width and depth."
        ),
    )
    add_config_argument(p, FitCommandConfig, "shape", metavar="SHAPE")
    add_output_option(p, FitCommandConfig, "MODEL.safetensors")
    add_config_option(p, "--preset", FitCommandConfig, "preset", choices=list(PRESETS))
    add_config_option(p, "--schedule", FitCommandConfig, "schedule", choices=list(SCHEDULES))
    add_config_option(p, "--arch", FitCommandConfig, "arch", choices=list(ARCHITECTURE_CONFIGS))
    add_config_option(
        p,
        "--frequencies",
        ReluPEConfig,
        "num_frequencies",
        f"{ReluPEConfig.num_frequencies}; --arch relu-pe only",
        type=int,
        metavar="L",
    )
    add_config_option(
        p,
        "--latent-dim",
        DeepSDFConfig,
        "latent_dim",
        f"{DeepSDFConfig.latent_dim}; --arch deepsdf only",
        type=int,
        metavar="N",
    )
    add_config_option(p, "--heads", FitCommandConfig, "heads", nargs="+", metavar="SHAPE")
    add_config_option(p, "--family", FitCommandConfig, "family", choices=sorted(FAMILY_NAMES))
    add_config_option(p, "--num-heads", FitCommandConfig, "num_heads", type=int)
    add_config_option(p, "--amplitude", FitCommandConfig, "amplitude", type=float)
    add_config_option(p, "--steps", FitConfig, "steps", f"the preset's: {preset_values_help('steps')}", type=int)
    add_config_option(
        p, "--batch-size", FitConfig, "batch_size", f"the preset's: {preset_values_help('batch_size')}", type=int
    )
    add_config_option(p, "--lr", FitConfig, "lr", learning_rates_help(), type=float)
    add_config_option(p, "--eikonal", FitConfig, "eikonal_weight", type=float, metavar="WEIGHT")
    add_seed_option(p, FitConfig)
    add_device_option(p, FitCommandConfig)
    add_config_option(p, "--no-progress", FitCommandConfig, "no_progress", action="store_true")
    add_json_option(p, FitCommandConfig)
    declare_paths(p, inputs=("shape", "heads"), outputs={"output": (".safetensors",), "json": ()})
    mark_distributed(p)
    p.set_defaults(run=run, work_points=parse_batch_points)


def parse_batch_points(args: argparse.Namespace) -> int:
    """Return the points in one training batch, the work size the thread policy sees."""
    if args.batch_size is not None:
        return int(args.batch_size)
    return resolve_fit_config(args.preset, schedule=getattr(args, "schedule", "current")).batch_size


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import Checkpoint, save_checkpoint_with_sha256
    from genie_inr.distributed import current_group
    from genie_inr.families import family_training_shapes
    from genie_inr.io import check_output_path, output_transaction, write_json
    from genie_inr.shapes import make_shape
    from genie_inr.training import fit_report, fit_sdf

    out = check_output_path(args.output)
    if args.json:
        check_output_path(args.json)
    group = current_group()
    device = group.device(args.device)
    if args.frequencies is not None and args.arch != ReluPEConfig.name:
        raise GenieInputError("--frequencies applies to --arch relu-pe only")
    if args.latent_dim is not None and args.arch != DeepSDFConfig.name:
        raise GenieInputError("--latent-dim applies to --arch deepsdf only")
    config = resolve_fit_config(
        args.preset,
        args.arch,
        {
            "steps": args.steps,
            "batch_size": args.batch_size,
            # a --batch-size is the batch of every step: no coarse batches before it
            "coarse_batch_size": 0 if args.batch_size is not None else None,
            "lr": args.lr,
            "eikonal_weight": args.eikonal,
            "seed": args.seed,
            "num_frequencies": args.frequencies,
            "latent_dim": args.latent_dim,
        },
        schedule=args.schedule,
    )
    check_fit_memory(args, config, group.world_size, 1 + len(args.heads) + (args.num_heads - 1 if args.family else 0))
    if args.family:
        if args.shape != args.family:
            raise GenieInputError(f"--family {args.family} deforms the shape '{args.family}'; got SHAPE '{args.shape}'")
        family_shapes = family_training_shapes(args.family, args.num_heads, args.amplitude)
        base = make_shape(args.shape)
        shapes = [base] + family_shapes[1:]
    else:
        base = make_shape(args.shape)
        shapes = [base]
    shapes += [make_shape(s, base.normalization) for s in args.heads]
    result = fit_sdf(shapes, config, device=device, progress=not args.no_progress, group=group)
    training = {
        "preset": args.preset,
        "schedule": args.schedule,
        "architecture": args.arch,
        "config": config.to_dict(),
        "shapes": [s.name for s in shapes],
        **result.to_dict(),
        "device": str(device),
        "world_size": group.world_size,
        "backend": group.backend,
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    names = [s.name for s in shapes]
    if not group.is_main:
        return  # rank 0 writes the checkpoint
    report = fit_report(result.model, shapes, PRESETS[args.preset].max_chamfer, seed=config.seed)
    training["report"] = report.to_dict()
    with output_transaction():  # the checkpoint and the --json together, or neither
        _, sha256 = save_checkpoint_with_sha256(
            out, Checkpoint(result.model.cpu(), base.normalization, names, training)
        )
        if args.json:
            write_json(args.json, {"output": str(out), "output_sha256": sha256, **training})
    stopped = f" (stopped early: {result.stop_reason})" if result.stop_reason else ""
    print(
        f"fit {len(shapes)} {args.arch} head(s) on {', '.join(names)}: {result.steps_run} steps in "
        f"{result.seconds:.1f} s on {device}{stopped}, final loss {result.final_loss:.3e}\n{report.summary()}\n"
        f"wrote {out}"
    )
    if not report.passed:
        raise ResultCheckError(f"the fit failed its report: {report.failure}; {out} was written for inspection")


def check_fit_memory(args: argparse.Namespace, config: FitConfig, world_size: int, heads: int) -> None:
    """Refuse a fit whose training step cannot fit in memory, or whose --batch-size the training set cannot fill."""
    from genie_inr.training import step_batch, training_step_bytes

    given = [f"--batch-size {config.batch_size}" if args.batch_size is not None else f"a batch of {config.batch_size}"]
    arch = config.architecture
    if isinstance(arch, DeepSDFConfig) and arch.latent_dim:
        given.append(f"--latent-dim {arch.latent_dim}")
    if isinstance(arch, ReluPEConfig) and args.frequencies is not None:
        given.append(f"--frequencies {arch.num_frequencies}")
    if config.eikonal_weight > 0.0:
        given.append(f"--eikonal {config.eikonal_weight:g}")
    request = f"fit --arch {args.arch} --preset {args.preset} with {', '.join(given)}"
    require_memory(training_step_bytes(config, world_size, heads), request)
    if args.batch_size is not None and config.batch_size // world_size > step_batch(config, world_size):
        raise GenieInputError(
            f"--batch-size {config.batch_size} is more than the {config.num_points} training points of the "
            f"{args.preset} preset{f' (per rank, over {world_size} ranks)' if world_size > 1 else ''}: each step "
            "draws its batch from them"
        )
