"""The external-edit study (paper Sec. 4.5, Figs. 8-9, Table 3 external rows), on the public API only.

- ear lift: a two-head model trained on the first and last mesh of the bend sequence; one-shot
  edits from head 0 toward each held-out intermediate.
- ear pull: a multi-head model trained on the original and some intermediates of the grab
  sequence; one-shot edits toward the withheld intermediates and the final mesh (extrapolation).
- the same targets from a single-head model of the undeformed bunny, to show what the extra heads add.
- the authors' released two-head model: head blends t = 0 .. 1.25 as one-shot edits from head 0.

Every edit target is y = sdf_target(X) - f_0(X) on sample points X from
:data:`genie_inr.sampling.EDIT_SAMPLING` of the
undeformed bunny; every distance is the point-to-surface Chamfer / Hausdorff of
:func:`genie_inr.metrics.surface_distances` in the normalized frame.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from genie_inr.checkpoint import BUNNY_CAPTION, bundled_bunny_checkpoint, load_checkpoint
from genie_inr.edit import EditSession, blend_parameters, shape_target
from genie_inr.errors import GenieInputError
from genie_inr.interop import load_authors_model
from genie_inr.mesh import grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import EditableModel, LastLayerModel, Siren, head_parameters
from genie_inr.render import render_meshes
from genie_inr.sampling import EDIT_SAMPLING, VolumetricSampling, parse_distribution, sample_points
from genie_inr.shapes import Shape, make_shape
from genie_inr.studies.ear_sequences import EAR_LIFT, EAR_PULL, ear_lift_sequence, ear_pull_sequence
from genie_inr.studies.scales import ExternalScale
from genie_inr.training import fit_sdf, resolve_fit_config

log = logging.getLogger(__name__)

AUTHORS_BLEND_TIMES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25)


@dataclass
class ExternalEditRow:
    """One recovered shape: its distances to the target, and the unedited head 0's."""

    experiment: str
    row: str
    target_step: int
    model: str
    chamfer: float
    hausdorff: float
    chamfer_unedited: float
    hausdorff_unedited: float
    eta: float
    seconds_solve: float

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass
class ExternalStudyResult:
    """Everything the study measured, ready for results.json and report.md."""

    scale: ExternalScale
    single_head_checkpoint: str | None = None
    """The single-head bunny checkpoint edited, or None when it was trained."""
    authors_model: str | None = None
    """The authors' two-head model edited, or None when that part was skipped."""
    seed: int = 0
    device: str = "cpu"
    rows: list[ExternalEditRow] = field(default_factory=list)
    reference: dict[str, dict[str, float]] = field(default_factory=dict)
    fits: dict[str, dict[str, object]] = field(default_factory=dict)
    authors: list[dict[str, float]] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict[str, object]:
        return {
            "config": {
                **self.scale.to_dict(),
                "single_head_checkpoint": self.single_head_checkpoint,
                "authors_model": self.authors_model,
                "seed": self.seed,
                "device": self.device,
            },
            "ear_lift": EAR_LIFT.to_dict(),
            "ear_pull": EAR_PULL.to_dict(),
            "rows": [r.to_dict() for r in self.rows],
            "reference": self.reference,
            "fits": self.fits,
            "authors_model": self.authors,
            "figures": self.figures,
            "seconds": self.seconds,
        }


def _fit(shapes: list[Shape], scale: ExternalScale, name: str, result: ExternalStudyResult) -> LastLayerModel:
    fit_config = resolve_fit_config(
        scale.preset, overrides={"steps": scale.fit_steps, "num_points": scale.fit_points, "seed": result.seed}
    )
    t0 = time.perf_counter()
    fit = fit_sdf(shapes, fit_config, device=result.device, progress=False)
    result.fits[name] = {
        "heads": [s.name for s in shapes],
        "seconds": time.perf_counter() - t0,
        "final_loss": fit.final_loss,
        "training": fit_config.to_dict(),
    }
    log.info("fit %s: %d heads in %.0f s", name, len(shapes), result.fits[name]["seconds"])
    return fit.model


