"""``genie-inr modes`` of a lifted checkpoint: its top modes, and what its spectrum means (called by ``modes``)."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING

from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    from genie_inr.checkpoint import Checkpoint
    from genie_inr.lift import LiftedModel


def run_lifted_modes(args: argparse.Namespace, ckpt: Checkpoint, model: LiftedModel) -> None:
    """Print (and with --json write) the lifted spectrum of ``model`` against its plain one."""
    from genie_inr.checkpoint import checkpoint_base_shape, sampling_surface
    from genie_inr.cli.edit_sampling import parse_sampling
    from genie_inr.cli.memory_estimate import require_memory
    from genie_inr.distributed import current_group
    from genie_inr.io import output_transaction, write_json
    from genie_inr.lift import LIFTED_EDIT_BIAS, lifted_gram_bytes, lifted_spectrum
    from genie_inr.model import head_parameters
    from genie_inr.sampling import sample_points

    if args.render:
        raise GenieInputError(
            "--render draws plain modes; a lifted model's modes are drawn by editing along them: render the "
            "plain model's modes, whose lifted copies these are"
        )
    if args.normalize or not args.bias:
        raise GenieInputError(
            "--normalize and --no-bias do not apply to a lifted model: its features [h; 1] carry the constant"
        )
    require_memory(lifted_gram_bytes(model), f"the lifted Gram of {model.final.in_features:,} features")
    distribution = parse_sampling(args)
    shape = sampling_surface(ckpt, args.head, checkpoint_base_shape(ckpt, args.head, args.base), distribution)
    X = sample_points(shape, distribution, args.n, args.seed)
    t0 = time.perf_counter()
    spectrum = lifted_spectrum(model, X, args.num_modes)
    seconds = time.perf_counter() - t0
    k, K, dim = args.num_modes, spectrum.num_functions, model.final.in_features
    lam, floor, spread = spectrum.eigenvalues, spectrum.plain_bound, spectrum.participation
    fractions = [
        spectrum.explained_fraction(head_parameters(model, h, LIFTED_EDIT_BIAS)) for h in range(model.num_heads)
    ]
    p = model.partition
    print(
        f"lifted Gram G' of {dim:,} features ({K} functions x {dim // K}) over N = {args.n} points of "
        f"{distribution.describe()}: top {k} eigenpairs in {seconds:.2f} s"
    )
    print(f"top eigenvalues: {', '.join(f'{v:.4g}' for v in lam[: min(k, 8)])}{' ...' if k > 8 else ''}")
    held = bool((lam >= floor * (1.0 - 1e-9)).all())
    print(
        f"a lifted mode is the change sum_k psi_k(x) v_k^T [h(x); 1] over the {p.functions_per_axis}^3 degree-"
        f"{p.degree} B-splines psi_k. The plain modes lie in the lifted span (equal weights on every function), "
        f"so lambda'_j >= lambda_j / {K}: {'holds' if held else 'FAILS'} for the top {k}"
    )
    print(
        f"each top mode spreads over {spread.min():.1f} to {spread.max():.1f} of the {K} functions "
        f"(participation); the plain span has {dim // K} dimensions, the lifted {dim:,}"
    )
    for h, f in enumerate(fractions):
        print(f"head {h} ({ckpt.head_names[h]}): top-{k} lifted modes explain {f:.5f} of its weights")
    if args.json and current_group().is_main:
        with output_transaction():
            write_json(
                args.json,
                {
                    "model": args.model,
                    "lift": {"functions_per_axis": p.functions_per_axis, "degree": p.degree},
                    "sampling": distribution.describe(),
                    "n": args.n,
                    "seed": args.seed,
                    "k": k,
                    "dim": dim,
                    "eigenvalues": lam.tolist(),
                    "plain_eigenvalues": spectrum.plain_eigenvalues.tolist(),
                    "plain_bound_holds": held,
                    "participation": spread.tolist(),
                    "explained_fraction": fractions,
                    "head_names": ckpt.head_names,
                    "seconds": seconds,
                },
            )
