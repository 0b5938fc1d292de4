"""Editor latency end to end in headless Chromium (``editor_latency.py browser``).

The bundled bunny served in-process (:class:`EditorServer`) and opened in headless Chromium through Playwright (the
system ``/usr/bin/chromium``, software WebGL). Everything is read from the page
(``genie_inr.view.headless.TIMELINE_PROBE_SCRIPT``) or the server, on clocks mapped onto this process's
``time.perf_counter`` (page and worker clocks by their shortest ``evaluate`` round trip, about 1 ms). Each move is
timed from the page's input event (the ``input`` event of a value typed into a mode's number box, or the
``pointermove`` of one mouse move of the handle's arrow) through these stages
(:data:`editor_latency_page_timeline.STAGES`): viser's worker sends the control's message; the server's callback
starts; the mesh is handed to viser; viser's websocket send starts; the frame arrives at the page's websocket (in
viser's worker: the acceptance's *arrival in the page*); it is decoded and posted to the main thread; the main
thread gets it; the first frame with WebGL draws starts and ends (its callback; software rasterization follows).
Also per stage gap: how long the main thread was in tasks over 50 ms between the post and its receipt.

Moves run *settled* (each waits until the page stopped drawing, 2.5 s without a drawing frame: a user's GPU
browser draws in a few ms) and *back to back* (the next as soon as the previous mesh reached the page's main
thread, while software WebGL still rasterizes). ``--variants`` compares Chromium set-ups (a device scale
factor of 0.5; no GPU vsync and no frame-rate limit), each in a fresh browser, ``--rounds`` times, alternating.
Then the same settled slider moves with Playwright copying every mesh frame to Python through the DevTools
protocol (``MeshFrames``, as the tests read frames and as this benchmark timed the arrival before): the page's
arrival beside the copy's. A plain Python websocket client gets the same frame for reference (no browser).
Finally the page is left alone for ``--idle-seconds`` and its frames with draws are counted, once as served
(viser's 1 s heartbeat skipped) and once as viser serves it. Slider moves are random modes 0-9 at random
amplitudes in the slider range (seed 0); the drag grabs the handle's x arrow at the surface point nearest the
camera and moves it by 2 pixels a move.
"""

from __future__ import annotations

import os
import tempfile
import time
from typing import Any

import numpy as np
from editor_latency_page_timeline import (
    IDLE_QUIET_MS,
    QUIET_MS,
    ServerProbe,
    batches,
    frame_intervals,
    marks_before_move,
    move_stages,
    socket_frames,
    stage_summary,
    wait_for_batch,
)
from editor_latency_timing import spread

#: Chromium set-ups compared side by side (fresh browser each, alternating): (device scale factor, extra flags).
#: A scale factor of 0.5 draws a quarter of the pixels (viser's canvas follows ``devicePixelRatio``).
BROWSER_VARIANTS: dict[str, tuple[float | None, tuple[str, ...]]] = {
    "default": (None, ()),
    "scale-0.5": (0.5, ()),
    "no-vsync": (None, ("--disable-gpu-vsync", "--disable-frame-rate-limit")),
}


