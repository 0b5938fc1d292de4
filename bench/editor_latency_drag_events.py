"""Editor latency of warm handle-drag events beside slider moves, in this process (``editor_latency.py drag-events``).

See :func:`drag_events`.
"""

from __future__ import annotations

import os

import numpy as np
import torch
from editor_latency_timing import spread


def drag_events(resolution: int = 128, moves: int = 20, seed: int = 0, ab_rounds: int = 2) -> dict[str, object]:
    """Return warm per-event times of a handle drag and, in the same run, of slider moves (in-process, no browser).

    The drag starts at the surface point nearest the editor's camera and moves the handle along +x in ``moves``
    steps to the longest move (0.15); the sequence runs once cold (new band features), then again, timed. The
    slider moves (random modes and amplitudes, seed ``seed``) likewise run once, are undone, then run timed.
    Between the two, ``ab_rounds`` rounds replay the drag with the mesher's certified upper neighbours
    (``NarrowBandMesher.certify_neighbours``) on and off, alternating, against the meshes of the first pass.
    """
    from genie_inr.checkpoint import bundled_checkpoint, load_checkpoint
    from genie_inr.view import MODE_RANGE, ShapeEditor
    from genie_inr.view.strokes import MAX_MOVE

    out: dict[str, object] = {
        "resolution": resolution,
        "torch_threads": torch.get_num_threads(),
        "load_before": os.getloadavg(),
    }
    editor = ShapeEditor(load_checkpoint(bundled_checkpoint("bunny")), resolution, 10)
    camera = np.array([0.6, 0.5, 2.4])  # EditorServer's initial camera
    V = editor.last_update.V
    p = editor.pick(camera, V[np.argmin(np.linalg.norm(V - camera, axis=1))] - camera)
    assert p is not None
    out["stroke_setup_seconds"] = editor.begin_stroke(p)
    targets = [p + np.array([MAX_MOVE * i / moves, 0.0, 0.0]) for i in range(1, moves + 1)]
    for q in targets:
        editor.move_stroke(q)
    event, solve, network, blocks = [], [], 0, []
    for q in targets:
        u = editor.move_stroke(q)
        event.append(u.seconds_solve + u.mesh.seconds)
        solve.append(u.seconds_solve)
        network += u.mesh.seconds_network > 0
        stats = editor.mesher.last_stats
        assert stats is not None
        blocks.append((stats.active_blocks, stats.computed_blocks))
    # The certified upper neighbours against computing them all, alternating passes over the same drag
    certified: dict[bool, list[float]] = {True: [], False: []}
    same_faces, vertex_gap = True, 0.0
    reference = [(u.V, u.F) for u in (editor.move_stroke(q).mesh for q in targets)]
    for k in range(2 * ab_rounds):
        flag = k % 4 in (0, 3)  # on, off, off, on, ...: each setting as often first as second
        editor.mesher.certify_neighbours = flag
        for q, (V0, F0) in zip(targets, reference, strict=True):
            u = editor.move_stroke(q)
            certified[flag].append(u.seconds_solve + u.mesh.seconds)
            same_faces &= bool(np.array_equal(u.mesh.F, F0))
            vertex_gap = max(vertex_gap, float(np.abs(u.mesh.V - V0).max()) if u.mesh.V.shape == V0.shape else np.inf)
    editor.mesher.certify_neighbours = True
    editor.undo()
    rng = np.random.default_rng(seed)
    sliders = [(int(rng.integers(editor.num_modes)), float(rng.uniform(-MODE_RANGE, MODE_RANGE))) for _ in range(moves)]
    for k, a in sliders:
        editor.set_mode(k, a)
    editor.undo()
    slider, slider_network = [], 0
    for k, a in sliders:
        u = editor.set_mode(k, a)
        slider.append(u.seconds)
        slider_network += u.seconds_network > 0
    out.update(
        drag_event=spread(event),
        drag_solve=spread(solve),
        drag_moves_with_network=network,
        drag_active_and_computed_blocks_median=np.median(np.array(blocks), axis=0).tolist(),
        drag_event_certified_neighbours=spread(certified[True]) if ab_rounds else None,
        drag_event_all_neighbours_computed=spread(certified[False]) if ab_rounds else None,
        drag_ab_same_faces=same_faces,
        drag_ab_largest_vertex_difference=vertex_gap,
        slider_move=spread(slider),
        slider_moves_with_network=slider_network,
        load_after=os.getloadavg(),
    )
    return out
