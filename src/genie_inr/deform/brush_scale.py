"""How large a brush may be: every length and point of a stroke in proportion to the shape it deforms.

The bounds are stated in the normalized frame, where the shape's longest bounding-box side is 1.8 and
the shape lies in [-1, 1]^3 (:mod:`genie_inr.shapes.normalization`), so they hold for a mesh in any
unit. A stroke given in another frame ``x' = (x - origin) * scale`` is mapped into it first.

- A radius or falloff must lie in [:data:`MIN_BRUSH_LENGTH`, :data:`MAX_BRUSH_EXTENT`]: below 1e-6 a
  brush is smaller than the float32 spacing of the network's inputs (1.2e-7 near 1) by less than a
  decade and smaller than any mesh's edges, so it moves nothing it could show; above 100 the shape is
  a point inside the brush, which then moves it rigidly or not at all.
- A grab's move must be at most :data:`MAX_BRUSH_EXTENT` long, and a centre or hinge at most that far
  from the frame's origin (the shape's centre) along every axis.

Beyond these bounds nothing is gained, and far beyond them the Kelvinlets' powers of the lengths
overflow float64: ``--radius 1e300`` ended in an OverflowError, ``--move 1e308,0,0`` wrote a mesh whose
largest displacement was infinite. (The brush functions refuse a non-finite result in any case.)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from genie_inr.deform.trajectory import Deformation
from genie_inr.errors import GenieInputError

#: Largest brush radius, falloff or move, and farthest centre or hinge from the shape's centre, normalized frame.
MAX_BRUSH_EXTENT = 100.0
#: Smallest brush radius or falloff, normalized frame.
MIN_BRUSH_LENGTH = 1e-6


def _frame(scale: float) -> str:
    return "the normalized frame" if scale == 1.0 else "the shape's own frame"


def check_brush_length(value: float, flag: str, scale: float = 1.0) -> None:
    """Raise GenieInputError unless the length ``value`` (a radius or falloff) is in proportion to the shape.

    ``scale`` maps lengths of the frame ``value`` is given in to the normalized frame (1: it is that frame);
    the message names ``flag`` and gives the range in the caller's frame.

    Examples
    --------
    >>> check_brush_length(0.2, "--radius")
    >>> check_brush_length(1e300, "--radius")
    Traceback (most recent call last):
    ...
    genie_inr.errors.GenieInputError: --radius 1e+300 is out of proportion to the shape: it must lie in [1e-06, 100] ...
    """
    with np.errstate(over="ignore", under="ignore"):
        normalized = float(value) * scale
    if not (math.isfinite(normalized) and MIN_BRUSH_LENGTH <= normalized <= MAX_BRUSH_EXTENT):
        raise GenieInputError(
            f"{flag} {value:.3g} is out of proportion to the shape: it must lie in "
            f"[{MIN_BRUSH_LENGTH / scale:.3g}, {MAX_BRUSH_EXTENT / scale:.3g}] in {_frame(scale)} "
            f"(the shape's longest side {1.8 / scale:.3g})"
        )


def _check_extent(given: ArrayLike, flag: str, scale: float, what: str, origin: ArrayLike | None = None) -> None:
    """Refuse ``given`` (3,) whose length (origin None) or largest offset from ``origin`` exceeds the bound."""
    norm = origin is None
    with np.errstate(over="ignore", invalid="ignore"):
        v = np.asarray(given, dtype=np.float64) - (0.0 if origin is None else np.asarray(origin, dtype=np.float64))
        big = float(np.max(np.abs(v))) if v.size else 0.0
        size = big * float(np.linalg.norm(v / big)) if norm and big > 0.0 and math.isfinite(big) else big
        normalized = size * scale
    if not (math.isfinite(normalized) and normalized <= MAX_BRUSH_EXTENT):
        shown = ",".join(f"{float(x):.3g}" for x in np.ravel(np.asarray(given, dtype=np.float64))[:3])
        raise GenieInputError(
            f"{flag} {shown} is out of proportion to the shape: {what} must be at most "
            f"{MAX_BRUSH_EXTENT / scale:.3g} in {_frame(scale)} (the shape's longest side {1.8 / scale:.3g})"
        )


def check_brush_scale(
    deformation: Deformation,
    origin: ArrayLike = (0.0, 0.0, 0.0),
    scale: float = 1.0,
    selection_falloff: float | None = None,
) -> None:
    """Raise GenieInputError unless every length and point of ``deformation`` is in proportion to the shape.

    Parameters
    ----------
    deformation : the stroke, in the frame that ``x' = (x - origin) * scale`` maps into the normalized frame
        (a :class:`~genie_inr.shapes.Normalization`'s centre and scale; the defaults: it is that frame).
    origin : (3,) the shape's centre in the stroke's frame.
    scale : normalized length per unit of the stroke's frame (> 0).
    selection_falloff : the falloff of a vertex selection the stroke is restricted to, if any.

    The bounds are :data:`MIN_BRUSH_LENGTH` and :data:`MAX_BRUSH_EXTENT` (module docstring); each message
    names the brush flag (``--radius``, ``--falloff``, ``--move``, ``--center``, ``--hinge``).

    Examples
    --------
    >>> d = Deformation("grab", (0.0, 0.0, 0.0), 0.2, move=(1e308, 0.0, 0.0))
    >>> check_brush_scale(d)
    Traceback (most recent call last):
    ...
    genie_inr.errors.GenieInputError: --move 1e+308,0,0 is out of proportion to the shape: its length must be ...
    """
    if not (math.isfinite(scale) and scale > 0.0):
        raise GenieInputError(f"frame scale must be a positive number, got {scale}")
    o = np.asarray(origin, dtype=np.float64)
    check_brush_length(deformation.radius, "--radius", scale)
    for falloff in (deformation.falloff, selection_falloff):
        if falloff is not None:
            check_brush_length(falloff, "--falloff", scale)
    if deformation.move is not None:
        _check_extent(deformation.move, "--move", scale, "its length")
    for flag, point in (("--center", deformation.center), ("--hinge", deformation.hinge)):
        if point is not None:
            _check_extent(point, flag, scale, "its distance from the shape's centre along each axis", o)
