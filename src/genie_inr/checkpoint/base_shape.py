"""The shape a checkpoint's head was fitted to, and the surface to sample around it."""

from __future__ import annotations

import logging
from pathlib import Path

from genie_inr.checkpoint.safetensors_file import Checkpoint
from genie_inr.mesh import model_surface_shape
from genie_inr.sampling import Distribution, distribution_needs_surface
from genie_inr.shapes import SHAPE_NAMES, Shape, make_shape

log = logging.getLogger(__name__)


def checkpoint_base_shape(ckpt: Checkpoint, head: int = 0, base: str | None = None) -> Shape | None:
    """Return head ``head``'s base shape in the model's normalized frame, or None if unknown.

    ``base`` (a mesh file or shape name, in the model's original frame) wins; otherwise the
    shape recorded at fit time is used when it is a named shape or a file that still exists
    and shares the checkpoint's normalization.
    """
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


def sampling_surface(ckpt: Checkpoint, head: int, base: Shape | None, distribution: Distribution) -> Shape:
    """Return the surface to draw ``distribution`` around: the base shape, else the model's zero level set."""
    if base is not None:
        return base
    if distribution_needs_surface(distribution):
        log.warning("no base shape known: sampling around the model's own zero level set (head %d)", head)
        return model_surface_shape(ckpt.model, head)
    return make_shape("sphere")  # volumetric sampling never looks at the shape
