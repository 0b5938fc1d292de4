"""Benchmark: the editor's latency from a parameter change to the new mesh, as a user moves the controls.

    python bench/editor_latency.py in-process [--resolutions 128 256] [--moves 30] [--baseline]
        [--marching-cubes lewiner flying-edges] [--two-head-resolutions 128]
    python bench/editor_latency.py browser [--resolution 128] [--moves 20] [--idle-seconds 5] [--out FILE.json]
        [--variants default scale-0.5 no-vsync] [--rounds 2]
    python bench/editor_latency.py drag-events [--resolution 128] [--moves 20] [--threads 2] [--ab-rounds 2]
        [--out FILE.json]

``in-process``: the bundled bunny in a :class:`~genie_inr.view.ShapeEditor` with 10 mode sliders at
±0.05, per resolution: the start-up seconds (Gram and modes, coarse corners, the reachable band's
features) and the cache memory, then ``--moves`` random slider moves (a random mode 0-9 set to a
random amplitude in its range, the same sequence for every variant), and a blend sweep t = -0.5 ..
1.5 on the authors' two-head model (``shared/models``, read through :mod:`genie_inr.interop`) when
it is there. Each move reports the whole update (``MeshUpdate.seconds``: theta, band values,
marching cubes) and whether it evaluated the network (``RemeshStats.evaluated_blocks > 0``).
``--marching-cubes`` replays the same moves on the same editor once per method (side by side).
``--baseline`` runs the editor without the reachable band too (``reachable_band=False``, the
editor before it), side by side in the same run. Prints a markdown table, writes JSON (``--out``).

``browser``: the bundled bunny served in-process (:class:`EditorServer`) and opened in headless Chromium
through Playwright (the system ``/usr/bin/chromium``, software WebGL). Everything is read from the page
(``genie_inr.view.headless.TIMELINE_PROBE_SCRIPT``) or the server, on clocks mapped onto this process's
``time.perf_counter`` (page and worker clocks by their shortest ``evaluate`` round trip, about 1 ms). Each
move is timed from the page's input event (the ``input`` event of a value typed into a mode's number box,
or the ``pointermove`` of one mouse move of the handle's arrow) through these stages (:data:`STAGES`):
viser's worker sends the control's message; the server's callback starts; the mesh is handed to viser;
viser's websocket send starts; the frame arrives at the page's websocket (in viser's worker: the
acceptance's *arrival in the page*); it is decoded and posted to the main thread; the main thread gets it;
the first frame with WebGL draws starts and ends (its callback; software rasterization follows). Also per
stage gap: how long the main thread was in tasks over 50 ms between the post and its receipt.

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

``drag-events``: in-process, warm handle-drag events beside slider moves in one run (see :func:`drag_events`).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from genie_inr.checkpoint import Checkpoint, bundled_bunny_checkpoint, load_checkpoint
from genie_inr.view import ShapeEditor

AUTHORS_MODEL = Path(__file__).resolve().parents[2] / "shared" / "models" / "bunny_ear_movement_two_head.json"


def _summary(seconds: list[float], networked: list[bool]) -> dict[str, Any]:
    ms = sorted(1000 * s for s in seconds)
    return {
        "median_ms": statistics.median(ms),
        "p90_ms": float(np.percentile(ms, 90)),
        "max_ms": ms[-1],
        "moves": len(ms),
        "network_moves": int(sum(networked)),
    }


def _moves(editor: ShapeEditor, settings: list[tuple[str, int, float]]) -> dict[str, Any]:
    seconds, networked, network_s, field, mc = [], [], [], [], []
    for what, k, value in settings:
        update = editor.set_mode(k, value) if what == "mode" else editor.set_blend(value)
        stats = editor.mesher.last_stats
        assert stats is not None
        seconds.append(update.seconds)
        networked.append(stats.evaluated_blocks > 0)
        network_s.append(update.seconds_network)
        field.append(stats.seconds_field)
        mc.append(stats.seconds_marching_cubes)
    return {
        **_summary(seconds, networked),
        "network_seconds_total": sum(network_s),
        "field_median_ms": 1000 * statistics.median(field),
        "marching_cubes_median_ms": 1000 * statistics.median(mc),
        "seconds": seconds,
    }


def _editor_run(
    checkpoint: Checkpoint,
    resolution: int,
    reachable: bool,
    settings: list[tuple[str, int, float]],
    progress: bool,
    methods: tuple[str, ...] = ("flying-edges",),
) -> list[dict[str, Any]]:
    """Start one editor and replay ``settings`` once per marching-cubes method (reset in between); a record each."""
    t0 = time.perf_counter()
    editor = ShapeEditor(checkpoint, resolution, 10, reachable_band=reachable, progress=progress)
    startup = time.perf_counter() - t0
    common: dict[str, Any] = {
        "resolution": resolution,
        "variant": "reachable band" if reachable else "no reachable band (before)",
        "startup_s": startup,
        "band_seconds": editor.band.seconds,
        "band": editor.band.note,
        "band_kind": editor.band.kind,
        "band_blocks": editor.band.blocks,
        "grid_blocks": editor.band.grid_blocks,
        "cache_mib": editor.mesher.cache_bytes / 1024**2,
        "mode_range": editor.mode_range,
    }
    records = []
    for method in methods:
        editor.mesher.marching_cubes = method
        editor.reset()
        record = {**common, "marching_cubes": method, "load_at_start": os.getloadavg()[0]}
        record.update(_moves(editor, settings))
        record["off_span"] = _off_span_moves(editor, len(settings) // 3)
        record["cache_mib_after"] = editor.mesher.cache_bytes / 1024**2
        records.append(record)
    return records


def _off_span_moves(editor: ShapeEditor, count: int, rms: float = 0.01, seed: int = 1) -> dict[str, Any]:
    """Mesh theta + delta for random deltas outside the slider span (as a drag or a target edit gives).

    Each delta changes f by ``rms`` (root mean square over the editor's sample points); the time is
    ``NarrowBandMesher.mesh`` alone (no solve), so it is the full-D path's share of a drag event.
    """
    rng = np.random.default_rng(seed)
    H, theta = editor.session.H, editor.theta()
    seconds, field, networked = [], [], []
    for _ in range(count):
        d = rng.standard_normal(len(theta))
        t0 = time.perf_counter()
        editor.mesher.mesh(theta + rms * d / np.sqrt(np.mean((H @ d) ** 2)))
        seconds.append(time.perf_counter() - t0)
        stats = editor.mesher.last_stats
        assert stats is not None
        field.append(stats.seconds_field)
        networked.append(stats.evaluated_blocks > 0)
    editor.remesh()
    return {**_summary(seconds, networked), "field_median_ms": 1000 * statistics.median(field)}


def in_process(
    resolutions: list[int],
    moves: int = 30,
    baseline: bool = False,
    seed: int = 0,
    blend_steps: int = 21,
    progress: bool = True,
    methods: tuple[str, ...] = ("flying-edges",),
    two_head_resolutions: list[int] | None = None,
) -> dict[str, Any]:
    """Return the in-process latency record (see the module docstring) and print its table.

    ``methods``: the marching-cubes methods replayed on each editor (the same moves, side by side);
    ``two_head_resolutions``: the grids the two-head blend sweep runs at (None: all).
    """
    bunny = load_checkpoint(bundled_bunny_checkpoint())
    rng = np.random.default_rng(seed)
    slider_moves = [("mode", int(rng.integers(10)), float(rng.uniform(-0.05, 0.05))) for _ in range(moves)]
    blends = [("blend", 0, float(t)) for t in np.linspace(-0.5, 1.5, blend_steps)]
    two_head = None
    if AUTHORS_MODEL.is_file():
        from genie_inr.interop import load_authors_model

        two_head = Checkpoint(load_authors_model(AUTHORS_MODEL), head_names=["pose 0", "pose 1"])
    runs = []
    for R in resolutions:
        for reachable in [False, True] if baseline else [True]:
            for run in _editor_run(bunny, R, reachable, slider_moves, progress, methods):
                runs.append({"model": "bundled bunny", "controls": "slider", **run})
                print(_row(runs[-1]), flush=True)
            if two_head is not None and (two_head_resolutions is None or R in two_head_resolutions):
                for run in _editor_run(two_head, R, reachable, blends, progress, methods):
                    runs.append({"model": "authors' two-head bunny", "controls": "blend sweep", **run})
                    print(_row(runs[-1]), flush=True)
    record = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, "
        f"{torch.get_num_threads()} torch threads",
        "load_average_at_start": runs[0]["load_at_start"] if runs else None,
        "load_average_at_end": os.getloadavg()[0],
        "runs": runs,
    }
    print()
    print(markdown_table(record))
    return record


HEADER = (
    "| model | controls | grid | variant | start-up | band stored | cache | moves | median | p90 | max | "
    "field / marching cubes (medians) | moves that evaluated the network | load |\n" + "| --- " * 14 + "|"
)


#: The page counts as done drawing after this long without a drawing frame. Software WebGL takes 1.3-1.8 s
#: a frame at 128^3 here, and frames are timed when their callback ends (the rasterization comes after),
#: so a shorter quiet time could fall between two frames of one redraw.
QUIET_MS = 2500.0
IDLE_QUIET_MS = 4000.0

#: Chromium set-ups compared side by side (fresh browser each, alternating): (device scale factor, extra flags).
#: A scale factor of 0.5 draws a quarter of the pixels (viser's canvas follows ``devicePixelRatio``).
BROWSER_VARIANTS: dict[str, tuple[float | None, tuple[str, ...]]] = {
    "default": (None, ()),
    "scale-0.5": (0.5, ()),
    "no-vsync": (None, ("--disable-gpu-vsync", "--disable-frame-rate-limit")),
}

#: The stages of one move, in order, as keys of :func:`_move_stages` (seconds after the page's input event).
STAGES = (
    "worker_send",  # viser's worker sends the control's message
    "callback",  # the server's control callback starts (slider) / the solve starts (drag)
    "handed_to_viser",  # the mesh is queued in viser (EditorServer.shown_at)
    "socket_send",  # viser's websocket send of the mesh frame starts (after its window and serialization)
    "worker_arrival",  # the frame arrives at the page's websocket (in viser's worker)
    "worker_posted",  # decoded (zstd + msgpack), posted to the page's main thread
    "page_batch",  # the decoded batch arrives on the main thread
    "draw_start",  # the first animation frame with WebGL draws after it starts
    "draw_end",  # ... and its callback ends (software rasterization follows in the GPU process)
)


def _spread(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=np.float64)
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)), "max": float(a.max()), "n": len(a)}


def _draws_after(page, frames_before: int) -> tuple[float | None, float | None]:
    """Wait for the page to stop drawing; return its drawing after frame ``frames_before`` (seconds).

    The first drawing frame's callback duration (JavaScript and WebGL calls; software WebGL rasterizes
    later), and the median interval between consecutive drawing frames (each waits for the last to be
    composited, so it includes the rasterization), None where there were too few frames.
    """
    from genie_inr.view.headless import draw_state, wait_until_quiet

    wait_until_quiet(page, QUIET_MS)
    state = draw_state(page)
    durations = state["durations"][frames_before:]
    ends = np.asarray(state["ends"][frames_before:], dtype=np.float64)
    first = float(durations[0]) / 1000 if durations else None
    interval = float(np.median(np.diff(ends))) / 1000 if len(ends) > 1 else None
    return first, interval


def socket_frames(server, repeats: int = 20) -> dict[str, object]:
    """Return the time from handing the current mesh to viser to its frame's arrival at a Python websocket client.

    No browser: serialization (viser's msgpack + zstd of the metadata, the arrays appended raw) and the
    loopback transfer only. The mesh is re-sent ``repeats`` times unchanged.
    """
    import viser
    from websockets.sync.client import connect

    from genie_inr.view.headless import MESH_FRAME_BYTES

    url = server.url.replace("http://", "ws://").rstrip("/")
    seconds, sizes = [], []
    with connect(url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None) as ws:  # type: ignore[list-item]
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # the backlog (GUI, scene, the first mesh)
            try:
                ws.recv(timeout=2.0)
            except TimeoutError:
                break
        for _ in range(repeats):
            server._show(server.editor.last_update)
            while True:
                frame = ws.recv(timeout=30.0)
                if len(frame) >= MESH_FRAME_BYTES:
                    break
            seconds.append(time.perf_counter() - server.shown_at)
            sizes.append(float(len(frame)))
    return {"shown_to_frame": _spread(seconds), "frame_bytes": _spread(sizes)}


class _ServerProbe:
    """Server-side timestamps (``time.perf_counter``): control callbacks, and the websocket sends of mesh frames.

    Wraps the server's ``set_mode`` and ``move_stroke`` (instance attributes) and, while active, the websockets
    connections' ``send`` (class-wide; restored by :meth:`close`).
    """

    def __init__(self, server) -> None:
        import websockets.asyncio.connection as connection

        from genie_inr.view.headless import MESH_FRAME_BYTES

        self.callbacks: list[float] = []
        self.sends: list[tuple[float, float, int]] = []
        self._connection = connection.Connection
        self._send = send0 = connection.Connection.send
        probe = self

        async def send(ws: Any, message: Any, *args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            result = await send0(ws, message, *args, **kwargs)
            if isinstance(message, bytes | bytearray) and len(message) >= MESH_FRAME_BYTES:
                probe.sends.append((t0, time.perf_counter(), len(message)))
            return result

        connection.Connection.send = send  # type: ignore[method-assign]
        for name in ("set_mode", "move_stroke"):
            method = getattr(server, name)

            def timed(*args: Any, _method: Any = method, **kwargs: Any) -> Any:
                self.callbacks.append(time.perf_counter())
                return _method(*args, **kwargs)

            setattr(server, name, timed)

    def close(self) -> None:
        self._connection.send = self._send  # type: ignore[method-assign]


def _batches(page) -> int:
    return int(page.evaluate("() => window.__genieTimeline.batches.length"))


def _wait_for_batch(page, count: int, timeout_ms: float = 60_000) -> None:
    """Wait until the page's main thread has received more than ``count`` decoded mesh batches."""
    page.wait_for_function("n => window.__genieTimeline.batches.length > n", arg=count, polling=5, timeout=timeout_ms)


def _move_stages(page, worker, marks: list[dict[str, Any]], probe: _ServerProbe) -> list[dict[str, float]]:
    """Return each move's stages (:data:`STAGES`, seconds after its input event) from the page's timeline.

    ``marks``: per move, the counts of the page's and the server's records before it (``inputs``, ``batches``,
    ``arrivals``, ``callbacks``, ``sends``, ``draws``), its ``input`` event type, and ``shown`` (the server's
    ``shown_at`` after it). Every move brings exactly one mesh frame (checked), so records align by index.
    """
    from genie_inr.view.headless import draw_state, page_clock_offset, page_timeline

    page_offset, worker_offset = page_clock_offset(page)[0], page_clock_offset(worker)[0]
    timeline, draws = page_timeline(page), draw_state(page)
    origin = float(page.evaluate("() => performance.timeOrigin"))
    wk = timeline["worker"]
    assert len(wk["arrivals"]) == len(wk["posts"]) == len(timeline["batches"]), "a mesh frame was merged or lost"

    def on_page(ms: float) -> float:
        return ms / 1000 + page_offset

    def in_worker(ms: float) -> float:
        return ms / 1000 + worker_offset

    rows = []
    for m in marks:
        inputs = [on_page(t) for kind, t in timeline["inputs"][m["inputs"] :] if kind == m["input"]]
        t_in = inputs[0]
        j = m["arrivals"]
        assert wk["arrivals"][j][1] == probe.sends[m["sends"]][2], "the page's frame is not the one sent"
        batch = on_page(timeline["batches"][j][0])
        drawn = next(
            (i for i in range(m["draws"], len(draws["starts"])) if on_page(origin + draws["starts"][i]) >= batch),
            None,
        )
        sends = [in_worker(t) for t in wk["sends"] if in_worker(t) >= t_in - 0.002]
        row = {
            "worker_send": sends[0] if sends else float("nan"),
            "callback": probe.callbacks[m["callbacks"]],
            "handed_to_viser": m["shown"],
            "socket_send": probe.sends[m["sends"]][0],
            "worker_arrival": in_worker(wk["arrivals"][j][0]),
            "worker_posted": in_worker(wk["posts"][j][0]),
            "page_batch": batch,
            "draw_start": on_page(origin + draws["starts"][drawn]) if drawn is not None else float("nan"),
            "draw_end": on_page(origin + draws["ends"][drawn]) if drawn is not None else float("nan"),
        }
        busy = sum(
            max(0.0, min(on_page(t + d), row["page_batch"]) - max(on_page(t), row["worker_posted"]))
            for t, d in timeline["longTasks"]
        )
        rows.append(
            {k: v - t_in for k, v in row.items()}
            | {"playwright_to_input": t_in - m["start"], "main_thread_busy_before_batch": busy}
        )
    return rows


def _stage_summary(rows: list[dict[str, float]]) -> dict[str, Any]:
    """Medians of the stages, the steps between them (ms), and the acceptance's input -> frame arrival spread."""
    keys = (*STAGES, "playwright_to_input", "main_thread_busy_before_batch")
    med = {k: 1000 * float(np.nanmedian([r[k] for r in rows])) for k in keys}
    steps = {}
    for a, b in zip(STAGES, STAGES[1:], strict=False):
        steps[f"{a} -> {b}"] = 1000 * float(np.nanmedian([r[b] - r[a] for r in rows]))
    return {
        "input_to_frame_arrival": _spread([r["worker_arrival"] for r in rows]),
        "input_to_page_batch": _spread([r["page_batch"] for r in rows]),
        "stage_medians_ms": med,
        "step_medians_ms": steps,
        "moves": rows,
    }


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
        mark = _marks(page, probe, "input")
        box.fill(f"{a}")
        _wait_for_batch(page, mark["batches"])
        mark["shown"] = server.shown_at
        marks.append(mark)
        if settled:
            wait_until_quiet(page, QUIET_MS)
    wait_until_quiet(page, QUIET_MS)
    return marks


def _marks(page, probe, input_kind: str) -> dict[str, Any]:
    from genie_inr.view.headless import draw_state

    counts = page.evaluate(
        "() => ({inputs: window.__genieTimeline.inputs.length, batches: window.__genieTimeline.batches.length})"
    )
    return {
        **counts,
        "arrivals": counts["batches"],
        "draws": int(draw_state(page)["frames"]),
        "callbacks": len(probe.callbacks),
        "sends": len(probe.sends),
        "input": input_kind,
        "start": time.perf_counter(),
    }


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
    count = _batches(page)
    page.mouse.move(canvas["x"] + a0[0], canvas["y"] + a0[1])
    page.mouse.down()
    _wait_for_batch(page, count)  # the grab itself (phase "start") re-solves at the start pose
    wait_until_quiet(page, QUIET_MS)
    marks, solve = [], []
    for i in range(1, moves + 1):
        q = a0 + i * step
        mark = _marks(page, probe, "pointermove")
        page.mouse.move(canvas["x"] + q[0], canvas["y"] + q[1])
        _wait_for_batch(page, mark["batches"])
        mark["shown"] = server.shown_at
        marks.append(mark)
        stroke = editor.last_stroke
        assert stroke is not None
        solve.append(stroke.seconds_solve)
        if settled:
            wait_until_quiet(page, QUIET_MS)
    page.mouse.up()
    wait_until_quiet(page, QUIET_MS)
    info["solve_seconds"] = _spread(solve)
    info["handle_miss"] = editor.last_stroke.handle_miss if editor.last_stroke else None
    info["move"] = float(np.linalg.norm(np.asarray(editor.stroke.record["target"]) - p0))
    return marks, info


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
    probe = _ServerProbe(server)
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
                            run[f"slider_{mode}"] = _stage_summary(_move_stages(page, worker, marks, probe))
                            server.reset()
                            wait_until_quiet(page, QUIET_MS)
                        run["draw_frame_interval"] = _frame_intervals(page)
                        if round_ == 0:
                            for mode in ("settled", "back_to_back"):
                                marks, info = _handle_drag(page, server, probe, moves, mode == "settled")
                                run[f"drag_{mode}"] = _stage_summary(_move_stages(page, worker, marks, probe)) | info
                                server.reset()
                                wait_until_quiet(page, QUIET_MS)
                        run["load_after"] = os.getloadavg()
                        runs.append(run)
                        print(_browser_row(run), flush=True)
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


def _frame_intervals(page) -> dict[str, float] | None:
    """The intervals between the page's consecutive drawing frames, where under 10 s apart (software raster)."""
    from genie_inr.view.headless import draw_state

    ends = np.asarray(draw_state(page)["ends"], dtype=np.float64)
    gaps = np.diff(ends) / 1000
    gaps = gaps[gaps < 10.0]
    return _spread(list(gaps)) if len(gaps) else None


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
        rows = _move_stages(page, page.workers[0], marks, probe)
        offset = page_clock_offset(page)[0]
        timeline = page.evaluate("() => window.__genieTimeline.inputs")
        relayed = []
        for m in marks:
            t_in = next(t for kind, t in timeline[m["inputs"] :] if kind == "input") / 1000 + offset
            i = frames.wait_for_mesh(page, count + m["batches"] - marks[0]["batches"])
            relayed.append(frames.received[i][0] - t_in)
        opened.close()
    return {
        "input_to_frame_arrival": _spread([r["worker_arrival"] for r in rows]),
        "input_to_python_copy": _spread(relayed),
        "relay": _spread([a - r["worker_arrival"] for a, r in zip(relayed, rows, strict=True)]),
    }


def _browser_row(run: dict[str, Any]) -> str:
    parts = [f"{run['variant']} (round {run['round']}, load {run['load'][0]:.1f})"]
    for key in ("slider_settled", "slider_back_to_back", "drag_settled", "drag_back_to_back"):
        if key in run:
            parts.append(f"{key} {1000 * run[key]['input_to_frame_arrival']['median']:.0f} ms")
    return ", ".join(parts)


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
        drag_event=_spread(event),
        drag_solve=_spread(solve),
        drag_moves_with_network=network,
        drag_active_and_computed_blocks_median=np.median(np.array(blocks), axis=0).tolist(),
        drag_event_certified_neighbours=_spread(certified[True]) if ab_rounds else None,
        drag_event_all_neighbours_computed=_spread(certified[False]) if ab_rounds else None,
        drag_ab_same_faces=same_faces,
        drag_ab_largest_vertex_difference=vertex_gap,
        slider_move=_spread(slider),
        slider_moves_with_network=slider_network,
        load_after=os.getloadavg(),
    )
    return out


