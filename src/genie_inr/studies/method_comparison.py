"""The comparison of edit methods (paper Sec. 4.6, Table 4): every method, every target, one process, one device.

For a model and a list of target shapes, every method of :data:`genie_inr.baselines.EDIT_METHODS`
edits head ``head`` toward each target from the same N sample points X (``sampling`` around the
model's own zero level set) and the target's SDF at X (the shared input, queried once per target
and timed apart). Timing: each method runs once untimed first (the warm-up), then its timed run
covers all its own work; on CUDA the device is synchronized before the clock is read. GENIE has
nothing cached; a second row, ``genie-warm``, times only the solve with the factorization cached.

Gradient methods take the learning rate, from a small grid, with the lowest final value of their
own objective on the first target (it never sees the evaluation meshes); the CD of every grid
value on that target is recorded too. GD-SDF (last) as a fine-tuning loop has the same Adam
iterates as its cached-feature variant, so it takes that variant's learning rate (searched once,
on the cheaper implementation); its warm-up is a few steps. Last-layer results are meshed from cached grid features,
the whole-network result by dense extraction, both at ``resolution``^3; distances are the
point-to-surface CD / HD of :func:`genie_inr.metrics.surface_distances`.
"""

from __future__ import annotations

import logging
import math
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TypeVar

import numpy as np
import torch

from genie_inr.baselines import EditOutcome, MethodSettings, edit_with_method
from genie_inr.baselines.methods import GRADIENT_METHODS, METHOD_LABELS, SAME_ITERATES
from genie_inr.edit import EditSession, shape_target
from genie_inr.errors import GenieInputError
from genie_inr.mesh import GridFeatures, extract_mesh, grid_features, model_surface_shape
from genie_inr.metrics import surface_distances
from genie_inr.model import EditableModel, head_parameters, model_device
from genie_inr.render import render_meshes
from genie_inr.sampling import parse_distribution, sample_points
from genie_inr.shapes import Shape
from genie_inr.studies.scales import ComparisonConfig

log = logging.getLogger(__name__)

T = TypeVar("T")

#: Adam steps of the warm-up of a method whose learning rate was searched on another implementation.
WARMUP_STEPS = 5


def best_learning_rate(trials: list[dict[str, float]]) -> float:
    """Return the learning rate of the trial with the lowest finite final loss (a diverged NaN loses to any number)."""
    finite = [t for t in trials if math.isfinite(t["final_loss"])]
    if not finite:
        raise GenieInputError("every learning rate of the grid diverged (non-finite final loss)")
    return min(finite, key=lambda t: t["final_loss"])["learning_rate"]


@dataclass
class ComparisonRow:
    """One method on one target."""

    target: str
    method: str
    label: str
    seconds: float
    chamfer: float
    hausdorff: float
    learning_rate: float | None = None
    final_loss: float | None = None
    num_surface_points: int | None = None
    model: str = ""
    """Name of the edited model (its group)."""

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass
class ComparisonResult:
    """Everything measured, ready for results.json and report.md."""

    config: ComparisonConfig
    device: str
    num_targets: int = 0
    """How many targets the comparison was asked to measure (rows may cover fewer while it runs)."""
    rows: list[ComparisonRow] = field(default_factory=list)
    unedited: dict[str, dict[str, float]] = field(default_factory=dict)
    learning_rate_trials: dict[str, list[dict[str, float]]] = field(default_factory=dict)
    target_query_seconds: dict[str, float] = field(default_factory=dict)
    figure: str | None = None
    seconds: float = 0.0

    def averages(self) -> dict[str, dict[str, float]]:
        """Return method -> mean seconds, CD and HD over the targets, plus the median seconds (Table 4)."""
        out: dict[str, dict[str, float]] = {}
        for method in dict.fromkeys(r.method for r in self.rows):
            rows = [r for r in self.rows if r.method == method]
            out[method] = {
                "seconds": float(np.mean([r.seconds for r in rows])),
                "seconds_median": float(statistics.median(r.seconds for r in rows)),
                "chamfer": float(np.mean([r.chamfer for r in rows])),
                "hausdorff": float(np.mean([r.hausdorff for r in rows])),
            }
        return out

    def to_dict(self) -> dict[str, object]:
        return {
            "config": self.config.to_dict(),
            "device": self.device,
            "num_targets": self.num_targets,
            "rows": [r.to_dict() for r in self.rows],
            "averages": self.averages(),
            "unedited": self.unedited,
            "learning_rate_trials": self.learning_rate_trials,
            "target_query_seconds": self.target_query_seconds,
            "figure": self.figure,
            "seconds": self.seconds,
        }


