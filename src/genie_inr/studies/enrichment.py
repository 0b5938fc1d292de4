"""Span enrichment (paper sections 4.3-4.4, Figs. 6-7, Table 2).

For each base shape: fit a single-head model and a multi-head model (the base plus five trained
modes of its deformation family, at the family's amplitude), then edit head 0 of both, with the
same one-shot update, toward targets outside the single-head span:

- three *trained-mode* targets: two new combinations of trained modes, and one trained mode at a new
  amplitude (1.6x the training amplitude);
- one *untrained-mode* target per shape, reported separately: does enrichment generalize?

eta is reported three ways, all on the same samples and regularized solve:

- ``eta_full``: y = sdf_target (the whole target field; near 1 whenever the base is in span);
- ``eta_deformation``: y = sdf_target - sdf_base (the requested deformation);
- ``eta_residual``: y = sdf_target - f (what the edit actually solves for).

d_H is the point-to-surface Hausdorff distance between the edited head's zero level set and the
target mesh; the trade-off column is the CD of head 0 against the base shape for each model.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from genie_inr.edit import EditSession, shape_target
from genie_inr.families import DEFAULT_FAMILY_AMPLITUDE, deformation_family, deformed_shape, family_training_shapes
from genie_inr.mesh import GRID_HIGH, grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import LastLayerModel, head_parameters
from genie_inr.render import render_meshes
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.studies.scales import ENRICHMENT_SCALES as ENRICHMENT_SCALES  # also importable from here, as before
from genie_inr.studies.scales import EnrichmentScale
from genie_inr.training import fit_sdf

log = logging.getLogger(__name__)


def target_combinations(
    shape: str, amplitude: float = DEFAULT_FAMILY_AMPLITUDE
) -> tuple[list[dict[str, float]], dict[str, float]]:
    """Return the three trained-mode targets and the untrained-mode target for a family."""
    fam = deformation_family(shape)
    t = fam.trained
    trained = [
        {t[0]: amplitude, t[1]: amplitude},
        {t[2]: amplitude, t[3]: -amplitude},
        {t[1]: 1.6 * amplitude},
    ]
    return trained, {fam.untrained[0]: amplitude}


@dataclass
class EnrichmentEditRow:
    """One target edited on one model."""

    target: str
    kind: str
    eta_full: float
    eta_deformation: float
    eta_residual: float
    hausdorff: float
    chamfer: float


@dataclass
class ShapeResult:
    """Everything measured for one base shape."""

    shape: str
    head_names: list[str]
    base_to_target_hausdorff: list[float] = field(default_factory=list)
    target_outside_box: list[float] = field(default_factory=list)
    """How far each target's mesh reaches beyond the meshing box [-1, 1]^3 (0 when inside): the edits are
    meshed inside the box, so a target poking out adds up to about this much, or more where the cut leaves
    a hole, to d_H whatever the edit does."""
    single: list[EnrichmentEditRow] = field(default_factory=list)
    multi: list[EnrichmentEditRow] = field(default_factory=list)
    single_fit_chamfer: float = float("nan")
    multi_fit_chamfer: float = float("nan")
    fit_seconds: dict[str, float] = field(default_factory=dict)
    pictures: dict[str, str] = field(default_factory=dict)


def _edit(
    model: LastLayerModel, X: np.ndarray, target, base, grid, kind: str, samples: int
) -> tuple[EnrichmentEditRow, tuple]:
    session = EditSession(model, X)
    sdf_t, sdf_b = target.signed_distance(X), base.signed_distance(X)
    full = session.solve(sdf_t, 0).diagnostics.eta
    deformation = session.solve(shape_target(sdf_t, X, sdf_b), 0).diagnostics.eta
    residual = session.solve(shape_target(sdf_t, X, session.head_output(0)), 0)
    VE, FE = grid.mesh(head_parameters(model, 0) + residual.delta)
    d = surface_distances(target.V, target.F, VE, FE, n=samples)
    return EnrichmentEditRow(target.name, kind, full, deformation, residual.diagnostics.eta, d.hausdorff, d.chamfer), (
        VE,
        FE,
    )


def run_enrichment_shape(
    shape: str,
    scale: EnrichmentScale,
    out: Path,
    seed: int = 0,
    progress: bool = False,
    device: str | torch.device = "cpu",
) -> ShapeResult:
    """Fit both models for one shape on ``device``, edit them toward the targets, measure and render."""
    training = family_training_shapes(shape, scale.num_heads)
    base = training[0]
    config = replace(scale.fit, seed=seed)
    single_fit = fit_sdf([base], config, device=device, progress=progress)
    multi_fit = fit_sdf(training, config, device=device, progress=progress)
    single, multi = single_fit.model, multi_fit.model
    result = ShapeResult(shape, [s.name for s in training])
    result.fit_seconds = {"single": single_fit.seconds, "multi": multi_fit.seconds}
    X = sample_points(base, parse_distribution(EDIT_SAMPLING), scale.edit_samples, seed)
    grid_s, grid_m = grid_features(single, scale.resolution), grid_features(multi, scale.resolution)
    VS, FS = grid_s.mesh(head_parameters(single, 0))
    result.single_fit_chamfer = surface_distances(base.V, base.F, VS, FS, n=scale.metric_samples).chamfer
    VM, FM = grid_m.mesh(head_parameters(multi, 0))
    result.multi_fit_chamfer = surface_distances(base.V, base.F, VM, FM, n=scale.metric_samples).chamfer

    trained, untrained = target_combinations(shape)
    targets_meshes, single_meshes, multi_meshes = [], [], []
    for combination, kind in [(c, "trained") for c in trained] + [(untrained, "untrained")]:
        target = deformed_shape(shape, combination)
        result.base_to_target_hausdorff.append(
            surface_distances(target.V, target.F, VM, FM, n=scale.metric_samples).hausdorff
        )
        outside = max(0.0, float(np.abs(target.V).max()) - GRID_HIGH)
        result.target_outside_box.append(outside)
        if outside > 0:
            log.warning(
                "target %s reaches %.3f beyond the meshing box [-1, 1]^3: its d_H includes the cut",
                target.name,
                outside,
            )
        row_s, mesh_s = _edit(single, X, target, base, grid_s, kind, scale.metric_samples)
        row_m, mesh_m = _edit(multi, X, target, base, grid_m, kind, scale.metric_samples)
        result.single.append(row_s)
        result.multi.append(row_m)
        targets_meshes.append((target.V, target.F))
        single_meshes.append(mesh_s)
        multi_meshes.append(mesh_m)

    up = "y" if shape == "sheet" else "z"
    heads = [grid_m.mesh(head_parameters(multi, h)) for h in range(multi.num_heads)]
    fig6 = render_meshes(
        heads, out / f"fig6_heads_{shape}.png", titles=[f"head {h}" for h in range(len(heads))], panel_size=300, up=up
    )
    titles = [f"target {i + 1}" for i in range(len(targets_meshes))]
    fig7 = render_meshes(
        targets_meshes + single_meshes + multi_meshes,
        out / f"fig7_edits_{shape}.png",
        titles=titles
        + [f"single-head {i + 1}" for i in range(len(titles))]
        + [f"multi-head {i + 1}" for i in range(len(titles))],
        panel_size=260,
        up=up,
        columns=len(titles),
    )
    result.pictures = {"fig6": fig6.name, "fig7": fig7.name}
    return result
