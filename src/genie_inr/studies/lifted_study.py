"""The lifted-edit study: a plain last layer against lifted ones, on the same samples and targets.

Methods: the plain model (:class:`~genie_inr.edit.ConstrainedEditor`, :class:`~genie_inr.edit.EditSession`),
the paper's gradient baseline GD-SDF (last) on the squeeze (Adam on the head's [w; b] toward the target's SDF at
the same samples, :func:`~genie_inr.baselines.fine_tune_last_layer`, ``DEFAULT_STEPS`` steps at each rate of
:data:`GD_LEARNING_RATES`, the rate with the lowest held-out error kept), and its lifts at each m of the scale
(:func:`~genie_inr.lift.lift`, degree 2 by default), edited with
:class:`~genie_inr.lift.LiftedDragEditor` (its default solve and keep weights) and
:class:`~genie_inr.lift.LiftedEditSession`. Every method sees the same N samples of ``EDIT_SAMPLING``
around the model's own zero level set; held-out samples of the same mixture (another seed) measure what
the fit does between them.

Edits:

- the ear drag: the topmost vertex of the base mesh, Newton-projected, moved by ``move`` along +x with
  the falloff ``radius``, a keep region beyond ``keep_beyond``; without and with the volume constraint;
- the squeeze: the target shape scaled to ``squeeze`` of its height (y) about the origin, y = sdf_target - f.

Numbers per method and edit, each edited field meshed at ``resolution``^3 (:func:`~genie_inr.mesh.grid_features`):

- handle miss: the distance from the drag's target q to the edited mesh;
- far-field mean and max motion: the distances from the base mesh's vertices farther than ``keep_beyond``
  from the handle to the edited mesh;
- fidelity in the ball: the mean distance from the base vertices inside the drag's ball, moved by the drag's
  field (v + u(v)), to the edited mesh;
- volume change: of the enclosed volume, relative;
- eta (the editor's), CD and HD (:func:`~genie_inr.metrics.surface_distances`) of the squeeze to the
  reference mesh, and its number of pieces;
- held-out error: the rms over the held-out samples of (the change minus the drag's target) for a drag, of
  (the edited SDF minus the target's SDF) for the squeeze;
- roughness: the rms over base-surface points (those in the drag's ball for a drag, all for the squeeze; at
  most ``roughness_points``) of the Frobenius norm of the change's Hessian, by central differences of step
  one grid cell, with the change evaluated from the features and the update (no cancellation of two fields);
  the drag's target -grad f . u, at the same points, is measured too, for comparison
  (:attr:`LiftedStudyResult.drag_target_roughness`);
- the time to form (features and Gram) and to factorize, and the time of the solve.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import igl
import numpy as np
import torch
from numpy.typing import NDArray

from genie_inr.baselines import fine_tune_last_layer
from genie_inr.edit import (
    ConstrainedEditor,
    Drag,
    EditSession,
    displacement_target,
    drag_displacement,
    shape_target,
)
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.lift import (
    LIFTED_EDIT_BIAS,
    LiftedDragEditor,
    LiftedEditSession,
    LiftedModel,
    lift,
    lifted_edit_warnings,
    lifted_features,
)
from genie_inr.mesh import GridFeatures, connected_pieces, enclosed_volume, grid_features
from genie_inr.metrics import surface_distances
from genie_inr.model import EditableModel, head_parameters, newton_projection, sdf_and_gradient
from genie_inr.sampling import EDIT_SAMPLING, parse_distribution, sample_points
from genie_inr.shapes import Shape
from genie_inr.studies.scales import LiftedStudyScale

log = logging.getLogger(__name__)

EDITS = ("ear drag", "ear drag + keep-volume", "squeeze")

GD_METHOD = "GD-SDF (last)"
"""The gradient baseline's name in the rows."""

GD_LEARNING_RATES = (1e-4, 1e-3, 1e-2)
"""Adam step sizes GD-SDF (last) tries; the held-out samples pick one (a search any user of it would make)."""

