"""``genie-inr deform``: author an edit as a sequence of deformed meshes with a brush."""

from __future__ import annotations

import argparse

import numpy as np

from genie_inr.cli.arguments import add_renamed_option
from genie_inr.cli.brush_options import add_brush_options, brush_from_arguments
from genie_inr.cli.command_paths import declare_paths
from genie_inr.deform import deformation_sequence, selection_weights, trajectory_times
from genie_inr.io import check_not_protected, check_output_folder, write_json
from genie_inr.shapes import make_shape, save_mesh, shape_mesh_in_original_frame


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "deform",
        help="deform a mesh with a brush into a sequence of meshes",
        description=(
            "Deform a mesh with a regularized-Kelvinlet brush (grab, twist, scale) or a hinge bend, and write "
            "STEPS meshes from the input (step 0) to the full deformation (last step), with the input's faces, "
            "plus deformation.json. Coordinates are in the mesh's own frame."
        ),
    )
    p.add_argument("mesh", metavar="MESH", help="mesh file (.obj .ply .stl .off) or a shape name")
    add_brush_options(p, brush_required=True)
    p.add_argument(
        "--steps",
        type=int,
        default=5,
        help="meshes to write, input and full deformation included (default %(default)s)",
    )
    add_renamed_option(
        p,
        ["--out"],
        ["-o", "--output"],
        required=True,
        metavar="DIR",
        help="folder for step-K meshes and deformation.json",
    )
    p.add_argument("--format", choices=("ply", "obj"), default="ply", help="mesh file format (default %(default)s)")
    declare_paths(p, inputs=("mesh", "selection"), folders=("out",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    out = check_output_folder(args.out)
    times = trajectory_times(args.steps)
    width = len(str(args.steps - 1))
    paths = [out / f"step-{k:0{width}d}.{args.format}" for k in range(args.steps)]
    for path in (*paths, out / "deformation.json"):
        check_not_protected(path)  # an input inside the output folder, at a name this run writes
    V, F = shape_mesh_in_original_frame(make_shape(args.mesh))
    deformation, selected, falloff = brush_from_arguments(args, V)
    weights = None if selected is None else selection_weights(V, selected, falloff)
    sequence = deformation_sequence(V, deformation, args.steps, weights)
    out.mkdir(exist_ok=True)
    files = [save_mesh(path, Vk, F).name for path, Vk in zip(paths, sequence, strict=True)]
    max_move = float(np.max(np.linalg.norm(sequence[-1] - V, axis=1)))
    write_json(
        out / "deformation.json",
        {
            "input": str(args.mesh),
            "frame": "the input mesh's own frame",
            "deformation": deformation.to_dict(),
            "selection": args.selection,
            "selected_vertices": None if selected is None else len(selected),
            "steps": args.steps,
            "times": times,
            "files": files,
            "vertices": len(V),
            "faces": len(F),
            "max_vertex_displacement": max_move,
        },
    )
    print(
        f"{args.brush}: {args.steps} meshes of {len(V)} vertices and {len(F)} faces (same faces), "
        f"largest vertex displacement {max_move:.4g}\nwrote {out}/{files[0]} .. {files[-1]} and deformation.json"
    )
