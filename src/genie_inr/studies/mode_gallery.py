"""Mode gallery (paper Fig. 3): the zero level set of f + alpha_k Delta f_k for chosen modes.

How alpha is set, in SDF units: on the model's zero level set |grad f| ~ 1, so adding
alpha Delta f_k moves the surface along its normal by about -alpha Delta f_k(x). We sample points
on the model's own surface and scale each mode so that this normal displacement has the requested
rms ``amplitude`` (default 0.03, 1.7% of the shape's 1.8 extent): alpha_k = amplitude / rms_surface(Delta f_k).
If the displaced surface breaks into more connected pieces than the original (a sign that the
linearization no longer holds), the amplitude is halved, up to four times, and the amplitude
actually used is reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from genie_inr.checkpoint import Checkpoint
from genie_inr.gram import feature_matrix, sampled_gram
from genie_inr.mesh import grid_features
from genie_inr.model import head_parameters
from genie_inr.modes import check_mode_index, deformation_modes
from genie_inr.render import render_meshes
from genie_inr.sampling import Volumetric, surface_points_with_normals
from genie_inr.shapes import make_shape

DEFAULT_GALLERY_AMPLITUDE = 0.03
HALVINGS = 4


@dataclass(frozen=True)
class GalleryEntry:
    """One mode of the gallery."""

    mode: int
    eigenvalue: float
    requested_amplitude: float
    amplitude: float
    """rms normal displacement actually used (SDF units)."""
    alpha: float
    """The coefficient on the unit eigenvector v_k."""
    clean: bool
    """Whether the displaced surface has no more connected pieces than the original."""


def _pieces(V: np.ndarray, F: np.ndarray) -> int:
    return len(
        trimesh.graph.connected_components(trimesh.Trimesh(V, F, process=False).face_adjacency, nodes=np.arange(len(F)))
    )


def run_mode_gallery(
    ckpt: Checkpoint,
    modes: list[int],
    out: Path,
    amplitude: float = DEFAULT_GALLERY_AMPLITUDE,
    head: int = 0,
    n: int = 100_000,
    resolution: int = 128,
    seed: int = 0,
    caption: str | None = None,
    up: str = "y",
) -> tuple[list[GalleryEntry], Path]:
    """Render the gallery into ``out/mode_gallery.png`` and return its entries and the picture path."""
    model = ckpt.model
    gram = sampled_gram(model, make_shape("sphere"), Volumetric(), n, seed=seed, progress=False)
    dm = deformation_modes(gram)
    for k in modes:
        check_mode_index(k, dm.dim)
    grid = grid_features(model, resolution)
    theta = head_parameters(model, head)
    V0, F0 = grid.mesh(theta)
    base_pieces = _pieces(V0, F0)
    P, _ = surface_points_with_normals(V0, F0, 20_000, seed)
    H_surface = feature_matrix(model, P)
    entries, meshes, titles = [], [(V0, F0)], [f"head {head} ({ckpt.head_names[head]})"]
    for k in modes:
        v = dm.vectors[:, k]
        rms_surface = float(np.sqrt(np.mean((H_surface @ v) ** 2)))
        used = amplitude
        for _ in range(HALVINGS + 1):
            alpha = used / rms_surface
            V, F = grid.mesh(theta + alpha * v)
            clean = _pieces(V, F) <= base_pieces
            if clean:
                break
            used /= 2.0
        entries.append(GalleryEntry(k, float(dm.eigenvalues[k]), amplitude, used, alpha, clean))
        meshes.append((V, F))
        titles.append(f"mode {k}, rms {used:g}" + ("" if clean else " (not clean)"))
    picture = render_meshes(meshes, out / "mode_gallery.png", titles=titles, caption=caption, panel_size=420, up=up)
    return entries, picture