Change = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""The SDF change of an edit at points (n, 3) -> (n,)."""


@dataclass
class LiftedStudyRow:
    """One edit by one method, measured on its mesh."""

    method: str
    edit: str
    unknowns: int
    """Parameters the edit could change (a local lifted drag: the free functions' columns)."""
    handle_miss: float | None = None
    far_mean_motion: float | None = None
    far_max_motion: float | None = None
    ball_fidelity: float | None = None
    volume_change_relative: float | None = None
    eta: float | None = None
    chamfer: float | None = None
    hausdorff: float | None = None
    pieces: int | None = None
    held_out_rmse: float | None = None
    roughness: float | None = None
    seconds_form: float = 0.0
    """Features and Gram (shared by the method's edits)."""
    seconds_factorization: float = 0.0
    """The factorizations this edit needed first (0 when an earlier edit made them)."""
    seconds_solve: float = 0.0
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass
class LiftedStudyResult:
    """Every row, with what the study was run on."""

    scale: LiftedStudyScale
    rows: list[LiftedStudyRow] = field(default_factory=list)
    handle: list[float] = field(default_factory=list)
    base_volume: float = 0.0
    far_vertices: int = 0
    ball_vertices: int = 0
    drag_target_roughness: float = 0.0
    """The roughness of the drag's target -grad f . u itself, at the drag rows' points."""
    seconds: float = 0.0
    base_mesh: tuple[NDArray[np.float64], NDArray[np.int64]] | None = field(default=None, repr=False)
    """The base mesh (V, F) the drags' motion is measured on (not in :meth:`to_dict`)."""
    motions: dict[str, NDArray[np.float64]] = field(default_factory=dict, repr=False)
    """Per "method, edit" of a drag, each base vertex's distance to the edited mesh (not in :meth:`to_dict`)."""

    def to_dict(self) -> dict[str, object]:
        return {
            "scale": self.scale.to_dict(),
            "rows": [r.to_dict() for r in self.rows],
            "handle": self.handle,
            "base_volume": self.base_volume,
            "far_vertices": self.far_vertices,
            "ball_vertices": self.ball_vertices,
            "drag_target_roughness": self.drag_target_roughness,
            "seconds": self.seconds,
        }


def squeezed_shape(shape: Shape, height: float) -> Shape:
    """Return ``shape`` scaled to ``height`` of itself along y about the origin, as a mesh shape."""
    return Shape(
        f"{shape.name} at {height:g} height", shape.V * np.array([1.0, height, 1.0]), shape.F, shape.normalization
    )


def distances_to_mesh(P: NDArray[np.float64], V: NDArray[np.float64], F: NDArray[np.int64]) -> NDArray[np.float64]:
    """Return the distance (n,) from each point of P (n, 3) to the triangle mesh (V, F)."""
    sq, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(P, dtype=np.float64), V, F)
    return np.sqrt(np.maximum(np.asarray(sq), 0.0))


def hessian_norms(change: Change, points: NDArray[np.float64], step: float) -> NDArray[np.float64]:
    """Return |Hess g|_F (n,) at points (n, 3) of g = ``change``, by central differences of ``step``."""
    n, e = len(points), np.eye(3) * step
    offsets = [np.zeros(3)] + [s * e[i] for i in range(3) for s in (1.0, -1.0)]
    pairs = [(i, j) for i in range(3) for j in range(i + 1, 3)]
    offsets += [a * e[i] + b * e[j] for i, j in pairs for a in (1.0, -1.0) for b in (1.0, -1.0)]
    values = change(np.concatenate([points + o for o in offsets])).reshape(len(offsets), n)
    center = values[0]
    total = np.zeros(n)
    for i in range(3):
        total += ((values[1 + 2 * i] - 2.0 * center + values[2 + 2 * i]) / step**2) ** 2
    for k in range(len(pairs)):
        pp, pm, mp, mm = values[7 + 4 * k : 11 + 4 * k]
        total += 2.0 * ((pp - pm - mp + mm) / (4.0 * step**2)) ** 2
    return np.sqrt(total)


