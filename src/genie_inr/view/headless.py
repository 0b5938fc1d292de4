"""The editor's page in headless Chromium (Playwright): what tests, the latency benchmark and screenshots share.

- :data:`CHROMIUM_FLAGS`: the system Chromium (``/usr/bin/chromium``) headless, software WebGL, no network.
- :data:`DRAW_PROBE_SCRIPT`: counts WebGL draw calls and the animation frames that issue them, with each
  such frame's duration and end time (``window.__genieDraws``), so a test can tell a page that redraws
  from one that is idle, and a benchmark can time the drawing of a new mesh; and records each WebGL buffer
  upload, so a test can wait until the page has drawn a given mesh (:func:`wait_for_drawn_mesh`).
- :class:`MeshFrames`: the websocket frames that carry a mesh (the large ones), with their arrival times.
- :func:`screen_point`: where a point of the scene is on the canvas, from viser's camera, to click a
  surface point or grab the handle's arrow.

Playwright is a development dependency: nothing here imports it; the callers pass its objects in.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--enable-unsafe-swiftshader",
]

DRAW_PROBE_SCRIPT = """(() => {
  const st = window.__genieDraws = {calls: 0, frames: 0, durations: [], ends: [], starts: [], uploads: []};
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    // Each upload as [bytes, frames drawn before it]: three.js uploads a mesh in the frame that first draws it.
    const upload = C.prototype.bufferData;
    C.prototype.bufferData = function (target, data, ...a) {
      const bytes = typeof data === "number" ? data : data?.byteLength ?? 0;
      if (st.uploads.length < 100000) st.uploads.push([bytes, st.frames]);
      return upload.call(this, target, data, ...a);
    };
    for (const m of ["drawElements", "drawArrays", "drawElementsInstanced", "drawArraysInstanced",
                     "drawRangeElements"]) {
      const f = C.prototype[m];
      if (!f) continue;
      C.prototype[m] = function (...a) { st.calls += 1; return f.apply(this, a); };
    }
  }
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => raf((t) => {
    const before = st.calls, t0 = performance.now();
    try { cb(t); } finally {
      if (st.calls > before) {
        st.frames += 1; st.durations.push(performance.now() - t0); st.ends.push(performance.now());
        st.starts.push(t0);
      }
    }
  });
})();"""

#: A websocket frame this large (bytes) carries a mesh; GUI and camera messages are far smaller.
MESH_FRAME_BYTES = 50_000

#: Runs in viser's websocket worker before viser's own code (:data:`TIMELINE_PROBE_SCRIPT` puts it there):
#: records, on the worker's clock (``performance.timeOrigin + performance.now()``, ms), each outgoing
#: message (``sends``), each mesh frame's arrival at the socket (``arrivals``: time, bytes) and the moment
#: its decoded batch is posted to the page (``posts``: time, bytes; after zstd + msgpack decoding, viser's
#: in-order lock and its pacing timer), and any pacing delay viser's worker schedules (``pacing``: ms).
WORKER_PROBE = """() => {
  const clock = () => performance.timeOrigin + performance.now();
  const tl = self.__genieWorkerTimeline = {sends: [], arrivals: [], posts: [], pacing: []};
  const WS = self.WebSocket;
  self.WebSocket = class extends WS {
    constructor(...args) {
      super(...args);
      this.addEventListener("message", (e) => {
        const n = e.data.byteLength ?? e.data.size ?? 0;
        if (n >= MIN_BYTES) tl.arrivals.push([clock(), n]);
      });
    }
    send(data) { tl.sends.push(clock()); return super.send(data); }
  };
  const post = self.postMessage.bind(self);
  self.postMessage = (data, transfer) => {
    const n = transfer && transfer[0] ? transfer[0].byteLength : 0;
    if (data && data.type === "message_batch" && n >= MIN_BYTES) tl.posts.push([clock(), n]);
    return post(data, transfer);
  };
  const setTimeout0 = self.setTimeout.bind(self);
  self.setTimeout = (fn, ms, ...rest) => { if (ms > 0) tl.pacing.push(ms); return setTimeout0(fn, ms, ...rest); };
  self.addEventListener("message", (e) => {
    if (e.data && e.data.type === "genie_timeline") post({type: "genie_timeline", timeline: tl});
  });
}"""

#: A page init script (Playwright ``add_init_script``) that times a mesh's way through the page, all on the
#: page's clocks (``performance.timeOrigin + performance.now()``, ms): the input events (``window.__genieTimeline``
#: ``.inputs``: type, event time), viser's websocket worker (its code is prefixed with :data:`WORKER_PROBE`;
#: the worker's records are fetched with :func:`page_timeline`), the arrival of each decoded mesh batch on the
#: page's main thread (``batches``: time, bytes, and the WebGL buffer uploads :data:`DRAW_PROBE_SCRIPT` had recorded
#: before it: ``since`` of :func:`wait_for_drawn_mesh`), the main thread's tasks over 50 ms (``longTasks``: start,
#: duration) and, with :data:`DRAW_PROBE_SCRIPT`, the frames that draw.
#: Viser builds its worker from a blob URL and revokes it at once, so the wrapper reads the worker's code
#: synchronously while the URL is still valid.
_TIMELINE_TEMPLATE = """(() => {
  const clock = () => performance.timeOrigin + performance.now();
  const tl = window.__genieTimeline = {inputs: [], batches: [], longTasks: [], worker: null};
  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) tl.longTasks.push([performance.timeOrigin + e.startTime, e.duration]);
    }).observe({type: "longtask", buffered: true});
  } catch (e) { /* no long-task timing in this browser */ }
  for (const type of ["input", "keydown", "pointerdown", "pointermove", "pointerup"]) {
    window.addEventListener(type, (e) => {
      if (tl.inputs.length < 100000) tl.inputs.push([type, performance.timeOrigin + e.timeStamp]);
    }, true);
  }
  const Worker0 = window.Worker;
  window.Worker = function (url, options) {
    const xhr = new XMLHttpRequest();
    xhr.open("GET", String(url), false);
    xhr.send();
    const probe = "(" + WORKER_PROBE + ")();\\n";
    const blob = new Blob([probe + xhr.responseText], {type: "text/javascript"});
    const worker = new Worker0(URL.createObjectURL(blob), options);
    worker.addEventListener("message", (e) => {
      const d = e.data;
      if (d && d.type === "genie_timeline") { tl.worker = d.timeline; return; }
      if (d && d.type === "message_batch") {
        let n = 0;
        for (const m of d.messages) for (const v of Object.values(m.props ?? {})) n += v?.byteLength ?? 0;
        if (n >= MIN_BYTES) tl.batches.push([clock(), n, window.__genieDraws?.uploads.length ?? 0]);
      }
    });
    window.__genieWorker = worker;
    return worker;
  };
  window.Worker.prototype = Worker0.prototype;
})();"""
TIMELINE_PROBE_SCRIPT = _TIMELINE_TEMPLATE.replace("WORKER_PROBE", json.dumps(WORKER_PROBE)).replace(
    "MIN_BYTES", str(MESH_FRAME_BYTES)
)


@dataclass
class MeshFrames:
    """Mesh-carrying websocket frames received by the page: (perf_counter seconds, payload) in order."""

    received: list[tuple[float, bytes]] = field(default_factory=list)

    @classmethod
    def attach(cls, page: Any) -> MeshFrames:
        """Record the mesh frames of every websocket the page (or its worker) opens."""
        frames = cls()

        def on_socket(ws: Any) -> None:
            ws.on("framereceived", frames._on_frame)

        page.on("websocket", on_socket)
        return frames

    def _on_frame(self, payload: bytes | str) -> None:
        if len(payload) >= MESH_FRAME_BYTES:
            data = payload if isinstance(payload, bytes) else payload.encode()
            self.received.append((time.perf_counter(), data))

    def wait_for_mesh(self, page: Any, after: int, predicate: Any = None, timeout: float = 60.0) -> int:
        """Wait for a mesh frame past the first ``after`` whose :func:`mesh_buffers` satisfy ``predicate``."""
        deadline = time.monotonic() + timeout
        seen = after
        while True:
            for i in range(seen, len(self.received)):
                if predicate is None or predicate(mesh_buffers(self.received[i][1])):
                    return i
            seen = len(self.received)
            if time.monotonic() > deadline:
                raise TimeoutError(f"no matching mesh frame within {timeout:g} s ({seen - after} other frames)")
            page.wait_for_timeout(5)

    def wait_for(self, page: Any, count: int, timeout: float = 60.0) -> tuple[float, bytes]:
        """Wait (letting Playwright deliver events) until ``count`` mesh frames have arrived; return the last."""
        deadline = time.monotonic() + timeout
        while len(self.received) < count:
            if time.monotonic() > deadline:
                raise TimeoutError(f"no mesh frame {count} within {timeout:g} s (got {len(self.received)})")
            page.wait_for_timeout(5)
        return self.received[count - 1]


@dataclass
class EditorPage:
    """A Chromium context with the editor open, and the mesh frames its page has received."""

    context: Any
    page: Any
    frames: MeshFrames

    def close(self) -> None:
        """Close the browser."""
        self.context.close()


def open_editor_page(
    playwright: Any,
    url: str,
    profile: str,
    viewport: tuple[int, int] = (1100, 700),
    chromium: str = CHROMIUM,
    timeline: bool = False,
    record_frames: bool = True,
    flags: tuple[str, ...] = (),
    device_scale_factor: float | None = None,
    timeout: float = 120.0,
) -> EditorPage:
    """Launch Chromium with a fresh profile, count draws, open the editor and wait until its status shows.

    ``timeline``: add :data:`TIMELINE_PROBE_SCRIPT` (read with :func:`page_timeline`); ``record_frames``: copy
    the mesh frames to Python (:class:`MeshFrames`, through the DevTools protocol: each frame's payload is
    sent to Playwright base64-encoded); ``flags``: more Chromium switches; ``device_scale_factor``: the
    page's pixel ratio (None: Chromium's default, 1 headless); ``timeout``: the seconds each Playwright
    step of the context may wait (loading the page, finding an element, clicking it), also later ones.
    """
    extra: dict[str, Any] = {} if device_scale_factor is None else {"device_scale_factor": device_scale_factor}
    context = playwright.chromium.launch_persistent_context(
        profile,
        executable_path=chromium,
        headless=True,
        args=[*CHROMIUM_FLAGS, *flags],
        viewport={"width": viewport[0], "height": viewport[1]},
        **extra,
    )
    context.set_default_timeout(1000 * timeout)
    context.set_default_navigation_timeout(1000 * timeout)
    context.add_init_script(DRAW_PROBE_SCRIPT)
    if timeline:
        context.add_init_script(TIMELINE_PROBE_SCRIPT)
    page = context.pages[0] if context.pages else context.new_page()
    frames = MeshFrames.attach(page) if record_frames else MeshFrames()
    page.goto(url)
    page.get_by_text("re-mesh").first.wait_for()
    return EditorPage(context, page, frames)


def page_timeline(page: Any, timeout: float = 30.0) -> dict[str, Any]:
    """Return :data:`TIMELINE_PROBE_SCRIPT`'s records: the page's (inputs, batches) and its worker's (``worker``)."""
    page.evaluate(
        "() => { window.__genieTimeline.worker = null; __genieWorker.postMessage({type: 'genie_timeline'}); }"
    )
    deadline = time.monotonic() + timeout
    while True:
        timeline = page.evaluate("() => window.__genieTimeline")
        if timeline["worker"] is not None:
            return dict(timeline)
        if time.monotonic() > deadline:
            raise TimeoutError("the websocket worker did not report its timeline")
        page.wait_for_timeout(10)


