"""``genie-inr space``: compute a model's design space (scaled Gram modes) and store it."""

from __future__ import annotations

import argparse
import time

from genie_inr.checkpoint import model_path
from genie_inr.cli.arguments import (
    add_config_option,
    add_head_option,
    add_json_option,
    add_model_argument,
    add_output_option,
    add_renamed_option,
    load_checkpoint_head,
)
from genie_inr.cli.command_paths import declare_paths
from genie_inr.cli.command_table import COMMAND_HELP
from genie_inr.cli.edit_sampling import add_sampling_options, parse_sampling
from genie_inr.configs import SpaceConfig
from genie_inr.errors import GenieInputError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "space",
        help=COMMAND_HELP["space"],
        description=(
            "Compute the design space f(x; c) = f0(x) + [h(x); 1]^T V_k S c of one head (c in SDF units: the rms "
            "change over the Gram's samples) and write its basis, spectrum, sampling, scaling and the trunk's "
            "fingerprint to a .safetensors file. Loading it needs the same model (checked by the fingerprint)."
        ),
    )
    add_model_argument(p, SpaceConfig)
    add_renamed_option(p, ["--num-modes"], ["--k"], SpaceConfig, "num_modes", type=int, metavar="K")
    add_head_option(p, SpaceConfig)
    add_sampling_options(p, SpaceConfig)
    add_config_option(p, "--bounds", SpaceConfig, "bounds", action="store_true")
    add_output_option(p, SpaceConfig, "SPACE.safetensors")
    add_json_option(p, SpaceConfig)
    declare_paths(
        p, inputs=("model", "base"), outputs={"output": (".safetensors",), "json": ()}, checkpoints=("model",)
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from genie_inr.checkpoint import checkpoint_base_shape, sampling_surface
    from genie_inr.design import DesignSpace, save_design_space
    from genie_inr.gram import feature_dim
    from genie_inr.io import check_output_path, output_transaction, write_json
    from genie_inr.modes import check_mode_count

    out = check_output_path(args.output)
    if out.suffix != ".safetensors":
        raise GenieInputError(f"design space path must end in .safetensors, got {out.name}")
    if args.json:
        check_output_path(args.json)
    ckpt = load_checkpoint_head(str(model_path(args.model)), args.head)
    check_mode_count(args.num_modes, feature_dim(ckpt.model, args.bias))
    distribution = parse_sampling(args)
    shape = sampling_surface(ckpt, args.head, checkpoint_base_shape(ckpt, args.head, args.base), distribution)
    t0 = time.perf_counter()
    space = DesignSpace(ckpt, args.head, args.num_modes, distribution, args.n, args.seed, args.bias, shape)
    seconds = time.perf_counter() - t0
    bounds = space.bounds() if args.bounds else None
    lam = space.eigenvalues
    with output_transaction():  # the design space and the --json together, or neither
        save_design_space(out, space)
        if args.json:
            write_json(
                args.json,
                {
                    "output": str(out),
                    "model": args.model,
                    "head": args.head,
                    "k": args.num_modes,
                    "sampling": distribution.describe(),
                    "n": args.n,
                    "seed": args.seed,
                    "eigenvalues": lam.tolist(),
                    "scaling": space.spec.scaling.tolist(),
                    "spectrum_fraction": space.spectrum_fraction,
                    "explained_fraction": space.explained_fraction,
                    "bounds": None if bounds is None else bounds.tolist(),
                    "trunk": space.spec.trunk,
                    "seconds": seconds,
                },
            )
    print(
        f"design space of head {args.head}: k = {args.num_modes} of D = {len(lam)} modes, Gram over N = {args.n} "
        f"points of "
        f"{distribution.describe()} in {seconds:.2f} s"
    )
    print(
        f"top-{args.num_modes} modes hold {space.spectrum_fraction:.4f} of the Gram's trace and "
        f"{space.explained_fraction:.4f} of the head's weights; lambda_1 / lambda_{args.num_modes} = "
        f"{lam[0] / lam[args.num_modes - 1]:.3g}"
    )
    if bounds is not None:
        for j, (lo, hi) in enumerate(bounds):
            print(f"c_{j}: one piece for {lo:+.4g} .. {hi:+.4g}")
    print(f"wrote {out}")
