"""Options and helpers shared by ``modes`` and ``edit``: where to sample, and around which surface."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from genie_inr.checkpoint import Checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.mesh import model_surface_shape
from genie_inr.sampling import Distribution, Mixture, Volumetric, parse_distribution
from genie_inr.shapes import SHAPE_NAMES, Shape, make_shape

log = logging.getLogger(__name__)


def add_sampling_options(parser: argparse.ArgumentParser, default_n: int) -> None:
    """Add --sampling, --n, --seed, --base and --bias/--no-bias."""
    parser.add_argument(
        "--sampling",
        default="volumetric",
        help="sampling distribution mu: volumetric (default), surface, band:W, thin-band, thick-band, or a mixture "
        "like 0.5*band:0.05+0.5*volumetric",
    )
    parser.add_argument("--n", type=int, default=default_n, help=f"number of sample points N (default {default_n})")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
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


def needs_surface(distribution: Distribution) -> bool:
    """True when the distribution samples around a surface (surface or band parts)."""
    if isinstance(distribution, Mixture):
        return any(needs_surface(d) for _, d in distribution.parts)
    return not isinstance(distribution, Volumetric)


def recorded_base_shape(ckpt: Checkpoint, head: int, base: str | None) -> Shape | None:
    """Return the base shape of head ``head`` in the model's frame: --base, or the one recorded at fit time."""
    if base is not None:
        return make_shape(base, ckpt.normalization)
    shapes = ckpt.training.get("shapes") or []
    if head < len(shapes):
        name = str(shapes[head])
        if name in SHAPE_NAMES or Path(name).is_file():
            shape = make_shape(name, ckpt.normalization)
            if shape.normalization == ckpt.normalization:
                return shape
    return None


def sampling_shape(ckpt: Checkpoint, head: int, base: Shape | None, distribution: Distribution) -> Shape:
    """Return the surface to sample around: the base shape if known, else the model's zero level set."""
    if base is not None:
        return base
    if needs_surface(distribution):
        log.warning("no base shape known: sampling around the model's own zero level set (head %d)", head)
        return model_surface_shape(ckpt.model, head)
    # Volumetric sampling never looks at the shape; any placeholder will do.
    return make_shape("sphere")


def parse_sampling(args: argparse.Namespace) -> Distribution:
    """Return the --sampling distribution after checking --n."""
    if args.n < 1:
        raise GenieInputError(f"--n must be positive, got {args.n}")
    return parse_distribution(args.sampling)