class _Editor:
    """One model: edit session at fixed samples, grid features, and head 0's mesh."""

    def __init__(self, model: EditableModel, base: Shape, scale: ExternalScale, seed: int) -> None:
        X = sample_points(base, parse_distribution(EDIT_SAMPLING), scale.edit_samples, seed)
        self.X = X
        self.session = EditSession(model, X)
        self.grid = grid_features(model, scale.resolution)
        self.theta = head_parameters(model, 0)
        self.head0 = self.grid.mesh(self.theta)
        self.model = model

    def recover(self, target: Shape) -> tuple[tuple[np.ndarray, np.ndarray], float, float]:
        """Return the mesh of the one-shot edit from head 0 toward ``target``, its eta and solve time."""
        y = shape_target(target, self.X, self.session.head_output(0))
        edit = self.session.solve(y, head=0)
        return self.grid.mesh(self.theta + edit.delta), edit.diagnostics.eta, edit.diagnostics.seconds_solve


def _row(
    experiment: str, row: str, step: int, model: str, editor: _Editor, target: Shape, cfg: ExternalScale, seed: int
):
    mesh, eta, seconds = editor.recover(target)
    d = surface_distances(target.V, target.F, *mesh, n=cfg.metric_samples, seed=seed)
    d0 = surface_distances(target.V, target.F, *editor.head0, n=cfg.metric_samples, seed=seed)
    return ExternalEditRow(
        experiment, row, step, model, d.chamfer, d.hausdorff, d0.chamfer, d0.hausdorff, eta, seconds
    ), mesh


def run_external_study(
    out: Path,
    scale: ExternalScale,
    authors_model: str | None = None,
    single_head_checkpoint: str | None = None,
    seed: int = 0,
    device: str | torch.device = "cpu",
) -> ExternalStudyResult:
    """Run the ear lift, the ear pull, the single-head comparison and the authors' blends into ``out``.

    ``authors_model`` is the authors' two-head JSON model (None skips that part); ``single_head_checkpoint``
    a single-head bunny checkpoint to edit instead of training one (the bundled one when the scale says
    so); ``seed`` seeds training, edit samples and metric samples; every network trains and runs on
    ``device``. Writes the PNG figures into ``out`` and returns the measurements (the caller writes the
    report). The authors' model is read and checked first, so a bad file is refused before any fit.

    Raises
    ------
    GenieInputError
        If ``authors_model`` is not a well-formed model with at least two heads
        (:func:`genie_inr.interop.load_authors_model`).
    """
    t_start = time.perf_counter()
    authors = _authors_model(Path(authors_model)) if authors_model else None
    if single_head_checkpoint is None and scale.reuse_bundled_bunny:
        single_head_checkpoint = str(bundled_bunny_checkpoint())
    result = ExternalStudyResult(scale, single_head_checkpoint, authors_model, seed, str(device))
    base = make_shape("bunny-closed")
    lift = ear_lift_sequence(base, scale.ear_lift_steps)
    pull = ear_pull_sequence(base, scale.ear_pull_steps)
    pull_targets = [k for k in range(scale.ear_pull_steps) if k not in scale.ear_pull_trained]
    last_trained = max(scale.ear_pull_trained)

    single: nn.Module
    if single_head_checkpoint:
        single = load_checkpoint(single_head_checkpoint, device=device).model
        result.fits["single"] = {"checkpoint": single_head_checkpoint}
    else:
        single = _fit([base], scale, "single", result)
    single_editor = _Editor(single, base, scale, seed)
    d = surface_distances(base.V, base.F, *single_editor.head0, n=scale.metric_samples, seed=seed)
    result.reference["single head 0 vs original"] = {"chamfer": d.chamfer, "hausdorff": d.hausdorff}

    # Ear lift: endpoints only.
    lift_model = _fit([lift[0], lift[-1]], scale, "ear lift", result)
    lift_editor = _Editor(lift_model, base, scale, seed)
    recovered = [lift_editor.head0]
    for k in range(1, scale.ear_lift_steps - 1):
        row, mesh = _row("ear lift", f"ear lift interp. {k}", k, "two-head", lift_editor, lift[k], scale, seed)
        result.rows.append(row)
        recovered.append(mesh)
        row, _ = _row("ear lift", f"ear lift interp. {k}", k, "single-head", single_editor, lift[k], scale, seed)
        result.rows.append(row)
    recovered.append(lift_editor.grid.mesh(head_parameters(lift_model, 1)))
    d = surface_distances(lift[0].V, lift[0].F, *lift_editor.head0, n=scale.metric_samples, seed=seed)
    result.reference["ear lift head 0 vs step 0"] = {"chamfer": d.chamfer, "hausdorff": d.hausdorff}
    result.figures += _render_sequence(
        out, "ear-lift", lift, recovered, list(range(1, scale.ear_lift_steps - 1)), scale
    )
    del lift_editor, lift_model  # free the grid features before the next model

    # Ear pull: original plus intermediates; the rest, the final mesh included, withheld.
    pull_model = _fit([pull[k] for k in scale.ear_pull_trained], scale, "ear pull", result)
    pull_editor = _Editor(pull_model, base, scale, seed)
    recovered = []
    interp = 0
    for k in pull_targets:
        if k < last_trained:
            interp += 1
            name = f"ear pull interp. {interp}"
        else:
            name = "ear pull extrap." if k == scale.ear_pull_steps - 1 else f"ear pull extrap. step {k}"
        row, mesh = _row("ear pull", name, k, "multi-head", pull_editor, pull[k], scale, seed)
        result.rows.append(row)
        recovered.append(mesh)
        row, _ = _row("ear pull", name, k, "single-head", single_editor, pull[k], scale, seed)
        result.rows.append(row)
    d = surface_distances(base.V, base.F, *pull_editor.head0, n=scale.metric_samples, seed=seed)
    result.reference["reference head 0"] = {"chamfer": d.chamfer, "hausdorff": d.hausdorff}
    panels = [pull_editor.head0, *recovered]
    result.figures += _render_sequence(out, "ear-pull", pull, panels, pull_targets, scale)

    if authors is not None:
        result.authors, figure = _authors_blends(authors.to(device), out, scale, seed)
        result.figures.append(figure)
    result.seconds = time.perf_counter() - t_start
    return result


