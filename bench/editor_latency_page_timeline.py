"""Reading one move's stages off the page, the worker and the server (``editor_latency.py browser``).

Every time is on this process's ``time.perf_counter``: page and worker clocks are mapped onto it by their
shortest ``evaluate`` round trip (:func:`~genie_inr.view.headless.page_clock_offset`). :class:`ServerProbe`
records the server's side (control callbacks, websocket sends of mesh frames), :func:`marks_before_move` the
counts of every record before a move, and :func:`move_stages` turns those into each move's :data:`STAGES`.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from editor_latency_timing import spread

#: The page counts as done drawing after this long without a drawing frame. Software WebGL takes 1.3-1.8 s
#: a frame at 128^3 here, and frames are timed when their callback ends (the rasterization comes after),
#: so a shorter quiet time could fall between two frames of one redraw.
QUIET_MS = 2500.0
IDLE_QUIET_MS = 4000.0

#: The stages of one move, in order, as keys of :func:`move_stages` (seconds after the page's input event).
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
    return {"shown_to_frame": spread(seconds), "frame_bytes": spread(sizes)}


class ServerProbe:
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


def batches(page) -> int:
    """Return how many decoded mesh batches the page's main thread has received."""
    return int(page.evaluate("() => window.__genieTimeline.batches.length"))


def wait_for_batch(page, count: int, timeout_ms: float = 60_000) -> None:
    """Wait until the page's main thread has received more than ``count`` decoded mesh batches."""
    page.wait_for_function("n => window.__genieTimeline.batches.length > n", arg=count, polling=5, timeout=timeout_ms)


def move_stages(page, worker, marks: list[dict[str, Any]], probe: ServerProbe) -> list[dict[str, float]]:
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


def stage_summary(rows: list[dict[str, float]]) -> dict[str, Any]:
    """Medians of the stages, the steps between them (ms), and the acceptance's input -> frame arrival spread."""
    keys = (*STAGES, "playwright_to_input", "main_thread_busy_before_batch")
    med = {k: 1000 * float(np.nanmedian([r[k] for r in rows])) for k in keys}
    steps = {}
    for a, b in zip(STAGES, STAGES[1:], strict=False):
        steps[f"{a} -> {b}"] = 1000 * float(np.nanmedian([r[b] - r[a] for r in rows]))
    return {
        "input_to_frame_arrival": spread([r["worker_arrival"] for r in rows]),
        "input_to_page_batch": spread([r["page_batch"] for r in rows]),
        "stage_medians_ms": med,
        "step_medians_ms": steps,
        "moves": rows,
    }


def marks_before_move(page, probe, input_kind: str) -> dict[str, Any]:
    """Return the counts of the page's and the server's records now, before a move of ``input_kind``."""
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


def frame_intervals(page) -> dict[str, float] | None:
    """The intervals between the page's consecutive drawing frames, where under 10 s apart (software raster)."""
    from genie_inr.view.headless import draw_state

    ends = np.asarray(draw_state(page)["ends"], dtype=np.float64)
    gaps = np.diff(ends) / 1000
    gaps = gaps[gaps < 10.0]
    return spread(list(gaps)) if len(gaps) else None
