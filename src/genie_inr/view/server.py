"""The browser editor: a viser page whose controls drive a :class:`~genie_inr.view.editor.ShapeEditor`.

viser serves the page and its JavaScript from the Python process (no network needed) and
streams meshes over a websocket. It binds to ``host`` (127.0.0.1 by default). Access is guarded
(:mod:`genie_inr.view.access`): the URL carries a per-run secret token, connections without it or
from a foreign web page's origin are refused, save/export/target paths stay inside the working
folder (``root``), and an existing file is replaced only when asked.
"""

from __future__ import annotations

import logging
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from genie_inr.checkpoint import save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.view.access import EditorAccess, WorkingFolder, guarded_serve
from genie_inr.view.control_queue import ControlQueue
from genie_inr.view.editor import ShapeEditor
from genie_inr.view.editor_updates import MeshUpdate, StrokeUpdate, mesh_chamfer
from genie_inr.view.strokes import KEEP_BEYOND_RANGE, RADIUS_RANGE, TOOLS, StrokeSettings

log = logging.getLogger(__name__)

SHAPE_COLOR = (200, 170, 120)
HANDLE_COLOR = (220, 60, 40)
CHAMFER_DELAY = 0.5
"""Seconds without a new mesh before the Chamfer distance to the base is computed and shown: it costs far more
than a re-mesh, so it stays off the path of a slider being moved."""
HANDLE_SCALE = 0.25
"""Length of the handle gizmo's arrows (normalized frame)."""