def browser(
    resolution: int = 128,
    moves: int = 20,
    idle_seconds: float = 5.0,
    seed: int = 0,
    variants: tuple[str, ...] = ("default",),
    rounds: int = 1,
) -> dict[str, object]:
    """Return the end-to-end latencies of slider moves and handle-drag moves, read from the page, and idle draws.

    For each Chromium variant (:data:`BROWSER_VARIANTS`; ``rounds`` times, alternating, a fresh browser each):
    ``moves`` slider moves *settled* (each after the page stopped drawing) and ``moves`` *back to back*
    (each as soon as the previous mesh reached the page's main thread, while the software draw still
    runs), then the same for a handle drag (first round only); one run with Playwright copying every
    mesh frame to Python (how this benchmark measured before), and the idle page.
    """
    from playwright.sync_api import sync_playwright

    from genie_inr.checkpoint import bundled_checkpoint, load_checkpoint
    from genie_inr.view import EditorServer, ShapeEditor
    from genie_inr.view.headless import idle_draws, open_editor_page, wait_until_quiet

    t0 = time.perf_counter()
    editor = ShapeEditor(load_checkpoint(bundled_checkpoint("bunny")), resolution, 10)
    startup = time.perf_counter() - t0
    server = EditorServer(editor, port=0)
    rng = np.random.default_rng(seed)
    out: dict[str, Any] = {"resolution": resolution, "startup_seconds": startup, "load_before": os.getloadavg()}
    probe = ServerProbe(server)
    runs: list[dict[str, Any]] = []
    out["runs"] = runs
    try:
        out["socket_without_browser"] = socket_frames(server, moves)
        with sync_playwright() as p:
            for round_ in range(rounds):
                for v, variant in enumerate(variants):
                    scale, flags = BROWSER_VARIANTS[variant]
                    with tempfile.TemporaryDirectory() as profile:
                        opened = open_editor_page(
                            p,
                            server.url,
                            profile,
                            viewport=(1280, 760),
                            timeline=True,
                            record_frames=False,
                            flags=flags,
                            device_scale_factor=scale,
                        )
                        page = opened.page
                        worker = page.workers[0]
                        wait_until_quiet(page, QUIET_MS)
                        run: dict[str, Any] = {"variant": variant, "round": round_, "load": os.getloadavg()}
                        for mode in ("settled", "back_to_back"):
                            marks = _slider_moves(page, server, probe, rng, moves, mode == "settled")
                            run[f"slider_{mode}"] = stage_summary(move_stages(page, worker, marks, probe))
                            server.reset()
                            wait_until_quiet(page, QUIET_MS)
                        run["draw_frame_interval"] = frame_intervals(page)
                        if round_ == 0:
                            for mode in ("settled", "back_to_back"):
                                marks, info = _handle_drag(page, server, probe, moves, mode == "settled")
                                run[f"drag_{mode}"] = stage_summary(move_stages(page, worker, marks, probe)) | info
                                server.reset()
                                wait_until_quiet(page, QUIET_MS)
                        run["load_after"] = os.getloadavg()
                        runs.append(run)
                        print(browser_row(run), flush=True)
                        if round_ == rounds - 1 and v == 0:
                            wait_until_quiet(page, IDLE_QUIET_MS)
                            out["idle_draws"] = {"seconds": idle_seconds, "frames": idle_draws(page, idle_seconds)}
                        opened.close()
            out["relayed_frames"] = _relayed_frames(p, server, probe, rng, min(moves, 10))
            plain = EditorServer(editor, port=0, idle_page=False)
            try:
                with tempfile.TemporaryDirectory() as profile2:
                    viser_page = open_editor_page(p, plain.url, profile2, viewport=(1280, 760))
                    viser_page.page.wait_for_timeout(5000)  # its start-up frames (it never goes quiet)
                    out["idle_draws_viser_heartbeat"] = {
                        "seconds": idle_seconds,
                        "frames": idle_draws(viser_page.page, idle_seconds),
                    }
                    viser_page.close()
            finally:
                plain.stop()
    finally:
        probe.close()
        server.stop()
    out["load_after"] = os.getloadavg()
    return out


def _slider_moves(page, server, probe, rng, moves: int, settled: bool) -> list[dict[str, float]]:
    """Type ``moves`` random amplitudes into random modes' number boxes; settled: wait until the page stops drawing."""
    from genie_inr.view import MODE_RANGE
    from genie_inr.view.headless import wait_until_quiet

    boxes = page.locator("input[inputmode=decimal]")
    marks = []
    wait_until_quiet(page, QUIET_MS)
    for _ in range(moves):
        k, a = int(rng.integers(server.editor.num_modes)), float(np.round(rng.uniform(-MODE_RANGE, MODE_RANGE), 3))
        box = boxes.nth(k)
        box.click()
        page.keyboard.press("Control+A")
        mark = marks_before_move(page, probe, "input")
        box.fill(f"{a}")
        wait_for_batch(page, mark["batches"])
        mark["shown"] = server.shown_at
        marks.append(mark)
        if settled:
            wait_until_quiet(page, QUIET_MS)
    wait_until_quiet(page, QUIET_MS)
    return marks


