"""In a real (headless) browser: the camera frames the robot, a reach map around the arm does
not hide it, and a plot of one sample still reads two different values at its ends."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import OpenPage, changed_fraction

import dlsik
from dlsik import reach
from dlsik.view import export_html

# where the joint origins of the first sample land on the canvas, in normalised device
# coordinates ([-1, 1] across the canvas), with the camera's own projection
PROJECTED = """() => {
  const v = window.dlsikViewer.viewer, THREE = MeshCat.THREE, f = window.dlsikViewer.state.scene.frames[0];
  v.camera.updateMatrixWorld();
  return f.map(m => new THREE.Vector3(m[12], m[14], -m[13]).project(v.camera).toArray());
}"""


@pytest.fixture(scope="module")
def ur5_map() -> reach.ReachMap:
    return reach.compute(dlsik.load_robot("ur5"), resolution=0.12, task="position", orientations=1)


def _hide_arm(open_page: OpenPage, hidden: bool) -> None:
    open_page.page.evaluate(f"""() => {{ const v = window.dlsikViewer.viewer;
      v.set_property(["dlsik", "arm"], "visible", {str(not hidden).lower()}); v.set_dirty(); }}""")


def test_the_camera_frames_the_robot_beside_its_map(open_page: OpenPage, tmp_path: Path,
                                                    ur5_map: reach.ReachMap) -> None:
    path = export_html(dlsik.load_robot("ur5"), tmp_path / "map.html", reach=ur5_map)
    open_page.open(path.resolve().as_uri())
    open_page.settle()
    ndc = np.array(open_page.page.evaluate(PROJECTED))[:, :2]
    assert np.all(np.abs(ndc) < 0.85), f"a joint of the arm is outside the view: {ndc.round(2).tolist()}"  # the pane clips the canvas's bottom
    span = ndc.max(axis=0) - ndc.min(axis=0)
    assert span.max() > 0.7, f"the arm fills only {span.max() / 2:.0%} of the view across"  # 21 % with the camera aimed at the base
    centre = np.array(open_page.page.evaluate("window.dlsikViewer.state.framed.centre"))
    frames = np.array(open_page.page.evaluate("window.dlsikViewer.state.scene.frames"))[..., 12:15].reshape(-1, 3)
    np.testing.assert_allclose(centre, 0.5 * (frames.min(axis=0) + frames.max(axis=0)), atol=1e-9)
    target = open_page.page.evaluate("window.dlsikViewer.viewer.controls.target.toArray()")
    np.testing.assert_allclose(target, [centre[0], centre[2], -centre[1]], atol=1e-9)  # orbits the robot
    assert open_page.errors == []


def test_the_map_does_not_hide_the_arm(open_page: OpenPage, tmp_path: Path, ur5_map: reach.ReachMap) -> None:
    path = export_html(dlsik.load_robot("ur5"), tmp_path / "map.html", reach=ur5_map)
    open_page.open(path.resolve().as_uri())
    open_page.page.locator("#dlsik-map").select_option("off")
    alone = open_page.scene_pixels()
    _hide_arm(open_page, True)
    empty = open_page.scene_pixels()
    arm = np.abs(alone - empty).max(axis=2) > 24  # the arm's pixels without the map
    assert arm.mean() > 0.01, "the arm is not drawn"
    open_page.page.locator("#dlsik-map").select_option("reachability")
    cloud = open_page.scene_pixels()
    _hide_arm(open_page, False)
    both = open_page.scene_pixels()
    assert changed_fraction(cloud, empty) > 0.01, "the map is not drawn"
    seen = float(np.mean(np.abs(both - cloud).max(axis=2)[arm] > 24))
    assert seen > 0.5, f"only {seen:.0%} of the arm shows through the map"
    assert open_page.errors == []


def test_a_single_pose_plot_reads_different_values_at_its_ends(open_page: OpenPage, tmp_path: Path) -> None:
    ur5 = dlsik.load_robot("ur5")
    path = export_html(ur5, tmp_path / "pose.html", eps_band=0.2)  # sigma_min 0.225 and eps in one decade
    open_page.open(path.resolve().as_uri())
    plots = open_page.page.evaluate("""() => window.dlsikViewer.state.panels.plots.map(p =>
      ({labels: p.labels(), lo: p.lo, hi: p.hi, log: !!p.options.log}))""")
    assert plots, "no plot"
    for plot in plots:
        top, bottom = plot["labels"]
        assert top != bottom, f"both ends of a plot read {top}"
    sigma = float(np.linalg.svd(ur5.jacobian(ur5.configuration("home")), compute_uv=False)[-1])
    assert plots[0]["log"] and plots[0]["lo"] < np.log10(sigma) < plots[0]["hi"]
    assert open_page.errors == []
