"""The report at the end of every fit: each head meshed coarsely and measured against its shape.

A fit can run to its last step and still be useless: a mesh that faces inward, a scale the
network cannot hold, an open mesh whose inside is ambiguous. The report makes that visible at a
small fixed cost: every head is meshed at ``REPORT_RESOLUTION``^3 (one forward pass over the grid
for all heads) and its Chamfer and Hausdorff distances to the training shape are measured with
``REPORT_SAMPLES`` points per surface (the definitions of :mod:`genie_inr.metrics`). A head fails
when it has no zero level set in [-1, 1]^3, or when its Chamfer distance exceeds the preset's
``max_chamfer`` (far beyond what the preset reaches on every shape it is run on).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from genie_inr.mesh import GRID_HIGH, GRID_LOW, grid_points
from genie_inr.metrics import surface_distances
from genie_inr.model import EditableModel, evaluate_sdf
from genie_inr.shapes import Shape

#: Grid nodes per axis of the report's meshes.
REPORT_RESOLUTION = 96
#: Points sampled on each surface for the report's Chamfer and Hausdorff distances.
REPORT_SAMPLES = 20_000


@dataclass(frozen=True)
class HeadReport:
    """How well one head fits its shape."""

    head: int
    """The head's index."""
    shape: str
    """The shape it was fitted to."""
    chamfer: float | None
    """Chamfer distance between the head's mesh and the shape (None when the head has no surface)."""
    hausdorff: float | None
    """Hausdorff distance between them (None when the head has no surface)."""
    inside_fraction: float
    """Fraction of the grid's nodes where the head is negative."""
    failure: str | None
    """Why the head failed, in one sentence; None when it passed."""


@dataclass(frozen=True)
class FitReport:
    """The report of one fit: a :class:`HeadReport` per head, and the bound they were held to."""

    heads: tuple[HeadReport, ...]
    """One entry per head."""
    max_chamfer: float
    """The Chamfer distance beyond which a head fails."""
    resolution: int
    """Grid nodes per axis of the meshes measured."""
    samples: int
    """Points per surface of the distances."""
    repairs: tuple[str, ...] = ()
    """What was fixed in the input meshes before fitting (their orientation, say)."""

    @property
    def passed(self) -> bool:
        """True when every head passed."""
        return all(h.failure is None for h in self.heads)

    @property
    def failure(self) -> str | None:
        """The first failing head's reason, or None."""
        return next((f"head {h.head}: {h.failure}" for h in self.heads if h.failure), None)

    def summary(self) -> str:
        """Return one line per head: its distances, or its failure."""
        lines = []
        for h in self.heads:
            if h.chamfer is None or h.hausdorff is None:
                lines.append(f"fit report: head {h.head} ({h.shape}): no surface")
            else:
                verdict = "ok" if h.failure is None else "FAILED"
                lines.append(
                    f"fit report: head {h.head} ({h.shape}): CD {h.chamfer:.4f}, HD {h.hausdorff:.4f} at "
                    f"{self.resolution}^3 and {self.samples:,} points (bound CD {self.max_chamfer:g}): {verdict}"
                )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description (the checkpoint's ``training["report"]`` and ``fit --json``)."""
        return {
            "passed": self.passed,
            "failure": self.failure,
            "max_chamfer": self.max_chamfer,
            "resolution": self.resolution,
            "samples": self.samples,
            "repairs": list(self.repairs),
            "heads": [asdict(h) for h in self.heads],
        }


def fit_report(
    model: EditableModel,
    shapes: Sequence[Shape],
    max_chamfer: float,
    resolution: int = REPORT_RESOLUTION,
    samples: int = REPORT_SAMPLES,
    seed: int = 0,
) -> FitReport:
    """Mesh every head of ``model`` and measure it against ``shapes[head]`` (see the module docstring).

    Parameters
    ----------
    model : the fitted model, one head per shape.
    shapes : the shapes it was fitted to, in the normalized frame.
    max_chamfer : the Chamfer distance beyond which a head fails.
    resolution : grid nodes per axis of the meshes.
    samples : points per surface of the distances.
    seed : seed of the surface samples.

    Returns
    -------
    FitReport; a failed head is reported, never raised.
    """
    from skimage import measure

    values = evaluate_sdf(model, grid_points(resolution)).reshape((resolution,) * 3 + (-1,))
    step = (GRID_HIGH - GRID_LOW) / (resolution - 1)
    heads = []
    for k, shape in enumerate(shapes):
        f = values[..., k]
        inside = float(np.mean(f < 0))
        if not np.all(np.isfinite(f)):
            heads.append(HeadReport(k, shape.name, None, None, inside, "the network is NaN or infinite on the grid"))
            continue
        if not f.min() < 0.0 < f.max():
            heads.append(HeadReport(k, shape.name, None, None, inside, _no_surface_cause(f, shape)))
            continue
        V, F, _, _ = measure.marching_cubes(f, level=0.0, spacing=(step,) * 3)
        d = surface_distances(shape.V, shape.F, V + GRID_LOW, F, samples, seed)
        failure = None
        if d.chamfer > max_chamfer:
            failure = (
                f"Chamfer distance {d.chamfer:.3g} is far beyond the {max_chamfer:g} this preset reaches: "
                f"{_poor_fit_cause(shape)}"
            )
        heads.append(HeadReport(k, shape.name, d.chamfer, d.hausdorff, inside, failure))
    repairs = tuple(r for s in shapes for r in s.repairs)
    return FitReport(tuple(heads), float(max_chamfer), int(resolution), int(samples), repairs)


def _no_surface_cause(f: np.ndarray, shape: Shape) -> str:
    if f.min() >= 0.0:
        return (
            "the network is positive everywhere in [-1, 1]^3, so it has no inside: the mesh's inside was not found "
            "(inward-facing or inconsistent triangles, or an open mesh with large holes)"
        )
    return "the network is negative everywhere in [-1, 1]^3, so it has no outside: the mesh may enclose the domain"


def _poor_fit_cause(shape: Shape) -> str:
    if shape.is_analytic:
        return "too few steps or too large a learning rate for this shape"
    return (
        "too few steps, an inward-facing or open mesh whose inside is ambiguous, or detail finer than the "
        "network resolves"
    )
