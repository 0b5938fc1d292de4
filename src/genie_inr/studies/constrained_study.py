"""The constrained-edit study: drags with and without keep regions and volume, brush edits, and
GD-SDF (last) with the same weights and constraints as a penalty, at equal time and at 400 steps.

For each model (the bundled single-head bunny, head 0 of a span-enriched ear model) the handle is the
highest vertex of the head's own mesh, Newton-projected, dragged by ``move`` along +x. Every case is
solved in closed form by :class:`genie_inr.edit.ConstrainedEditor`; the gradient baseline minimizes

    mean over rows of [sqrt(w) H; sqrt(rho) C] dtheta - [sqrt(w) y; sqrt(rho) d]

with Adam on cached features (:func:`genie_inr.baselines.fine_tune_last_layer`), the same weights w,
target y and constraints C dtheta = d, each constraint row weighing ``penalty`` times all samples
(rho = penalty * sum(w)). Its learning rate is the one of ``LAST_LAYER_LEARNING_RATES`` with the lowest
final objective on the model's first case (it never sees the meshes). "Equal time" runs as many Adam
steps as fit in the closed-form edit's own time (at least one).

Everything is measured on ``resolution``^3 meshes: the handle miss (distance from the target point to
the edited mesh), the mean and largest motion of base vertices farther than ``keep_beyond`` from the
handle (distance to the edited mesh), and the change of the enclosed volume.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import igl
import numpy as np
import torch

from genie_inr.baselines import fine_tune_last_layer
from genie_inr.deform import Deformation
from genie_inr.edit import ConstrainedEditor, Drag, EditSession, combined_constraints
from genie_inr.mesh import NarrowBandMesher, enclosed_volume
from genie_inr.model import EditableModel, head_parameters, newton_projection
from genie_inr.render import render_meshes
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import Shape
from genie_inr.studies.report_files import markdown_table
from genie_inr.studies.scales import LAST_LAYER_LEARNING_RATES, ConstrainedStudyConfig

log = logging.getLogger(__name__)

CASES = ("drag", "drag + keep", "drag + keep + volume", "grab brush", "grab brush + keep")


@dataclass
class CaseRow:
    """One case of one model, solved one way."""

    model: str
    case: str
    method: str
    seconds: float
    steps: int | None
    handle_miss: float
    far_mean_motion: float
    far_max_motion: float
    volume_change_relative: float
    constraint_residual_max: float | None

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass
class ConstrainedStudyResult:
    config: ConstrainedStudyConfig
    rows: list[CaseRow] = field(default_factory=list)
    models: dict[str, dict[str, object]] = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict[str, object]:
        return {
            "config": self.config.to_dict(),
            "rows": [r.to_dict() for r in self.rows],
            "models": self.models,
            "figures": self.figures,
            "seconds": self.seconds,
        }


class _Measure:
    """A head's base mesh, the handle, and the numbers of an edited theta on its own mesh."""

    def __init__(self, model: EditableModel, config: ConstrainedStudyConfig) -> None:
        self.mesher = NarrowBandMesher(model, config.resolution)
        self.theta = head_parameters(model, 0)
        self.V0, self.F0 = self.mesher.mesh(self.theta)
        self.volume0 = enclosed_volume(self.V0, self.F0)
        top = self.V0[np.argmax(self.V0[:, 1])]
        projected, _, _ = newton_projection(model, top[None])
        self.p = projected[0]
        self.q = self.p + np.array([config.move, 0.0, 0.0])
        self.far = np.linalg.norm(self.V0 - self.p, axis=1) > config.keep_beyond

    def numbers(
        self, delta: np.ndarray
    ) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray, float, float, float, float]:
        V, F = self.mesher.mesh(self.theta + delta)
        sq, _, _ = igl.point_mesh_squared_distance(np.vstack([self.q[None], self.V0]), V, F)
        d = np.sqrt(np.maximum(np.asarray(sq), 0.0))
        motion = d[1:]
        far = motion[self.far]
        volume = enclosed_volume(V, F)
        return (V, F), motion, float(d[0]), float(far.mean()), float(far.max()), (volume - self.volume0) / self.volume0