class EditorServer:
    """A running viser server bound to one editor; every control is also callable from Python.

    Parameters
    ----------
    editor : ShapeEditor
        What the controls drive.
    host, port : str, int
        Where viser listens (port 0 picks a free one).
    root : path, optional
        The folder that save, export and target paths must lie in (default: the working folder).
    protected : paths
        Files never written (the checkpoint being edited).
    token : str, optional
        The URL's secret (default: a fresh random one).
    idle_page : bool
        Serve the page without viser's once-a-second redraw (see :mod:`genie_inr.view.access`); False
        only to compare.
    """

    def __init__(
        self,
        editor: ShapeEditor,
        host: str = "127.0.0.1",
        port: int = 8080,
        root: str | Path | None = None,
        protected: tuple[str | Path, ...] = (),
        token: str | None = None,
        idle_page: bool = True,
    ) -> None:
        try:
            import viser
        except ImportError as exc:  # an optional dependency: fail only when the viewer is used
            raise GenieInputError("genie-inr view needs viser: pip install 'genie-inr[view]'") from exc
        self.editor = editor
        self._lock = threading.RLock()
        self.folder = WorkingFolder(root if root is not None else Path.cwd(), protected)
        self.access = EditorAccess(host, token, page_script=idle_page)
        with guarded_serve(self.access):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        # genie-inr draws +y up (as in its pictures); look at the unit box from the front.
        self.server.scene.set_up_direction("+y")
        self.server.initial_camera.up = (0.0, 1.0, 0.0)
        self.server.initial_camera.position = (0.6, 0.5, 2.4)
        self.server.initial_camera.look_at = (0.0, 0.0, 0.0)
        self.mesh_version = 0
        self.status_text = ""
        self.seconds_send = 0.0
        """Time of the last mesh's ``add_mesh_simple`` call (the message is queued; viser serializes it)."""
        self.shown_at = 0.0
        """``time.perf_counter()`` when the last mesh was handed to viser."""
        self.handle: Any = None
        self._chamfer_timer: threading.Timer | None = None
        self._stopped = False  # set by stop(): a Chamfer timer already running then posts nothing
        self.controls = ControlQueue(self._guarded)
        """The page's control events, run in order on one thread; a burst of one slider's or the handle's moves
        is reduced to the latest (:mod:`genie_inr.view.control_queue`)."""
        self._build_gui()
        self._show(editor.last_update)
        self.server.scene.on_click()(self._on_scene_click)

    @property
    def url(self) -> str:
        """The editor's address, with the run's secret token: the only URL that opens the editor."""
        host = self.server.get_host()
        return (
            f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.server.get_port()}/{self.access.token}/"
        )

    def stop(self) -> None:
        """Stop serving."""
        self.controls.stop()
        with self._lock:
            self._stopped = True
            if self._chamfer_timer is not None:
                self._chamfer_timer.cancel()
        self.server.stop()
        # viser joins its event-loop thread for a few seconds at most; on loaded cores the thread can outlive
        # that and print "(viser) Server stopped" into whatever runs next. Wait for it (bounded).
        loop_thread = getattr(getattr(self.server, "_websock_server", None), "_server_thread", None)
        if loop_thread is not None:
            loop_thread.join(timeout=60.0)

    # -- GUI --------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui, ed = self.server.gui, self.editor
        names = self.editor.checkpoint.head_names
        self.status = gui.add_markdown("")
        with gui.add_folder("Modes (SDF units)"):
            self.mode_sliders = []
            for k in range(ed.num_modes):
                slider = gui.add_slider(f"mode {k}", -ed.mode_range, ed.mode_range, 0.001, 0.0)
                slider.on_update(self._mode_callback(k, slider))
                self.mode_sliders.append(slider)
        with gui.add_folder("Heads"):
            options = [f"{h}: {n}" for h, n in enumerate(names)]
            self.head_dropdown = gui.add_dropdown("edit head", options, initial_value=options[ed.head])
            self.head_dropdown.on_update(
                lambda _e: self.controls.submit(None, self.select_head, options.index(self.head_dropdown.value))
            )
            self.blend_dropdown = gui.add_dropdown("blend with", options, initial_value=options[ed.blend_head])
            self.blend_slider = gui.add_slider("blend t", ed.blend_range[0], ed.blend_range[1], 0.01, 0.0)
            self.blend_slider.on_update(
                lambda _e: self.controls.submit(
                    "blend", self.set_blend, float(self.blend_slider.value), options.index(self.blend_dropdown.value)
                )
            )
        with gui.add_folder("Drag / brush"):
            gui.add_markdown("Click the surface: a handle appears; drag it (twist: turn it).")
            self.tool_dropdown = gui.add_dropdown("tool", TOOLS, initial_value="drag")
            radius = StrokeSettings().radius
            self.radius_slider = gui.add_slider("radius", RADIUS_RANGE[0], RADIUS_RANGE[1], 0.01, radius)
            self.keep_checkbox = gui.add_checkbox("keep beyond", False)
            self.keep_slider = gui.add_slider(
                "keep-beyond radius", KEEP_BEYOND_RANGE[0], KEEP_BEYOND_RANGE[1], 0.05, 0.45
            )
            self.volume_checkbox = gui.add_checkbox("keep volume", False)
            gui.add_button("Release handle").on_click(lambda _e: self.controls.submit(None, self.end_stroke))
        with gui.add_folder("Target edit"):
            self.target_path = gui.add_text("target mesh (server path)", "")
            gui.add_button("Solve toward path").on_click(
                lambda _e: self.controls.submit(None, self.propose_target, self.target_path.value)
            )
            upload = gui.add_upload_button("Upload target mesh", mime_type="*/*")
            upload.on_upload(lambda _e: self.controls.submit(None, self._propose_upload, upload.value))
            gui.add_button("Apply edit").on_click(lambda _e: self.controls.submit(None, self.apply_proposal))
        with gui.add_folder("History"):
            gui.add_button("Commit edits").on_click(lambda _e: self.controls.submit(None, self.commit))
            gui.add_button("Undo").on_click(lambda _e: self.controls.submit(None, self.undo))
            gui.add_button("Reset").on_click(lambda _e: self.controls.submit(None, self.reset))
        with gui.add_folder("Save"):
            self.save_path = gui.add_text("checkpoint path", "edited.safetensors")
            self.overwrite = gui.add_checkbox("overwrite existing files", False)
            gui.add_button("Save checkpoint").on_click(
                lambda _e: self.controls.submit(None, self.save, self.save_path.value, bool(self.overwrite.value))
            )
            self.export_path = gui.add_text("mesh path (.ply/.obj)", "edited.ply")
            gui.add_button("Export mesh").on_click(
                lambda _e: self.controls.submit(None, self.export, self.export_path.value, bool(self.overwrite.value))
            )

    def _mode_callback(self, k: int, slider: Any) -> Any:
        def callback(_event: Any) -> None:
            self.controls.submit(("mode", k), self.set_mode, k, float(slider.value))

        return callback

    def _guarded(self, action: Any, *args: Any) -> None:
        """Run a control's action; bad input shows on screen instead of killing the callback thread."""
        try:
            action(*args)
        except GenieInputError as exc:
            self._set_status(f"**error:** {exc}")
        except Exception as exc:  # keep serving whatever one callback did
            log.exception("editor action failed")
            self._set_status(f"**failed:** {type(exc).__name__}: {exc}")

    def _show(self, update: MeshUpdate, note: str = "") -> None:
        t0 = time.perf_counter()
        self.server.scene.add_mesh_simple(
            "/shape", update.V.astype(np.float32), update.F.astype(np.uint32), color=SHAPE_COLOR, side="double"
        )
        self.shown_at = time.perf_counter()
        self.seconds_send = self.shown_at - t0
        self.mesh_version += 1
        ed = self.editor
        lines = [
            f"**head** {ed.head} ({ed.checkpoint.head_names[ed.head]}), {ed.mesher.resolution}^3 grid",
            f"**re-mesh** {1000 * update.seconds:.0f} ms"
            + (f" ({1000 * update.seconds_network:.0f} ms new band features)" if update.seconds_network else ""),
            f"**mesh** {len(update.V)} vertices, {len(update.F)} faces",
            f"**band** {ed.band.note}",
        ]
        if ed.proposal is not None:
            d = ed.proposal.diagnostics
            lines.append(
                f"**target edit** η = {d.eta:.4f}, residual {d.relative_residual:.3g}, solve "
                f"{1000 * d.seconds_solve:.1f} ms" + ("" if note == "applied" else " (not applied yet)")
            )
        stroke = ed.last_stroke if ed.stroke is not None or ed.strokes else None
        if stroke is not None:
            lines.append(_stroke_line(stroke))
        if note:
            lines.append(note if note != "applied" else "target edit applied")
        self.status_text = "  \n".join(lines)
        self.status.content = self.status_text
        # viser sends its queue in windows: after a quiet spell it still waits one window (1/60 s) before
        # sending a new message. Flush, so the mesh and its status leave now rather than a window later.
        self.server.flush()

    def _set_status(self, text: str) -> None:
        self.status_text = f"{self.status_text}  \n{text}"
        self.status.content = self.status_text

    # -- drags and brushes ------------------------------------------------------------------------
    def stroke_settings(self) -> StrokeSettings:
        """Return the drag/brush settings of the GUI controls."""
        return StrokeSettings(
            str(self.tool_dropdown.value),
            float(self.radius_slider.value),
            float(self.keep_slider.value),
            bool(self.keep_checkbox.value),
            bool(self.volume_checkbox.value),
        )

    def _on_scene_click(self, event: Any) -> None:
        self.controls.submit(None, self.click, event.ray_origin, event.ray_direction)

    def click(self, origin: Any, direction: Any) -> Any:
        """Start a stroke where the ray first meets the shown surface (a handle appears there); None on a miss."""
        with self._lock:
            point = self.editor.pick(origin, direction)
            if point is None:
                self._set_status("the click missed the surface")
                return None
            self.begin_stroke(point)
            return point

    def begin_stroke(self, point: Any, settings: StrokeSettings | None = None) -> None:
        """Start a drag or brush at a surface point, with the GUI's settings unless given; show its handle."""
        with self._lock:
            s = settings or self.stroke_settings()
            seconds = self.editor.begin_stroke(point, s)
            self._remove_handle()
            p = (float(point[0]), float(point[1]), float(point[2]))
            self.server.scene.add_icosphere("/stroke/point", radius=0.012, color=HANDLE_COLOR, position=p)
            self.handle = self.server.scene.add_transform_controls(
                "/stroke/handle",
                scale=HANDLE_SCALE,
                position=p,
                disable_rotations=s.tool != "twist",
                disable_sliders=True,
                depth_test=False,
            )
            self.handle.on_update(self._on_handle_update)
            self._set_status(f"**{s.tool}** at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}): set up in {1000 * seconds:.0f} ms")

    async def _on_handle_update(self, event: Any) -> None:
        # Runs on viser's event loop in message order; the control queue solves for the latest pose only.
        target = event.target
        self.controls.submit("handle", self._move_handle, target, np.asarray(target.position), np.asarray(target.wxyz))

    def _move_handle(self, handle: Any, target: Any, wxyz: Any) -> None:
        """Follow a pose of ``handle``; a late pose of a handle already removed (a new click came) is dropped."""
        with self._lock:
            if handle is self.handle:
                self.move_stroke(target, wxyz)

    def move_stroke(self, target: Any, wxyz: Any = None) -> StrokeUpdate | None:
        """Move the stroke's handle (and rotation, for a twist): solve, re-mesh, show; None when no stroke is active."""
        with self._lock:
            if self.editor.stroke is None:
                return None
            update = self.editor.move_stroke(target, wxyz)
            self._show(update.mesh)
            return update

    def end_stroke(self) -> None:
        """Release the handle: the stroke stays as an uncommitted edit."""
        with self._lock:
            self.editor.end_stroke()
            self._remove_handle()
            self._show(self.editor.last_update, "handle released")

    def _remove_handle(self) -> None:
        if self.handle is not None:
            self.handle.remove()
            self.server.scene.remove_by_name("/stroke/point")
            self.handle = None

    def _show_chamfer(self) -> None:
        """Show the Chamfer distance to the base once no new mesh has come for CHAMFER_DELAY seconds."""
        if self._stopped:
            return
        if self._chamfer_timer is not None:
            self._chamfer_timer.cancel()
        timer = threading.Timer(CHAMFER_DELAY, self._guarded, (self._post_chamfer, self.mesh_version))
        timer.daemon = True
        self._chamfer_timer = timer
        timer.start()

    def _post_chamfer(self, version: int) -> None:
        with self._lock:
            if self._stopped or version != self.mesh_version:
                return  # a newer mesh came: a slider's schedules its own (a drag shows its leakage instead)
            base, update = self.editor.base_mesh(), self.editor.last_update
        cd = mesh_chamfer(base, update)  # outside the lock: moves go on meanwhile
        with self._lock:
            if not self._stopped and version == self.mesh_version:
                self._set_status(f"**CD vs base** {cd:.3g}")

    def settle(self, timeout: float = 120.0) -> None:
        """Wait until the page's waiting control events have run and the deferred numbers of the last change (the
        Chamfer distance to the base) are shown."""
        self.controls.wait_idle(timeout)
        timer = self._chamfer_timer
        if timer is not None:
            timer.join(timeout)

    # -- actions, callable in-process -----------------------------------------------------------
    def set_mode(self, k: int, amplitude: float) -> MeshUpdate:
        """Move mode k's slider; return the new mesh."""
        with self._lock:
            update = self.editor.set_mode(k, amplitude)
            self._show(update)
            self._show_chamfer()
            return update

    def set_blend(self, t: float, blend_head: int | None = None) -> MeshUpdate:
        """Move the head-blend slider; return the new mesh."""
        with self._lock:
            update = self.editor.set_blend(t, blend_head)
            self._show(update)
            self._show_chamfer()
            return update

    def select_head(self, head: int) -> MeshUpdate:
        """Edit another head."""
        with self._lock:
            update = self.editor.select_head(head)
            self._remove_handle()
            self._reset_sliders()
            self._show(update)
            return update

    def propose_target(self, path: str) -> float:
        """Solve the edit toward a mesh file on the server; return eta (shown, not applied)."""
        with self._lock:
            if not path:
                raise GenieInputError("give the target mesh's path on the server")
            proposal = self.editor.propose_target(str(self.folder.inside(path, "target mesh")))
            self._show(self.editor.last_update)
            return proposal.diagnostics.eta

    def _propose_upload(self, uploaded: Any) -> None:
        suffix = Path(uploaded.name).suffix.lower()
        if suffix not in (".ply", ".obj", ".stl", ".off"):
            raise GenieInputError(f"target mesh must be .ply, .obj, .stl or .off, got {uploaded.name}")
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"target{suffix}"
            path.write_bytes(uploaded.content)
            with self._lock:
                self.editor.propose_target(str(path))
                self._show(self.editor.last_update)

    def apply_proposal(self) -> MeshUpdate:
        """Apply the proposed target edit."""
        with self._lock:
            update = self.editor.apply_proposal()
            self._remove_handle()
            self._reset_sliders()
            self._show(update, "applied")
            self._show_chamfer()
            return update

    def commit(self) -> MeshUpdate:
        """Commit the sliders, drags and brushes."""
        with self._lock:
            update = self.editor.commit()
            self._remove_handle()
            self._reset_sliders()
            self._show(update, "sliders committed")
            return update

    def undo(self) -> MeshUpdate:
        """Undo the sliders or the last committed edit."""
        with self._lock:
            update = self.editor.undo()
            self._remove_handle()  # undo always ends a stroke in progress
            self._reset_sliders()
            self._show(update, "undone")
            return update

    def reset(self) -> MeshUpdate:
        """Back to the trained model."""
        with self._lock:
            update = self.editor.reset()
            self._remove_handle()
            self._reset_sliders()
            self._show(update, "reset to the trained model")
            return update

    def save(self, path: str, overwrite: bool = False) -> Path:
        """Save the edited checkpoint inside the editor's folder; an existing file only with ``overwrite``."""
        with self._lock:
            out = save_checkpoint(self.folder.output(path, "checkpoint", overwrite), self.editor.edited_checkpoint())
            self._set_status(f"saved {out}")
            return out

    def export(self, path: str, overwrite: bool = False) -> Path:
        """Export the current mesh in the original frame, inside the editor's folder; see :meth:`save`."""
        with self._lock:
            out = self.folder.output(path, "mesh export", overwrite)
            self.editor.export_mesh(str(out))
            self._set_status(f"exported {out}")
            return out

    def _reset_sliders(self) -> None:
        """Put the GUI sliders back to 0 without triggering their callbacks' re-meshing twice."""
        ed = self.editor
        for k, slider in enumerate(self.mode_sliders):
            if slider.max != ed.mode_range:  # a band stored again may cover another range
                slider.min, slider.max = -ed.mode_range, ed.mode_range
            if slider.value != ed.coefficients[k]:
                slider.value = float(ed.coefficients[k])  # type: ignore[misc]
        if self.blend_slider.value != ed.blend:
            self.blend_slider.value = ed.blend  # type: ignore[misc]


def _stroke_line(stroke: StrokeUpdate) -> str:
    """Return the status line of a drag or brush: handle miss, far-surface motion (leakage), eta, timings."""
    loc = stroke.result.locality
    parts = []
    if stroke.handle_miss is not None:
        parts.append(f"**handle miss** {stroke.handle_miss:.2e}")
    if loc.far_mean_normal_motion is not None:
        parts.append(
            f"**leakage** (surface beyond {loc.far_distance:g}) mean {loc.far_mean_normal_motion:.2e}, "
            f"max {loc.far_max_normal_motion:.2e}"
        )
    if loc.volume_change is not None and loc.volume_base:
        parts.append(f"**ΔV** {100 * loc.volume_change / loc.volume_base:+.3f}%")
    parts.append(f"**η** {stroke.result.diagnostics.eta:.3f}")
    parts.append(f"solve {1000 * stroke.seconds_solve:.1f} ms")
    return ", ".join(parts)
