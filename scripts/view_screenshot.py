"""Take the README's screenshots of ``genie-inr view`` on the bundled bunny, in headless Chromium.

    python scripts/view_screenshot.py [-o docs/view-bunny.png] [--resolution 128]
    python scripts/view_screenshot.py --drag [-o docs/view-bunny-drag.png] [--resolution 128]

Starts the editor in-process and opens it with Playwright and the system Chromium. Without ``--drag`` it
moves mode 1's slider a few steps and saves the page. With ``--drag`` it clicks just below the tip of an
ear (a handle appears), grabs the handle's y arrow and drags it up by 0.15, and saves the page while the
mouse button is still down (mid-drag: the ear follows the handle; the status shows the handle miss, the
leakage, the volume change and eta).
"""

from __future__ import annotations

import argparse
import tempfile

import numpy as np

from genie_inr.checkpoint import bundled_checkpoint, load_checkpoint
from genie_inr.view import EditorServer, ShapeEditor
from genie_inr.view.headless import CHROMIUM, open_editor_page, screen_point, wait_until_quiet
from genie_inr.view.server import HANDLE_SCALE


def slider_screenshot(page, output: str) -> None:
    """Move mode 1's slider 15 steps and save the page."""
    slider = page.get_by_role("slider").nth(1)
    slider.focus()
    for _ in range(15):
        page.keyboard.press("ArrowRight")
    page.get_by_text("CD vs base").first.wait_for(timeout=120_000)
    page.wait_for_timeout(3000)
    page.screenshot(path=output)


def drag_screenshot(server: EditorServer, opened, output: str, moves: int = 12) -> None:
    """Click an ear's tip, drag the handle's y arrow up, save the page mid-drag."""
    page, editor = opened.page, server.editor
    notice = page.locator(".mantine-Notification-closeButton")
    if notice.count():
        notice.first.click()  # the "software WebGL" notice
    page.get_by_text("Modes (SDF units)").first.click()  # fold the sliders: the drag controls show
    camera = next(iter(server.server.get_clients().values())).camera
    canvas = page.locator("canvas").first.bounding_box()
    size = (canvas["width"], canvas["height"])
    V = editor.last_update.V
    # The highest vertex near x = 0.15, |z| < 0.2 (an ear's tip), clicked 4 pixels below it.
    ear = V[(np.abs(V[:, 0] - 0.15) < 0.1) & (np.abs(V[:, 2]) < 0.2)]
    top = ear[np.argmax(ear[:, 1])]
    x, y = screen_point(camera, size, top) + [0.0, 4.0]
    page.mouse.click(canvas["x"] + x, canvas["y"] + y)
    page.get_by_text("set up in").first.wait_for(timeout=120_000)
    wait_until_quiet(page, 1000)
    p0 = editor.stroke.point
    a = screen_point(camera, size, p0 + [0.0, 0.9 * HANDLE_SCALE, 0.0])
    b = screen_point(camera, size, p0 + [0.0, 0.9 * HANDLE_SCALE + 0.15, 0.0])
    page.mouse.move(canvas["x"] + a[0], canvas["y"] + a[1])
    page.mouse.down()
    for i in range(1, moves + 1):
        q = a + (b - a) * i / moves
        page.mouse.move(canvas["x"] + q[0], canvas["y"] + q[1])
        page.wait_for_timeout(100)
    count = len(opened.frames.received)
    opened.frames.wait_for_mesh(page, count - 1)
    page.get_by_text("handle miss").first.wait_for(timeout=120_000)
    wait_until_quiet(page, 1500)
    page.screenshot(path=output)
    page.mouse.up()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default=None)
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--drag", action="store_true", help="a handle drag, saved mid-drag")
    parser.add_argument("--chromium", default=CHROMIUM)
    args = parser.parse_args()
    output = args.output or ("docs/view-bunny-drag.png" if args.drag else "docs/view-bunny.png")
    from playwright.sync_api import sync_playwright

    server = EditorServer(ShapeEditor(load_checkpoint(bundled_checkpoint("bunny")), args.resolution), port=0)
    try:
        with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
            opened = open_editor_page(p, server.url, profile, viewport=(1280, 760), chromium=args.chromium)
            if args.drag:
                drag_screenshot(server, opened, output)
            else:
                slider_screenshot(opened.page, output)
            opened.close()
    finally:
        server.stop()
    print(f"wrote {output}")


if __name__ == "__main__":
    main()
