"""``genie-inr deform``: author an edit as a sequence of deformed meshes with a brush."""

from __future__ import annotations

import argparse

import numpy as np

from genie_inr.deform import (
    BRUSHES,
    DEFAULT_POISSON_RATIO,
    Deformation,
    deformation_sequence,
    load_vertex_selection,
    selection_weights,
    trajectory_times,
)
from genie_inr.errors import GenieInputError
from genie_inr.io import check_output_folder, write_json
from genie_inr.shapes import make_shape, save_mesh, shape_mesh_in_original_frame


def vector3(text: str) -> tuple[float, float, float]:
    """argparse type: ``X,Y,Z`` as three finite floats."""
    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        x, y, z = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers X,Y,Z, got '{text}'") from None
    if not all(np.isfinite((x, y, z))):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got '{text}'")
    return (x, y, z)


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
    p.add_argument("--brush", required=True, choices=BRUSHES, help="grab, twist, scale (Kelvinlets) or bend")
    p.add_argument("--center", type=vector3, metavar="X,Y,Z", help="brush centre (default: the selection's centroid)")
    p.add_argument(
        "--radius",
        type=float,
        help="Kelvinlet radius eps, or the bent ball's radius (default: the selection's rms radius)",
    )
    p.add_argument("--move", type=vector3, metavar="DX,DY,DZ", help="grab: displacement of the centre")
    p.add_argument("--angle", type=float, metavar="DEG", help="twist, bend: rotation angle in degrees")
    p.add_argument("--axis", type=vector3, metavar="AX,AY,AZ", help="twist, bend: rotation axis")
    p.add_argument("--factor", type=float, metavar="S", help="scale: scale factor at the centre")
    p.add_argument("--hinge", type=vector3, metavar="X,Y,Z", help="bend: a point of the hinge line (default: centre)")
    p.add_argument("--falloff", type=float, help="bend and selections: width of the smooth falloff (default radius/2)")
    p.add_argument(
        "--poisson-ratio",
        type=float,
        default=DEFAULT_POISSON_RATIO,
        help=f"grab, scale: the material's Poisson ratio in (-1, 0.5] (default {DEFAULT_POISSON_RATIO})",
    )
    p.add_argument("--biscale", action="store_true", help="Kelvinlets: bi-scale field, decaying as 1/r^3 (more local)")
    p.add_argument(
        "--selection",
        metavar="FILE",
        help="vertex selection file (0-based indices): the brush acts on these vertices, with a smooth falloff",
    )
    p.add_argument(
        "--steps", type=int, default=5, help="meshes to write, input and full deformation included (default 5)"
    )
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="folder for step-K meshes and deformation.json")
    p.add_argument("--format", choices=("ply", "obj"), default="ply", help="mesh file format (default ply)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    out = check_output_folder(args.output)
    times = trajectory_times(args.steps)
    V, F = shape_mesh_in_original_frame(make_shape(args.mesh))
    weights = None
    selected = None
    center, radius = args.center, args.radius
    if args.selection:
        selected = load_vertex_selection(args.selection, len(V))
        if center is None:
            center = tuple(float(c) for c in V[selected].mean(axis=0))
        if radius is None:
            radius = float(np.sqrt(np.mean(np.sum((V[selected] - np.asarray(center)) ** 2, axis=1)))) or 1e-3
    if center is None or radius is None:
        raise GenieInputError("give --center and --radius, or a --selection file")
    deformation = Deformation(
        brush=args.brush,
        center=center,
        radius=radius,
        move=args.move,
        angle_degrees=args.angle,
        axis=args.axis,
        factor=args.factor,
        poisson_ratio=args.poisson_ratio,
        biscale=args.biscale,
        hinge=args.hinge,
        falloff=args.falloff if args.brush == "bend" else None,
    )
    if selected is not None:
        weights = selection_weights(V, selected, args.falloff if args.falloff is not None else radius / 2.0)
    sequence = deformation_sequence(V, deformation, args.steps, weights)
    out.mkdir(exist_ok=True)
    width = len(str(args.steps - 1))
    files = []
    for k, Vk in enumerate(sequence):
        files.append(save_mesh(out / f"step-{k:0{width}d}.{args.format}", Vk, F).name)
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
