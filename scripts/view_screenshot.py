"""Take the README's screenshot of ``genie-inr view`` on the bundled bunny, in headless Chromium.

    python scripts/view_screenshot.py [-o docs/view-bunny.png] [--resolution 128]

Starts the editor in-process, opens it with Playwright and the system Chromium, moves mode 1's
slider a few steps and saves the page.
"""

from __future__ import annotations

import argparse
import tempfile

from genie_inr.checkpoint import bundled_bunny_checkpoint, load_checkpoint
from genie_inr.view import EditorServer, ShapeEditor

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--enable-unsafe-swiftshader",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default="docs/view-bunny.png")
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    server = EditorServer(ShapeEditor(load_checkpoint(bundled_bunny_checkpoint()), args.resolution), port=0)
    try:
        with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
            context = p.chromium.launch_persistent_context(
                profile,
                executable_path=args.chromium,
                headless=True,
                args=FLAGS,
                viewport={"width": 1280, "height": 760},
            )
            page = context.new_page()
            page.goto(server.url)
            page.get_by_text("re-mesh").first.wait_for(timeout=120_000)
            slider = page.get_by_role("slider").nth(1)
            slider.focus()
            for _ in range(15):
                page.keyboard.press("ArrowRight")
            page.get_by_text("CD vs base").first.wait_for(timeout=120_000)
            page.wait_for_timeout(3000)
            page.screenshot(path=args.output)
            context.close()
    finally:
        server.stop()
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
