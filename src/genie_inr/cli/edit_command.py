"""``genie-inr edit``: the one-shot closed-form last-layer edit toward a target."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_head_option,
    add_json_option,
    add_lift_options,
    add_model_argument,
    add_output_option,
    load_checkpoint_head,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.edit_direct import (
    add_direct_options,
    check_direct_flags,
    locality_lines,
    parse_direct_request,
    parse_is_direct,
    run_direct_edit,
)
from genie_inr.cli.edit_lifted import parse_lift_request, run_lifted_edit
from genie_inr.cli.edit_points import add_point_options, run_point_edit
from genie_inr.cli.edit_sampling import add_sampling_options, parse_sampling
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.cli.process_group import mark_distributed
from genie_inr.configs import EditConfig
from genie_inr.edit import DEFAULT_RIDGE, RIDGE_SCALES, SOLVE_METHODS
from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEFAULT_LIFTED_RIDGE, DEFAULT_LIFTED_SAMPLES
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES

if TYPE_CHECKING:
    import numpy as np

    from genie_inr.checkpoint import Checkpoint
    from genie_inr.model import LastLayerModel

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "edit",
        help=COMMAND_HELP["edit"],
        description=(
            "Edit one head's last layer in closed form, dtheta = (G + gamma I)^-1 H^T y, toward a target given as "
            "mode amplitudes, a mesh, a blend of heads, raw y, drags of surface points or a brush (both as "
            "displacement-field targets y = -grad f . u, with optional keep regions, fixed points and volume). "
            "Reports the editability ratio eta, the residual and the locality of the edit, and writes a new "
            "checkpoint; every other head is left bit-identical."
        ),
    )
    add_model_argument(p, EditConfig)
    target = p.add_mutually_exclusive_group()
    add_config_option(target, "--amplitudes", EditConfig, "amplitudes", metavar="K=A,...")
    add_config_option(target, "--target", EditConfig, "target", metavar="MESH")
    add_config_option(target, "--blend", EditConfig, "blend", metavar="H:W,...")
    add_config_option(target, "--y", EditConfig, "y", metavar="FILE")
    add_direct_options(p, target)
    add_head_option(p, EditConfig)
    add_point_options(p, target)
    add_sampling_options(p, EditConfig, f"{DEFAULT_GRAM_SAMPLES}; a lifted model's {DEFAULT_LIFTED_SAMPLES}")
    add_lift_options(p, EditConfig)
    ridge = f"{DEFAULT_RIDGE:g}; a lifted model's {DEFAULT_LIFTED_RIDGE:g}"
    add_config_option(p, "--ridge", EditConfig, "ridge", ridge, type=float)
    add_config_option(p, "--ridge-scale", EditConfig, "ridge_scale", choices=RIDGE_SCALES)
    add_config_option(p, "--solver", EditConfig, "solver", choices=SOLVE_METHODS)
    add_output_option(p, EditConfig, "OUT.safetensors")
    add_device_option(p, EditConfig)
    add_json_option(p, EditConfig)
    declare_paths(
        p,
        inputs=("model", "target", "y", "base", "fix_points", "selection", "points"),
        outputs={"output": (".safetensors",), "json": ()},
        checkpoints=("model",),
    )
    mark_distributed(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    import numpy as np

    from genie_inr.checkpoint import checkpoint_base_shape, edit_record, sampling_surface
    from genie_inr.distributed import current_group
    from genie_inr.edit import (
        EditResult,
        EditSession,
        blend_parameters,
        check_nonzero_target,
        check_raw_target,
        edited_copy,
        head_blend_target,
        mode_target,
        parse_blend,
        parse_mode_coefficients,
        shape_target,
    )
    from genie_inr.gram import feature_dim, feature_matrix_bytes
    from genie_inr.io import check_output_path
    from genie_inr.modes import check_mode_index
    from genie_inr.sampling import sample_points
    from genie_inr.shapes import make_shape

    t_start = time.perf_counter()
    out = check_output_path(args.output)
    if args.json:
        check_output_path(args.json)
    given = [args.amplitudes, args.target, args.blend, args.y, args.drag, args.brush, args.points]
    if sum(g is not None for g in given) != 1:
        raise GenieInputError(
            "give exactly one target: --amplitudes, --target, --blend, --y, --drag, --brush or --points"
        )
    check_direct_flags(args)
    ckpt = load_checkpoint_head(args.model, args.head, args.device)
    lifted = parse_lift_request(args, ckpt)
    if args.n is None:
        args.n = DEFAULT_GRAM_SAMPLES if lifted is None else DEFAULT_LIFTED_SAMPLES
    if lifted is not None:
        return run_lifted_edit(args, ckpt, lifted, out, t_start)
    if args.ridge is None:
        args.ridge = DEFAULT_RIDGE
    if args.points:
        return run_point_edit(args, ckpt, out, t_start)
    model, K = ckpt.model, ckpt.model.num_heads
    require_memory(feature_matrix_bytes(args.n, feature_dim(model, args.bias)), f"--n {args.n}")
    coefficients = parse_mode_coefficients(args.amplitudes) if args.amplitudes is not None else None
    for k in coefficients or {}:
        check_mode_index(k, feature_dim(model, args.bias))
    weights = parse_blend(args.blend) if args.blend is not None else None
    if weights is not None:
        blend_parameters(np.zeros((K, 1)), weights)  # checks head indices before any work
    target_shape = make_shape(args.target, ckpt.normalization) if args.target is not None else None
    raw_points, raw_y = (
        parse_raw_y_file(Path(args.y), args.n, feature_dim(model, args.bias)) if args.y is not None else (None, None)
    )

    distribution = parse_sampling(args)
    base = checkpoint_base_shape(ckpt, args.head, args.base)
    direct = parse_direct_request(args, ckpt, base) if parse_is_direct(args) else None
    if raw_points is not None:
        X = raw_points
    else:
        X = sample_points(sampling_surface(ckpt, args.head, base, distribution), distribution, args.n, args.seed)
    t_sampled = time.perf_counter()
    session = EditSession(model, X, args.bias, args.ridge, args.ridge_scale, args.solver)

    y_def = None
    extra: dict[str, object] = {}
    if direct is not None:
        constrained, described, extra = run_direct_edit(args, direct, session)
        result = EditResult(constrained.delta, constrained.diagnostics)
        warnings = constrained.warnings()
    elif coefficients is not None:
        y = mode_target(session.H, session.modes, coefficients)
        described = f"modes {args.amplitudes}"
    elif target_shape is not None:
        sdf_target = target_shape.signed_distance(X)
        y = shape_target(sdf_target, X, session.head_output(args.head))
        if base is not None:
            y_def = shape_target(sdf_target, X, base.signed_distance(X))
        described = f"mesh {args.target}"
    elif weights is not None:
        y = head_blend_target(model, session.H, weights, args.head)
        described = f"blend {args.blend}"
    else:
        assert raw_y is not None
        y = check_raw_target(raw_y, len(X))
        described = f"raw y from {args.y}"
    if direct is None:
        result = session.solve(check_nonzero_target(y, described), args.head, y_def)
        warnings = result.diagnostics.warnings()
    d = result.diagnostics
    edited = edited_copy(model, args.head, result.delta, args.bias)
    record = edit_record(
        tool="edit",
        head=args.head,
        target=described,
        sampling=distribution.describe() if raw_points is None else f"points from {args.y}",
        n=len(X),
        seed=args.seed,
        bias=args.bias,
        ridge=args.ridge,
        ridge_scale=args.ridge_scale,
        method=d.method,
        diagnostics=d.to_dict(),
        warnings=warnings,
        **extra,
    )
    if not current_group().is_main:
        return  # rank 0 writes the outputs
    run_edit_outputs(out, args.json, edited, record, ckpt, t_start)
    print(f"edited head {args.head} toward {described} with N = {len(X)} samples ({record['sampling']})")
    print(
        f"eta = {d.eta:.4f} (share of the target realizable in one shot), relative residual = {d.relative_residual:.3e}"
    )
    if d.eta_deformation is not None:
        print(f"eta of the deformation alone (target - base shape) = {d.eta_deformation:.4f}")
    print(
        f"cond(G + gamma I) = {d.condition_number:.3g}, gamma = {d.gamma:.3g}, |dtheta| = {d.update_norm:.3g} "
        f"({d.update_relative:.2%} of the head), rms change at samples = {d.rms_change:.3g}"
    )
    print(
        f"time (ms): sampling {(t_sampled - t_start) * 1e3:.1f}, features {d.seconds_features * 1e3:.1f}, "
        f"Gram {d.seconds_gram * 1e3:.1f}, factorization {d.seconds_factorization * 1e3:.1f}, "
        f"solve {d.seconds_solve * 1e3:.2f}, diagnostics {d.seconds_diagnostics * 1e3:.2f}\nwrote {out}"
    )
    if direct is not None:
        print("\n".join(locality_lines(constrained.locality, constrained.inverse)))
    print_edit_warnings(warnings)


def run_edit_outputs(
    out: Path, json_path: str | None, edited: LastLayerModel, record: dict[str, Any], ckpt: Checkpoint, t_start: float
) -> None:
    """Write the edited checkpoint to ``out`` and, given ``json_path``, the edit's report: both files, or neither.

    The checkpoint is ``ckpt`` with the ``edited`` model and ``record`` appended to its edits; the report counts
    the command's wall time from ``t_start``.
    """
    from genie_inr.checkpoint import checkpoint_with_edits, edit_report, save_checkpoint_with_sha256
    from genie_inr.io import output_transaction, write_json

    with output_transaction():
        _, sha256 = save_checkpoint_with_sha256(out, checkpoint_with_edits(edited, [record], ckpt))
        if json_path:
            write_json(json_path, edit_report(record, str(out), sha256, time.perf_counter() - t_start))


def print_edit_warnings(warnings: list[str], edit: str = "") -> None:
    """Print an edit's warnings (``EditDiagnostics.warnings()``, say) to stderr, as ``edit`` does; ``edit`` names it."""
    for warning in warnings:
        print(f"genie-inr: warning: {edit + ': ' if edit else ''}{warning}", file=sys.stderr)