def _timed(fn: Callable[[], T], device: torch.device) -> tuple[T, float]:
    """Return fn() and its wall time, with the device synchronized at both ends."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    t0 = time.perf_counter()
    value = fn()
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    return value, time.perf_counter() - t0


@dataclass
class _Figure:
    """Panels of the side-by-side picture, with their titles.

    First the first target, its unedited mesh and every method's result; then GD-BS (all) at the
    grid's other learning rates.
    """

    panels: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    titles: list[str] = field(default_factory=list)
    extra_panels: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    extra_titles: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class ModelTargets:
    """A model to edit and the target shapes it is edited toward."""

    name: str
    model: EditableModel
    """The model (on the device the comparison runs on); never modified."""
    targets: list[Shape]
    """Target shapes in the model's normalized frame; their SDF is the ground truth."""


def compare_methods(
    groups: list[ModelTargets],
    config: ComparisonConfig,
    out: Path | None = None,
    on_target: Callable[[ComparisonResult], object] | None = None,
) -> ComparisonResult:
    """Run every method of ``config`` on every target of every group; render the first target's results into ``out``.

    Every group's model is edited toward its own targets, from its own samples; the learning rates
    are searched once, on the very first target, and kept for all.

    Parameters
    ----------
    groups : the models and their targets (all models on one device).
    config : see :class:`ComparisonConfig`.
    out : folder for ``compare-first-target.png``; None renders nothing.
    on_target : called with the result so far after each target (to save partial results).
    """
    if not groups or not all(g.targets for g in groups):
        raise GenieInputError("no target shapes to compare on")
    names = [t.name for g in groups for t in g.targets]
    if len(set(names)) != len(names):
        raise GenieInputError(f"target names must be distinct, got {', '.join(names)}")
    t_start = time.perf_counter()
    device = model_device(groups[0].model)
    result = ComparisonResult(config, str(device), len(names))
    learning_rates: dict[str, float] = {}
    figure = _Figure()
    for group in groups:
        _compare_group(group, config, result, learning_rates, figure, t_start, on_target)
    if out is not None:
        path = render_meshes(
            figure.panels + figure.extra_panels,
            out / "compare-first-target.png",
            titles=figure.titles + figure.extra_titles,
            caption=f"Toward '{names[0]}', meshed at {config.resolution}^3.",
            panel_size=config.panel_size,
            columns=5,
        )
        result.figure = path.name
    result.seconds = time.perf_counter() - t_start
    return result


def _compare_group(
    group: ModelTargets,
    config: ComparisonConfig,
    result: ComparisonResult,
    learning_rates: dict[str, float],
    figure: _Figure,
    t_start: float,
    on_target: Callable[[ComparisonResult], object] | None,
) -> None:
    """Add the rows of ``group``'s targets to ``result``; the first target of the comparison fills ``figure``."""
    first_overall = not result.rows
    inputs = _group_inputs(group, config)
    for index, target in enumerate(group.targets):
        show = first_overall and index == 0
        values = _measure_unedited(inputs, target, config, result, figure if show else None)
        for method in config.methods:
            searched = SAME_ITERATES.get(method, method)
            grid_run = method in GRADIENT_METHODS and searched not in learning_rates
            if grid_run:
                _search_learning_rate(inputs, method, target, values, config, result, learning_rates, figure)
            if method in GRADIENT_METHODS:
                learning_rates[method] = learning_rates[searched]
            if index == 0:
                _warm_up(inputs, method, target, values, learning_rates, warmed=grid_run and searched == method)
            row, mesh = _timed_row(inputs, method, target, values, learning_rates.get(method), config)
            result.rows.append(row)
            if show:
                figure.panels.append(mesh)
                figure.titles.append(f"{METHOD_LABELS[method]} (CD {row.chamfer:.4f})")
            if method == "genie":
                result.rows.append(
                    _genie_warm_row(group.model, inputs.X, values, inputs.settings, target, row, inputs.device)
                )
        result.seconds = time.perf_counter() - t_start
        if on_target is not None:
            on_target(result)


