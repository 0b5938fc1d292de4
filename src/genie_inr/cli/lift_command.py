"""``genie-inr lift``: a checkpoint's last layer lifted onto a B-spline partition of unity, with no training."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_json_option,
    add_model_argument,
    add_output_option,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.configs import LiftConfig
from genie_inr.lift.defaults import DEGREES


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "lift",
        help=COMMAND_HELP["lift"],
        description=(
            "Write a lifted copy of MODEL: f(x) = sum_k psi_k(x) w_k^T [h(x); 1] over M^3 clamped B-splines psi_k "
            "that sum to 1, every w_k the trained head's [w; b]. It is the same field (the command measures "
            "the difference), with (D + 1) M^3 editable weights per head instead of D + 1: its edits are local "
            "and reach shapes the plain span cannot. mesh, view, edit and render take the result like any "
            "checkpoint; edit --lift M and view --lift M lift on the fly instead."
        ),
    )
    add_model_argument(p, LiftConfig)
    add_config_option(p, "--cells", LiftConfig, "cells", type=int, required=True, metavar="M")
    add_config_option(p, "--degree", LiftConfig, "degree", type=int, choices=DEGREES)
    add_output_option(p, LiftConfig, "OUT.safetensors")
    add_device_option(p, LiftConfig)
    add_json_option(p, LiftConfig)
    declare_paths(p, inputs=("model",), outputs={"output": (".safetensors",), "json": ()}, checkpoints=("model",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import lifted_checkpoint, load_checkpoint, model_path, save_checkpoint_with_sha256
    from genie_inr.io import check_output_path, output_transaction, write_json
    from genie_inr.lift import LIFT_ERROR_POINTS, LiftedModel, lift_error

    out = check_output_path(args.output)
    if args.json:
        check_output_path(args.json)
    ckpt = load_checkpoint(model_path(args.model), device=args.device)
    new = lifted_checkpoint(ckpt, args.cells, args.degree)
    lifted = new.model
    assert isinstance(lifted, LiftedModel)
    error = lift_error(lifted, ckpt.model, LIFT_ERROR_POINTS)
    partition = lifted.partition
    report = {
        "model": str(args.model),
        "functions_per_axis": partition.functions_per_axis,
        "degree": partition.degree,
        "functions": partition.num_functions,
        "unknowns_per_head": lifted.final.in_features,
        "heads": lifted.num_heads,
        "lift_error": error,
        "lift_error_points": LIFT_ERROR_POINTS,
    }
    with output_transaction():
        _, sha256 = save_checkpoint_with_sha256(out, new)
        if args.json:
            write_json(args.json, {**report, "output": str(out), "output_sha256": sha256})
    print(
        f"lifted {args.model} ({lifted.num_heads} head{'s' if lifted.num_heads > 1 else ''}) onto "
        f"{partition.functions_per_axis}^3 = {partition.num_functions} degree-{partition.degree} B-splines: "
        f"{lifted.final.in_features:,} weights per head\nmax |lifted - original| = {error:.2g} at "
        f"{LIFT_ERROR_POINTS:,} points (the lift is exact up to round-off)\nwrote {out}"
    )
