"""``genie-inr edit --drag`` and ``--brush``: displacement-field targets with keep regions and constraints."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from genie_inr.cli.arguments import add_config_option
from genie_inr.cli.brush_options import add_brush_options, parse_brush
from genie_inr.configs import EditConfig
from genie_inr.configs.shared_options import FRAMES
from genie_inr.edit import DEFAULT_DRAG_RADIUS, FAR_RADII, TARGET_ORDERS
from genie_inr.errors import GenieInputError
from genie_inr.io import open_regular_file

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from genie_inr.checkpoint import Checkpoint
    from genie_inr.deform import Deformation
    from genie_inr.edit import (
        ConstrainedEditResult,
        Drag,
        EditSession,
        InversePoints,
        LocalityDiagnostics,
        RegionWeights,
    )
    from genie_inr.shapes import Shape


def add_direct_options(parser: argparse.ArgumentParser, target: argparse._MutuallyExclusiveGroup) -> None:
    """Add --drag (to the target group), the brush flags, --keep-beyond, --keep-weight, --keep-volume,
    --fix-points, --far-distance, --brush-target and --frame."""
    add_config_option(target, "--drag", EditConfig, "drag", action="append", metavar="PX,PY,PZ:QX,QY,QZ")
    radius = f"a drag's {DEFAULT_DRAG_RADIUS} in the normalized frame, a brush's the selection's rms radius"
    add_brush_options(parser, EditConfig, brush_required=False, radius_default=radius)
    add_config_option(parser, "--keep-beyond", EditConfig, "keep_beyond", type=float, metavar="K")
    add_config_option(parser, "--keep-weight", EditConfig, "keep_weight", type=float)
    add_config_option(parser, "--keep-volume", EditConfig, "keep_volume", action="store_true")
    add_config_option(parser, "--fix-points", EditConfig, "fix_points", metavar="FILE")
    far = f"--keep-beyond, else {FAR_RADII:g} radii"
    add_config_option(parser, "--far-distance", EditConfig, "far_distance", far, type=float)
    add_config_option(parser, "--brush-target", EditConfig, "brush_target", choices=TARGET_ORDERS)
    add_config_option(parser, "--frame", EditConfig, "frame", choices=FRAMES)


def parse_is_direct(args: argparse.Namespace) -> bool:
    """Whether the edit is a drag or a brush."""
    return bool(args.drag) or args.brush is not None


@dataclass(frozen=True)
class DirectRequest:
    """The parsed drags or brush, every length and point in the normalized frame."""

    drags: list[Drag] | None
    deformation: Deformation | None
    selected_anchors: NDArray[np.float64] | None
    selection_falloff: float
    radius: float | None
    keep_beyond: float | None
    far_distance: float | None
    fixed_points: NDArray[np.float64] | None
    scale: float
    """Normalized length per unit of the user's frame."""


def check_direct_flags(args: argparse.Namespace) -> None:
    """Raise GenieInputError when a brush or direct-edit flag is given to an edit it does not apply to."""
    brush_only = ("center", "move", "angle", "axis", "factor", "hinge", "falloff", "selection")
    if args.brush is None:
        given = [name for name in brush_only if getattr(args, name) is not None] + (["biscale"] if args.biscale else [])
        if given:
            raise GenieInputError(f"--{given[0].replace('_', '-')} applies to --brush only")
    if not parse_is_direct(args):
        direct_only = ("radius", "keep_beyond", "fix_points", "far_distance")
        given = [name for name in direct_only if getattr(args, name) is not None]
        given += ["keep_volume"] if args.keep_volume else []
        if given:
            raise GenieInputError(f"--{given[0].replace('_', '-')} applies to --drag and --brush only")