def _row(r: dict[str, Any]) -> str:
    band = f"{r['band_blocks']:,} of {r['grid_blocks']:,} blocks, {r['band_kind']}" if r["band_blocks"] else "none"
    return (
        f"| {r['model']} | {r['controls']} | {r['resolution']}³ | {r['variant']}, {r['marching_cubes']} | "
        f"{r['startup_s']:.1f} s | {band} | "
        f"{r['cache_mib']:,.0f} MiB | {r['moves']} | {r['median_ms']:.0f} ms | {r['p90_ms']:.0f} ms | "
        f"{r['max_ms']:.0f} ms | {r['field_median_ms']:.0f} / {r['marching_cubes_median_ms']:.0f} ms | "
        f"{r['network_moves']} of {r['moves']} | {r['load_at_start']:.1f} |"
    )


def markdown_table(record: dict[str, Any]) -> str:
    """Return the runs of an in-process record as a markdown table, with the machine and the load."""
    lines = [HEADER, *(_row(r) for r in record["runs"])]
    lines.append(
        f"\nMachine: {record['machine']}; load average {record['load_average_at_start']:.1f} at the start, "
        f"{record['load_average_at_end']:.1f} at the end."
    )
    lines += ["", "Off-span moves (theta + a random delta of rms 0.01 outside the slider span, mesher only):", ""]
    lines += ["| model | grid | variant | median | p90 | field (band values) median | evaluated the network |"]
    lines += ["| --- " * 7 + "|"]
    for r in record["runs"]:
        o = r["off_span"]
        lines.append(
            f"| {r['model']} | {r['resolution']}³ | {r['variant']} | {o['median_ms']:.0f} ms | {o['p90_ms']:.0f} ms | "
            f"{o['field_median_ms']:.0f} ms | {o['network_moves']} of {o['moves']} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("in-process", help="ShapeEditor in this process: start-up, slider moves, blend sweep")
    p.add_argument("--resolutions", type=int, nargs="+", default=[128, 256])
    p.add_argument("--moves", type=int, default=30, help="random slider moves per run")
    p.add_argument("--baseline", action="store_true", help="also run the editor without the reachable band")
    p.add_argument(
        "--marching-cubes",
        nargs="+",
        default=["flying-edges"],
        choices=["lewiner", "flying-edges"],
        help="marching-cubes methods, each replaying the same moves on the same editor",
    )
    p.add_argument("--two-head-resolutions", type=int, nargs="+", default=None, help="grids of the blend sweep")
    p.add_argument("--threads", type=int, default=2, help="torch threads")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("bench-editor-latency.json"))
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    b = sub.add_parser("browser", help="end to end in headless Chromium: input event to mesh frame arrival")
    b.add_argument("--resolution", type=int, default=128)
    b.add_argument("--moves", type=int, default=20)
    b.add_argument("--idle-seconds", type=float, default=5.0)
    b.add_argument("--out", type=Path, default=None)
    b.add_argument("--variants", nargs="+", default=["default"], choices=sorted(BROWSER_VARIANTS))
    b.add_argument("--rounds", type=int, default=1, help="times each variant runs, alternating")
    d = sub.add_parser("drag-events", help="in-process: warm handle-drag events beside slider moves")
    d.add_argument("--resolution", type=int, default=128)
    d.add_argument("--moves", type=int, default=20)
    d.add_argument("--out", type=Path, default=None)
    d.add_argument("--threads", type=int, default=2, help="torch threads (the band mat-vec and flying edges follow)")
    d.add_argument(
        "--ab-rounds", type=int, default=2, help="rounds of the drag with certified upper neighbours on and off"
    )
    args = parser.parse_args()
    if args.command == "drag-events":
        torch.set_num_threads(args.threads)
    if args.command in ("browser", "drag-events"):
        result = (
            browser(args.resolution, args.moves, args.idle_seconds, variants=tuple(args.variants), rounds=args.rounds)
            if args.command == "browser"
            else drag_events(args.resolution, args.moves, ab_rounds=args.ab_rounds)
        )
        text = json.dumps(result, indent=2)
        print(text)
        if args.out is not None:
            args.out.write_text(text + "\n")
        return
    torch.set_num_threads(args.threads)
    record = in_process(
        args.resolutions,
        args.moves,
        args.baseline,
        args.seed,
        progress=not args.no_progress,
        methods=tuple(args.marching_cubes),
        two_head_resolutions=args.two_head_resolutions,
    )
    args.out.write_text(json.dumps(record, indent=2, default=float))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
