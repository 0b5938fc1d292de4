"""A real browser drives ``genie-inr view``: Playwright with the system Chromium, no browser download.

The first test starts the command; the others serve a closed-form two-head model in-process (to read the
camera and the editor's state) and read the page: the mesh frames its websocket receives (their raw
vertex and face buffers, bit for bit), and its WebGL draws (``genie_inr.view.headless``).

Chromium comes from Debian's ``chromium`` package (``setup.sh`` installs it). Without it this test fails, on
purpose: a viewer nobody opened in a browser is not tested. The one exception is a user who cannot install it
(not root, and no sudo without a password): ``setup.sh`` then skips the browser and says so, and this test skips
with the same reason.
"""

from __future__ import annotations

import io
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from genie_inr.checkpoint import Checkpoint
from genie_inr.view import EditorServer, ShapeEditor
from genie_inr.view.headless import (
    draw_state,
    idle_draws,
    open_editor_page,
    page_timeline,
    screen_point,
    upload_count,
    wait_for_drawn_mesh,
    wait_until_quiet,
)
from genie_inr.view.server import HANDLE_SCALE

ARTIFACTS = Path(os.environ.get("GENIE_INR_TEST_ARTIFACTS", "test-artifacts"))
#: Seconds any one wait may last before the test fails: a guard against a hang, not a speed limit. The tests wait
#: for the page's or the server's state (a mesh frame, a drawn mesh, a status line), never for a fixed time, so a
#: loaded machine only makes them slower.
HANG_GUARD_S = 600.0


def can_install_system_packages() -> bool:
    """Return whether this user could run apt-get: root, or sudo without a password (setup.sh's test)."""
    if os.geteuid() == 0:
        return True
    if shutil.which("sudo") is None:
        return False
    return subprocess.run(["sudo", "-n", "true"], capture_output=True).returncode == 0


def chromium_path() -> str:
    for candidate in (os.environ.get("CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")):
        if candidate and Path(candidate).is_file():
            return candidate
    if not can_install_system_packages():
        pytest.skip("Chromium is not installed and this user cannot install it (not root, no sudo without a password)")
    pytest.fail(
        "Chromium not found (looked at $CHROMIUM, /usr/bin/chromium, PATH): run setup.sh, or "
        "apt-get install -y --no-install-recommends chromium"
    )


def run_cli(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "genie_inr", *args], capture_output=True, text=True, **kwargs)


@pytest.fixture()
def viewer(tmp_path):
    model = tmp_path / "sphere.safetensors"
    # The test preset's network; 60 steps give a sphere-like level set, enough for the viewer.
    fit = run_cli(
        "fit", "sphere", "-o", str(model), "--preset", "test", "--steps", "60", "--no-progress", timeout=HANG_GUARD_S
    )
    assert fit.returncode == 0, fit.stderr
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "genie_inr",
            "view",
            str(model),
            "--port",
            "0",
            "--resolution",
            "48",
            "--num-modes",
            "3",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    watchdog = threading.Timer(HANG_GUARD_S, proc.kill)  # ends the read below if the command hangs silently
    watchdog.start()
    try:
        url, lines = None, []
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            found = re.search(r"editor ready .*: (http://\S+)", line)
            if found:
                url = found.group(1)
                break
        watchdog.cancel()
        assert url is not None, f"genie-inr view did not report its URL (exit {proc.poll()}): {''.join(lines)[-2000:]}"
        # Keep reading its output, so that the command never blocks on a full pipe.
        threading.Thread(target=proc.stdout.read, daemon=True).start()
        yield url
    finally:
        watchdog.cancel()
        proc.terminate()
        try:
            proc.wait(timeout=HANG_GUARD_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            raise


def canvas_pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.locator("canvas").first.screenshot())).convert("RGB"), dtype=float)


@pytest.fixture()
def chromium() -> str:
    """The Chromium executable, found before the viewer fixture fits a model (a skip then costs nothing)."""
    return chromium_path()


def shown_mesh_size(page) -> tuple[int, int]:
    """Return the (vertices, faces) of the mesh that the page's status reports."""
    found = re.search(r"\bmesh (\d+) vertices, (\d+) faces", page.evaluate("() => document.body.innerText"))
    assert found is not None, "the status shows no mesh line"
    return int(found.group(1)), int(found.group(2))


def drawn_canvas(page, size: tuple[int, int], since: int) -> np.ndarray:
    """Return the canvas once the page has drawn the mesh of ``size`` uploaded after ``since`` and gone quiet."""
    wait_for_drawn_mesh(page, *size, since=since, timeout=HANG_GUARD_S)
    wait_until_quiet(page, 1000, timeout=HANG_GUARD_S)
    return canvas_pixels(page)