def parse_raw_y_file(path: Path, n: int, dim: int) -> tuple[np.ndarray | None, np.ndarray]:
    """Return the sample points (None: sample --n of them) and the target values of an ``--y`` file.

    A ``.npy`` holds y (n,) for the --n sampled points; an ``.npz`` holds 'points' (N, 3) and 'y' (N,).
    The shapes, dtypes and the memory of the N points' features (``dim`` wide) are checked from the arrays'
    headers before any data is read or decompressed.
    """
    import numpy as np

    from genie_inr.gram import feature_matrix_bytes
    from genie_inr.io import open_user_arrays

    with open_user_arrays(path, "y file") as arrays:
        if not arrays.is_archive:
            shape = arrays.shape()
            if len(shape) != 1:
                raise GenieInputError(f"y in {path} must be a vector (N,) of numbers, got shape {shape}")
            if shape[0] != n:
                raise GenieInputError(
                    f"y has {shape[0]} values, but --n is {n}: y must hold one value per sample point"
                )
            return None, arrays.load()
        if "y" not in arrays.names or "points" not in arrays.names:
            raise GenieInputError(f"{path} must hold arrays 'points' (N, 3) and 'y' (N,)")
        points_shape, y_shape = arrays.shape("points"), arrays.shape("y")
        if len(points_shape) != 2 or points_shape[1] != 3:
            raise GenieInputError(f"'points' in {path} must be a finite (N, 3) array, got shape {points_shape}")
        if y_shape != points_shape[:1]:
            raise GenieInputError(
                f"'y' in {path} must hold one value per point, shape ({points_shape[0]},), got shape {y_shape}"
            )
        require_memory(feature_matrix_bytes(points_shape[0], dim), f"the {points_shape[0]} points of {path}")
        points = arrays.load("points")
        if not np.all(np.isfinite(points)):
            raise GenieInputError(f"'points' in {path} must be a finite (N, 3) array: it holds NaN or Inf")
        return points, arrays.load("y")
