"""Direct manipulation in the editor: a handle drag or a brush stroke from a picked surface point.

A stroke starts at a surface point p of the shape on screen (parameters theta_0). Each move of its
handle solves one closed-form edit from theta_0 (:class:`~genie_inr.edit.ConstrainedEditor`):

- ``drag``: move p to the handle's position q exactly (a handle constraint), the rest by the
  falloff of radius ``radius``;
- ``grab``: a Kelvinlet grab brush at p (regularization radius ``radius``) moving p by q - p;
- ``twist``: a Kelvinlet twist at p by the handle's rotation (axis and angle).

Options: a keep region (samples farther than ``keep_beyond`` from p weigh 100, so the far field
stays), and the first-order volume held fixed. Moves are bounded (|q - p| <= :data:`MAX_MOVE`,
|angle| <= :data:`MAX_TWIST_DEGREES`) so the set of grid cells a stroke can reach is bounded too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.deform import Deformation
from genie_inr.edit import DEFAULT_DRAG_RADIUS, ConstrainedEditor, ConstrainedEditResult, Drag
from genie_inr.errors import GenieInputError

#: The stroke tools: a handle drag (exact) and two brushes of ``genie_inr.deform``.
TOOLS = ("drag", "grab", "twist")
#: Longest handle move from the picked point (normalized frame); longer moves are cut to it.
MAX_MOVE = 0.15
#: Largest twist angle of one stroke, degrees; larger rotations are cut to it.
MAX_TWIST_DEGREES = 90.0
#: Range of the drag/brush radius and of the keep-beyond distance the editor offers.
RADIUS_RANGE = (0.03, 0.5)
KEEP_BEYOND_RANGE = (0.1, 1.5)


@dataclass(frozen=True)
class StrokeSettings:
    """How a stroke acts: the tool, its radius, the keep region and the volume."""

    tool: str = "drag"
    radius: float = DEFAULT_DRAG_RADIUS
    """Drag falloff radius, or the Kelvinlet regularization radius of a brush."""
    keep_beyond: float = 0.45
    """Distance from the picked point beyond which the surface is measured as far (and kept, with ``keep``)."""
    keep: bool = False
    """Weigh samples farther than ``keep_beyond`` by 100 with a zero target (the far field stays)."""
    keep_volume: bool = False
    """Hold the first-order enclosed volume fixed (an exact constraint)."""

    def __post_init__(self) -> None:
        if self.tool not in TOOLS:
            raise GenieInputError(f"unknown stroke tool '{self.tool}': use one of {', '.join(TOOLS)}")
        for name, value, (lo, hi) in (
            ("radius", self.radius, RADIUS_RANGE),
            ("keep-beyond distance", self.keep_beyond, KEEP_BEYOND_RANGE),
        ):
            if not (np.isfinite(value) and lo <= value <= hi):
                raise GenieInputError(f"{name} must be in [{lo}, {hi}], got {value}")


@dataclass(frozen=True)
class StrokeMove:
    """Where the handle is: its position q (drag, grab) and its rotation (twist), both bounded."""

    target: NDArray[np.float64]
    """(3,) the handle position, cut to |q - p| <= MAX_MOVE."""
    axis: NDArray[np.float64]
    """(3,) unit rotation axis (twist)."""
    angle_degrees: float
    """Rotation angle about ``axis``, cut to [-MAX_TWIST_DEGREES, MAX_TWIST_DEGREES]."""


def bounded_move(point: ArrayLike, target: ArrayLike, wxyz: ArrayLike | None = None) -> StrokeMove:
    """Return the handle's move from ``point``: the target within MAX_MOVE and the rotation's axis and angle.

    ``wxyz`` is the handle's rotation as a unit quaternion (None: no rotation).

    Examples
    --------
    >>> m = bounded_move([0, 0, 0], [0.3, 0, 0], [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    >>> m.target.tolist(), m.axis.tolist(), round(m.angle_degrees, 6)
    ([0.15, 0.0, 0.0], [0.0, 0.0, 1.0], 90.0)
    """
    p = np.asarray(point, dtype=np.float64)
    q = np.asarray(target, dtype=np.float64)
    if q.shape != (3,) or not np.all(np.isfinite(q)):
        raise GenieInputError(f"the handle position must be 3 finite numbers, got {np.ravel(q).tolist()}")
    d = q - p
    length = float(np.linalg.norm(d))
    if length > MAX_MOVE:
        q = p + d * (MAX_MOVE / length)
    axis, angle = np.array([0.0, 1.0, 0.0]), 0.0
    if wxyz is not None:
        w = np.asarray(wxyz, dtype=np.float64)
        if w.shape != (4,) or not np.all(np.isfinite(w)) or not np.any(w):
            raise GenieInputError(f"the handle rotation must be a quaternion (w, x, y, z), got {np.ravel(w).tolist()}")
        w = w / np.linalg.norm(w)
        if w[0] < 0.0:
            w = -w  # the same rotation, angle in [0, 180]
        s = float(np.linalg.norm(w[1:]))
        if s > 1e-12:
            axis = w[1:] / s
            angle = float(np.degrees(2.0 * np.arctan2(s, w[0])))
    return StrokeMove(q, axis, float(np.clip(angle, -MAX_TWIST_DEGREES, MAX_TWIST_DEGREES)))


def solve_stroke(
    editor: ConstrainedEditor, point: NDArray[np.float64], settings: StrokeSettings, move: StrokeMove
) -> ConstrainedEditResult:
    """Return the closed-form edit of one handle position, from the editor's theta (:meth:`ConstrainedEditor.rebase`).

    Far-surface motion is measured beyond ``settings.keep_beyond`` from the picked point.
    """
    keep_beyond = settings.keep_beyond if settings.keep else None
    far = settings.keep_beyond
    if settings.tool == "drag":
        drag = Drag(tuple(map(float, point)), tuple(map(float, move.target)))  # type: ignore[arg-type]
        return editor.drag(
            [drag], settings.radius, keep_beyond=keep_beyond, keep_volume=settings.keep_volume, far_distance=far
        )
    return editor.brush(
        stroke_deformation(point, settings, move),
        keep_beyond=keep_beyond,
        keep_volume=settings.keep_volume,
        far_distance=far,
    )


def stroke_deformation(point: NDArray[np.float64], settings: StrokeSettings, move: StrokeMove) -> Deformation:
    """Return the brush stroke (grab or twist) centred at the picked point."""
    center = (float(point[0]), float(point[1]), float(point[2]))
    if settings.tool == "grab":
        d = move.target - point
        return Deformation("grab", center, settings.radius, move=(float(d[0]), float(d[1]), float(d[2])))
    if settings.tool == "twist":
        axis = (float(move.axis[0]), float(move.axis[1]), float(move.axis[2]))
        return Deformation("twist", center, settings.radius, angle_degrees=move.angle_degrees, axis=axis)
    raise GenieInputError(f"'{settings.tool}' is not a brush")
