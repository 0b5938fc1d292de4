"""``genie-inr edit MODEL --points SCAN``: the point-cloud edit's flags and its run (called by ``edit_command``)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import add_config_option
from genie_inr.cli.edit_sampling import parse_sampling
from genie_inr.configs import EditConfig

if TYPE_CHECKING:
    from genie_inr.checkpoint import Checkpoint


def add_point_options(parser: argparse.ArgumentParser, target: argparse._MutuallyExclusiveGroup) -> None:
    """Add --points to the edit's target group, and the flags only the point-cloud edit reads.

    The scan's frame is the edit's shared ``--frame`` (original by default, or normalized).
    """
    add_config_option(target, "--points", EditConfig, "points", metavar="SCAN")
    g = parser.add_argument_group("point-cloud edit (--points)")
    add_config_option(g, "--normals", EditConfig, "normals", action="store_true")
    add_config_option(g, "--model-normals", EditConfig, "model_normals", action="store_true")
    add_config_option(g, "--robust", EditConfig, "robust", action="store_true")
    add_config_option(g, "--num-modes", EditConfig, "num_modes", "the whole last layer", type=int, metavar="K")
    add_config_option(g, "--tolerance", EditConfig, "tolerance", type=float)
    add_config_option(g, "--normal-offset", EditConfig, "normal_offset", type=float)
    add_config_option(g, "--smoothness", EditConfig, "smoothness", type=float)


def run_point_edit(args: argparse.Namespace, ckpt: Checkpoint, out: Path, t_start: float) -> None:
    """Run the point-cloud edit of ``ckpt`` (output paths already checked): solve, write the checkpoint and JSON."""
    from genie_inr.checkpoint import checkpoint_base_shape, edit_record, sampling_surface
    from genie_inr.cli.edit_command import run_edit_outputs
    from genie_inr.edit import edit_to_points, edited_copy
    from genie_inr.gram import feature_dim, sampled_gram
    from genie_inr.modes import check_mode_count
    from genie_inr.shapes import load_point_cloud

    if args.num_modes is not None:
        check_mode_count(args.num_modes, feature_dim(ckpt.model, args.bias))
    points, normals = load_point_cloud(args.points, args.normals)
    if args.frame == "original":
        points = ckpt.normalization.to_normalized(points)  # normals keep their direction under scale + shift
    distribution = parse_sampling(args)
    shape = sampling_surface(ckpt, args.head, checkpoint_base_shape(ckpt, args.head, args.base), distribution)
    gram = sampled_gram(ckpt.model, shape, distribution, args.n, args.seed, args.bias, progress=False)
    result = edit_to_points(
        ckpt.model,
        points,
        gram,
        head=args.head,
        normals=normals,
        model_normals=args.model_normals,
        k=args.num_modes,
        smoothness=args.smoothness,
        robust=args.robust,
        tolerance=args.tolerance,
        offset=args.normal_offset,
    )
    edited = edited_copy(ckpt.model, args.head, result.delta, args.bias)
    unknowns = "the whole last layer" if args.num_modes is None else f"the first {args.num_modes} modes"
    record = edit_record(
        tool="edit --points",
        head=args.head,
        target=f"points {args.points}" + (" with normals" if args.normals else ""),
        sampling=distribution.describe(),
        n=args.n,
        seed=args.seed,
        bias=args.bias,
        diagnostics=result.to_dict(),
        unknowns=unknowns,
        robust=args.robust,
        normal_rows="scan" if args.normals else ("model" if args.model_normals else "none"),
        smoothness=args.smoothness,
    )
    run_edit_outputs(out, args.json, edited, record, ckpt, t_start)
    r = result
    print(
        f"edited head {args.head} through {r.num_points} points ({r.num_rows} rows) in {unknowns}"
        + (f", Huber IRLS {r.robust_iterations} iterations" if args.robust else "")
    )
    print(
        f"eta on the rows = {r.eta:.4f}"
        + (f" (weighted {r.eta_weighted:.4f})" if args.robust else "")
        + f"; {r.fraction_within:.1%} of the points within |f| <= {r.tolerance:g}"
        + (f" ({r.fraction_within_inliers:.1%} of the {r.inlier_fraction:.1%} kept as inliers)" if args.robust else "")
        + f"; rms f at the points {r.rms_at_points:.3g}; rms change over the domain {r.rms_change:.3g}"
    )
    print(f"time: {r.seconds:.2f} s solve, {time.perf_counter() - t_start:.2f} s in all\nwrote {out}")