@dataclass(frozen=True)
class _GroupInputs:
    """What every edit of one group starts from: the model, the shared samples X and the unedited mesh."""

    group: ModelTargets
    X: np.ndarray
    """(N, 3) sample points around the model's zero level set."""
    settings: MethodSettings
    grid: GridFeatures
    """The model's cached grid features, for meshing last-layer results."""
    mesh0: tuple[np.ndarray, np.ndarray]
    """The unedited head's mesh."""
    device: torch.device
    resolution: int

    def edit(
        self, method: str, lr: float | None, target: Shape, values: np.ndarray, settings: MethodSettings | None = None
    ) -> EditOutcome:
        """Edit the group's model with ``method`` toward ``target`` (its SDF ``values`` (N,) at X)."""
        return edit_with_method(
            method,
            self.group.model,
            self.X,
            values,
            target.signed_distance,
            self.settings if settings is None else settings,
            lr,
        )

    def mesh_of(self, outcome: EditOutcome) -> tuple[np.ndarray, np.ndarray]:
        """Return the edited mesh: from the cached grid for a last-layer result, by dense extraction otherwise."""
        if outcome.theta is not None:
            return self.grid.mesh(outcome.theta)
        assert outcome.model is not None
        return extract_mesh(outcome.model, self.resolution, self.settings.head)


def _group_inputs(group: ModelTargets, config: ComparisonConfig) -> _GroupInputs:
    """Sample X around ``group``'s model's zero level set, cache its grid features and mesh the unedited head."""
    model, head = group.model, config.head
    device = model_device(model)
    surface = model_surface_shape(model, head, min(config.resolution, 128))
    X = sample_points(surface, parse_distribution(config.sampling), config.edit_samples, config.seed)
    settings = MethodSettings(head=head, surface_points=config.surface_points, steps=config.steps, seed=config.seed)
    grid = grid_features(model, config.resolution)
    mesh0 = grid.mesh(head_parameters(model, head))
    return _GroupInputs(group, X, settings, grid, mesh0, device, config.resolution)


def _measure_unedited(
    inputs: _GroupInputs, target: Shape, config: ComparisonConfig, result: ComparisonResult, figure: _Figure | None
) -> np.ndarray:
    """Return the target's SDF (N,) at X (timed into ``result``); record the unedited mesh's distances to it.

    With a ``figure``, add the target's and the unedited mesh's panels.
    """
    values, seconds = _timed(lambda: target.signed_distance(inputs.X), inputs.device)
    result.target_query_seconds[target.name] = seconds
    d0 = surface_distances(target.V, target.F, *inputs.mesh0, n=config.metric_samples, seed=config.seed)
    result.unedited[target.name] = {"chamfer": d0.chamfer, "hausdorff": d0.hausdorff}
    if figure is not None:
        figure.panels += [(target.V, target.F), inputs.mesh0]
        figure.titles += ["target", f"unedited (CD {d0.chamfer:.4f})"]
    return values