def parse_direct_request(args: argparse.Namespace, ckpt: Checkpoint, base: Shape | None) -> DirectRequest:
    """Read and check every direct-edit flag before any work; raise GenieInputError on bad input."""
    import numpy as np

    from genie_inr.deform import check_brush_length, check_brush_scale
    from genie_inr.edit import Drag, domain_points
    from genie_inr.shapes import shape_mesh_in_original_frame

    if args.drag and args.brush is not None:
        raise GenieInputError("give --drag or --brush, not both")
    original = args.frame == "original"
    norm = ckpt.normalization
    scale = norm.scale if original else 1.0

    def to_normalized(points: NDArray[np.float64]) -> NDArray[np.float64]:
        return norm.to_normalized(points) if original else points

    def length(value: float | None, flag: str) -> float | None:
        if value is None:
            return None
        if not (np.isfinite(value) and value > 0.0):
            raise GenieInputError(f"{flag} must be a positive number, got {value}")
        return value * scale

    keep = length(args.keep_beyond, "--keep-beyond")
    far = length(args.far_distance, "--far-distance")
    fixed = None
    if args.fix_points:
        fixed = domain_points(to_normalized(parse_points_file(Path(args.fix_points))), "fixed point")
    if args.drag:
        P, Q = zip(*(parse_drag(text) for text in args.drag), strict=True)
        Pn = domain_points(to_normalized(np.array(P)), "handle")
        Qn = domain_points(to_normalized(np.array(Q)), "handle target")
        drags = [Drag.between(p, q) for p, q in zip(Pn, Qn, strict=True)]
        if args.radius is not None:
            check_brush_length(args.radius, "--radius", scale)
        radius = length(args.radius, "--radius") if args.radius is not None else DEFAULT_DRAG_RADIUS
        return DirectRequest(drags, None, None, 0.0, radius, keep, far, fixed, scale)
    V = None
    if args.selection:
        if base is None:
            raise GenieInputError("--selection indexes the base mesh's vertices: give --base")
        V = shape_mesh_in_original_frame(base)[0] if original else base.V
    deformation, selected, falloff = parse_brush(args, V)
    anchors = None if selected is None or V is None else to_normalized(V[selected])
    # In proportion to the shape, before the stroke is mapped (a huge --move would overflow on the way).
    check_brush_scale(
        deformation, norm.center if original else (0.0, 0.0, 0.0), scale, None if selected is None else falloff
    )
    if original:
        deformation = deformation.in_frame(norm.center, norm.scale)
    domain_points(np.array([deformation.center]), "brush centre")
    return DirectRequest(None, deformation, anchors, falloff * scale, None, keep, far, fixed, scale)


def run_direct_edit(
    args: argparse.Namespace, request: DirectRequest, session: EditSession
) -> tuple[ConstrainedEditResult, str, dict[str, object]]:
    """Return the edit, a description and the record fields (projections, frame) of a drag or brush."""
    from genie_inr.deform import anchor_weights
    from genie_inr.edit import ConstrainedEditor, project_drags

    editor = ConstrainedEditor(session, args.head)
    record: dict[str, object] = {"frame": args.frame, "lengths_in_diagnostics": "normalized frame"}
    if request.drags is not None:
        assert request.radius is not None
        drags, moved = project_drags(session.model, request.drags, args.head)
        result = editor.drag(drags, request.radius, **parse_drag_keywords(args, request))
        record["drags"] = [{"point": d.point, "target": d.target} for d in drags]
        record["handle_projection_distance"] = (moved / request.scale).tolist()
        record["drag_radius"] = request.radius
        described = f"{len(drags)} drag{'s' if len(drags) > 1 else ''} (radius {request.radius:.4g})"
    else:
        deformation = request.deformation
        assert deformation is not None
        weights: RegionWeights | None = None
        if request.selected_anchors is not None:  # a function of points: the pullback needs the stroke off the samples
            anchors, falloff = request.selected_anchors, request.selection_falloff

            def in_selection(P: NDArray[np.float64]) -> NDArray[np.float64]:
                return anchor_weights(P, anchors, falloff)

            weights = in_selection

        result = editor.brush(
            deformation,
            weights,
            keep_beyond=request.keep_beyond,
            keep_weight=args.keep_weight,
            keep_volume=args.keep_volume,
            fixed_points=request.fixed_points,
            far_distance=request.far_distance,
            order=args.brush_target,
        )
        record["brush"] = deformation.to_dict()
        record["brush_target"] = args.brush_target
        record["inverse"] = result.to_dict()["inverse"]
        described = f"{deformation.brush} brush (displacement-field target)"
    record.update(
        keep_beyond=request.keep_beyond,
        keep_weight=args.keep_weight if request.keep_beyond is not None else None,
        keep_volume=args.keep_volume,
        fixed_points=None if request.fixed_points is None else len(request.fixed_points),
        seconds_gradients=editor.seconds_gradients,
        seconds_base_surface=editor.surface.seconds,
        locality=result.locality.to_dict(),
        seconds_target=result.seconds_target,
    )
    return result, described, record


