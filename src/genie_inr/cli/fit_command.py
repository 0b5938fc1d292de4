"""``genie-inr fit``: fit SDF heads (SIREN, relu-pe or deepsdf) to shapes and save a checkpoint."""

from __future__ import annotations

import argparse
import time

from genie_inr.checkpoint import Checkpoint, save_checkpoint_with_sha256
from genie_inr.cli.arguments import add_json_option, resolve_device
from genie_inr.cli.command_paths import declare_paths
from genie_inr.errors import GenieInputError
from genie_inr.families import DEFAULT_AMPLITUDE, FAMILIES, family_training_shapes
from genie_inr.io import check_output_path, write_json
from genie_inr.model import ARCHITECTURES
from genie_inr.shapes import make_shape
from genie_inr.training import PRESETS, fit_sdf, preset_architecture, preset_config, preset_learning_rate


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fit",
        help="fit a neural SDF to a shape",
        description=(
            "Fit a neural SDF to SHAPE (a mesh file or a name), one extra head per --heads shape. --arch picks the "
            "network: the authors' SIREN (default), a NeRF-style ReLU MLP on positional encodings (relu-pe), or a "
            "DeepSDF decoder (deepsdf), at the preset's width and depth."
        ),
    )
    p.add_argument("shape", metavar="SHAPE", help="mesh file (OBJ/PLY/STL/OFF) or shape name (sphere, torus, ...)")
    p.add_argument("-o", "--output", required=True, metavar="MODEL.safetensors", help="checkpoint to write")
    p.add_argument("--preset", choices=list(PRESETS), default="quick", help="training preset (default: quick)")
    p.add_argument("--arch", choices=list(ARCHITECTURES), default="siren", help="network architecture (default: siren)")
    p.add_argument("--frequencies", type=int, metavar="L", help="relu-pe: number of encoding frequencies (default 6)")
    p.add_argument("--latent-dim", type=int, metavar="N", help="deepsdf: length of the latent code (default 0)")
    p.add_argument("--heads", nargs="+", default=[], metavar="SHAPE", help="more shapes, one head each")
    p.add_argument(
        "--family",
        choices=sorted(FAMILIES),
        help="add heads on deformed copies of SHAPE from this deformation family (SHAPE must be the family's base)",
    )
    p.add_argument("--num-heads", type=int, default=6, help="with --family: heads in all, base included (default 6)")
    p.add_argument(
        "--amplitude",
        type=float,
        default=DEFAULT_AMPLITUDE,
        help=f"with --family: mode amplitude in units of the shape's size (default {DEFAULT_AMPLITUDE})",
    )
    p.add_argument("--steps", type=int, help="override the preset's number of steps")
    p.add_argument("--batch-size", type=int, help="override the preset's batch size")
    p.add_argument(
        "--lr", type=float, help="override the learning rate (default: the preset's, 1e-3 or so for the ReLU networks)"
    )
    p.add_argument("--eikonal", type=float, metavar="WEIGHT", help="eikonal term weight (default 0: off)")
    p.add_argument("--seed", type=int, help="seed for points, initialization and batches (default 0)")
    p.add_argument("--device", default="auto", help="torch device: auto (cuda if available), cpu, cuda, cuda:1")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    add_json_option(p)
    declare_paths(p, inputs=("shape", "heads"), outputs={"output": (".safetensors",), "json": ()})
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    out = check_output_path(args.output)
    if args.json:
        check_output_path(args.json)
    device = resolve_device(args.device)
    if args.frequencies is not None and args.arch != "relu-pe":
        raise GenieInputError("--frequencies applies to --arch relu-pe only")
    if args.latent_dim is not None and args.arch != "deepsdf":
        raise GenieInputError("--latent-dim applies to --arch deepsdf only")
    architecture = preset_architecture(
        args.preset, args.arch, num_frequencies=args.frequencies, latent_dim=args.latent_dim
    )
    config = preset_config(
        args.preset,
        architecture=architecture,
        steps=args.steps,
        batch_size=args.batch_size,
        lr=args.lr if args.lr is not None else preset_learning_rate(args.preset, args.arch),
        eikonal_weight=args.eikonal,
        seed=args.seed,
    )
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
    result = fit_sdf(shapes, config, device=device, progress=not args.no_progress)
    training = {
        "preset": args.preset,
        "architecture": args.arch,
        "config": config.to_dict(),
        "shapes": [s.name for s in shapes],
        "final_loss": result.final_loss,
        "seconds": result.seconds,
        "sampling_seconds": result.sampling_seconds,
        "device": str(device),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    names = [s.name for s in shapes]
    _, sha256 = save_checkpoint_with_sha256(out, Checkpoint(result.model.cpu(), base.normalization, names, training))
    print(
        f"fit {len(shapes)} {args.arch} head(s) on {', '.join(names)}: {config.steps} steps in {result.seconds:.1f} s "
        f"on {device}, final loss {result.final_loss:.3e}\nwrote {out}"
    )
    if args.json:
        write_json(args.json, {"output": str(out), "output_sha256": sha256, **training})
