"""``genie-inr modes``: the Gram spectrum, deformation modes and explained fractions of a model."""

from __future__ import annotations

import argparse
import logging
import time
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import (
    add_config_option,
    add_device_option,
    add_head_option,
    add_json_option,
    add_model_argument,
    add_renamed_option,
    add_up_option,
    load_checkpoint_head,
    resolution,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.edit_sampling import add_sampling_options, parse_sampling
from genie_inr.cli.memory_estimate import require_memory
from genie_inr.cli.process_group import mark_distributed
from genie_inr.cli.validation import parse_index_list
from genie_inr.configs import ModesConfig
from genie_inr.mesh import HALVINGS
from genie_inr.mesh.grid_memory import grid_features_bytes

if TYPE_CHECKING:
    from genie_inr.mesh import DisplacedMode

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "modes",
        help=COMMAND_HELP["modes"],
        description=(
            "Sample N points from a distribution, accumulate the Gram G = H^T H of the penultimate features "
            "in float64, and report its spectrum and each head's explained fraction ||V_k V_k^T w||^2/||w||^2."
        ),
    )
    add_model_argument(p, ModesConfig)
    add_renamed_option(p, ["--num-modes"], ["--k"], ModesConfig, "num_modes", type=int, metavar="K")
    add_sampling_options(p, ModesConfig)
    add_config_option(p, "--normalize", ModesConfig, "normalize", action="store_true")
    add_config_option(p, "--render", ModesConfig, "render", metavar="OUT.png")
    add_renamed_option(p, ["--modes"], ["--render-modes"], ModesConfig, "modes", metavar="I,J,...")
    add_config_option(p, "--amplitude", ModesConfig, "amplitude", type=float)
    add_config_option(p, "--resolution", ModesConfig, "resolution", type=resolution)
    add_up_option(p, ModesConfig)
    add_head_option(p, ModesConfig)
    add_device_option(p, ModesConfig)
    add_json_option(p, ModesConfig)
    declare_paths(p, inputs=("model", "base"), outputs={"json": (), "render": (".png",)}, checkpoints=("model",))
    mark_distributed(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import checkpoint_base_shape, sampling_surface
    from genie_inr.cli.modes_lifted import run_lifted_modes
    from genie_inr.distributed import current_group
    from genie_inr.gram import feature_dim, feature_matrix_bytes, sampled_gram
    from genie_inr.io import check_output_path, output_transaction, write_json
    from genie_inr.lift import LiftedModel
    from genie_inr.model import head_parameters
    from genie_inr.modes import check_mode_count, check_mode_index, deformation_modes, explained_fraction

    if args.json:
        check_output_path(args.json)
    if args.render:
        check_output_path(args.render)
    ckpt = load_checkpoint_head(args.model, args.head, args.device)
    model = ckpt.model
    if isinstance(model, LiftedModel):
        return run_lifted_modes(args, ckpt, model)
    K = model.num_heads
    D = feature_dim(model, args.bias)
    k = args.num_modes
    check_mode_count(k, D)
    render_modes = parse_index_list(args.modes, "--modes") if args.render else []
    require_memory(feature_matrix_bytes(args.n, D), f"--n {args.n}")
    if args.render:
        require_memory(grid_features_bytes(args.resolution, D), f"--resolution {args.resolution}")
    for i in render_modes:
        check_mode_index(i, D)
    distribution = parse_sampling(args)
    if args.n < D:
        log.warning("N = %d < D = %d: the Gram is rank-deficient; its trailing eigenvalues are zero", args.n, D)
    shape = sampling_surface(ckpt, args.head, checkpoint_base_shape(ckpt, args.head, args.base), distribution)
    t0 = time.perf_counter()
    gram = sampled_gram(model, shape, distribution, args.n, args.seed, args.bias, normalize=args.normalize)
    t1 = time.perf_counter()
    modes = deformation_modes(gram)
    seconds_eigh = time.perf_counter() - t1
    fractions = [explained_fraction(modes, head_parameters(model, h, args.bias), k) for h in range(K)]
    lam = modes.eigenvalues
    print(
        f"Gram of {D} features ({'with' if args.bias else 'without'} bias) over N = {args.n} points of "
        f"{distribution.describe()} in {t1 - t0:.2f} s; eigendecomposition {seconds_eigh * 1e3:.1f} ms"
    )
    print(f"top eigenvalues: {', '.join(f'{v:.4g}' for v in lam[: min(k, 8)])}{' ...' if k > 8 else ''}")
    print(
        f"lambda_1 / lambda_{k} = {lam[0] / lam[k - 1]:.3g}; cond(G) = {lam[0] / lam[-1]:.3g}"
        if lam[-1] > 0
        else f"lambda_1 / lambda_{k} = {lam[0] / max(lam[k - 1], 1e-300):.3g}; G is singular"
    )
    for h, f in enumerate(fractions):
        print(f"head {h} ({ckpt.head_names[h]}): top-{k} modes explain {f:.5f} of its weights")
    if not current_group().is_main:
        return  # rank 0 writes the outputs
    with output_transaction():  # the picture and the --json together, or neither
        drawn = run_mode_render(args, ckpt.model, modes, render_modes) if args.render else []
        if args.json:
            write_json(
                args.json,
                {
                    "model": args.model,
                    "sampling": distribution.describe(),
                    "n": args.n,
                    "seed": args.seed,
                    "bias": args.bias,
                    "normalized": args.normalize,
                    "k": k,
                    "dim": D,
                    "eigenvalues": lam[:k].tolist(),
                    "all_eigenvalues": lam.tolist(),
                    "explained_fraction": fractions,
                    "head_names": ckpt.head_names,
                    "seconds_gram": t1 - t0,
                    "seconds_eigh": seconds_eigh,
                },
            )
    for e in drawn:
        print(
            f"mode {e.mode} drawn at rms displacement {e.amplitude:g} (alpha {e.alpha:.4g})"
            + ("" if e.clean else f": still more pieces than the original after {HALVINGS} halvings")
        )
    if args.render:
        print(f"wrote {args.render}")


def run_mode_render(args: argparse.Namespace, model, modes, indices: list[int]) -> list[DisplacedMode]:
    from genie_inr.mesh import clean_mode_meshes, displaced_mode_title, grid_features
    from genie_inr.render import render_meshes

    grid = grid_features(model, args.resolution, modes.bias)
    base, entries, meshes = clean_mode_meshes(model, modes, indices, grid, args.head, args.amplitude, args.seed)
    titles = [f"head {args.head}"] + [displaced_mode_title(e) for e in entries]
    render_meshes([base, *meshes], args.render, titles=titles, panel_size=400, up=args.up)
    return entries
