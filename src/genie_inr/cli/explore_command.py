"""``genie-inr explore``: random designs of a model's design space, their validity, and per-mode sensitivities."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import load_checkpoint_head, resolution
from genie_inr.demo import model_path
from genie_inr.design import DesignSpace, load_design_space
from genie_inr.gram import feature_dim
from genie_inr.modes import check_mode_count
from genie_inr.studies import prepare_output_folder
from genie_inr.studies.design_exploration import explore_design_space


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
    p.add_argument("--k", type=int, default=10, help="number of modes (default 10)")
    p.add_argument("--samples", type=int, default=16, help="random designs (default 16)")
    p.add_argument("--sigma", type=float, default=0.01, help="standard deviation of each c_j, SDF units (default 0.01)")
    p.add_argument("--head", type=int, default=0, help="head (default 0)")
    p.add_argument("--n", type=int, default=100_000, help="volumetric Gram samples (default 100000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the Gram and of the designs (default 0)")
    p.add_argument("--resolution", type=resolution, default=64, help="mesh resolution (default 64)")
    p.add_argument("--up", choices=("x", "y", "z"), default="y", help="axis drawn pointing up (default y)")
    p.add_argument("--out", default="explore", metavar="DIR", help="output folder (default explore)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    ckpt = load_checkpoint_head(str(model_path(args.model)), args.head)
    check_mode_count(args.k, feature_dim(ckpt.model))
    if args.space:
        space = load_design_space(args.space, ckpt, args.head)
    else:
        space = DesignSpace(ckpt, args.head, args.k, "volumetric", args.n, args.seed)
    out = prepare_output_folder(args.out)
    r = explore_design_space(space, out, args.samples, args.sigma, args.seed, args.resolution, up=args.up)
    print(f"{r.valid} of {r.samples} designs valid (one piece, closed, no self-intersection) in {r.seconds:.1f} s")
    print(f"wrote {r.gallery}, {r.sensitivity}, {r.report}, {r.results}")
