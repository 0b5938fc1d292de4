"""``genie-inr render``: meshes to a PNG, side by side."""

from __future__ import annotations

import argparse

from genie_inr.cli.arguments import add_config_argument, add_config_option, add_output_option, add_up_option
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.configs import RenderConfig
from genie_inr.errors import GenieInputError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help=COMMAND_HELP["render"],
        description="Render one or more meshes (files or shape names) side by side into a PNG, headless.",
    )
    add_config_argument(p, RenderConfig, "meshes", nargs="+", metavar="MESH")
    add_output_option(p, RenderConfig, "OUT.png")
    add_config_option(p, "--titles", RenderConfig, "titles", nargs="+", metavar="TITLE")
    add_config_option(p, "--caption", RenderConfig, "caption")
    add_up_option(p, RenderConfig)
    add_config_option(p, "--size", RenderConfig, "size", type=int)
    add_config_option(p, "--separate-views", RenderConfig, "separate_views", action="store_true")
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
