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
        """The 3D view, as shown (the canvas clipped to its pane), as an RGB array (H, W, 3)."""
        from PIL import Image

        self.settle()
        png = self.page.locator("#dlsik-scene-wrap").screenshot()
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


def dilate(mask: np.ndarray, radius: int) -> np.ndarray:
    """``mask`` (H, W) grown by ``radius`` pixels (a square neighbourhood)."""
    out = mask.copy()
    for _ in range(radius):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def changed_fraction(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> float:
    """Share of the pixels whose colour differs by more than ``threshold`` in some channel."""
    return float(np.mean(np.abs(a - b).max(axis=2) > threshold))


def _binary_stl(path: Path, size: float) -> None:
    """A cube of edge ``size`` [m] centred at the origin, as a binary STL file (12 triangles)."""
    h = size / 2
    corners = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)], dtype=np.float32)
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.zeros(len(faces), dtype=record)
    for i, f in enumerate(faces):
        data["v"][i] = corners[list(f)]
    path.write_bytes(b"dlsik test cube".ljust(80, b" ") + np.uint32(len(faces)).tobytes() + data.tobytes())


@pytest.fixture()
def mesh_urdf(tmp_path: Path) -> Path:
    """A 2-joint arm whose links carry STL meshes through package:// URIs, one of them missing.

    Layout: tmp/demo_pkg/urdf/arm.urdf and tmp/demo_pkg/meshes/cube.stl; link_2 names
    ``missing.stl``; the tool (a fixed child of link_2) is a box.
    """
    pkg = tmp_path / "demo_pkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    _binary_stl(pkg / "meshes" / "cube.stl", 0.2)
    mesh = '<visual><geometry><mesh filename="package://demo_pkg/meshes/{0}"/></geometry></visual>'
    text = f"""<robot name="demo_arm">
  <link name="base">{mesh.format("cube.stl")}</link>
  <link name="link_1">{mesh.format("cube.stl")}</link>
  <link name="link_2">{mesh.format("missing.stl")}</link>
  <link name="tool"><visual><origin xyz="0 0 0.05"/><geometry><box size="0.05 0.05 0.1"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link_1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link_1"/><child link="link_2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="2" effort="1"/></joint>
  <joint name="fix" type="fixed"><parent link="link_2"/><child link="tool"/><origin xyz="0.4 0 0"/></joint>
</robot>"""
    path = pkg / "urdf" / "arm.urdf"
    path.write_text(text, encoding="utf-8")
    return path
