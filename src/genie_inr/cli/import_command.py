"""``genie-inr import``: convert an authors' GENIE model (JSON export or state dict) to a checkpoint."""

from __future__ import annotations

import argparse
from pathlib import Path

from genie_inr.cli.arguments import add_config_argument, add_config_option, add_output_option
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.configs import ImportConfig
from genie_inr.errors import GenieInputError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "import",
        help=COMMAND_HELP["import"],
        description=(
            "Read a model released by the GENIE authors, as their JSON export (meta/layers/final) or as a PyTorch "
            "state dict (.pth, loaded with weights_only=True), and write it as a genie-inr checkpoint. Their domain "
            "is [-1, 1]^3, so the checkpoint gets the identity normalization."
        ),
    )
    add_config_argument(p, ImportConfig, "file", metavar="FILE")
    add_output_option(p, ImportConfig, "MODEL.safetensors")
    add_config_option(p, "--head-names", ImportConfig, "head_names", "head0, head1, ...", nargs="+", metavar="NAME")
    declare_paths(p, inputs=("file",), outputs={"output": (".safetensors",)})
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import Checkpoint, save_checkpoint
    from genie_inr.interop import load_authors_model
    from genie_inr.io import check_output_path
    from genie_inr.shapes import Normalization

    out = check_output_path(args.output)
    model = load_authors_model(args.file)
    names = args.head_names or [f"head{k}" for k in range(model.num_heads)]
    if len(names) != model.num_heads:
        raise GenieInputError(f"{len(names)} head names for a model with {model.num_heads} heads")
    training = {"imported_from": Path(args.file).name, "format": "GENIE authors' release"}
    save_checkpoint(out, Checkpoint(model, Normalization.identity(), names, training))
    c = model.config
    print(
        f"imported {Path(args.file).name}: SIREN {c.hidden_layers} x {c.hidden_dim}, w0 {c.w0:g}/{c.w0_hidden:g}, "
        f"skip {list(c.skip_in)}, {model.num_heads} head(s)\nwrote {out}"
    )
