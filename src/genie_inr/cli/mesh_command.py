"""``genie-inr mesh``: extract a head's zero level set as a mesh."""

from __future__ import annotations

import argparse
import time

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_head_option,
    add_json_option,
    add_memory_budget_option,
    add_model_argument,
    add_output_option,
    load_checkpoint_head,
    memory_budget_bytes,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.configs import MeshConfig
from genie_inr.configs.mesh_config import MESH_METHODS
from genie_inr.configs.shared_options import FRAMES
from genie_inr.mesh.grid_memory import grid_bytes


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "mesh",
        help=COMMAND_HELP["mesh"],
        description="Marching cubes of one head's zero level set on a regular grid over [-1, 1]^3.",
    )
    add_model_argument(p, MeshConfig)
    add_output_option(p, MeshConfig, "OUT.ply")
    add_config_option(p, "--resolution", MeshConfig, "resolution", type=resolution)
    add_head_option(p, MeshConfig)
    add_config_option(p, "--frame", MeshConfig, "frame", choices=FRAMES)
    add_config_option(p, "--method", MeshConfig, "method", choices=MESH_METHODS)
    add_memory_budget_option(p, MeshConfig)
    add_device_option(p, MeshConfig)
    add_json_option(p, MeshConfig)
    declare_paths(p, inputs=("model",), outputs={"output": (".ply", ".obj"), "json": ()}, checkpoints=("model",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.io import check_output_path, output_transaction, write_json
    from genie_inr.mesh import band_mesher, extract_mesh
    from genie_inr.model import head_parameters
    from genie_inr.shapes import save_mesh

    out = check_output_path(args.output)
    if args.json:
        check_output_path(args.json)
    require_memory(grid_bytes(args.resolution), f"--resolution {args.resolution}")
    memory_budget = memory_budget_bytes(args)
    ckpt = load_checkpoint_head(args.model, args.head, args.device)
    method = args.method if args.method != "auto" else ("band" if ckpt.edits else "dense")
    t0 = time.perf_counter()
    if method == "band":
        mesher = band_mesher(ckpt.model, args.resolution, memory_budget=memory_budget)
        V, F = mesher.mesh(head_parameters(ckpt.model, args.head))
    else:
        V, F = extract_mesh(ckpt.model, args.resolution, args.head)
    seconds = time.perf_counter() - t0
    if args.frame == "original":
        V = ckpt.normalization.to_original(V)
    with output_transaction():  # the mesh and the --json together, or neither
        save_mesh(out, V, F)
        if args.json:
            write_json(
                args.json,
                {
                    "output": str(out),
                    "head": args.head,
                    "resolution": args.resolution,
                    "frame": args.frame,
                    "method": method,
                    "vertices": len(V),
                    "faces": len(F),
                    "seconds": seconds,
                },
            )
    print(
        f"meshed head {args.head} ({ckpt.head_names[args.head]}) at {args.resolution}^3 ({method}) in {seconds:.1f} s: "
        f"{len(V)} vertices, {len(F)} faces, {args.frame} frame\nwrote {out}"
    )
