"""``genie-inr explore``: random designs of a model's design space, their validity, and per-mode sensitivities."""

from __future__ import annotations

import argparse

from genie_inr.checkpoint import model_path
from genie_inr.cli.arguments import (
    add_head_option,
    add_out_folder_option,
    add_renamed_option,
    add_seed_option,
    load_checkpoint_head,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explore",
        help="random shapes of a design space, a validity table and per-mode sensitivities",
        description=(
            "Draw random designs c ~ N(0, sigma^2 I) in a head's design space, mesh and check each (one piece, "
            "closed, no self-intersection), render a gallery, and plot volume, area and centroid against each c_j. "
            "Writes gallery.png, sensitivity.png, report.md and results.json into --out."
        ),
    )
    p.add_argument("model", metavar="MODEL", help="checkpoint, or a bundled model name (bunny, double-torus)")
    p.add_argument("--space", metavar="SPACE.safetensors", help="a stored design space (default: compute one)")
    add_renamed_option(
        p, ["--num-modes"], ["--k"], type=int, default=10, metavar="K", help="number of modes (default %(default)s)"
    )
    p.add_argument("--samples", type=int, default=16, help="random designs (default 16)")
    p.add_argument("--sigma", type=float, default=0.01, help="standard deviation of each c_j, SDF units (default 0.01)")
    add_head_option(p, "head whose design space it is")
    p.add_argument("--n", type=int, default=DEFAULT_GRAM_SAMPLES, help="volumetric Gram samples (default %(default)s)")
    add_seed_option(p, "seed of the Gram and of the designs")
    p.add_argument("--resolution", type=resolution, default=64, help="mesh resolution (default 64)")
    p.add_argument("--up", choices=("x", "y", "z"), default="y", help="axis drawn pointing up (default y)")
    add_out_folder_option(p, "explore")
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
