"""The editing half of the demo: modes, an in-span edit and an out-of-span squeeze of the bunny."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from genie_inr.checkpoint import Checkpoint
from genie_inr.edit import EditDiagnostics, EditSession, mode_parameters, mode_target, shape_target
from genie_inr.mesh import clean_mode_meshes, displaced_mode_title, grid_features
from genie_inr.metrics import SurfaceDistances, surface_distances
from genie_inr.model import head_parameters
from genie_inr.render import render_meshes
from genie_inr.sampling import (
    DEFAULT_GRAM_SAMPLES,
    EDIT_SAMPLING,
    VolumetricSampling,
    parse_distribution,
    sample_points,
)
from genie_inr.shapes import Shape, make_shape, save_mesh

#: The in-span target: amplitudes (SDF units, rms over the samples) of three modes.
IN_SPAN_MODES = {1: 0.01, 3: -0.008, 6: 0.008}
#: The out-of-span target: the bunny squeezed to 90% of its height (y) about its centre.
SQUEEZE = (1.0, 0.9, 1.0)
EDIT_SAMPLES = DEFAULT_GRAM_SAMPLES
EDIT_RESOLUTION = 128


@dataclass(frozen=True)
class EditDemoResult:
    """What the editing demo wrote and measured."""

    modes_picture: Path
    in_span_picture: Path
    squeeze_picture: Path
    squeeze_target: Path
    """The squeezed closed bunny, in the model's original frame: ``genie-inr edit --target`` takes it."""
    in_span: EditDiagnostics
    in_span_distances: SurfaceDistances
    squeeze: EditDiagnostics
    squeeze_distances: SurfaceDistances
    unedited_distances: SurfaceDistances
    seconds_grid: float


def squeezed(shape: Shape, factors: tuple[float, float, float]) -> Shape:
    """Return the shape scaled by ``factors`` about the origin, as a mesh shape."""
    return Shape(f"{shape.name} squeezed {factors}", shape.V * np.asarray(factors), shape.F, shape.normalization)


def squeeze_caption(eta: float) -> str:
    """Return the lines under the squeeze picture: what ``eta`` says about the target, and what CD and HD measure.

    Short lines: the renderer draws the caption inside the first panel.

    >>> print(squeeze_caption(0.49))
    eta = 0.49: 49% of the target change (squared norm over the samples)
    lies in the span of the last layer, 51% outside it; the edit
    realizes only the part inside. CD, HD: to the squeezed bunny.
    """
    return (
        f"eta = {eta:.2f}: {eta:.0%} of the target change (squared norm over the samples)\n"
        f"lies in the span of the last layer, {1 - eta:.0%} outside it; the edit\n"
        "realizes only the part inside. CD, HD: to the squeezed bunny."
    )


def run_edit_demo(ckpt: Checkpoint, out: Path, caption: str, seed: int = 0) -> EditDemoResult:
    """Compute modes, edit in span and out of span, measure, and render into ``out``."""
    model = ckpt.model
    X = sample_points(make_shape("sphere"), VolumetricSampling(), EDIT_SAMPLES, seed)
    session = EditSession(model, X)
    theta = head_parameters(model, 0)
    t0 = time.perf_counter()
    grid = grid_features(model, EDIT_RESOLUTION)
    seconds_grid = time.perf_counter() - t0
    base_mesh = grid.mesh(theta)

    # Each mode at the largest amplitude that keeps the surface in one piece, as `study modes` picks it.
    _, mode_entries, mode_meshes = clean_mode_meshes(model, session.modes, [0, 1, 2], grid, 0, seed=seed)
    modes_picture = render_meshes(
        [base_mesh, *mode_meshes],
        out / "modes.png",
        titles=["head 0"] + [displaced_mode_title(e) for e in mode_entries],
        caption=caption,
        panel_size=400,
    )

    # In span: the target is itself a combination of modes, so one solve recovers it.
    y = mode_target(session.H, session.modes, IN_SPAN_MODES)
    target_theta = theta + mode_parameters(session.modes, IN_SPAN_MODES)
    in_span = session.solve(y, head=0)
    target_mesh = grid.mesh(target_theta)
    edit_mesh = grid.mesh(theta + in_span.delta)
    in_span_distances = surface_distances(*target_mesh, *edit_mesh)
    in_span_picture = render_meshes(
        [base_mesh, target_mesh, edit_mesh],
        out / "edit-in-span.png",
        titles=[
            "original",
            f"target: modes {', '.join(map(str, IN_SPAN_MODES))}",
            f"edit: eta {in_span.diagnostics.eta:.4f}",
        ],
        caption=caption,
        panel_size=500,
    )

    # Out of span: a squeezed bunny, which the features cannot represent exactly.
    scan = make_shape("bunny")
    target = squeezed(scan, SQUEEZE)
    Xs = sample_points(scan, parse_distribution(EDIT_SAMPLING), EDIT_SAMPLES, seed)
    squeeze_session = EditSession(model, Xs)
    sdf_target = target.signed_distance(Xs)
    squeeze = squeeze_session.solve(
        shape_target(sdf_target, Xs, squeeze_session.head_output(0)),
        head=0,
        y_deformation=shape_target(sdf_target, Xs, scan.signed_distance(Xs)),
    )
    squeeze_mesh = grid.mesh(theta + squeeze.delta)
    closed_target = squeezed(make_shape("bunny-closed"), SQUEEZE)
    squeeze_target = save_mesh(out / "squeezed.ply", ckpt.normalization.to_original(closed_target.V), closed_target.F)
    squeeze_distances = surface_distances(closed_target.V, closed_target.F, *squeeze_mesh)
    unedited_distances = surface_distances(closed_target.V, closed_target.F, *base_mesh)
    d = squeeze.diagnostics
    squeeze_picture = render_meshes(
        [base_mesh, (closed_target.V, closed_target.F), squeeze_mesh],
        out / "edit-squeeze.png",
        titles=[
            f"original: CD {unedited_distances.chamfer:.4f}, HD {unedited_distances.hausdorff:.3f}",
            "target: 90% height",
            f"edit: CD {squeeze_distances.chamfer:.4f}, HD {squeeze_distances.hausdorff:.3f}",
        ],
        caption=f"{squeeze_caption(d.eta)}\n{caption}",
        panel_size=500,
    )
    return EditDemoResult(
        modes_picture,
        in_span_picture,
        squeeze_picture,
        squeeze_target,
        in_span.diagnostics,
        in_span_distances,
        d,
        squeeze_distances,
        unedited_distances,
        seconds_grid,
    )
