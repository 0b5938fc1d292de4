"""``genie-inr explore``: random designs of a model's design space, their validity, and per-mode sensitivities."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_path
from genie_inr.cli.arguments import (
    add_config_option,
    add_head_option,
    add_model_argument,
    add_out_folder_option,
    add_renamed_option,
    add_seed_option,
    add_up_option,
    load_checkpoint_head,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.configs import ExploreConfig


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explore",
        help=COMMAND_HELP["explore"],
        description=(
            "Draw random designs c ~ N(0, sigma^2 I) in a head's design space, mesh and check each (one piece, "
            "closed, no self-intersection), render a gallery, and plot volume, area and centroid against each c_j. "
            "Writes gallery.png, sensitivity.png, report.md and results.json into --out."
        ),
    )
    add_model_argument(p, ExploreConfig)
    add_config_option(p, "--space", ExploreConfig, "space", "compute one", metavar="SPACE.safetensors")
    add_renamed_option(p, ["--num-modes"], ["--k"], ExploreConfig, "num_modes", type=int, metavar="K")
    add_config_option(p, "--samples", ExploreConfig, "samples", type=int)
    add_config_option(p, "--sigma", ExploreConfig, "sigma", type=float)
    add_head_option(p, ExploreConfig)
    add_config_option(p, "--n", ExploreConfig, "n", type=int)
    add_seed_option(p, ExploreConfig)
    add_config_option(p, "--resolution", ExploreConfig, "resolution", type=resolution)
    add_up_option(p, ExploreConfig)
    add_out_folder_option(p, ExploreConfig)
    declare_paths(p, inputs=("model", "space"), folders=("out",), checkpoints=("model",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.design import DesignSpace, load_design_space
    from genie_inr.gram import feature_dim
    from genie_inr.io import staged_output_folder
    from genie_inr.modes import check_mode_count
    from genie_inr.studies.design_exploration import explore_design_space

    ckpt = load_checkpoint_head(str(model_path(args.model)), args.head)
    check_mode_count(args.num_modes, feature_dim(ckpt.model))
    if args.space:
        space = load_design_space(args.space, ckpt, args.head)
    else:
        space = DesignSpace(ckpt, args.head, args.num_modes, "volumetric", args.n, args.seed)
    with staged_output_folder(args.out) as folder:  # moved onto --out when every file is written
        r = explore_design_space(space, folder.path, args.samples, args.sigma, args.seed, args.resolution, up=args.up)
    print(f"{r.valid} of {r.samples} designs valid (one piece, closed, no self-intersection) in {r.seconds:.1f} s")
    print(f"wrote {', '.join(str(folder.final(p)) for p in (r.gallery, r.sensitivity, r.report, r.results))}")
