"""In-span one-shot edits (paper section 4.2, Fig. 5, Table 3 in-span rows).

Each target is a seeded random combination of a few Gram modes of the unmodified model,
theta_t = theta + sum_k a_k v_k / rms_k (a_k in SDF units: the rms change over the samples). The
target mesh is the zero level set of theta_t from cached grid features; the edit is the one-shot
update from the unmodified model toward y = H (theta_t - theta), applied to the checkpoint (float32
weights), and its mesh comes from evaluating the edited network densely on the same grid. CD/HD
(point-to-surface, docs/conventions.md) compare the two meshes in the normalized frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from genie_inr.checkpoint import Checkpoint
from genie_inr.edit import EditDiagnostics, EditSession, edited_copy, mode_parameters, mode_target
from genie_inr.errors import GenieInputError
from genie_inr.mesh import extract_mesh, grid_features
from genie_inr.metrics import SurfaceDistances, surface_distances
from genie_inr.model import head_parameters
from genie_inr.render import render_meshes
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES, VolumetricSampling, sample_points
from genie_inr.shapes import make_shape


@dataclass(frozen=True)
class InSpanEdit:
    """One in-span target and how the one-shot edit recovered it."""

    coefficients: dict[int, float]
    diagnostics: EditDiagnostics
    distances: SurfaceDistances


def random_mode_combination(
    rng: np.random.Generator, num_modes: int, max_mode: int, amplitude: float
) -> dict[int, float]:
    """Return {mode: a} for ``num_modes`` distinct modes below ``max_mode``, with a = +-U(0.5, 1) x amplitude."""
    if not 1 <= num_modes <= max_mode:
        raise GenieInputError(
            f"modes per edit must be 1..{max_mode} (distinct modes among the top {max_mode}), got {num_modes}"
        )
    chosen = rng.choice(max_mode, size=num_modes, replace=False)
    signs = rng.choice([-1.0, 1.0], size=num_modes)
    return {int(k): float(s * rng.uniform(0.5, 1.0) * amplitude) for k, s in zip(chosen, signs, strict=True)}


def run_in_span_study(
    ckpt: Checkpoint,
    out: Path,
    edits: int = 3,
    modes_per_edit: int = 3,
    max_mode: int = 20,
    amplitude: float = 0.01,
    n: int = DEFAULT_GRAM_SAMPLES,
    resolution: int = 128,
    seed: int = 0,
    head: int = 0,
    caption: str | None = None,
    up: str = "y",
    name: str = "model",
) -> tuple[list[InSpanEdit], Path]:
    """Make ``edits`` in-span edits, measure them, and render targets beside edits into ``out``."""
    model = ckpt.model
    rng = np.random.default_rng(seed)
    X = sample_points(make_shape("sphere"), VolumetricSampling(), n, seed)
    session = EditSession(model, X)
    grid = grid_features(model, resolution)
    theta = head_parameters(model, head)
    results, meshes, titles = [], [], []
    for e in range(edits):
        coefficients = random_mode_combination(rng, modes_per_edit, min(max_mode, session.modes.dim), amplitude)
        y = mode_target(session.H, session.modes, coefficients)
        target_theta = theta + mode_parameters(session.modes, coefficients)
        target_mesh = grid.mesh(target_theta)
        result = session.solve(y, head)
        edited = edited_copy(model, head, result.delta)
        edit_mesh = extract_mesh(edited, resolution, head)
        distances = surface_distances(*target_mesh, *edit_mesh)
        results.append(InSpanEdit(coefficients, result.diagnostics, distances))
        meshes += [target_mesh, edit_mesh]
        modes_text = ", ".join(str(k) for k in coefficients)
        titles += [f"target {e + 1}: modes {modes_text}", f"edit {e + 1}: CD {distances.chamfer:.1e}"]
    picture = render_meshes(meshes, out / f"in_span_{name}.png", titles=titles, caption=caption, panel_size=360, up=up)
    return results, picture
