"""A real browser drives ``genie-inr view``: Playwright with the system Chromium, no browser download.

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
import time
from pathlib import Path

import numpy as np
import pytest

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
ARTIFACTS = Path(os.environ.get("GENIE_INR_TEST_ARTIFACTS", "test-artifacts"))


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
    fit = run_cli("fit", "sphere", "-o", str(model), "--preset", "test", "--steps", "60", "--no-progress", timeout=300)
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
    try:
        url = None
        deadline = time.monotonic() + 90
        assert proc.stdout is not None
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            found = re.search(r"editor ready .*: (http://\S+)", line)
            if found:
                url = found.group(1)
                break
        assert url is not None, f"genie-inr view did not report its URL (exit {proc.poll()})"
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def canvas_pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.locator("canvas").first.screenshot())).convert("RGB"), dtype=float)


@pytest.fixture()
def chromium() -> str:
    """The Chromium executable, found before the viewer fixture fits a model (a skip then costs nothing)."""
    return chromium_path()


def test_moving_a_slider_in_chromium_changes_the_displayed_mesh(chromium, viewer, tmp_path):
    executable = chromium
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),  # a fresh --user-data-dir
            executable_path=executable,
            headless=True,
            args=CHROMIUM_FLAGS,
            viewport={"width": 1100, "height": 700},
        )
        try:
            page = context.new_page()
            page.goto(viewer)
            page.get_by_text("re-mesh").first.wait_for(timeout=60_000)
            slider = page.get_by_role("slider").first
            slider.wait_for(timeout=30_000)
            page.wait_for_timeout(1500)  # let the first frames of the mesh settle
            before = canvas_pixels(page)
            slider.focus()
            page.keyboard.press("End")  # mode 0 to its largest amplitude
            page.get_by_text("CD vs base").first.wait_for(timeout=60_000)
            page.wait_for_timeout(1500)
            after = canvas_pixels(page)
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / "view-browser.png"))
        finally:
            context.close()
    assert before.shape == after.shape
    assert before.std() > 1.0  # something is drawn, not a blank canvas
    changed = np.mean(np.abs(after - before).max(axis=2) > 30)
    assert changed > 0.002, f"only {changed:.4%} of the canvas changed"