def page_clock_offset(context: Any, samples: int = 15) -> tuple[float, float]:
    """Return (offset, uncertainty) in seconds with ``time.perf_counter() = page clock / 1000 + offset``.

    ``context``: a Playwright page or worker; its clock is ``performance.timeOrigin + performance.now()`` (ms).
    The offset comes from the round trip with the shortest time; the uncertainty is half that round trip.
    """
    best = (np.inf, 0.0)
    for _ in range(samples):
        t0 = time.perf_counter()
        clock = float(context.evaluate("() => performance.timeOrigin + performance.now()"))
        t1 = time.perf_counter()
        if t1 - t0 < best[0]:
            best = (t1 - t0, 0.5 * (t0 + t1) - clock / 1000)
    return best[1], best[0] / 2


def mesh_buffers(payload: bytes) -> bytes:
    """Return the raw binary buffers of a viser websocket frame (a mesh's vertices and faces, bit for bit).

    viser's frame: 8 bytes msgpack size, 8 bytes compressed size, the zstd-compressed msgpack, padding to
    8 bytes, then the arrays' bytes uncompressed.
    """
    compressed = int.from_bytes(payload[8:16], "little")
    start = 16 + compressed
    return payload[start + (-start) % 8 :]


def draw_state(page: Any) -> dict[str, Any]:
    """Return the draw probe's counters: calls, frames, per-frame durations and end times (ms, page clock)."""
    return dict(page.evaluate("() => window.__genieDraws"))


