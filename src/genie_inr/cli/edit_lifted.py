"""``genie-inr edit --lift M`` and edits of a lifted checkpoint: the lifted flags and run (called by ``edit_command``).

A lifted model (``genie-inr lift``, or ``--lift M`` here, which lifts on the fly) is edited on its lifted
features: drags by :class:`~genie_inr.lift.LiftedDragEditor` (the local solve: only the functions near the
handles change), mesh, blend and raw targets by :class:`~genie_inr.lift.LiftedEditSession`. The checkpoint
written is lifted too. Mode amplitudes, brushes and point clouds name the plain model's Gram or solver and
are refused with a one-line error.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from genie_inr.checkpoint import Checkpoint
    from genie_inr.cli.edit_direct import DirectRequest
    from genie_inr.lift import LiftedDragResult, LiftedEditSession, LiftedModel

#: The edit flags a lifted edit does not take, with the reason the error gives.
_PLAIN_ONLY = {
    "amplitudes": "mode amplitudes name the plain model's Gram modes; edit the plain model, or give a mesh or raw y",
    "brush": "brushes edit the plain last layer; brush the plain model, or drag the lifted one",
    "points": "point-cloud edits solve on the plain last layer; edit the plain model",
}


def parse_lift_request(args: argparse.Namespace, ckpt: Checkpoint) -> LiftedModel | None:
    """Return the lifted model the edit acts on (the checkpoint's own, or lifted by --lift), or None: a plain edit.

    Raises GenieInputError for --lift on a lifted checkpoint and for a target a lifted edit does not take.
    """
    from genie_inr.lift import LiftedModel, lift

    lifted = ckpt.model if isinstance(ckpt.model, LiftedModel) else None
    if args.lift is not None:
        if lifted is not None:
            p = lifted.partition
            raise GenieInputError(
                f"--lift: {args.model} is lifted already ({p.functions_per_axis}^3 degree-{p.degree} B-splines): "
                "edit it without --lift"
            )
        lifted = lift(ckpt.model, args.lift, args.lift_degree)
    if lifted is None:
        return None
    for name, why in _PLAIN_ONLY.items():
        if getattr(args, name) is not None:
            raise GenieInputError(f"--{name} does not apply to a lifted model: {why}")
    if args.solver != "eigh":
        raise GenieInputError("--solver does not apply to a lifted model: its edits solve by Cholesky")
    return lifted


def run_lifted_edit(args: argparse.Namespace, ckpt: Checkpoint, model: LiftedModel, out: Path, t_start: float) -> None:
    """Run the edit of the lifted ``model`` (output paths already checked): solve, write the checkpoint and JSON."""
    from genie_inr.checkpoint import checkpoint_base_shape, edit_record, sampling_surface
    from genie_inr.cli.edit_command import parse_raw_y_file, print_edit_warnings, run_edit_outputs
    from genie_inr.cli.edit_direct import parse_direct_request, parse_is_direct
    from genie_inr.cli.edit_sampling import parse_sampling
    from genie_inr.cli.memory_estimate import require_memory
    from genie_inr.edit import check_nonzero_target, edited_copy
    from genie_inr.lift import (
        LIFTED_EDIT_BIAS,
        LiftedEditSession,
        lift_record,
        lifted_edit_warnings,
        lifted_gram_bytes,
    )
    from genie_inr.sampling import sample_points

    ridge = DEFAULT_LIFTED_RIDGE if args.ridge is None else args.ridge
    require_memory(lifted_gram_bytes(model), f"a lifted edit on {model.partition.functions_per_axis}^3 functions")
    distribution = parse_sampling(args)
    base = checkpoint_base_shape(ckpt, args.head, args.base)
    direct = parse_direct_request(args, ckpt, base) if parse_is_direct(args) else None
    X, raw_y = (None, None) if args.y is None else parse_raw_y_file(Path(args.y), args.n, model.final.in_features)
    if X is None:
        X = sample_points(sampling_surface(ckpt, args.head, base, distribution), distribution, args.n, args.seed)
    t_sampled = time.perf_counter()
    session = LiftedEditSession(model, X, ridge, args.ridge_scale)
    extra: dict[str, object] = {"lift": lift_record(model), "lifted_on_the_fly": args.lift is not None}
    lines: list[str] = []
    if direct is not None:
        result, described, drag_record, lines = run_lifted_drag(args, direct, session)
        d, warnings, delta = result.diagnostics, result.warnings(), result.delta
        extra.update(drag_record)
    else:
        y, described = run_lifted_target(args, ckpt, session, raw_y)
        edit = session.solve(check_nonzero_target(y, described), args.head)
        d, delta = edit.diagnostics, edit.delta
        bounds = session.update_bounds(delta, args.head)
        warnings = lifted_edit_warnings(d, bounds)
        extra["bounds"] = bounds.to_dict()
    edited = edited_copy(model, args.head, delta, LIFTED_EDIT_BIAS)
    record = edit_record(
        tool="edit",
        head=args.head,
        target=described,
        sampling=distribution.describe() if raw_y is None or args.y.endswith(".npy") else f"points from {args.y}",
        n=len(X),
        seed=args.seed,
        bias=LIFTED_EDIT_BIAS,
        ridge=ridge,
        ridge_scale=args.ridge_scale,
        method=d.method,
        diagnostics=d.to_dict(),
        warnings=warnings,
        **extra,
    )
    from genie_inr.distributed import current_group

    if not current_group().is_main:
        return
    run_edit_outputs(out, args.json, edited, record, ckpt, t_start)
    p = model.partition
    print(
        f"edited head {args.head} of the model lifted onto {p.functions_per_axis}^3 degree-{p.degree} B-splines "
        f"({d.dim:,} unknowns) toward {described} with N = {len(X)} samples ({record['sampling']})"
    )
    print(
        f"eta = {d.eta:.4f} (share of the target realizable in one shot), relative residual = {d.relative_residual:.3e}"
    )
    print(f"gamma = {d.gamma:.3g}, rms change at samples = {d.rms_change:.3g}")
    print(
        f"time (ms): sampling {(t_sampled - t_start) * 1e3:.1f}, features {d.seconds_features * 1e3:.1f}, "
        f"Gram {d.seconds_gram * 1e3:.1f}, factorization {d.seconds_factorization * 1e3:.1f}, "
        f"solve {d.seconds_solve * 1e3:.2f}, diagnostics {d.seconds_diagnostics * 1e3:.2f}\nwrote {out}"
    )
    if lines:
        print("\n".join(lines))
    print_edit_warnings(warnings)


def run_lifted_target(
    args: argparse.Namespace, ckpt: Checkpoint, session: LiftedEditSession, raw_y: NDArray[np.float64] | None
) -> tuple[NDArray[np.float64], str]:
    """Return y at the session's samples and its description, for --target, --blend or --y."""
    from genie_inr.edit import blend_of_outputs, check_raw_target, parse_blend, shape_target
    from genie_inr.model import evaluate_sdf
    from genie_inr.shapes import make_shape

    X = session.X
    if args.target is not None:
        target = make_shape(args.target, ckpt.normalization)
        return shape_target(target.signed_distance(X), X, session.head_output(args.head)), f"mesh {args.target}"
    if args.blend is not None:
        y = blend_of_outputs(evaluate_sdf(session.model, X), parse_blend(args.blend), args.head)
        return y, f"blend {args.blend}"
    assert raw_y is not None
    return check_raw_target(raw_y, len(X)), f"raw y from {args.y}"


def run_lifted_drag(
    args: argparse.Namespace, request: DirectRequest, session: LiftedEditSession
) -> tuple[LiftedDragResult, str, dict[str, object], list[str]]:
    """Return the lifted drag's result, description, record fields and locality lines."""
    from genie_inr.cli.edit_direct import locality_lines, parse_drag_keywords
    from genie_inr.edit import project_drags
    from genie_inr.lift import LiftedDragEditor

    assert request.drags is not None and request.radius is not None  # brushes are refused before
    editor = LiftedDragEditor(session, args.head)
    drags, moved = project_drags(session.model, request.drags, args.head)
    result = editor.drag(drags, request.radius, **parse_drag_keywords(args, request))
    record: dict[str, object] = {
        "frame": args.frame,
        "lengths_in_diagnostics": "normalized frame",
        "drags": [{"point": d.point, "target": d.target} for d in drags],
        "handle_projection_distance": (moved / request.scale).tolist(),
        "drag_radius": request.radius,
        "keep_beyond": request.keep_beyond,
        "keep_weight": args.keep_weight if request.keep_beyond is not None else None,
        "keep_volume": args.keep_volume,
        "fixed_points": None if request.fixed_points is None else len(request.fixed_points),
        "lifted_drag": result.to_dict(),
        "locality": result.locality.to_dict(),
    }
    described = f"{len(drags)} drag{'s' if len(drags) > 1 else ''} (radius {request.radius:.4g})"
    lines = locality_lines(result.locality) + [
        f"{len(result.functions)} of {session.features.num_functions} functions free ({result.solve} solve); "
        f"largest function change bound {float(result.bounds.bounds.max()):.3g}"
    ]
    return result, described, record, lines
