"""Headless pictures of meshes: shaded, light background, shape filling the frame.

The renderer is pyvista (VTK) off screen through EGL, which needs no display and no GPU
(Mesa's software EGL works). Where VTK cannot open an off-screen window, matplotlib's
Agg backend draws the same layout without OpenGL, more slowly.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path
from genie_inr.pause_point import pause_point
from genie_inr.render.defaults import MAX_PANEL_SIZE, MAX_PICTURE_SIDE, MIN_PANEL_SIZE
from genie_inr.shapes import check_mesh
from genie_inr.signal_hold import signals_held

log = logging.getLogger(__name__)

MeshArrays = tuple[NDArray[np.float64], NDArray[np.int64]]

BACKGROUND = "#f4f4f2"
MESH_COLOR = "#8fb3d9"
TEXT_COLOR = "#222222"
_UP_VECTORS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
# Camera direction (from the target towards the eye) for each up axis: front, a little
# from the right and above, the usual three-quarter view.
_VIEW_DIRECTIONS = {"y": (0.55, 0.35, 1.0), "z": (0.55, -1.0, 0.45), "x": (0.35, 1.0, 0.55)}


def render_meshes(
    meshes: Sequence[MeshArrays],
    path: str | os.PathLike[str],
    titles: Sequence[str] | None = None,
    caption: str | None = None,
    panel_size: int = 800,
    up: str = "y",
    backend: str = "auto",
    shared_view: bool = True,
    columns: int | None = None,
    vertex_values: Sequence[NDArray[np.float64] | None] | None = None,
    value_range: tuple[float, float] | None = None,
) -> Path:
    """Render meshes side by side (one panel each, left to right) into a PNG.

    Parameters
    ----------
    meshes : sequence of (V (n, 3), F (m, 3)).
    path : output PNG path; written atomically.
    titles : one title per panel, or None.
    caption : a line of text under the panels (attribution, say), or None.
    panel_size : width and height of each panel in pixels.
    up : the axis drawn pointing up: "x", "y" or "z".
    backend : "pyvista", "matplotlib", or "auto" (pyvista, falling back to matplotlib).
    shared_view : frame every panel on the union of all meshes' bounding boxes, so sizes and
        positions compare across panels (before/after); False frames each mesh on its own.
    columns : panels per row (default: all in one row); more panels wrap onto further rows.
    vertex_values : one (n,) array per mesh (or None for the plain colour): colours the surface by value.
    value_range : (low, high) of the colour scale; None: the values' own range.

    Returns
    -------
    The path of the written PNG.
    """
    if not meshes:
        raise GenieInputError("nothing to render: no meshes given")
    if titles is not None and len(titles) != len(meshes):
        raise GenieInputError(f"{len(titles)} titles for {len(meshes)} meshes")
    if up not in _UP_VECTORS:
        raise GenieInputError(f"up axis must be x, y or z, got '{up}'")
    for i, (V, F) in enumerate(meshes):
        check_mesh(V, F, f"mesh {i}")
    values: list[NDArray[np.float64] | None] = (
        list(vertex_values) if vertex_values is not None else [None] * len(meshes)
    )
    if len(values) != len(meshes) or any(
        v is not None and np.shape(v) != (len(m[0]),) for v, m in zip(values, meshes, strict=True)
    ):
        raise GenieInputError("vertex_values needs one (n,) array (or None) per mesh")
    colours = _colour_scale(values, value_range)
    check_picture_size(len(meshes), panel_size, columns)
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise GenieInputError(f"picture path must end in .png, got {out.name}")
    panels = _Panels(meshes, titles, caption, panel_size, up, shared_view, columns, colours)
    with atomic_output_path(out) as tmp:
        if backend in ("auto", "pyvista"):
            try:
                # VTK runs Python code from C++ (its imports, its callbacks): a signal handled there can crash the
                # interpreter, so an interrupt waits until the picture is drawn, and then removes it
                with signals_held():
                    pause_point("render")  # where tests send SIGTERM (genie_inr.pause_point)
                    _render_pyvista(panels, tmp)
                return out
            except Exception as exc:  # VTK raises plain RuntimeErrors when no GL context opens
                if backend == "pyvista":
                    raise
                log.warning("pyvista rendering failed (%s); falling back to matplotlib", exc)
        _render_matplotlib(panels, tmp)
    return out


#: Colour map of vertex values.
VALUE_COLORMAP = "viridis"


def _colour_scale(
    values: list[NDArray[np.float64] | None], value_range: tuple[float, float] | None
) -> tuple[list[NDArray[np.float64] | None], tuple[float, float]] | None:
    """Return the per-mesh values and the colour range, or None when no mesh is coloured."""
    given = [np.asarray(v, dtype=np.float64) for v in values if v is not None]
    if not given:
        return None
    if value_range is None:
        low, high = min(float(v.min()) for v in given), max(float(v.max()) for v in given)
    else:
        low, high = value_range
    return [None if v is None else np.asarray(v, dtype=np.float64) for v in values], (low, max(high, low + 1e-12))


def check_picture_size(num_panels: int, panel_size: int, columns: int | None = None) -> None:
    """Raise GenieInputError unless the panels make a picture the renderer can draw (checked before VTK runs)."""
    if not isinstance(panel_size, int) or not MIN_PANEL_SIZE <= panel_size <= MAX_PANEL_SIZE:
        raise GenieInputError(f"panel size must be {MIN_PANEL_SIZE}..{MAX_PANEL_SIZE} pixels, got {panel_size}")
    rows, cols = _grid_shape(num_panels, columns)
    if max(rows, cols) * panel_size > MAX_PICTURE_SIDE:
        raise GenieInputError(
            f"{num_panels} panels of {panel_size} pixels make a picture {cols * panel_size} x {rows * panel_size}: "
            f"more than {MAX_PICTURE_SIDE} pixels a side; use a smaller size"
        )


def _grid_shape(n: int, columns: int | None) -> tuple[int, int]:
    cols = n if not columns else max(1, min(columns, n))
    return -(-n // cols), cols


def _framing(meshes: Sequence[MeshArrays], i: int, shared: bool) -> NDArray[np.float64]:
    """Return the vertices whose bounding box frames panel i."""
    if shared:
        return np.concatenate([np.asarray(V) for V, _ in meshes])
    return np.asarray(meshes[i][0])


def _camera(V: NDArray[np.float64], up: str) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    lo, hi = V.min(axis=0), V.max(axis=0)
    centre = (lo + hi) / 2.0
    radius = float(np.linalg.norm(hi - lo)) / 2.0
    direction = np.asarray(_VIEW_DIRECTIONS[up])
    return centre, direction / np.linalg.norm(direction), max(radius, 1e-9)


@dataclass(frozen=True)
class _Panels:
    """What either renderer draws: the meshes, one panel each, with their text, framing and colour scale."""

    meshes: Sequence[MeshArrays]
    titles: Sequence[str] | None
    caption: str | None
    size: int
    up: str
    shared: bool
    columns: int | None
    colours: tuple[list[NDArray[np.float64] | None], tuple[float, float]] | None

    def grid(self) -> tuple[int, int]:
        """Return the (rows, columns) of the panels."""
        return _grid_shape(len(self.meshes), self.columns)

    def values(self, i: int) -> NDArray[np.float64] | None:
        """Return mesh i's vertex values, or None for the plain colour."""
        return None if self.colours is None else self.colours[0][i]

    def camera(self, i: int) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """Return panel i's camera target, unit direction towards the eye and framed radius."""
        return _camera(_framing(self.meshes, i, self.shared), self.up)


