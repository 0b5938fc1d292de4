"""``genie-inr deform``: author an edit as a sequence of deformed meshes with a brush."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import add_config_argument, add_config_option, add_out_folder_option
from genie_inr.cli.brush_options import add_brush_options, parse_brush
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.configs import DeformConfig
from genie_inr.configs.deform_config import MESH_FORMATS
from genie_inr.errors import GenieInputError
from genie_inr.io import check_not_protected
from genie_inr.memory import format_bytes

if TYPE_CHECKING:
    pass


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "deform",
        help=COMMAND_HELP["deform"],
        description=(
            "Deform a mesh with a regularized-Kelvinlet brush (grab, twist, scale) or a hinge bend, and write "
            "STEPS meshes from the input (step 0) to the full deformation (last step), with the input's faces, "
            "plus deformation.json. Coordinates are in the mesh's own frame."
        ),
    )
    add_config_argument(p, DeformConfig, "mesh", metavar="MESH")
    add_brush_options(p, DeformConfig, brush_required=True, radius_default="the selection's rms radius")
    add_config_option(p, "--steps", DeformConfig, "steps", type=int)
    add_out_folder_option(p, DeformConfig, required=True)
    add_config_option(p, "--format", DeformConfig, "format", choices=MESH_FORMATS)
    declare_paths(p, inputs=("mesh", "selection"), folders=("out",))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.deform import (
        check_brush_scale,
        deformation_steps,
        largest_displacement,
        selection_weights,
        trajectory_times,
    )
    from genie_inr.io import check_output_folder, staged_output_folder, write_json
    from genie_inr.shapes import make_shape, save_mesh, shape_mesh_in_original_frame

    out = check_output_folder(args.out)
    times = trajectory_times(args.steps)
    width = len(str(args.steps - 1))
    paths = [out / f"step-{k:0{width}d}.{args.format}" for k in range(args.steps)]
    for path in (*paths, out / "deformation.json"):
        check_not_protected(path)  # an input inside the output folder, at a name this run writes
    shape = make_shape(args.mesh)
    V, F = shape_mesh_in_original_frame(shape)
    deformation, selected, falloff = parse_brush(args, V)
    norm = shape.normalization
    check_brush_scale(deformation, norm.center, norm.scale, None if selected is None else falloff)
    weights = None if selected is None else selection_weights(V, selected, falloff)
    steps = deformation_steps(V, deformation, args.steps, weights)  # the full stroke is computed and checked here
    check_disk_space(out, args.steps, len(V), len(F), args.format)
    with staged_output_folder(out) as folder:  # the meshes and deformation.json together, or none of them
        files, last = [], V
        for path, Vk in zip(paths, steps, strict=True):  # one step in memory at a time, written as it comes
            files.append(save_mesh(folder.path / path.name, Vk, F).name)
            last = Vk
        max_move = largest_displacement(last - V)
        write_json(
            folder.path / "deformation.json",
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


#: Bytes per vertex and per face of the mesh files, at least: binary PLY holds three doubles and a face's count
#: byte and three 4-byte indices; OBJ 17 significant digits a coordinate (at least 18 characters each).
MESH_FILE_BYTES = {"ply": (24, 13), "obj": (3 * 18 + 3, 3 * 2 + 3)}


def check_disk_space(out: Path, steps: int, vertices: int, faces: int, file_format: str) -> None:
    """Refuse ``--steps`` whose meshes cannot fit in the free space of the output folder's file system."""
    per_vertex, per_face = MESH_FILE_BYTES[file_format]
    need = steps * (vertices * per_vertex + faces * per_face)
    folder = out if out.exists() else out.parent
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return  # not known: the atomic writes still refuse a full disk, one file at a time
    if need > free:
        raise GenieInputError(
            f"--steps {steps} writes about {format_bytes(need)} of meshes ({steps} x {vertices} vertices), more "
            f"than the {format_bytes(free)} free in {folder}"
        )