def drag_point(p: np.ndarray) -> tuple[float, float, float]:
    """Return a point (3,) as a tuple of floats."""
    return (float(p[0]), float(p[1]), float(p[2]))


def _case(editor: ConstrainedEditor, m: _Measure, case: str, config: ConstrainedStudyConfig):
    """Return the closed-form result and (y, weights, constraints) of one case."""
    keep = config.keep_beyond if "keep" in case else None
    if case.startswith("drag"):
        drag = Drag(drag_point(m.p), drag_point(m.q))
        result = editor.drag(
            [drag], config.radius, keep_beyond=keep, keep_volume="volume" in case, far_distance=config.keep_beyond
        )
        y = editor.drag_target([drag], config.radius)
        C = editor.handle_constraints(m.q[None])
        if "volume" in case:
            C = combined_constraints([C, editor.volume_constraint(0.0)])
    else:
        grab = Deformation("grab", drag_point(m.p), config.radius, move=(config.move, 0.0, 0.0))
        result = editor.brush(grab, keep_beyond=keep, far_distance=config.keep_beyond)
        y = editor.brush_target(grab)
        C = None
    weights = None if keep is None else editor.keep_weights(m.p[None], keep)
    return result, y, weights, C


def _penalty_problem(editor, y, weights, C, penalty):
    H = editor.session.H
    w = np.ones(len(y)) if weights is None else weights
    sw = np.sqrt(w)
    A, b = sw[:, None] * H, sw * y
    if C is not None and C.count:
        rho = np.sqrt(penalty * w.sum())
        A = np.vstack([A, rho * C.rows])
        b = np.concatenate([b, rho * C.values])
    return torch.from_numpy(np.ascontiguousarray(A, dtype=np.float32)), torch.from_numpy(b.astype(np.float32))


def run_constrained_study(
    models: Sequence[tuple[str, EditableModel]], out: Path, config: ConstrainedStudyConfig
) -> ConstrainedStudyResult:
    """Run every case on every (name, model) and write the figures into ``out``; return the measurements."""
    t_start = time.perf_counter()
    result = ConstrainedStudyResult(config)
    for name, model in models:
        m = _Measure(model, config)
        X = sample_points(Shape(name, m.V0, m.F0), parse_distribution(EDIT_SAMPLING), config.edit_samples, config.seed)
        editor = ConstrainedEditor(EditSession(model, X))
        _ = editor.gradients, editor.surface
        learning_rate = None
        figure_meshes, titles = [(m.V0, m.F0)], ["base"]
        colored: list[np.ndarray] = []
        for case in CASES:
            t0 = time.perf_counter()
            closed, y, weights, C = _case(editor, m, case, config)
            seconds = time.perf_counter() - t0
            mesh, _, miss, far_mean, far_max, dv = m.numbers(closed.delta)
            residual = max(map(abs, closed.locality.constraint_residuals), default=None)
            result.rows.append(CaseRow(name, case, "GENIE", seconds, None, miss, far_mean, far_max, dv, residual))
            if case in ("drag", "drag + keep + volume"):
                sq, _, _ = igl.point_mesh_squared_distance(mesh[0], m.V0, m.F0)
                figure_meshes.append(mesh)
                colored.append(np.sqrt(np.maximum(np.asarray(sq), 0.0)))
                titles.append(case)
            A, b = _penalty_problem(editor, y, weights, C, config.penalty)
            if learning_rate is None:
                trials = [(fine_tune_last_layer(A, b, lr, config.gd_steps), lr) for lr in LAST_LAYER_LEARNING_RATES]
                finite = [(fit.final_loss, lr) for fit, lr in trials if np.isfinite(fit.final_loss)]
                learning_rate = min(finite)[1]
                result.models[name] = {"learning_rate": learning_rate, "samples": config.edit_samples}
            t0 = time.perf_counter()
            long = fine_tune_last_layer(A, b, learning_rate, config.gd_steps)
            seconds_long = time.perf_counter() - t0
            per_step = seconds_long / config.gd_steps
            equal = max(1, int(seconds / per_step))
            t0 = time.perf_counter()
            short = fine_tune_last_layer(A, b, learning_rate, equal)
            seconds_short = time.perf_counter() - t0
            for label, fit, sec, steps in (
                ("GD-SDF (last), equal time", short, seconds_short, equal),
                (f"GD-SDF (last), {config.gd_steps} steps", long, seconds_long, config.gd_steps),
            ):
                _, _, miss, far_mean, far_max, dv = m.numbers(fit.delta)
                res = None if C is None else float(np.max(np.abs(C.residuals(fit.delta))))
                result.rows.append(CaseRow(name, case, label, sec, steps, miss, far_mean, far_max, dv, res))
            log.info("%s, %s: done", name, case)
        top = max(float(np.max(v)) for v in colored)
        picture = render_meshes(
            figure_meshes,
            out / f"{name.replace(' ', '-')}-drag.png",
            titles=titles,
            caption="colour: distance to the base surface",
            panel_size=config.panel_size,
            vertex_values=[None, *colored],
            value_range=(0.0, top),
        )
        result.figures.append(picture.name)
        result.models[name].update(
            handle=m.p.tolist(), target=m.q.tolist(), volume=m.volume0, far_vertices=int(m.far.sum())
        )
    result.seconds = time.perf_counter() - t_start
    return result