def _handle_drag(page, server, probe, moves: int, settled: bool) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Click the surface point nearest the camera and drag the handle's x arrow ``moves`` times by 2 pixels."""
    from genie_inr.view.headless import screen_point, wait_until_quiet
    from genie_inr.view.server import HANDLE_SCALE

    editor = server.editor
    camera = next(iter(server.server.get_clients().values())).camera
    canvas = page.locator("canvas").first.bounding_box()
    size = (canvas["width"], canvas["height"])
    V = editor.last_update.V
    nearest = V[np.argmin(np.linalg.norm(V - camera.position, axis=1))]
    x, y = screen_point(camera, size, nearest)
    c0 = time.perf_counter()
    page.mouse.click(canvas["x"] + x, canvas["y"] + y)
    page.get_by_text("set up in").first.wait_for(timeout=120_000)
    info: dict[str, Any] = {"stroke_setup_seconds": time.perf_counter() - c0}
    wait_until_quiet(page, QUIET_MS)
    p0 = editor.stroke.point
    a0 = screen_point(camera, size, p0 + [0.9 * HANDLE_SCALE, 0.0, 0.0])
    a1 = screen_point(camera, size, p0 + [1.9 * HANDLE_SCALE, 0.0, 0.0])
    step = (a1 - a0) / np.linalg.norm(a1 - a0) * 2.0  # 2 pixels along the arrow per mouse move
    count = batches(page)
    page.mouse.move(canvas["x"] + a0[0], canvas["y"] + a0[1])
    page.mouse.down()
    wait_for_batch(page, count)  # the grab itself (phase "start") re-solves at the start pose
    wait_until_quiet(page, QUIET_MS)
    marks, solve = [], []
    for i in range(1, moves + 1):
        q = a0 + i * step
        mark = marks_before_move(page, probe, "pointermove")
        page.mouse.move(canvas["x"] + q[0], canvas["y"] + q[1])
        wait_for_batch(page, mark["batches"])
        mark["shown"] = server.shown_at
        marks.append(mark)
        stroke = editor.last_stroke
        assert stroke is not None
        solve.append(stroke.seconds_solve)
        if settled:
            wait_until_quiet(page, QUIET_MS)
    page.mouse.up()
    wait_until_quiet(page, QUIET_MS)
    info["solve_seconds"] = spread(solve)
    info["handle_miss"] = editor.last_stroke.handle_miss if editor.last_stroke else None
    info["move"] = float(np.linalg.norm(np.asarray(editor.stroke.record["target"]) - p0))
    return marks, info


def _relayed_frames(p, server, probe, rng, moves: int) -> dict[str, Any]:
    """Settled slider moves with Playwright copying every mesh frame to Python (``MeshFrames``, the tests' way).

    Returns the page's own input -> frame arrival beside the time the frame's copy reached Python (what this
    benchmark reported as the arrival before), and the DevTools relay between the two.
    """
    from genie_inr.view.headless import open_editor_page, page_clock_offset

    with tempfile.TemporaryDirectory() as profile:
        opened = open_editor_page(p, server.url, profile, viewport=(1280, 760), timeline=True)
        page, frames = opened.page, opened.frames
        count = len(frames.received)
        marks = _slider_moves(page, server, probe, rng, moves, settled=True)
        rows = move_stages(page, page.workers[0], marks, probe)
        offset = page_clock_offset(page)[0]
        timeline = page.evaluate("() => window.__genieTimeline.inputs")
        relayed = []
        for m in marks:
            t_in = next(t for kind, t in timeline[m["inputs"] :] if kind == "input") / 1000 + offset
            i = frames.wait_for_mesh(page, count + m["batches"] - marks[0]["batches"])
            relayed.append(frames.received[i][0] - t_in)
        opened.close()
    return {
        "input_to_frame_arrival": spread([r["worker_arrival"] for r in rows]),
        "input_to_python_copy": spread(relayed),
        "relay": spread([a - r["worker_arrival"] for a, r in zip(relayed, rows, strict=True)]),
    }


def browser_row(run: dict[str, Any]) -> str:
    """Return one line of a browser run: each sequence's median input -> frame arrival."""
    parts = [f"{run['variant']} (round {run['round']}, load {run['load'][0]:.1f})"]
    for key in ("slider_settled", "slider_back_to_back", "drag_settled", "drag_back_to_back"):
        if key in run:
            parts.append(f"{key} {1000 * run[key]['input_to_frame_arrival']['median']:.0f} ms")
    return ", ".join(parts)