def test_moving_a_slider_in_chromium_changes_the_displayed_mesh(chromium, viewer, tmp_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        # Every Playwright step may wait up to the hang guard; what the test waits for is the page's state.
        opened = open_editor_page(
            p, viewer, str(tmp_path / "chromium-profile"), chromium=chromium, record_frames=False, timeout=HANG_GUARD_S
        )
        try:
            page = opened.page
            before = drawn_canvas(page, shown_mesh_size(page), since=0)  # the trained shape, drawn
            mark = upload_count(page)
            slider = page.get_by_role("slider").first
            slider.focus()
            page.keyboard.press("End")  # mode 0 to its largest amplitude
            page.get_by_text("CD vs base").first.wait_for()  # shown once no newer mesh came: the status is the last
            after = drawn_canvas(page, shown_mesh_size(page), since=mark)
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / "view-browser.png"))
        finally:
            opened.close()
    assert before.shape == after.shape
    assert before.std() > 1.0  # something is drawn, not a blank canvas
    changed = np.mean(np.abs(after - before).max(axis=2) > 30)
    assert changed > 0.002, f"only {changed:.4%} of the canvas changed"


@pytest.fixture(scope="module")
def page_editor(closed_form_model, tmp_path_factory):
    """The closed-form torus/sphere model served in-process at 40^3 and open in headless Chromium."""
    from playwright.sync_api import sync_playwright

    executable = chromium_path()
    editor = ShapeEditor(Checkpoint(closed_form_model, head_names=["torus", "sphere"]), 40, 3, num_samples=4000)
    server = EditorServer(editor, port=0, root=tmp_path_factory.mktemp("editor-root"))
    with sync_playwright() as p:
        # With the timeline probe: every test below also shows that viser's worker, wrapped by it, still works.
        opened = open_editor_page(
            p,
            server.url,
            str(tmp_path_factory.mktemp("profile")),
            chromium=executable,
            timeline=True,
            timeout=HANG_GUARD_S,
        )
        try:
            yield server, opened
        finally:
            opened.close()
            server.stop()


@pytest.fixture()
def page_fresh(page_editor):
    """The page showing the trained shape, with no mesh frame on its way (each test waits for those it caused)."""
    server, opened = page_editor
    opened.frames.wait_for(opened.page, 1, timeout=HANG_GUARD_S)  # the first mesh, for the first test
    if server.editor.strokes or server.editor.stroke or np.any(server.editor.coefficients):
        count = len(opened.frames.received)
        server.reset()
        opened.frames.wait_for_mesh(opened.page, count, timeout=HANG_GUARD_S)
    return server, opened


def undo_and_wait(server, opened) -> None:
    """Undo in-process and wait for the page's mesh frame of it, so that the next test finds none on its way."""
    count = len(opened.frames.received)
    server.undo()
    opened.frames.wait_for_mesh(opened.page, count, timeout=HANG_GUARD_S)


def base_buffers(server, opened):
    """The raw buffers of the page's last mesh frame, checked to be the trained shape's."""
    from genie_inr.view.headless import mesh_buffers

    buffers = mesh_buffers(opened.frames.received[-1][1])
    V = server.editor.last_update.V.astype(np.float32).tobytes()
    assert V in buffers
    return buffers


def test_a_slider_drag_changes_the_mesh_in_the_page_and_undo_restores_it(page_fresh):
    server, opened = page_fresh
    page, frames = opened.page, opened.frames
    base = base_buffers(server, opened)
    count = len(frames.received)
    slider = page.get_by_role("slider").first
    slider.focus()
    page.keyboard.press("End")  # mode 0 to +0.05
    moved = frames.wait_for_mesh(page, count, lambda b: b != base, timeout=HANG_GUARD_S)
    assert server.editor.coefficients[0] == pytest.approx(0.05)
    page.get_by_role("button", name="Undo").click()
    restored = frames.wait_for_mesh(page, moved + 1, lambda b: b == base, timeout=HANG_GUARD_S)
    assert restored > moved and not np.any(server.editor.coefficients)