def _search_learning_rate(
    inputs: _GroupInputs,
    method: str,
    target: Shape,
    values: np.ndarray,
    config: ComparisonConfig,
    result: ComparisonResult,
    learning_rates: dict[str, float],
    figure: _Figure,
) -> None:
    """Run the learning-rate grid of ``method`` (through its same-iterates implementation) on ``target``; keep the best.

    The trials go into ``result``, the chosen rate into ``learning_rates``; for GD-BS (all) the
    rates not chosen are added to ``figure``, so fracturing, if any, is visible.
    """
    searched = SAME_ITERATES.get(method, method)
    grid_lrs = config.all_parameter_learning_rates if method == "gd-bs-all" else config.last_layer_learning_rates
    trials: list[dict[str, float]] = []
    trial_meshes = []
    for lr in grid_lrs:  # the first of these runs is the method's warm-up
        outcome = inputs.edit(searched, lr, target, values)
        trial_meshes.append(inputs.mesh_of(outcome))
        d = surface_distances(target.V, target.F, *trial_meshes[-1], n=config.metric_samples, seed=config.seed)
        loss = float("nan") if outcome.final_loss is None else outcome.final_loss
        trials.append({"learning_rate": lr, "final_loss": loss, "chamfer": d.chamfer})
        log.info("%s lr %g: loss %.3e, CD %.4f", searched, lr, loss, d.chamfer)
    result.learning_rate_trials[searched] = trials
    learning_rates[searched] = best_learning_rate(trials)
    if method == "gd-bs-all":
        for trial, trial_mesh in zip(trials, trial_meshes, strict=True):
            if trial["learning_rate"] != learning_rates[searched]:
                figure.extra_panels.append(trial_mesh)
                figure.extra_titles.append(
                    f"{METHOD_LABELS[method]}, lr {trial['learning_rate']:g} (CD {trial['chamfer']:.4f})"
                )


def _warm_up(
    inputs: _GroupInputs,
    method: str,
    target: Shape,
    values: np.ndarray,
    learning_rates: dict[str, float],
    warmed: bool,
) -> None:
    """Run ``method`` once untimed on the group's model, unless its learning-rate search already did (``warmed``).

    A gradient method's warm-up is short: its learning rate is known.
    """
    if method not in GRADIENT_METHODS:
        inputs.edit(method, None, target, values)
    elif not warmed:
        short = replace(inputs.settings, steps=min(inputs.settings.steps, WARMUP_STEPS))
        inputs.edit(method, learning_rates[method], target, values, short)


def _timed_row(
    inputs: _GroupInputs,
    method: str,
    target: Shape,
    values: np.ndarray,
    lr: float | None,
    config: ComparisonConfig,
) -> tuple[ComparisonRow, tuple[np.ndarray, np.ndarray]]:
    """Time ``method``'s edit toward ``target``; return its row (time, CD, HD) and the edited mesh."""
    outcome, seconds = _timed(lambda: inputs.edit(method, lr, target, values), inputs.device)
    mesh = inputs.mesh_of(outcome)
    d = surface_distances(target.V, target.F, *mesh, n=config.metric_samples, seed=config.seed)
    row = ComparisonRow(
        target.name,
        method,
        METHOD_LABELS[method],
        seconds,
        d.chamfer,
        d.hausdorff,
        outcome.learning_rate,
        outcome.final_loss,
        outcome.num_surface_points,
        inputs.group.name,
    )
    log.info("%s / %s: %.3f s, CD %.4f, HD %.4f", target.name, method, seconds, d.chamfer, d.hausdorff)
    return row, mesh


def _genie_warm_row(
    model: EditableModel,
    X: np.ndarray,
    values: np.ndarray,
    settings: MethodSettings,
    target: Shape,
    cold: ComparisonRow,
    device: torch.device,
) -> ComparisonRow:
    """GENIE with features, Gram and factorization cached: the solve alone (median of 5), same update."""
    session = EditSession(model, X, ridge=settings.ridge)
    y = shape_target(values, X, session.head_output(settings.head))
    session.solve(y, head=settings.head)  # warm-up
    times = [_timed(lambda: session.solve(y, head=settings.head), device)[1] for _ in range(5)]
    return ComparisonRow(
        target.name,
        "genie-warm",
        "GENIE (warm, cached factorization)",
        statistics.median(times),
        cold.chamfer,
        cold.hausdorff,
        model=cold.model,
    )
