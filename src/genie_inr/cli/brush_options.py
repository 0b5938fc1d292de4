"""The brush flags of ``deform`` and ``edit --brush``, parsed in this one place."""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import add_config_option
from genie_inr.cli.validation import MAX_BRUSH_MAGNITUDE
from genie_inr.deform import BRUSHES
from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from genie_inr.configs import BrushOptions
    from genie_inr.deform import Deformation


def parse_vector3(text: str) -> tuple[float, float, float]:
    """argparse type: ``X,Y,Z`` as three finite floats, each at most MAX_BRUSH_MAGNITUDE (1e100) in magnitude."""
    shown = text if len(text) <= 60 else text[:57] + "..."
    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        x, y, z = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers X,Y,Z, got '{shown}'") from None
    if not all(math.isfinite(c) for c in (x, y, z)):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got '{shown}'")
    if max(abs(x), abs(y), abs(z)) > MAX_BRUSH_MAGNITUDE:
        raise argparse.ArgumentTypeError(
            f"each coordinate must be at most {MAX_BRUSH_MAGNITUDE:g} in magnitude, got '{shown}'"
        )
    return (x, y, z)


def add_brush_options(
    parser: argparse.ArgumentParser, cls: type[BrushOptions], brush_required: bool, radius_default: str
) -> None:
    """Add --brush, --center, --radius, --move, --angle, --axis, --factor, --hinge, --falloff,
    --poisson-ratio, --biscale and --selection, from the fields of ``cls``; ``radius_default`` says what a missing
    --radius means."""
    add_config_option(parser, "--brush", cls, "brush", required=brush_required, metavar="|".join(BRUSHES))
    add_config_option(
        parser, "--center", cls, "center", "the selection's centroid", type=parse_vector3, metavar="X,Y,Z"
    )
    add_config_option(parser, "--radius", cls, "radius", radius_default, type=float)
    add_config_option(parser, "--move", cls, "move", type=parse_vector3, metavar="DX,DY,DZ")
    add_config_option(parser, "--angle", cls, "angle", type=float, metavar="DEG")
    add_config_option(parser, "--axis", cls, "axis", type=parse_vector3, metavar="AX,AY,AZ")
    add_config_option(parser, "--factor", cls, "factor", type=float, metavar="S")
    add_config_option(parser, "--hinge", cls, "hinge", "the centre", type=parse_vector3, metavar="X,Y,Z")
    add_config_option(parser, "--falloff", cls, "falloff", "radius/2", type=float)
    add_config_option(parser, "--poisson-ratio", cls, "poisson_ratio", type=float)
    add_config_option(parser, "--biscale", cls, "biscale", action="store_true")
    add_config_option(parser, "--selection", cls, "selection", metavar="FILE")


def parse_brush(
    args: argparse.Namespace, V: NDArray[np.float64] | None
) -> tuple[Deformation, NDArray[np.int64] | None, float]:
    """Return the stroke, the selected vertex indices (None without --selection) and the selection's falloff.

    ``V`` (n, 3) are the vertices a --selection indexes (None: no mesh to select on), in the frame
    the flags are given in. Without --center or --radius a selection supplies them: its centroid
    and its rms radius about it.
    """
    import numpy as np

    from genie_inr.deform import Deformation, load_vertex_selection

    selected = None
    center, radius = args.center, args.radius
    if args.selection:
        if V is None:
            raise GenieInputError("--selection needs a mesh whose vertices it indexes (give --base)")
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
    falloff = args.falloff if args.falloff is not None else radius / 2.0
    return deformation, selected, falloff