def _render_pyvista(panels: _Panels, path: Path) -> None:
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.OFF_SCREEN = True
    size = panels.size
    rows, cols = panels.grid()
    plotter = pv.Plotter(off_screen=True, shape=(rows, cols), window_size=[size * cols, size * rows], border=False)
    try:
        for i, (V, F) in enumerate(panels.meshes):
            plotter.subplot(i // cols, i % cols)
            plotter.set_background(BACKGROUND)
            faces = np.hstack([np.full((len(F), 1), 3, dtype=np.int64), np.asarray(F, dtype=np.int64)])
            surface = pv.PolyData(np.asarray(V, dtype=np.float64), faces.ravel())
            value = panels.values(i)
            if value is None:
                plotter.add_mesh(surface, color=MESH_COLOR, smooth_shading=True, specular=0.3, specular_power=20)
            else:
                assert panels.colours is not None
                plotter.add_mesh(
                    surface,
                    scalars=value,
                    cmap=VALUE_COLORMAP,
                    clim=panels.colours[1],
                    smooth_shading=True,
                    scalar_bar_args={"color": TEXT_COLOR, "title": "", "n_labels": 3, "fmt": "%.3g"},
                )
            centre, direction, radius = panels.camera(i)
            distance = radius / np.tan(np.radians(15.0)) * 1.05  # 30 degree view angle
            plotter.camera_position = [tuple(centre + direction * distance), tuple(centre), _UP_VECTORS[panels.up]]
            plotter.camera.view_angle = 30.0
            plotter.reset_camera_clipping_range()
            if panels.titles is not None:
                plotter.add_text(
                    panels.titles[i], position="upper_edge", font_size=max(7, size // 45), color=TEXT_COLOR
                )
            if panels.caption and i == 0:
                plotter.add_text(panels.caption, position="lower_left", font_size=9, color=TEXT_COLOR)
        plotter.screenshot(str(path))
    finally:
        plotter.close()


def _render_matplotlib(panels: _Panels, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    size, titles = panels.size, panels.titles
    rows, cols = panels.grid()
    dpi = 100
    fig = plt.figure(figsize=(size * cols / dpi, size * rows / dpi), dpi=dpi, facecolor=BACKGROUND)
    light = np.array([0.3, 0.5, 1.0]) / np.linalg.norm([0.3, 0.5, 1.0])
    for i, (V, F) in enumerate(panels.meshes):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        ax.set_facecolor(BACKGROUND)
        V = np.asarray(V)
        tri = V[np.asarray(F)]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        shade = 0.35 + 0.65 * np.clip(np.abs(normals @ light), 0.0, 1.0)
        value = panels.values(i)
        if value is None:
            base = np.array(matplotlib.colors.to_rgb(MESH_COLOR))[None, :]
        else:
            assert panels.colours is not None
            low, high = panels.colours[1]
            face_value = np.clip((value[np.asarray(F)].mean(axis=1) - low) / (high - low), 0.0, 1.0)
            base = matplotlib.colormaps[VALUE_COLORMAP](face_value)[:, :3]
        ax.add_collection3d(Poly3DCollection(tri, facecolors=shade[:, None] * base, edgecolors="none"))
        centre, _, radius = panels.camera(i)
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            setter(c - radius * 0.6, c + radius * 0.6)
        ax.set_box_aspect((1, 1, 1), zoom=1.3)
        ax.view_init(elev=20, azim=-60, vertical_axis=panels.up)
        ax.set_axis_off()
        if titles is not None:
            ax.set_title(titles[i], color=TEXT_COLOR)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.92 if titles else 1.0, wspace=0.0)
    if panels.caption:
        fig.text(0.01, 0.01, panels.caption, fontsize=8, color=TEXT_COLOR)
    fig.savefig(path, facecolor=BACKGROUND, format="png")
    plt.close(fig)
