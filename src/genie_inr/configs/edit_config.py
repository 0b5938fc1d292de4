"""The settings of ``genie-inr edit``: the target, the sampling, the solve, and the drag, brush and point-cloud
edits' own settings."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.brush_options import BrushOptions
from genie_inr.configs.sampling_options import SamplingOptions
from genie_inr.configs.shared_options import (
    FRAMES,
    DeviceOption,
    HeadOption,
    JsonOption,
    LiftOptions,
    ModelOption,
    OutputOption,
)
from genie_inr.edit.defaults import DEFAULT_KEEP_WEIGHT, NORMAL_OFFSET, POINT_TOLERANCE, SMOOTHNESS


@dataclass(frozen=True, kw_only=True)
class EditConfig(
    ModelOption, OutputOption, HeadOption, SamplingOptions, BrushOptions, LiftOptions, DeviceOption, JsonOption
):
    """One closed-form edit of one head: exactly one target, and how it is solved."""

    output: str
    """Edited checkpoint to write."""
    head: int = HeadOption.head
    """Head to edit."""

    amplitudes: str | None = None
    """Mode amplitudes in SDF units (rms change), e.g. 3=0.02,10=-0.01."""
    target: str | None = None
    """Target mesh (file or shape name) in the model's original frame."""
    blend: str | None = None
    """Blend of heads with any real weights, e.g. 0:0.3,1:0.7."""
    y: str | None = None
    """Raw y: .npy (N,) on this sampling, or .npz with 'points' (N, 3) and 'y'."""
    drag: list[str] | None = None
    """Move the surface point p by q - p (p is first projected onto the surface); repeat for several."""
    points: str | None = None
    """Scan to pass the surface through: .ply, .xyz or .npy (n x 3, or n x 6)."""

    radius: float | None = None
    """Drag: falloff radius; brush: its radius (Kelvinlet eps, or the bent ball's radius)."""
    keep_beyond: float | None = None
    """Keep the SDF at samples farther than K from every handle (brush: its centre), with --keep-weight."""
    keep_weight: float = DEFAULT_KEEP_WEIGHT
    """Weight of a keep-region sample (the others weigh 1)."""
    keep_volume: bool = False
    """Hold the enclosed volume fixed (first order, exactly)."""
    fix_points: str | None = None
    """Points (k, 3) whose SDF must not change: .npy, or text X Y Z per line."""
    far_distance: float | None = None
    """Measure the base surface's motion beyond this distance from the handles."""
    brush_target: str = "linear"
    """Brush: y = -grad f . u (linear), the SDF carried along the stroke (transported), the SDF pulled back through
    the stroke, f(phi^-1(x)) - f(x) (pullback: exact zero level set for large strokes, one forward pass), or the
    signed distance to the stroked surface (distance: the pullback near the surface, the distance to the base
    surface's points pushed through the stroke off it)."""
    frame: str = FRAMES[0]
    """Frame of every coordinate and length."""

    normals: bool = False
    """Read per-point normals from the scan and add normal rows."""
    model_normals: bool = False
    """Without --normals, add normal rows along the model's own gradient (for noisy scans)."""
    robust: bool = False
    """IRLS weights against outliers (Huber, then Tukey)."""
    num_modes: int | None = None
    """Edit in the first K Gram modes."""
    tolerance: float = POINT_TOLERANCE
    """|f| counted as on the surface."""
    normal_offset: float = NORMAL_OFFSET
    """Offset of normal rows."""
    smoothness: float = SMOOTHNESS
    """Weight of the SDF's mean-square change over the --sampling domain."""

    n: int | None = None  # type: ignore[assignment]  # None: the command picks the plain or the lifted default
    """Number of sample points N."""
    ridge: float | None = None
    """Relative ridge."""
    ridge_scale: str = "lambda_max"
    """gamma = ridge x this."""
    solver: str = "eigh"
    """Ridge solver."""
