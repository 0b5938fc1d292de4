"""``genie-inr metrics``: Chamfer and Hausdorff distances of a mesh against a reference."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import add_config_argument, add_config_option, add_json_option, add_seed_option
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.configs import MetricsConfig
from genie_inr.metrics.sample_memory import surface_samples_bytes


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "metrics",
        help=COMMAND_HELP["metrics"],
        description=(
            "Point-to-surface Chamfer (CD = mean d(a,B) + mean d(b,A), unsquared; also squared) and "
            "Hausdorff (HD = max of both one-sided maxima) distances. A is the reference: both meshes "
            "are measured in A's normalized frame (A's bounding-box centre at the origin, longest side 1.8)."
        ),
    )
    add_config_argument(p, MetricsConfig, "reference", metavar="A")
    add_config_argument(p, MetricsConfig, "other", metavar="B")
    add_config_option(p, "--metric-samples", MetricsConfig, "metric_samples", type=int, metavar="N")
    add_seed_option(p, MetricsConfig)
    add_json_option(p, MetricsConfig)
    declare_paths(p, inputs=("reference", "other"), outputs={"json": ()})
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.io import check_output_path, write_json
    from genie_inr.metrics import compare_meshes
    from genie_inr.shapes import make_shape, shape_mesh_in_original_frame

    if args.json:
        check_output_path(args.json)
    require_memory(surface_samples_bytes(args.metric_samples), f"--metric-samples {args.metric_samples}")
    VA, FA = shape_mesh_in_original_frame(make_shape(args.reference))
    VB, FB = shape_mesh_in_original_frame(make_shape(args.other))
    d = compare_meshes(VA, FA, VB, FB, n=args.metric_samples, seed=args.seed)
    print(
        f"chamfer {d.chamfer:.6f}  chamfer_squared {d.chamfer_squared:.3e}  hausdorff {d.hausdorff:.6f}  "
        f"({d.num_samples} points per surface, in {args.reference}'s normalized frame)"
    )
    if args.json:
        write_json(args.json, {"reference": args.reference, "other": args.other, **d.to_dict()})