def upload_count(page: Any) -> int:
    """Return how many WebGL buffer uploads the draw probe has recorded (``since`` of :func:`wait_for_drawn_mesh`)."""
    return int(page.evaluate("() => window.__genieDraws.uploads.length"))


def wait_for_drawn_mesh(page: Any, vertices: int, faces: int, since: int = 0, timeout: float = 120.0) -> None:
    """Wait until the page has drawn a mesh of ``vertices`` and ``faces`` uploaded after the first ``since`` uploads.

    viser sends float32 vertices and uint32 faces; three.js uploads them (12 bytes a vertex, then 12 a face) in
    the animation frame that first draws the mesh. Drawn: such uploads were recorded and that frame has ended.
    """
    page.wait_for_function(
        """([vertexBytes, faceBytes, since]) => {
          const st = window.__genieDraws, uploads = st.uploads.slice(since);
          const f = uploads.findLastIndex(([n]) => n === faceBytes);
          if (f < 0) return false;
          const v = uploads.slice(0, f + 1).findLastIndex(([n]) => n === vertexBytes);
          return v >= 0 && st.frames > uploads[f][1];
        }""",
        arg=[12 * vertices, 12 * faces, since],
        polling=50,
        timeout=1000 * timeout,
    )


def wait_until_quiet(page: Any, quiet_ms: float = 2000.0, timeout: float = 120.0) -> None:
    """Wait until the page has drawn nothing for ``quiet_ms`` (its start-up frames are over)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        idle = page.evaluate("() => performance.now() - (window.__genieDraws.ends.at(-1) ?? 0)")
        if idle >= quiet_ms:
            return
        page.wait_for_timeout(max(50.0, quiet_ms - idle))
    raise TimeoutError(f"the page kept drawing for {timeout:g} s")


def idle_draws(page: Any, seconds: float) -> int:
    """Return how many frames with WebGL draws the page makes in ``seconds`` while nothing changes."""
    before = int(draw_state(page)["frames"])
    page.wait_for_timeout(1000.0 * seconds)
    return int(draw_state(page)["frames"]) - before


def screen_point(camera: Any, size: tuple[float, float], point: ArrayLike) -> NDArray[np.float64]:
    """Return the canvas pixel (x, y) of a scene point under viser's camera (OpenCV frame: +z ahead, +y down).

    ``camera``: a viser client's camera (``position``, ``wxyz``, vertical ``fov`` in radians);
    ``size``: the canvas (width, height) in CSS pixels.
    """
    w, x, y, z = np.asarray(camera.wxyz, dtype=np.float64)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    c = R.T @ (np.asarray(point, dtype=np.float64) - np.asarray(camera.position, dtype=np.float64))
    f = 0.5 * size[1] / np.tan(0.5 * float(camera.fov))
    return np.array([0.5 * size[0] + f * c[0] / c[2], 0.5 * size[1] + f * c[1] / c[2]])