class _Base:
    """The base mesh, the drag and the samples every method shares, and the measures of an edited mesh."""

    def __init__(self, model: EditableModel, scale: LiftedStudyScale) -> None:
        self.scale = scale
        self.grid: GridFeatures | None = grid_features(model, scale.resolution)
        """The plain model's features on the grid, for its edits' meshes (dropped once they are meshed)."""
        self.V0, self.F0 = self.grid.mesh(head_parameters(model, 0))
        self.volume0 = enclosed_volume(self.V0, self.F0)
        top = self.V0[np.argmax(self.V0[:, 1])]
        self.p = newton_projection(model, top[None])[0][0]
        self.q = self.p + np.array([scale.move, 0.0, 0.0])
        self.drag = Drag.between(self.p, self.q)
        distance = np.linalg.norm(self.V0 - self.p, axis=1)
        self.far = distance > scale.keep_beyond
        self.ball = np.flatnonzero(distance < scale.radius)
        self.ball_moved = self.V0[self.ball] + drag_displacement(
            self.V0[self.ball], self.p, self.drag.move, scale.radius
        )
        shape = Shape("base mesh", self.V0, self.F0)
        mixture = parse_distribution(EDIT_SAMPLING)
        self.X = sample_points(shape, mixture, scale.edit_samples, scale.seed)
        self.X_held = sample_points(shape, mixture, scale.held_out_samples, scale.seed + 1)
        _, g = sdf_and_gradient(model, self.X_held, 0)
        u = drag_displacement(self.X_held, self.p, self.drag.move, scale.radius)
        self.y_held = displacement_target(g, u)
        rng = np.random.default_rng(scale.seed)
        count = min(scale.roughness_points, len(self.V0))
        self.rough_all = self.V0[rng.choice(len(self.V0), count, replace=False)]
        inside = self.ball if len(self.ball) <= count else rng.choice(self.ball, count, replace=False)
        self.rough_ball = self.V0[inside]
        self.step = 2.0 / (scale.resolution - 1)
        self.motions: dict[str, NDArray[np.float64]] = {}
        """Per "method, edit" of a drag, each base vertex's distance to the edited mesh."""

        def target(P: NDArray[np.float64]) -> NDArray[np.float64]:
            return displacement_target(
                sdf_and_gradient(model, P, 0)[1], drag_displacement(P, self.p, self.drag.move, scale.radius)
            )

        self.target_roughness = _roughness(target, self.rough_ball, self.step)

    def drag_row(self, row: LiftedStudyRow, V: NDArray[np.float64], F: NDArray[np.int64], change: Change) -> None:
        d = distances_to_mesh(np.vstack([self.q[None], self.V0, self.ball_moved]), V, F)
        motion = self.motions[f"{row.method}, {row.edit}"] = d[1 : 1 + len(self.V0)]
        far = motion[self.far]
        row.handle_miss = float(d[0])
        row.far_mean_motion, row.far_max_motion = float(far.mean()), float(far.max())
        row.ball_fidelity = float(d[1 + len(self.V0) :].mean()) if len(self.ball) else None
        row.volume_change_relative = (enclosed_volume(V, F) - self.volume0) / self.volume0
        row.held_out_rmse = float(np.sqrt(np.mean((change(self.X_held) - self.y_held) ** 2)))
        row.roughness = float(np.sqrt(np.mean(hessian_norms(change, self.rough_ball, self.step) ** 2)))


def run_lifted_study(
    model: EditableModel,
    squeeze_target: Shape,
    squeeze_reference: tuple[NDArray[np.float64], NDArray[np.int64]] | None,
    scale: LiftedStudyScale,
) -> LiftedStudyResult:
    """Run every edit with every method; return the rows.

    Parameters
    ----------
    model : the plain model (head 0 is edited), in its normalized frame.
    squeeze_target : the shape whose SDF, squeezed to ``scale.squeeze`` of its height, is the squeeze's target.
    squeeze_reference : the mesh (V, F) of the unsqueezed shape that CD and HD are measured against (a closed
        version of a scan, say), squeezed the same way; None: ``squeeze_target``'s own mesh.
    scale : the sizes.
    """
    t_start = time.perf_counter()
    base = _Base(model, scale)
    target = squeezed_shape(squeeze_target, scale.squeeze)
    ref_V, ref_F = (squeeze_target.V, squeeze_target.F) if squeeze_reference is None else squeeze_reference
    squeeze = _Squeeze(
        base,
        target.signed_distance(base.X),
        target.signed_distance(base.X_held),
        (np.asarray(ref_V) * np.array([1.0, scale.squeeze, 1.0]), np.asarray(ref_F)),
    )
    result = LiftedStudyResult(scale, handle=base.p.tolist(), base_volume=base.volume0)
    result.far_vertices, result.ball_vertices = int(base.far.sum()), len(base.ball)
    result.drag_target_roughness = base.target_roughness
    session = EditSession(model, base.X)  # the plain rows' features, which GD-SDF (last) fine-tunes on
    H_held = feature_matrix(model, base.X_held)
    plain = _plain_rows(model, base, squeeze, session, H_held)
    result.rows += [*plain, _gradient_descent_row(model, base, squeeze, session, H_held, plain[-1].eta)]
    base.grid = None
    log.info("plain and %s: done", GD_METHOD)
    for m in scale.cells:
        result.rows += _lifted_rows(lift(model, m, scale.degree), f"lifted m={m}", base, squeeze)
        log.info("lifted m=%d: done", m)
    result.base_mesh, result.motions = (base.V0, base.F0), base.motions
    result.seconds = time.perf_counter() - t_start
    return result


