"""``genie-inr demo``: the README's main job, with the bundled bunny model."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import resolution
from genie_inr.demo import DEMO_RESOLUTION, run_bunny_demo


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help="mesh, measure and render the bundled bunny model",
        description=(
            "Load the bundled bunny checkpoint, extract its mesh, measure it against the closed "
            "bunny (point-to-surface CD/HD), and render a picture."
        ),
    )
    p.add_argument("--out", default="genie-demo", metavar="DIR", help="output folder (default ./genie-demo)")
    p.add_argument(
        "--resolution", type=resolution, default=DEMO_RESOLUTION, help=f"grid resolution (default {DEMO_RESOLUTION})"
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    r = run_bunny_demo(args.out, args.resolution)
    d = r.distances
    print(
        f"bunny model meshed at {args.resolution}^3 in {r.mesh_seconds:.1f} s ({r.num_faces} faces)\n"
        f"against the closed bunny: chamfer {d.chamfer:.5f}, hausdorff {d.hausdorff:.5f}\n"
        f"mesh:    {r.mesh_path}\npicture: {r.picture_path}\nmetrics: {r.metrics_path}"
    )
