"""One judgement of a mesh input for every command: a zero-area mesh is refused alike everywhere, and a tiny mesh
is judged like the same mesh at unit size."""

from __future__ import annotations

import trimesh
from bounded_cli import assert_refused, run_bounded

from genie_inr.shapes import save_mesh


def test_a_zero_area_mesh_is_refused_alike_by_render_metrics_and_fit(work):
    (work / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    messages = set()
    for argv in (
        ["render", "flat.obj", "-o", "r.png"],
        ["metrics", "flat.obj", "sphere"],
        ["metrics", "sphere", "flat.obj"],
        ["fit", "flat.obj", "-o", "f.safetensors", "--preset", "test"],
    ):
        messages.add(assert_refused(argv, work, "flat.obj has zero surface area").stderr.strip())
    assert len(messages) == 1


def test_a_tiny_mesh_is_judged_like_the_same_mesh_at_unit_size(work):
    sphere = trimesh.creation.icosphere(subdivisions=1)
    save_mesh(work / "tiny.obj", sphere.vertices * 1e-30, sphere.faces)  # 17 digits: trimesh's export rounds to 0
    for argv in (
        ["metrics", "tiny.obj", "tiny.obj", "--metric-samples", "200"],
        ["render", "tiny.obj", "-o", "t.png", "--size", "64"],
    ):
        result = run_bounded(argv, work)
        assert result.code == 0, result.stderr
