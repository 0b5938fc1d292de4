"""``genie-inr render``: meshes to a PNG, side by side."""

from __future__ import annotations

import argparse

from genie_inr.cli.command_paths import declare_paths
from genie_inr.errors import GenieInputError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render meshes to a PNG",
        description="Render one or more meshes (files or shape names) side by side into a PNG, headless.",
    )
    p.add_argument("meshes", nargs="+", metavar="MESH", help="mesh files or shape names, left to right")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png", help="picture to write")
    p.add_argument("--titles", nargs="+", metavar="TITLE", help="one title per mesh")
    p.add_argument("--caption", help="a line of text under the pictures")
    p.add_argument("--up", choices=("x", "y", "z"), default="y", help="axis drawn pointing up (default %(default)s)")
    p.add_argument("--size", type=int, default=800, help="pixels per panel side (default %(default)s)")
    p.add_argument(
        "--separate-views",
        action="store_true",
        help="frame each mesh on its own (default: one shared view, to compare)",
    )
    declare_paths(p, inputs=("meshes",), outputs={"output": (".png",)})
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.io import check_output_path
    from genie_inr.render import check_picture_size, render_meshes
    from genie_inr.shapes import make_shape, shape_mesh_in_original_frame

    out = check_output_path(args.output)
    if args.titles is not None and len(args.titles) != len(args.meshes):
        raise GenieInputError(f"{len(args.titles)} titles for {len(args.meshes)} meshes")
    check_picture_size(len(args.meshes), args.size)
    meshes = [shape_mesh_in_original_frame(make_shape(m)) for m in args.meshes]
    render_meshes(
        meshes,
        out,
        titles=args.titles,
        caption=args.caption,
        panel_size=args.size,
        up=args.up,
        shared_view=not args.separate_views,
    )
    print(f"rendered {len(meshes)} mesh(es)\nwrote {out}")