def constrained_report(result: ConstrainedStudyResult, command: str, machine: str) -> str:
    """Return the study's report.md text."""
    c = result.config
    lines = [
        "# Constrained and direct edits vs GD-SDF (last) with the same weights and constraints",
        "",
        f"Command: `{command}`. Machine: {machine}. Total {result.seconds:.0f} s.",
        "",
        f"Each model's head 0: the highest vertex of its {c.resolution}^3 mesh (Newton-projected) dragged by "
        f"{c.move} along +x, radius {c.radius}; keep region and far surface beyond {c.keep_beyond}; "
        f"N = {c.edit_samples} samples of `{EDIT_SAMPLING}`. GD-SDF (last): Adam on the same weighted objective, "
        "each constraint a "
        f"penalty row weighing {c.penalty:g} x all samples. Miss: distance from the target point to the edited "
        f"mesh; far motion: distance of base vertices farther than {c.keep_beyond} from the handle to the edited "
        "mesh; dV/V: change of the enclosed volume; residual: largest |C dtheta - d| (constraints of the case).",
        "",
    ]
    for name, info in result.models.items():
        lines += [f"## {name}", "", f"GD-SDF learning rate: {info['learning_rate']:g}.", ""]
        rows = [r for r in result.rows if r.model == name]
        lines.append(
            markdown_table(
                ["case", "method", "time (s)", "steps", "miss", "far mean", "far max", "dV/V", "residual"],
                [
                    [
                        r.case,
                        r.method,
                        r.seconds,
                        "" if r.steps is None else r.steps,
                        r.handle_miss,
                        r.far_mean_motion,
                        r.far_max_motion,
                        r.volume_change_relative,
                        "" if r.constraint_residual_max is None else f"{r.constraint_residual_max:.2e}",
                    ]
                    for r in rows
                ],
            )
        )
        lines.append("")
    lines += ["## Figures", ""]
    lines += [
        f"![{f}]({f})\n\n*Base, then the closed-form drag and drag + keep + volume, each vertex coloured by its "
        "distance to the base surface (the leakage; the handle region moves by design).*\n"
        for f in result.figures
    ]
    return "\n".join(lines)
