"""Options shared by ``modes`` and ``edit``: the sampling distribution, N, seed, base shape and bias."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from genie_inr.cli.arguments import add_config_option, add_seed_option
from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    from genie_inr.configs import SamplingOptions
    from genie_inr.sampling import Distribution


def add_sampling_options(
    parser: argparse.ArgumentParser, cls: type[SamplingOptions], n_default_text: str | None = None
) -> None:
    """Add --sampling, --n, --seed, --base and --bias, from the fields of ``cls``.

    ``n_default_text``: --n defaults to None, which the command resolves, and this says to what.
    """
    add_config_option(parser, "--sampling", cls, "sampling")
    add_config_option(parser, "--n", cls, "n", n_default_text, type=int)
    add_seed_option(parser, cls)
    add_config_option(
        parser, "--base", cls, "base", "the shape recorded at fit time, if it can be found", metavar="MESH"
    )
    add_config_option(parser, "--bias", cls, "bias", action=argparse.BooleanOptionalAction)


def parse_sampling(args: argparse.Namespace) -> Distribution:
    """Return the --sampling distribution after checking --n."""
    from genie_inr.sampling import parse_distribution

    if args.n < 1:
        raise GenieInputError(f"--n must be positive, got {args.n}")
    return parse_distribution(args.sampling)