def test_a_handle_drag_changes_the_mesh_in_the_page_and_undo_restores_it(page_fresh):
    server, opened = page_fresh
    page, frames, editor = opened.page, opened.frames, server.editor
    base = base_buffers(server, opened)
    camera = next(iter(server.server.get_clients().values())).camera
    box = page.locator("canvas").first.bounding_box()
    size = (box["width"], box["height"])
    # Click the mesh vertex nearest to the camera (nothing hides it): a handle appears there.
    V = editor.last_update.V
    nearest = V[np.argmin(np.linalg.norm(V - camera.position, axis=1))]
    hit = editor.pick(camera.position, nearest - camera.position)
    assert hit is not None
    x, y = screen_point(camera, size, hit)
    page.mouse.click(box["x"] + x, box["y"] + y)
    page.get_by_text("set up in").first.wait_for()
    p0 = editor.stroke.point
    assert np.linalg.norm(p0 - hit) < 0.05  # the page's ray met the surface where the camera sees it
    # Grab the x arrow's cone and drag it 10 mouse moves along the arrow.
    a = screen_point(camera, size, p0 + [0.9 * HANDLE_SCALE, 0.0, 0.0])
    b = screen_point(camera, size, p0 + [0.9 * HANDLE_SCALE + 0.06, 0.0, 0.0])
    count = len(frames.received)
    page.mouse.move(box["x"] + a[0], box["y"] + a[1])
    page.mouse.down()
    for i in range(1, 11):
        q = a + (b - a) * i / 10
        page.mouse.move(box["x"] + q[0], box["y"] + q[1])
    page.mouse.up()
    moved = frames.wait_for_mesh(page, count, lambda buf: buf != base, timeout=HANG_GUARD_S)
    deadline = time.monotonic() + HANG_GUARD_S
    while time.monotonic() < deadline and editor.stroke.record.get("target") is None:
        page.wait_for_timeout(20)
    target = np.asarray(editor.stroke.record["target"])
    assert target[0] - p0[0] > 0.01 and abs(target[1] - p0[1]) < 1e-6 and abs(target[2] - p0[2]) < 1e-6
    assert editor.last_stroke is not None and editor.last_stroke.handle_miss < 1e-9
    page.get_by_role("button", name="Undo").click()
    frames.wait_for_mesh(page, moved + 1, lambda buf: buf == base, timeout=HANG_GUARD_S)
    assert editor.stroke is None and not editor.strokes


def wait_until_drawn(server, page, frames) -> None:
    """Wait until the page has drawn the server's last mesh: every frame that came is on the main thread and drawn."""
    server.settle(HANG_GUARD_S)
    last_batch = _settled_timeline(page, len(frames.received))["batches"][-1]
    update = server.editor.last_update
    wait_for_drawn_mesh(page, len(update.V), len(update.F), since=last_batch[2], timeout=HANG_GUARD_S)


def test_an_idle_page_does_not_redraw_and_a_change_still_draws(page_fresh):
    server, opened = page_fresh
    page = opened.page
    assert page.evaluate("() => window.__genieSkippedHeartbeats") == 1  # viser's 1 s heartbeat was not started
    wait_until_drawn(server, page, opened.frames)  # no mesh of an earlier change still on its way to the screen
    wait_until_quiet(page, 1500, timeout=HANG_GUARD_S)
    assert idle_draws(page, 3.0) == 0
    before = draw_state(page)["frames"]
    count, mark = len(opened.frames.received), upload_count(page)
    update = server.set_mode(1, 0.02)
    opened.frames.wait_for_mesh(page, count, timeout=HANG_GUARD_S)
    wait_for_drawn_mesh(page, len(update.V), len(update.F), since=mark, timeout=HANG_GUARD_S)
    assert draw_state(page)["frames"] > before  # the new mesh is drawn without the heartbeat
    undo_and_wait(server, opened)


def _settled_timeline(page, batches, timeout=HANG_GUARD_S):
    """Return :func:`page_timeline` once the page has drawn ``batches`` or more and every frame that arrived."""
    deadline = time.monotonic() + timeout
    while True:
        timeline = page_timeline(page, timeout)
        worker = timeline["worker"]
        if len(worker["arrivals"]) == len(worker["posts"]) == len(timeline["batches"]) >= batches:
            return timeline
        if time.monotonic() > deadline:
            raise TimeoutError(f"the page's mesh frames did not settle within {timeout:g} s")
        page.wait_for_timeout(10)


def test_the_page_timeline_follows_one_mesh_frame_from_the_socket_to_the_main_thread(page_fresh):
    server, opened = page_fresh
    page, frames = opened.page, opened.frames
    count = len(frames.received)
    before = _settled_timeline(page, count)  # no frame of an earlier change still on its way to the page
    server.set_mode(2, -0.02)
    i = frames.wait_for_mesh(page, count, timeout=HANG_GUARD_S)
    after = _settled_timeline(page, len(before["batches"]) + 1)
    arrivals, posts = after["worker"]["arrivals"], after["worker"]["posts"]
    n = len(before["worker"]["arrivals"])
    assert len(arrivals) == n + 1 and len(posts) == n + 1 and len(after["batches"]) == len(before["batches"]) + 1
    frame_bytes = len(frames.received[i][1])
    assert arrivals[n][1] == frame_bytes and posts[n][1] == frame_bytes  # the websocket's frame, whole
    assert posts[n][0] >= arrivals[n][0]  # decoded after it arrived (the worker's clock)
    update = server.editor.last_update
    assert after["batches"][-1][1] == 12 * len(update.V) + 12 * len(update.F)  # float32 vertices, uint32 faces
    undo_and_wait(server, opened)
