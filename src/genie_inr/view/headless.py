"""The editor's page in headless Chromium (Playwright): what tests, the latency benchmark and screenshots share.

- :data:`CHROMIUM_FLAGS`: the system Chromium (``/usr/bin/chromium``) headless, software WebGL, no network.
- :data:`DRAW_PROBE_SCRIPT`: counts WebGL draw calls and the animation frames that issue them, with each
  such frame's duration and end time (``window.__genieDraws``), so a test can tell a page that redraws
  from one that is idle, and a benchmark can time the drawing of a new mesh.
- :class:`MeshFrames`: the websocket frames that carry a mesh (the large ones), with their arrival times.
- :func:`screen_point`: where a point of the scene is on the canvas, from viser's camera, to click a
  surface point or grab the handle's arrow.

Playwright is a development dependency: nothing here imports it; the callers pass its objects in.
"""

from __future__ import annotations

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
  const st = window.__genieDraws = {calls: 0, frames: 0, durations: [], ends: []};
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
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
      }
    }
  });
})();"""

#: A websocket frame this large (bytes) carries a mesh; GUI and camera messages are far smaller.
MESH_FRAME_BYTES = 50_000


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
    playwright: Any, url: str, profile: str, viewport: tuple[int, int] = (1100, 700), chromium: str = CHROMIUM
) -> EditorPage:
    """Launch Chromium with a fresh profile, count draws, open the editor and wait until its status shows."""
    context = playwright.chromium.launch_persistent_context(
        profile,
        executable_path=chromium,
        headless=True,
        args=CHROMIUM_FLAGS,
        viewport={"width": viewport[0], "height": viewport[1]},
    )
    context.add_init_script(DRAW_PROBE_SCRIPT)
    page = context.pages[0] if context.pages else context.new_page()
    frames = MeshFrames.attach(page)
    page.goto(url)
    page.get_by_text("re-mesh").first.wait_for(timeout=120_000)
    return EditorPage(context, page, frames)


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
