"""``genie-inr demo``: the README's main job, with the bundled bunny model."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import add_config_option, add_device_option, add_out_folder_option, resolution
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.edit_command import print_edit_warnings
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.configs import DemoConfig
from genie_inr.mesh.grid_memory import grid_bytes


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help=COMMAND_HELP["demo"],
        description=(
            "Load the bundled bunny checkpoint, extract its mesh, measure it against the closed "
            "bunny (point-to-surface CD/HD), and render a picture."
        ),
    )
    add_out_folder_option(p, DemoConfig)
    add_config_option(p, "--resolution", DemoConfig, "resolution", type=resolution)
    add_config_option(p, "--no-edits", DemoConfig, "no_edits", action="store_true")
    add_device_option(p, DemoConfig)
    declare_paths(p, folders=("out",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.demo import run_bunny_demo
    from genie_inr.io import staged_output_folder

    require_memory(grid_bytes(args.resolution), f"--resolution {args.resolution}")
    with staged_output_folder(args.out) as folder:  # moved onto --out when every file is written
        r = run_bunny_demo(folder.path, args.resolution, edits=not args.no_edits, device=args.device)
    where = folder.final
    d = r.distances
    print(
        f"bunny model meshed at {args.resolution}^3 in {r.mesh_seconds:.1f} s ({r.num_faces} faces)\n"
        f"against the closed bunny: chamfer {d.chamfer:.5f}, hausdorff {d.hausdorff:.5f}"
    )
    e = r.edits
    if e is not None:
        i, s = e.in_span, e.squeeze
        print(
            f"in-span edit (3 modes): eta {i.eta:.6f}, relative residual {i.relative_residual:.1e}, "
            f"CD to target {e.in_span_distances.chamfer:.2e}; solve {i.seconds_solve * 1e3:.1f} ms "
            f"after {i.seconds_features + i.seconds_gram + i.seconds_factorization:.2f} s of features, Gram, "
            "factorization\n"
            f"squeeze edit (out of span): eta {s.eta:.3f} (deformation alone {s.eta_deformation:.3f}), "
            f"CD {e.squeeze_distances.chamfer:.4f}, HD {e.squeeze_distances.hausdorff:.4f} against the squeezed bunny "
            f"(unedited: CD {e.unedited_distances.chamfer:.4f}, HD {e.unedited_distances.hausdorff:.4f})"
        )
        print_edit_warnings(i.warnings(), "in-span edit")
        print_edit_warnings(s.warnings(), "squeeze edit")
    print(f"mesh:    {where(r.mesh_path)}\npicture: {where(r.picture_path)}\nmetrics: {where(r.metrics_path)}")
    if e is not None:
        print(f"modes:   {where(e.modes_picture)}\nedits:   {where(e.in_span_picture)}")
        print(f"         {where(e.squeeze_picture)}")
        print(f"squeeze target (original frame): {where(e.squeeze_target)}")
