"""Options shared by ``modes`` and ``edit``: the sampling distribution, N, seed, base shape and bias."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import add_seed_option
from genie_inr.errors import GenieInputError
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES, EDIT_SAMPLING

if TYPE_CHECKING:
    from genie_inr.sampling import Distribution


def add_sampling_options(parser: argparse.ArgumentParser) -> None:
    """Add --sampling, --n (default :data:`~genie_inr.sampling.DEFAULT_GRAM_SAMPLES`), --seed, --base and --bias."""
    parser.add_argument(
        "--sampling",
        default="volumetric",
        help="sampling distribution mu: volumetric (default), surface, band:W, thin-band, thick-band, or a mixture "
        f"like {EDIT_SAMPLING}",
    )
    parser.add_argument(
        "--n", type=int, default=DEFAULT_GRAM_SAMPLES, help="number of sample points N (default %(default)s)"
    )
    add_seed_option(parser, "sampling seed")
    parser.add_argument(
        "--base",
        metavar="MESH",
        help="the model's base shape (mesh file or name), in the model's original frame; default: the shape "
        "recorded at fit time, if it can be found",
    )
    parser.add_argument(
        "--bias",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="include the last-layer bias as a constant feature (default); --no-bias is the authors' protocol",
    )


def parse_sampling(args: argparse.Namespace) -> Distribution:
    """Return the --sampling distribution after checking --n."""
    from genie_inr.sampling import parse_distribution

    if args.n < 1:
        raise GenieInputError(f"--n must be positive, got {args.n}")
    return parse_distribution(args.sampling)
