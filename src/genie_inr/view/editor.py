"""The interactive editor's state: mode sliders, head blends and target edits of one model, meshed fast.

Everything the browser editor does goes through :class:`ShapeEditor`, so it can be driven and
tested in-process without a browser. The edited head's last-layer parameters are

    theta = (1 - t) theta_anchor + t theta_blend_head + sum_k a_k v_k / rms_k,

with ``theta_anchor`` the committed state (the trained head, then each applied target edit),
``t`` the head-blend weight (t = 0 the head itself, t = 1 the other head, outside [0, 1]
extrapolation), and ``a_k`` the mode coefficients in SDF units (the rms of mode k's change over
the sample points, as in ``genie-inr edit --amplitudes``). Each change re-meshes through a
:class:`~genie_inr.mesh.NarrowBandMesher`: a mat-vec over cached band features and marching cubes.

At start-up (and whenever the anchors change) the editor stores the features of every block the
surface can reach with the sliders in ``mode_range`` and t in ``blend_range``
(:func:`~genie_inr.mesh.reachable_band.reachable_blocks`), so no slider or blend move inside the
ranges evaluates the network: full features where the memory budget holds them, else their
projection onto the slider span only, else narrower slider ranges (:attr:`ShapeEditor.band`).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.checkpoint import Checkpoint, checkpoint_with_edits, edit_record, lifted_checkpoint
from genie_inr.edit import (
    ConstrainedEditor,
    EditSession,
    mode_basis,
    shape_target,
)
from genie_inr.errors import GenieInputError
from genie_inr.lift import DEFAULT_DEGREE, LiftedModel
from genie_inr.mesh import DEFAULT_MEMORY_BUDGET, NarrowBandMesher, band_mesher
from genie_inr.mesh.reachable_band import ParameterBox, reachable_blocks
from genie_inr.model import head_parameters, with_head_parameters
from genie_inr.shapes import Shape, make_shape, save_mesh
from genie_inr.view.editor_updates import (
    BandReport,
    MeshUpdate,
    StrokeUpdate,
    TargetProposal,
    lewiner_mesh,
    mesh_chamfer,
)
from genie_inr.view.lifted_strokes import LiftedStrokes, tiled_directions
from genie_inr.view.picking import first_ray_hit
from genie_inr.view.strokes import StrokeSettings, bounded_move, solve_stroke

log = logging.getLogger(__name__)

BLEND_RANGE = (-0.5, 1.5)
"""Head-blend weights the editor accepts: interpolation in [0, 1], extrapolation beyond."""

MODE_RANGE = 0.05
"""Default mode slider span [-MODE_RANGE, MODE_RANGE] in SDF units (normalized frame, box [-1, 1]^3)."""

RANGE_HALVINGS = 8
"""How many times the slider ranges may be halved to fit the reachable band into the memory budget."""


@dataclass
class _Stroke:
    """A stroke being dragged: where it started and its current update of theta."""

    point: NDArray[np.float64]
    settings: StrokeSettings
    delta: NDArray[np.float64]
    record: dict[str, Any]


#: Marching-cubes resolution of the quadrature surface of a stroke (volume, far-surface motion).
STROKE_SURFACE_RESOLUTION = 32


@dataclass
class _HeadState:
    anchor: NDArray[np.float64]
    history: list[NDArray[np.float64]] = field(default_factory=list)


class ShapeEditor:
    """Edit one checkpoint interactively: see the module docstring for the parameterization.

    Parameters
    ----------
    checkpoint : the model to edit; it is not modified (edits go to :meth:`edited_checkpoint`).
    resolution : grid nodes per axis for the meshes.
    num_modes : how many top Gram eigenmodes get sliders.
    num_samples : uniform sample points in [-1, 1]^3 for the Gram, the modes and target edits.
    memory_budget : bytes of cached band features (:class:`~genie_inr.mesh.NarrowBandMesher`), the reachable
        band's included.
    seed : seed of the sample points.
    mode_range : mode sliders span [-mode_range, mode_range] (SDF units); :attr:`mode_range` may be smaller
        if the memory budget cannot hold the reachable band of the asked range.
    reachable_band : store the features of every block the sliders and the blend can reach, so that moves
        inside the ranges never evaluate the network (see :attr:`band`).
    progress : show a progress bar while the band's features are evaluated.
    marching_cubes : how the shown meshes are made: ``"flying-edges"`` (VTK, the default: several times
        faster) or ``"lewiner"`` (skimage, as ``genie-inr mesh``); they differ only in how ambiguous cells
        are triangulated. Exported meshes are always Lewiner's (:meth:`export_mesh`).
    lift, lift_degree : edit the model lifted onto lift^3 B-splines (:func:`~genie_inr.lift.lift`); a lifted
        checkpoint is edited lifted without them. A lifted editor's sliders are the plain modes, its drags are
        local (:mod:`genie_inr.view.lifted_strokes`) and it stores no reachable band.
    """

    def __init__(
        self,
        checkpoint: Checkpoint,
        resolution: int = 128,
        num_modes: int = 10,
        num_samples: int = 20_000,
        memory_budget: int = DEFAULT_MEMORY_BUDGET,
        seed: int = 0,
        mode_range: float = MODE_RANGE,
        reachable_band: bool = True,
        progress: bool = True,
        marching_cubes: str = "flying-edges",
        lift: int | None = None,
        lift_degree: int = DEFAULT_DEGREE,
    ) -> None:
        if num_modes < 1:
            raise GenieInputError(f"num_modes must be at least 1, got {num_modes}")
        if not (np.isfinite(mode_range) and mode_range > 0):
            raise GenieInputError(f"mode_range must be positive, got {mode_range}")
        if lift is not None:
            checkpoint = lifted_checkpoint(checkpoint, lift, lift_degree)
        self.checkpoint = checkpoint
        model = checkpoint.model
        self.num_heads = int(model.num_heads)
        X = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(num_samples, 3))
        self.seed = seed
        self.lifted = LiftedStrokes(model, X, STROKE_SURFACE_RESOLUTION) if isinstance(model, LiftedModel) else None
        """The lifted model's drags and target edits; None for a plain model."""
        self.session = EditSession(model.base if isinstance(model, LiftedModel) else model, X)
        self.num_modes = min(num_modes, self.session.modes.dim)
        directions = mode_basis(self.session.modes, self.num_modes)
        if isinstance(model, LiftedModel):
            directions = tiled_directions(directions, model.num_functions)
            reachable_band = False
        self._mode_directions = np.ascontiguousarray(directions.T)
        self.mesher = band_mesher(model, resolution, memory_budget=memory_budget, marching_cubes=marching_cubes)
        self.asked_mode_range = float(mode_range)
        self.mode_range = float(mode_range)
        """Mode sliders span [-mode_range, mode_range]: what the reachable band covers."""
        self.blend_range = BLEND_RANGE
        self.reachable_band = reachable_band
        self.progress = progress
        note = "no band stored" if self.lifted is None else self.lifted.describe()
        self.band = BandReport(0, self.mesher.num_blocks**3, "none", 0, 0.0, self.mode_range, note)
        self._heads = [_HeadState(head_parameters(model, h)) for h in range(self.num_heads)]
        self._trained = [s.anchor.copy() for s in self._heads]
        self.head = 0
        self.blend_head = 1 if self.num_heads > 1 else 0
        self.blend = 0.0
        self.coefficients = np.zeros(self.num_modes)
        self.proposal: TargetProposal | None = None
        self.applied: list[dict[str, Any]] = []
        self._basis_key: tuple[int, int, int, int] | None = None
        self._base_meshes: dict[int, tuple[NDArray[np.float64], NDArray[np.int64]]] = {}
        self._constrained: dict[int, ConstrainedEditor] = {}
        self.strokes: list[_Stroke] = []
        """Released strokes not committed yet (undo drops the last)."""
        self.stroke: _Stroke | None = None
        """The stroke being dragged, if any."""
        self.last_stroke: StrokeUpdate | None = None
        self.last_update = self.remesh()

    # -- parameters -------------------------------------------------------------------------
    def theta(self) -> NDArray[np.float64]:
        """Return the edited head's current parameters (D,)."""
        anchor = self._heads[self.head].anchor
        other = self._heads[self.blend_head].anchor
        theta = (1.0 - self.blend) * anchor + self.blend * other + self.coefficients @ self._mode_directions
        for stroke in self._strokes():
            theta = theta + stroke.delta
        return theta

    def _strokes(self) -> list[_Stroke]:
        return self.strokes + ([self.stroke] if self.stroke is not None else [])

    def remesh(self) -> MeshUpdate:
        """Mesh the current parameters; the latency is in the returned update."""
        t0 = time.perf_counter()
        key = (self.head, self.blend_head, id(self._heads[self.head].anchor), id(self._heads[self.blend_head].anchor))
        if key != self._basis_key and isinstance(self.mesher, NarrowBandMesher):
            # Slider moves stay in this span: the mesher then needs a mat-vec with k + 2 columns, not D.
            # Uncommitted strokes leave it (theta + delta meshes through the full columns until committed), so
            # that the reachable band, stored for this span, is not re-stored on every stroke.
            anchors = [self._heads[self.head].anchor, self._heads[self.blend_head].anchor]
            self.mesher.set_basis(np.stack([*anchors, *self._mode_directions], axis=1))
            self._basis_key = key
            if self.reachable_band:
                self.band = self._store_reachable_band()
        if isinstance(self.mesher, NarrowBandMesher):
            V, F = self.mesher.mesh(self.theta())
            network = self.mesher.last_stats.seconds_network if self.mesher.last_stats else 0.0
        else:
            before = self.mesher.seconds_network
            V, F = self.mesher.mesh(self.theta())
            network = self.mesher.seconds_network - before
        self.last_update = MeshUpdate(V, F, time.perf_counter() - t0, network)
        return self.last_update

    def parameter_box(self, mode_range: float | None = None) -> ParameterBox:
        """Return the parameters the controls reach from the current anchors: sliders within ±mode_range, t in range.

        ``mode_range`` defaults to :attr:`mode_range`.
        """
        half_width = self.mode_range if mode_range is None else float(mode_range)
        return ParameterBox(
            self._heads[self.head].anchor,
            self._heads[self.blend_head].anchor,
            self.blend_range,
            self._mode_directions,
            np.full(self.num_modes, half_width),
        )

    def _store_reachable_band(self) -> BandReport:
        """Store the features of the blocks the sliders and the blend can reach from the current anchors."""
        t0 = time.perf_counter()
        self.mode_range = self.asked_mode_range  # a band stored earlier may have shrunk it
        mesher = self.mesher
        assert isinstance(mesher, NarrowBandMesher)  # a lifted editor stores no band
        anchor = self._heads[self.head].anchor
        box = self.parameter_box(self.asked_mode_range)
        basis = mesher.basis
        r = 0 if basis is None else basis.shape[1]
        room = mesher.band_room
        grid = mesher.num_blocks**3
        mib = 1024**2
        blocks = reachable_blocks(mesher, box)
        full_bytes = mesher.band_bytes(len(blocks), full=True)
        if full_bytes <= room:
            mesher.store_band(blocks, full=True, progress=self.progress)
            kind, what = "full", "full features"
            meaning = (
                "sliders and blends in their ranges, and drags whose surface stays in the band, evaluate no network"
            )
        else:
            scale = 1.0
            for _ in range(RANGE_HALVINGS + 1):
                if mesher.band_bytes(len(blocks), full=False) <= room:
                    break
                scale /= 2
                blocks = reachable_blocks(mesher, box.with_amplitudes(box.amplitudes * scale))
            if mesher.band_bytes(len(blocks), full=False) > room:
                note = (
                    f"reachable band not stored: even its projection onto the {r} slider directions exceeds the "
                    f"{mesher.memory_budget / mib:.0f} MiB memory budget; slider moves evaluate the network for "
                    "new blocks"
                )
                log.warning(note)
                return BandReport(0, grid, "none", 0, time.perf_counter() - t0, self.mode_range, note)
            self.mode_range = self.asked_mode_range * scale
            mesher.store_band(mesher.blocks_by_distance(anchor, blocks), full=False, progress=self.progress)
            kind, what = "projected", f"projected onto the {r} slider directions only"
            meaning = (
                f"sliders and blends evaluate no network (full features would need {full_bytes / mib:,.0f} MiB, "
                f"over the {mesher.memory_budget / mib:,.0f} MiB budget); a drag or target edit evaluates the network "
                f"for blocks beyond the {mesher.cached_blocks:,} nearest the surface, whose full features are cached"
            )
            if scale < 1:
                meaning += f"; slider ranges shrunk from ±{self.asked_mode_range:g} to ±{self.mode_range:g} to fit"
        stored = mesher.stored_bytes
        seconds = time.perf_counter() - t0
        note = (
            f"reachable band: {len(blocks):,} of {grid:,} blocks ({100 * len(blocks) / grid:.0f}%), {what} "
            f"({stored / mib:,.0f} MiB, {seconds:.1f} s), sliders ±{self.mode_range:g}, blend t in "
            f"[{self.blend_range[0]:g}, {self.blend_range[1]:g}]: {meaning}"
        )
        log.info(note)
        return BandReport(len(blocks), grid, kind, stored, seconds, self.mode_range, note)

    def set_mode(self, k: int, amplitude: float) -> MeshUpdate:
        """Set mode k's coefficient (SDF units) and re-mesh."""
        if not 0 <= k < self.num_modes:
            raise GenieInputError(f"mode {k} out of range: the editor has modes 0..{self.num_modes - 1}")
        if not np.isfinite(amplitude):
            raise GenieInputError(f"mode amplitude must be finite, got {amplitude}")
        self.coefficients[k] = amplitude
        return self.remesh()

    def set_blend(self, t: float, blend_head: int | None = None) -> MeshUpdate:
        """Blend the edited head toward ``blend_head`` with weight t in :attr:`blend_range` and re-mesh."""
        lo, hi = self.blend_range
        if not lo <= t <= hi:
            raise GenieInputError(f"blend weight must be in [{lo}, {hi}], got {t}")
        if blend_head is not None:
            self._check_head(blend_head)
            self.blend_head = blend_head
        self.blend = float(t)
        return self.remesh()

    def select_head(self, head: int) -> MeshUpdate:
        """Edit another head; uncommitted slider settings are dropped."""
        self._check_head(head)
        self.head = head
        self._clear_sliders()
        return self.remesh()

    def _check_head(self, head: int) -> None:
        if not 0 <= head < self.num_heads:
            raise GenieInputError(f"head {head} out of range: the model has {self.num_heads} heads")

    def _clear_sliders(self) -> None:
        self.coefficients[:] = 0.0
        self.blend = 0.0
        self.proposal = None
        self.strokes, self.stroke, self.last_stroke = [], None, None

    # -- drags and brushes ------------------------------------------------------------------
    def pick(self, origin: ArrayLike, direction: ArrayLike) -> NDArray[np.float64] | None:
        """Return the first point (3,) of the shown mesh on the ray origin + s direction, or None (a miss)."""
        u = self.last_update
        return first_ray_hit(origin, direction, u.V, u.F)

    def constrained_editor(self) -> ConstrainedEditor:
        """Return the edited head's :class:`ConstrainedEditor` (one per head: its factorizations are reused)."""
        if self.head not in self._constrained:
            self._constrained[self.head] = ConstrainedEditor(self.session, self.head, STROKE_SURFACE_RESOLUTION)
        return self._constrained[self.head]

    def begin_stroke(self, point: ArrayLike, settings: StrokeSettings | None = None) -> float:
        """Start a drag or brush at the surface point ``point`` (3,), from the current shape; return its set-up seconds.

        A stroke in progress is released first (kept, uncommitted). The set-up computes what depends on
        the current theta once (the SDF gradients at the samples, the quadrature surface), so each
        :meth:`move_stroke` costs a solve and a mesh.
        """
        t0 = time.perf_counter()
        p = np.asarray(point, dtype=np.float64)
        if p.shape != (3,) or not np.all(np.isfinite(p)) or np.any(np.abs(p) > 1.0):
            raise GenieInputError(f"a stroke starts at a point inside [-1, 1]^3, got {np.ravel(p).tolist()}")
        s = settings or StrokeSettings()
        self.end_stroke()
        if self.lifted is not None:
            self.lifted.begin(self.head, self.theta(), s)
        else:
            editor = self.constrained_editor()
            editor.rebase(self.theta())
            editor.gradients  # noqa: B018 (computed now, not on the first move)
            editor.surface  # noqa: B018
        record = {"tool": s.tool, "point": p.tolist(), "radius": s.radius, "keep_volume": s.keep_volume}
        if s.keep:
            record["keep_beyond"] = s.keep_beyond
        self.stroke = _Stroke(p, s, np.zeros_like(self.theta()), record)
        return time.perf_counter() - t0

    def move_stroke(self, target: ArrayLike, wxyz: ArrayLike | None = None) -> StrokeUpdate:
        """Move the handle to ``target`` (3,) (rotation ``wxyz``, a twist): solve from the stroke's start, re-mesh."""
        stroke = self.stroke
        if stroke is None:
            raise GenieInputError("no drag or brush in progress: pick a surface point first")
        t0 = time.perf_counter()
        move = bounded_move(stroke.point, target, wxyz)
        if self.lifted is not None:
            result, stroke.delta = self.lifted.solve(self.head, stroke.point, stroke.settings, move)
        else:
            result = solve_stroke(self.constrained_editor(), stroke.point, stroke.settings, move)
            stroke.delta = result.delta
        seconds_solve = time.perf_counter() - t0
        stroke.record.update(target=move.target.tolist(), angle_degrees=move.angle_degrees, axis=move.axis.tolist())
        self.last_stroke = StrokeUpdate(self.remesh(), result, seconds_solve)
        return self.last_stroke

    def end_stroke(self) -> None:
        """Release the stroke in progress: it stays as an uncommitted edit (commit keeps it, undo drops it)."""
        if self.stroke is not None and np.any(self.stroke.delta):
            self.strokes.append(self.stroke)
        self.stroke = None

    # -- target edits -----------------------------------------------------------------------
    def propose_target(self, path: str) -> TargetProposal:
        """Solve the one-shot edit from the current parameters toward the mesh at ``path`` (original frame)."""
        target: Shape = make_shape(path, self.checkpoint.normalization)
        if self.lifted is not None:
            result, delta = self.lifted.propose(self.head, self.theta(), target)
        else:
            result = self.session.solve(shape_target(target, self.session.X, self.session.H @ self.theta()), self.head)
            delta = result.delta
        self.proposal = TargetProposal(str(path), delta, result.diagnostics)
        return self.proposal

    def apply_proposal(self) -> MeshUpdate:
        """Commit the current sliders plus the proposed target edit; undo goes back before both."""
        if self.proposal is None:
            raise GenieInputError("no target edit to apply: load a target mesh first")
        proposal = self.proposal
        self._commit(self.theta() + proposal.delta)
        d = proposal.diagnostics
        self.applied.append(self._record(f"mesh {proposal.name}", diagnostics=d.to_dict(), warnings=d.warnings()))
        return self.remesh()

    def commit(self) -> MeshUpdate:
        """Make the current slider settings the new anchor (so further edits start from them)."""
        record = self._slider_record()
        self._commit(self.theta())
        self.applied.append(record)
        return self.remesh()

    def _commit(self, theta: NDArray[np.float64]) -> None:
        state = self._heads[self.head]
        state.history.append(state.anchor.copy())
        state.anchor = theta
        self._clear_sliders()

    def undo(self) -> MeshUpdate:
        """Drop the last drag or brush stroke, else the slider settings, else the last committed edit of this head."""
        if self._strokes():
            if self.stroke is not None:
                self.stroke = None
            else:
                self.strokes.pop()
            self.last_stroke = None
            return self.remesh()
        state = self._heads[self.head]
        if not (np.any(self.coefficients) or self.blend) and state.history:
            state.anchor = state.history.pop()
            if self.applied:
                self.applied.pop()
        self._clear_sliders()
        return self.remesh()

    def reset(self) -> MeshUpdate:
        """Back to the trained parameters of every head."""
        for state, trained in zip(self._heads, self._trained, strict=True):
            state.anchor, state.history = trained.copy(), []
        self.applied = []
        self._clear_sliders()
        return self.remesh()

    # -- outputs ----------------------------------------------------------------------------
    def chamfer_to_base(self, n: int = 2000) -> float:
        """Return the Chamfer distance (normalized frame) between the current mesh and the head's trained mesh."""
        return mesh_chamfer(self.base_mesh(), self.last_update, n)

    def base_mesh(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return the edited head's trained mesh (V, F), meshed once per head."""
        if self.head not in self._base_meshes:
            self._base_meshes[self.head] = self.mesher.mesh(self._trained[self.head])
            self.mesher.mesh(self.theta())  # leave the mesher's buffer on the current shape
        return self._base_meshes[self.head]

    def edited_checkpoint(self) -> Checkpoint:
        """Return a checkpoint with every head's current parameters (sliders included) and the edits' records."""
        model = self.checkpoint.model
        params = [s.anchor for s in self._heads]
        params[self.head] = self.theta()
        for h, theta in enumerate(params):
            model = with_head_parameters(model, h, theta)
        records = list(self.applied)
        if np.any(self.coefficients) or self.blend or self._strokes():
            records.append(self._slider_record())
        return checkpoint_with_edits(model, records, self.checkpoint)

    def _record(self, target: str, **details: Any) -> dict[str, Any]:
        """Return the edit record of the edited head toward ``target`` on this editor's samples and solve."""
        solver = self.session.solver
        solve: dict[str, Any] = {"bias": self.session.bias, "ridge": solver.ridge, "ridge_scale": solver.ridge_scale}
        if self.lifted is not None:  # every edit but the sliders (plain modes, tiled) solved on the lifted features
            solve = {**self.lifted.solve_record(), "plain_modes_tiled": True}
        return edit_record(
            tool="view",
            head=self.head,
            target=target,
            sampling="volumetric",
            n=self.session.num_points,
            seed=self.seed,
            **{"method": solver.method, **solve},
            **details,
        )

    def _slider_record(self) -> dict[str, Any]:
        """Return the record of the current sliders (mode amplitudes, blend) and strokes."""
        strokes = [dict(s.record) for s in self._strokes()]
        return self._record(
            "sliders",
            modes={int(k): float(a) for k, a in enumerate(self.coefficients) if a},
            blend={"head": self.blend_head, "t": self.blend},
            **({"strokes": strokes} if strokes else {}),
        )

    def export_mesh(self, path: str) -> None:
        """Write the current mesh (.ply or .obj) in the model's original frame: Lewiner's, as ``genie-inr mesh``."""
        if not str(path).lower().endswith((".ply", ".obj")):
            raise GenieInputError(f"mesh export must end in .ply or .obj, got {path}")
        V, F = self.last_update.V, self.last_update.F
        if self.mesher.marching_cubes != "lewiner":
            V, F = lewiner_mesh(self.mesher, self.checkpoint.model, self.theta())
        save_mesh(path, self.checkpoint.normalization.to_original(V), F)
