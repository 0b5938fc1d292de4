"""``genie-inr study lifted``: the plain last layer against lifted ones, on the same samples and edits."""

from __future__ import annotations

import argparse
from dataclasses import replace

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_model_argument,
    add_out_folder_option,
    add_scale_option,
    load_checkpoint_head,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.configs import StudyLiftedConfig
from genie_inr.lift.defaults import DEGREES
from genie_inr.studies import LIFTED_SCALES

HELP = "lifted edits: plain against lifted last layers on the ear drag and the squeeze, with motion maps"


def scale_values_help(name: str) -> str:
    """Return what field ``name`` of each lifted scale is, for the help: ``the scale's: test 2, quick 2, ...``."""
    values = {scale: getattr(s, name) for scale, s in LIFTED_SCALES.items()}
    shown = {scale: " ".join(map(str, v)) if isinstance(v, tuple) else str(v) for scale, v in values.items()}
    return "the scale's: " + ", ".join(f"{scale} {text}" for scale, text in shown.items())


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_model_argument(p, StudyLiftedConfig)
    add_out_folder_option(p, StudyLiftedConfig)
    add_scale_option(p, StudyLiftedConfig, LIFTED_SCALES)
    add_config_option(
        p, "--cells", StudyLiftedConfig, "cells", scale_values_help("cells"), type=int, nargs="+", metavar="M"
    )
    add_config_option(
        p, "--degree", StudyLiftedConfig, "degree", scale_values_help("degree"), type=int, choices=DEGREES
    )
    add_config_option(p, "--target", StudyLiftedConfig, "target", "the base shape recorded at fit time", metavar="MESH")
    add_config_option(p, "--reference", StudyLiftedConfig, "reference", "the target itself", metavar="MESH")
    add_device_option(p, StudyLiftedConfig)
    declare_paths(p, inputs=("model", "target", "reference"), folders=("out",), checkpoints=("model",))


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import checkpoint_base_shape, model_path
    from genie_inr.cli.process_group import study_output_folder
    from genie_inr.errors import GenieInputError
    from genie_inr.lift import BSplinePartition
    from genie_inr.shapes import make_shape
    from genie_inr.studies import (
        lifted_study_markdown,
        plot_lifted_motion,
        run_lifted_study,
        run_record,
        write_report,
    )

    path = model_path(args.model)
    ckpt = load_checkpoint_head(str(path), 0, args.device)
    target = (
        make_shape(args.target, ckpt.normalization) if args.target is not None else checkpoint_base_shape(ckpt, 0, None)
    )
    if target is None:
        raise GenieInputError(f"{args.model} records no base shape: give the squeeze's shape with --target")
    reference = make_shape(args.reference, ckpt.normalization) if args.reference is not None else None
    scale = LIFTED_SCALES[args.scale]
    if args.cells:
        scale = replace(scale, cells=tuple(dict.fromkeys(args.cells)))
    if args.degree is not None:
        scale = replace(scale, degree=args.degree)
    for m in scale.cells:
        BSplinePartition(m, scale.degree)  # a degree-3 lift needs m >= 4: refused before any work
    with study_output_folder(args.out) as folder:
        out = folder.path
        result = run_lifted_study(ckpt.model, target, None if reference is None else (reference.V, reference.F), scale)
        plot_lifted_motion(result, out / "motion-ear-drag.png")
        markdown = (
            f"# Lifted edits on {path.name}\n\n"
            "`motion-ear-drag.png`: the base mesh per method, coloured by log10 of each vertex's distance to the "
            "edited mesh, from 1e-6 or less (dark) to 0.1 (yellow).\n\n" + lifted_study_markdown(result)
        )
        data = {
            "model": str(path),
            "scale": args.scale,
            "target": args.target,
            "reference": args.reference,
            "run": run_record(args.argv, args.device).to_dict(),
            **result.to_dict(),
        }
        report, _ = write_report(out, markdown, data)
    for row in result.rows:
        far = "" if row.far_mean_motion is None else f", far mean {row.far_mean_motion:.2e}"
        cd = "" if row.chamfer is None else f", CD {row.chamfer:.4f}"
        print(f"{row.method:>12} | {row.edit:<24} eta {row.eta:.3f}{far}{cd}")
    print(f"wrote {args.out}/report.md, results.json and motion-ear-drag.png ({result.seconds:.0f} s)")