def parse_drag_keywords(args: argparse.Namespace, request: DirectRequest) -> dict[str, Any]:
    """Return the keep, volume, fixed-point and far-surface arguments of a drag, plain or lifted, from the flags."""
    return {
        "keep_beyond": request.keep_beyond,
        "keep_weight": args.keep_weight,
        "keep_volume": args.keep_volume,
        "fixed_points": request.fixed_points,
        "far_distance": request.far_distance,
    }


def locality_lines(L: LocalityDiagnostics, inverse: InversePoints | None = None) -> list[str]:
    """Return the locality numbers (and a brush's inverse-map check) as printable lines."""
    lines = []
    if L.handle_miss:
        lines.append("handle miss |f'(q)| = " + ", ".join(f"{m:.2e}" for m in L.handle_miss))
    if L.keep_rms_change is not None:
        lines.append(f"keep region: {L.keep_samples} samples, rms SDF change {L.keep_rms_change:.3g}")
    if L.far_mean_normal_motion is not None:
        lines.append(
            f"base surface farther than {L.far_distance:.3g} ({L.far_surface_points} points): normal motion mean "
            f"{L.far_mean_normal_motion:.3g}, max {L.far_max_normal_motion:.3g} (first order)"
        )
    if L.volume_change is not None and L.volume_base:
        lines.append(
            f"volume change {L.volume_change:.3g} ({L.volume_change / L.volume_base:.3%} of {L.volume_base:.4g}, "
            "first order)"
        )
    if L.constraint_names:
        worst = max(abs(r) for r in L.constraint_residuals)
        lines.append(f"{len(L.constraint_names)} exact constraints, largest residual {worst:.2e}")
    if inverse is not None:
        lines.append(
            f"inverse map of the stroke: |z + u(z) - x| <= {inverse.max_residual:.1e} at "
            f"{len(inverse.residual) - inverse.unconverged} samples, none found at {inverse.unconverged}"
        )
    return lines


def parse_drag(text: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    import numpy as np

    usage = "--drag expects PX,PY,PZ:QX,QY,QZ (the surface point, then where it goes)"
    p, found, q = text.partition(":")
    try:
        if not found:
            raise ValueError
        P, Q = (np.array([float(c) for c in part.split(",")]) for part in (p, q))
    except ValueError:
        raise GenieInputError(f"cannot read '{text}': {usage}") from None
    if P.shape != (3,) or Q.shape != (3,):
        raise GenieInputError(f"cannot read '{text}': {usage}")
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(Q))):
        raise GenieInputError(f"'{text}' holds NaN or Inf coordinates: {usage}")
    return P, Q


def parse_points_file(path: Path) -> NDArray[np.float64]:
    """Return the (k, 3) points of a ``--fix-points`` file: .npy (shape and dtype checked from its header) or text."""
    import numpy as np

    from genie_inr.io import load_user_array

    if path.suffix.lower() == ".npy":
        return load_user_array(path, "points file", ndim=2, columns=(3,))
    with open_regular_file(path, "points file") as handle:
        try:
            P = np.loadtxt(handle, dtype=np.float64, delimiter=None, ndmin=2)
        except (OSError, ValueError) as exc:
            raise GenieInputError(
                f"cannot read points from {path}: .npy, or text with X Y Z per line ({str(exc)[:80]})"
            ) from None
    if P.ndim != 2 or P.shape[1] != 3:
        raise GenieInputError(f"{path} must hold points of shape (k, 3), got {P.shape}")
    return P