@dataclass(frozen=True)
class _Squeeze:
    """The squeeze's target at the samples and held-out samples, and the reference mesh of CD and HD."""

    base: _Base
    sdf: NDArray[np.float64]
    sdf_held: NDArray[np.float64]
    reference: tuple[NDArray[np.float64], NDArray[np.int64]]

    def measure(
        self, row: LiftedStudyRow, V: NDArray[np.float64], F: NDArray[np.int64], held: NDArray[np.float64]
    ) -> None:
        """Fill the squeeze's numbers of the edited mesh (V, F), with the edited SDF at the held-out samples."""
        scale = self.base.scale
        d = surface_distances(*self.reference, V, F, n=scale.metric_samples, seed=scale.seed)
        row.chamfer, row.hausdorff, row.pieces = d.chamfer, d.hausdorff, connected_pieces(V, F)
        row.volume_change_relative = (enclosed_volume(V, F) - self.base.volume0) / self.base.volume0
        row.held_out_rmse = self.held_out_rmse(held)

    def held_out_rmse(self, held: NDArray[np.float64]) -> float:
        """Return the rms over the held-out samples of an edited SDF ``held`` there minus the target's SDF."""
        return float(np.sqrt(np.mean((held - self.sdf_held) ** 2)))


def plain_change(model: EditableModel, delta: NDArray[np.float64]) -> Change:
    """Return the SDF change of a plain update (D + 1,), from the features: h(P)^T delta."""
    return lambda P: feature_matrix(model, P) @ delta


def lifted_change(model: LiftedModel, delta: NDArray[np.float64]) -> Change:
    """Return the SDF change of a lifted update (K (D + 1),), from the factored lifted features."""
    return lambda P: lifted_features(model, P).matvec(delta)


def _plain_rows(
    model: EditableModel, base: _Base, squeeze: _Squeeze, session: EditSession, H_held: NDArray[np.float64]
) -> list[LiftedStudyRow]:
    theta = head_parameters(model, 0)
    grid = base.grid
    assert grid is not None, "the plain rows come first"
    editor = ConstrainedEditor(session)
    form = session.gram.seconds_features + session.gram.seconds_gram
    rows = _drag_rows(
        "plain", editor, base, form, lambda delta: grid.mesh(theta + delta), lambda delta: plain_change(model, delta)
    )
    edit = session.solve(shape_target(squeeze.sdf, base.X, session.head_output(0)), head=0)
    row = LiftedStudyRow(
        "plain",
        EDITS[2],
        len(theta),
        eta=edit.diagnostics.eta,
        seconds_form=form,
        seconds_solve=edit.diagnostics.seconds_solve,
        warnings=edit.diagnostics.warnings(),
    )
    squeeze.measure(row, *grid.mesh(theta + edit.delta), H_held @ (theta + edit.delta))
    row.roughness = _roughness(plain_change(model, edit.delta), base.rough_all, base.step)
    rows.append(row)
    return rows


