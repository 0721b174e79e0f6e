"""Fixtures of the viewer's tests: a short recorded run, and a headless Chromium driven by Playwright.

The browser is Debian's Chromium (``make browser`` installs it); where it is missing the
browser tests skip and say so. It is started once per session with a fresh profile, no
network services of its own and bounded timeouts, and always closed.
"""

from __future__ import annotations

import io
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import dlsik

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
TIMEOUT_MS = 30_000


@pytest.fixture(scope="session")
def irb2000() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


@pytest.fixture(scope="session")
def wrist_run(irb2000: dlsik.Robot) -> dlsik.Recording:
    """0.3 s of tracking a line across the IRb2000's wrist singularity (q5 from 0.15 to -0.15 rad)."""
    q0 = irb2000.configuration("wrist_singular").copy()
    q0[4] += 0.15
    q1 = q0.copy()
    q1[4] -= 0.3
    q1[0] += 0.3
    traj = dlsik.Trajectory.line(irb2000.fk(q0), irb2000.fk(q1), 0.3)
    return dlsik.track(irb2000, traj, q0, dt=1e-3)


@pytest.fixture(scope="session")
def browser_context() -> Iterator[Any]:
    if not CHROMIUM.is_file():
        pytest.skip(f"no Chromium at {CHROMIUM}: run `make browser` (apt-get install chromium) for the browser tests")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install -e '.[test]')")
    profile = tempfile.mkdtemp(prefix="dlsik-chromium-")
    with sync_api.sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1100, "height": 700}, timeout=TIMEOUT_MS,
        )
        context.set_default_timeout(TIMEOUT_MS)
        try:
            yield context
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)


class OpenPage:
    """A viewer page in the browser with the console errors it logged."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.errors: list[str] = []
        page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda exc: self.errors.append(f"page error: {exc}"))

    def open(self, url: str) -> OpenPage:
        self.page.goto(url)
        self.page.wait_for_function("window.dlsikViewer !== undefined && window.dlsikViewer.state.scene !== null")
        return self

    def settle(self) -> None:
        """Wait two animation frames, so the last change has been drawn."""
        self.page.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def scene_pixels(self) -> np.ndarray:
        """The 3D canvas as an RGB array (H, W, 3)."""
        from PIL import Image

        self.settle()
        png = self.page.locator("#dlsik-scene canvas").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)

    def move_slider(self, value: int) -> None:
        self.page.locator("#dlsik-time").fill(str(value))


@pytest.fixture()
def open_page(browser_context: Any) -> Iterator[OpenPage]:
    page = browser_context.new_page()
    try:
        yield OpenPage(page)
    finally:
        page.close()


def changed_fraction(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> float:
    """Share of the pixels whose colour differs by more than ``threshold`` in some channel."""
    return float(np.mean(np.abs(a - b).max(axis=2) > threshold))
