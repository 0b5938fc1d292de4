"""The README's main job: mesh the bundled bunny model, measure it, and draw it."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from genie_inr.checkpoint import load_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.io import write_json
from genie_inr.mesh import extract_mesh
from genie_inr.metrics import SurfaceDistances, compare_meshes
from genie_inr.render import render_meshes
from genie_inr.shapes import make_shape, save_mesh, shape_mesh_in_original_frame

BUNNY_CAPTION = "Stanford Bunny: Stanford 3D Scanning Repository (Turk & Levoy 1994)"
DEMO_RESOLUTION = 192


def bundled_bunny_checkpoint() -> Path:
    """Return the path of the bundled bunny checkpoint (see demo/data/bunny-quick.md)."""
    return Path(str(resources.files("genie_inr.demo") / "data" / "bunny-quick.safetensors"))


@dataclass(frozen=True)
class DemoResult:
    """Where the demo wrote its outputs, and what it measured."""

    mesh_path: Path
    picture_path: Path
    metrics_path: Path
    distances: SurfaceDistances
    mesh_seconds: float
    num_faces: int


def run_bunny_demo(out_dir: str | os.PathLike[str], resolution: int = DEMO_RESOLUTION) -> DemoResult:
    """Mesh the bundled bunny model, measure it against the closed bunny, and render both.

    Writes ``bunny.ply`` (original frame), ``bunny.png`` (reference beside fit) and
    ``metrics.json`` into ``out_dir``, which is created if missing.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise GenieInputError(f"demo output path exists and is not a folder: {out}")
    if not out.parent.is_dir():
        raise GenieInputError(f"output folder does not exist: {out.parent}")
    out.mkdir(exist_ok=True)
    ckpt = load_checkpoint(bundled_bunny_checkpoint())
    t0 = time.perf_counter()
    V, F = extract_mesh(ckpt.model, resolution)
    mesh_seconds = time.perf_counter() - t0
    V = ckpt.normalization.to_original(V)
    mesh_path = save_mesh(out / "bunny.ply", V, F)

    VR, FR = shape_mesh_in_original_frame(make_shape("bunny-closed"))
    distances = compare_meshes(VR, FR, V, F)
    metrics_path = write_json(
        out / "metrics.json",
        {
            "reference": "bunny-closed",
            "model": "bunny-quick.safetensors",
            "resolution": resolution,
            **distances.to_dict(),
        },
    )
    picture_path = render_meshes(
        [(VR, FR), (V, F)],
        out / "bunny.png",
        titles=["reference (closed scan)", f"genie-inr fit, CD {distances.chamfer:.4f}"],
        caption=BUNNY_CAPTION,
        panel_size=600,
    )
    return DemoResult(mesh_path, picture_path, metrics_path, distances, mesh_seconds, len(F))