def _gradient_descent_row(
    model: EditableModel,
    base: _Base,
    squeeze: _Squeeze,
    session: EditSession,
    H_held: NDArray[np.float64],
    eta: float | None,
) -> LiftedStudyRow:
    """Return GD-SDF (last) on the squeeze: its best rate's edit, with the target's eta (the plain span's).

    It fine-tunes on the plain session's features H, so it forms nothing of its own (form s 0).
    """
    theta = head_parameters(model, 0)
    H = session.H
    features = torch.from_numpy(np.ascontiguousarray(H, dtype=np.float32))
    y = torch.from_numpy((squeeze.sdf - H @ theta).astype(np.float32))
    best: tuple[float, NDArray[np.float64], float] | None = None
    for rate in GD_LEARNING_RATES:
        t0 = time.perf_counter()
        delta = fine_tune_last_layer(features, y, rate).delta
        seconds = time.perf_counter() - t0
        held = squeeze.held_out_rmse(H_held @ (theta + delta))
        if np.isfinite(held) and (best is None or held < best[0]):
            best = (held, delta, seconds)
    if best is None:
        raise GenieInputError(f"{GD_METHOD} diverged at every learning rate of {GD_LEARNING_RATES}")
    _, delta, seconds = best
    row = LiftedStudyRow(GD_METHOD, EDITS[2], len(theta), eta=eta, seconds_form=0.0, seconds_solve=seconds)
    assert base.grid is not None, "the plain rows come first"
    squeeze.measure(row, *base.grid.mesh(theta + delta), H_held @ (theta + delta))
    row.roughness = _roughness(plain_change(model, delta), base.rough_all, base.step)
    return row


def _lifted_rows(lifted: LiftedModel, name: str, base: _Base, squeeze: _Squeeze) -> list[LiftedStudyRow]:
    scale = base.scale
    theta = head_parameters(lifted, 0, LIFTED_EDIT_BIAS)
    # The lifted layer's own bias (0 after lifting): the grid takes it last.
    bias = float(head_parameters(lifted, 0)[-1])
    grid = grid_features(lifted, scale.resolution)
    session = LiftedEditSession(lifted, base.X)
    form = session.seconds_features + session.seconds_gram
    editor = LiftedDragEditor(session)
    rows = _drag_rows(
        name,
        editor,
        base,
        form,
        lambda delta: grid.mesh(np.r_[theta + delta, bias]),
        lambda delta: lifted_change(lifted, delta),
    )
    edit = session.solve(shape_target(squeeze.sdf, base.X, session.head_output(0)), head=0)
    row = LiftedStudyRow(
        name,
        EDITS[2],
        edit.diagnostics.dim,
        eta=edit.diagnostics.eta,
        seconds_form=form,
        seconds_factorization=session.seconds_reference + session.seconds_factorization,
        seconds_solve=edit.diagnostics.seconds_solve,
        warnings=lifted_edit_warnings(edit.diagnostics, session.update_bounds(edit.delta, 0)),
    )
    edited = theta + edit.delta
    squeeze.measure(row, *grid.mesh(np.r_[edited, bias]), lifted_features(lifted, base.X_held).matvec(edited))
    row.roughness = _roughness(lifted_change(lifted, edit.delta), base.rough_all, base.step)
    rows.append(row)
    return rows


def _drag_rows(
    name: str,
    editor: ConstrainedEditor | LiftedDragEditor,
    base: _Base,
    seconds_form: float,
    edited_mesh: Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.int64]]],
    change: Callable[[NDArray[np.float64]], Change],
) -> list[LiftedStudyRow]:
    """Return the rows of the ear drag without and with the volume row; the first drag's factorization is timed."""
    scale = base.scale
    rows = []
    for i, keep_volume in enumerate((False, True)):
        drag = editor.drag(
            [base.drag],
            scale.radius,
            keep_beyond=scale.keep_beyond,
            keep_volume=keep_volume,
            far_distance=scale.keep_beyond,
        )
        d = drag.diagnostics
        row = LiftedStudyRow(name, EDITS[i], d.dim, eta=d.eta, seconds_form=seconds_form)
        row.seconds_factorization = d.seconds_factorization if i == 0 else 0.0
        row.seconds_solve = drag.seconds_target + d.seconds_solve
        row.warnings = drag.warnings()
        base.drag_row(row, *edited_mesh(drag.delta), change(drag.delta))
        rows.append(row)
    return rows


def _roughness(change: Change, points: NDArray[np.float64], step: float) -> float:
    return float(np.sqrt(np.mean(hessian_norms(change, points, step) ** 2)))
