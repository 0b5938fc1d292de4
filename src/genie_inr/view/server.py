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
from pathlib import Path
from typing import Any

import numpy as np

from genie_inr.checkpoint import save_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.view.access import EditorAccess, WorkingFolder, guarded_serve
from genie_inr.view.editor import MeshUpdate, ShapeEditor

log = logging.getLogger(__name__)

SHAPE_COLOR = (200, 170, 120)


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
    """

    def __init__(
        self,
        editor: ShapeEditor,
        host: str = "127.0.0.1",
        port: int = 8080,
        root: str | Path | None = None,
        protected: tuple[str | Path, ...] = (),
        token: str | None = None,
    ) -> None:
        try:
            import viser
        except ImportError as exc:  # an optional dependency: fail only when the viewer is used
            raise GenieInputError("genie-inr view needs viser: pip install 'genie-inr[view]'") from exc
        self.editor = editor
        self._lock = threading.RLock()
        self.folder = WorkingFolder(root if root is not None else Path.cwd(), protected)
        self.access = EditorAccess(host, token)
        with guarded_serve(self.access):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        # genie-inr draws +y up (as in its pictures); look at the unit box from the front.
        self.server.scene.set_up_direction("+y")
        self.server.initial_camera.up = (0.0, 1.0, 0.0)
        self.server.initial_camera.position = (0.6, 0.5, 2.4)
        self.server.initial_camera.look_at = (0.0, 0.0, 0.0)
        self.mesh_version = 0
        self.status_text = ""
        self._build_gui()
        self._show(editor.last_update)

    @property
    def url(self) -> str:
        """The editor's address, with the run's secret token: the only URL that opens the editor."""
        host = self.server.get_host()
        return (
            f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.server.get_port()}/{self.access.token}/"
        )

    def stop(self) -> None:
        """Stop serving."""
        self.server.stop()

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
                lambda _e: self._guarded(self.select_head, options.index(self.head_dropdown.value))
            )
            self.blend_dropdown = gui.add_dropdown("blend with", options, initial_value=options[ed.blend_head])
            self.blend_slider = gui.add_slider("blend t", ed.blend_range[0], ed.blend_range[1], 0.01, 0.0)
            self.blend_slider.on_update(
                lambda _e: self._guarded(
                    self.set_blend, float(self.blend_slider.value), options.index(self.blend_dropdown.value)
                )
            )
        with gui.add_folder("Target edit"):
            self.target_path = gui.add_text("target mesh (server path)", "")
            gui.add_button("Solve toward path").on_click(
                lambda _e: self._guarded(self.propose_target, self.target_path.value)
            )
            upload = gui.add_upload_button("Upload target mesh", mime_type="*/*")
            upload.on_upload(lambda _e: self._guarded(self._propose_upload, upload.value))
            gui.add_button("Apply edit").on_click(lambda _e: self._guarded(self.apply_proposal))
        with gui.add_folder("History"):
            gui.add_button("Commit sliders").on_click(lambda _e: self._guarded(self.commit))
            gui.add_button("Undo").on_click(lambda _e: self._guarded(self.undo))
            gui.add_button("Reset").on_click(lambda _e: self._guarded(self.reset))
        with gui.add_folder("Save"):
            self.save_path = gui.add_text("checkpoint path", "edited.safetensors")
            self.overwrite = gui.add_checkbox("overwrite existing files", False)
            gui.add_button("Save checkpoint").on_click(
                lambda _e: self._guarded(self.save, self.save_path.value, bool(self.overwrite.value))
            )
            self.export_path = gui.add_text("mesh path (.ply/.obj)", "edited.ply")
            gui.add_button("Export mesh").on_click(
                lambda _e: self._guarded(self.export, self.export_path.value, bool(self.overwrite.value))
            )

    def _mode_callback(self, k: int, slider: Any) -> Any:
        def callback(_event: Any) -> None:
            self._guarded(self.set_mode, k, float(slider.value))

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
        self.server.scene.add_mesh_simple(
            "/shape", update.V.astype(np.float32), update.F.astype(np.uint32), color=SHAPE_COLOR, side="double"
        )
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
        if note:
            lines.append(note if note != "applied" else "target edit applied")
        self.status_text = "  \n".join(lines)
        self.status.content = self.status_text

    def _set_status(self, text: str) -> None:
        self.status_text = f"{self.status_text}  \n{text}"
        self.status.content = self.status_text

    def _show_chamfer(self) -> None:
        cd = self.editor.chamfer_to_base()
        self._set_status(f"**CD vs base** {cd:.3g}")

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
            self._reset_sliders()
            self._show(update, "applied")
            self._show_chamfer()
            return update

    def commit(self) -> MeshUpdate:
        """Commit the sliders."""
        with self._lock:
            update = self.editor.commit()
            self._reset_sliders()
            self._show(update, "sliders committed")
            return update

    def undo(self) -> MeshUpdate:
        """Undo the sliders or the last committed edit."""
        with self._lock:
            update = self.editor.undo()
            self._reset_sliders()
            self._show(update, "undone")
            return update

    def reset(self) -> MeshUpdate:
        """Back to the trained model."""
        with self._lock:
            update = self.editor.reset()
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
            if slider.value != ed.coefficients[k]:
                slider.value = float(ed.coefficients[k])  # type: ignore[misc]
        if self.blend_slider.value != ed.blend:
            self.blend_slider.value = ed.blend  # type: ignore[misc]