def _render_sequence(out: Path, name: str, sequence: list[Shape], recovered: list, targets: list[int], cfg) -> list:
    target_picture = render_meshes(
        [(s.V, s.F) for s in sequence],
        out / f"{name}-targets.png",
        titles=[f"target step {k}" for k in range(len(sequence))],
        caption=BUNNY_CAPTION,
        panel_size=cfg.panel_size,
    )
    titles = ["head 0"] + [f"edit -> step {k}" for k in targets]
    if len(recovered) > len(targets) + 1:
        titles.append("head 1")
    recovered_picture = render_meshes(
        recovered,
        out / f"{name}-recovered.png",
        titles=titles,
        caption=BUNNY_CAPTION,
        panel_size=cfg.panel_size,
    )
    return [target_picture.name, recovered_picture.name]


def _authors_model(path: Path) -> Siren:
    """Return the authors' model at ``path``, checked to have the two heads that the blends need."""
    model = load_authors_model(path)
    if model.num_heads < 2:
        raise GenieInputError(f"the authors' model {path} has {model.num_heads} head: the blends need two")
    return model


def _authors_blends(model: Siren, out: Path, cfg: ExternalScale, seed: int) -> tuple[list[dict[str, float]], str]:
    """One-shot edits from head 0 toward head blends (1 - t) f_0 + t f_1 of the authors' model."""
    X = sample_points(make_shape("sphere"), VolumetricSampling(), cfg.edit_samples, seed)
    session = EditSession(model, X)
    grid = grid_features(model, cfg.resolution)
    K = model.num_heads
    params = np.stack([head_parameters(model, j) for j in range(K)])
    rows, meshes = [], []
    for t in AUTHORS_BLEND_TIMES:
        target_theta = blend_parameters(params, {0: 1.0 - t, 1: t})
        y = session.H @ (target_theta - params[0])
        edit = session.solve(y, head=0)
        mesh = grid.mesh(params[0] + edit.delta)
        exact = grid.mesh(target_theta)
        d = surface_distances(*exact, *mesh, n=cfg.metric_samples, seed=seed)
        rows.append(
            {"t": t, "eta": edit.diagnostics.eta, "chamfer_to_blend": d.chamfer, "hausdorff_to_blend": d.hausdorff}
        )
        meshes.append(mesh)
    picture = render_meshes(
        meshes,
        out / "authors-blends.png",
        titles=[f"t = {t:g}" + (" (extrap.)" if t > 1 else "") for t in AUTHORS_BLEND_TIMES],
        caption=BUNNY_CAPTION,
        panel_size=cfg.panel_size,
        up="z",
    )
    return rows, picture.name
