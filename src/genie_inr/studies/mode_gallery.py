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

from pathlib import Path

from genie_inr.checkpoint import Checkpoint
from genie_inr.gram import sampled_gram
from genie_inr.mesh import DisplacedMode, clean_mode_meshes, displaced_mode_title, grid_features
from genie_inr.modes import check_mode_index, deformation_modes
from genie_inr.render import render_meshes
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES, VolumetricSampling
from genie_inr.shapes import make_shape
from genie_inr.studies.scales import DEFAULT_GALLERY_AMPLITUDE

GalleryEntry = DisplacedMode
"""One mode of the gallery (the name this package exported before the amplitude rule moved to genie_inr.mesh)."""


def run_mode_gallery(
    ckpt: Checkpoint,
    modes: list[int],
    out: Path,
    amplitude: float = DEFAULT_GALLERY_AMPLITUDE,
    head: int = 0,
    n: int = DEFAULT_GRAM_SAMPLES,
    resolution: int = 128,
    seed: int = 0,
    caption: str | None = None,
    up: str = "y",
) -> tuple[list[GalleryEntry], Path]:
    """Render the gallery into ``out/mode_gallery.png`` and return its entries and the picture path."""
    model = ckpt.model
    gram = sampled_gram(model, make_shape("sphere"), VolumetricSampling(), n, seed=seed, progress=False)
    dm = deformation_modes(gram)
    for k in modes:
        check_mode_index(k, dm.dim)
    grid = grid_features(model, resolution, dm.bias)
    base, entries, meshes = clean_mode_meshes(model, dm, modes, grid, head, amplitude, seed)
    titles = [f"head {head} ({ckpt.head_names[head]})"] + [displaced_mode_title(e) for e in entries]
    picture = render_meshes(
        [base, *meshes], out / "mode_gallery.png", titles=titles, caption=caption, panel_size=420, up=up
    )
    return entries, picture
