"""The README's main job: mesh the bundled bunny model, measure it, and draw it."""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import torch

from genie_inr.checkpoint import BUNNY_CAPTION, bundled_bunny_checkpoint, load_checkpoint
from genie_inr.demo.defaults import DEMO_RESOLUTION
from genie_inr.demo.edit_demo import EditDemoResult, run_edit_demo
from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path, write_json
from genie_inr.mesh import extract_mesh
from genie_inr.metrics import SurfaceDistances, compare_meshes
from genie_inr.render import render_meshes
from genie_inr.shapes import make_shape, save_mesh, shape_mesh_in_original_frame


@dataclass(frozen=True)
class DemoResult:
    """Where the demo wrote its outputs, and what it measured."""

    mesh_path: Path
    picture_path: Path
    metrics_path: Path
    distances: SurfaceDistances
    mesh_seconds: float
    num_faces: int
    edits: EditDemoResult | None


def run_bunny_demo(
    out_dir: str | os.PathLike[str],
    resolution: int = DEMO_RESOLUTION,
    edits: bool = True,
    device: str | torch.device = "cpu",
) -> DemoResult:
    """Mesh the bundled bunny model, measure it against the closed bunny, render both, then edit it.

    Writes ``bunny.safetensors`` (the model used), ``bunny.ply`` (original frame), ``bunny.png`` (reference beside
    fit) and ``metrics.json`` into ``out_dir``, which is created if missing. With ``edits``, also
    ``modes.png``, ``edit-in-span.png``, ``edit-squeeze.png`` and ``squeezed.ply`` (see :mod:`edit_demo`), and
    their figures in ``metrics.json``. The network runs on ``device``.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise GenieInputError(f"demo output path exists and is not a folder: {out}")
    if not out.parent.is_dir():
        raise GenieInputError(f"output folder does not exist: {out.parent}")
    out.mkdir(exist_ok=True)
    ckpt = load_checkpoint(bundled_bunny_checkpoint(), device=device)
    with atomic_output_path(out / "bunny.safetensors") as tmp:  # the model it used, for the next commands
        shutil.copyfile(bundled_bunny_checkpoint(), tmp)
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
    edit_result = run_edit_demo(ckpt, out, BUNNY_CAPTION) if edits else None
    report: dict[str, object] = {
        "reference": "bunny-closed",
        "model": "bunny-quick.safetensors",
        "resolution": resolution,
        **distances.to_dict(),
    }
    if edit_result is not None:
        report["in_span_edit"] = {
            **edit_result.in_span.to_dict(),
            "chamfer_to_target": edit_result.in_span_distances.chamfer,
            "hausdorff_to_target": edit_result.in_span_distances.hausdorff,
        }
        report["squeeze_edit"] = {
            **edit_result.squeeze.to_dict(),
            "chamfer_to_target": edit_result.squeeze_distances.chamfer,
            "hausdorff_to_target": edit_result.squeeze_distances.hausdorff,
            "unedited_chamfer_to_target": edit_result.unedited_distances.chamfer,
            "unedited_hausdorff_to_target": edit_result.unedited_distances.hausdorff,
        }
    metrics_path = write_json(out / "metrics.json", report)
    return DemoResult(mesh_path, picture_path, metrics_path, distances, mesh_seconds, len(F), edit_result)
