"""The viewer in a real (headless) browser: it draws the arm, the slider moves it, nothing errs.

Checks read the 3D canvas's pixels: "not blank" is a spread of colours (not a uniform fill)
plus the arm itself covering part of the picture (pixels that change when the arm is hidden);
"the slider moves the arm" is a share of changed pixels between two slider positions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from conftest import OpenPage, changed_fraction, dilate

import dlsik
from dlsik.view import export_folder, export_html, view, view_folder

ARM_SHARE = 0.005  # the arm covers at least this share of the canvas
MOVED_SHARE = 0.002  # moving the slider changes at least this share of it


def _without_robot(page: OpenPage) -> np.ndarray:
    """The canvas with everything dlsik drew hidden (background, grid and axes only)."""
    page.page.evaluate("dlsikViewer.viewer.set_property(['dlsik'], 'visible', false); dlsikViewer.viewer.set_dirty()")
    hidden = page.scene_pixels()
    page.page.evaluate("dlsikViewer.viewer.set_property(['dlsik'], 'visible', true); dlsikViewer.viewer.set_dirty()")
    return hidden


def _outline(pixels: np.ndarray, hidden: np.ndarray) -> np.ndarray:
    """Mask (H, W) of the pixels covered by what dlsik drew."""
    return np.abs(pixels - hidden).max(axis=2) > 24


def _check_draws_and_moves(page: OpenPage, to: int) -> None:
    """The canvas shows the arm at sample 0, and moving the slider to sample ``to`` moves it.

    Moving is judged on the outline of what is drawn, not only on changed pixels, so that a
    change of the arm's colour alone (sigma_min changes along the run) does not count: some
    pixels must be covered now that were more than a few pixels away from the old outline.
    """
    start = page.scene_pixels()
    assert start.std() > 5.0, "the canvas is blank (one colour)"
    hidden = _without_robot(page)
    before = _outline(start, hidden)
    assert before.mean() > ARM_SHARE, "the arm is not drawn"
    page.move_slider(to)
    middle = page.scene_pixels()
    assert page.page.evaluate("dlsikViewer.state.k") == to
    assert changed_fraction(start, middle) > MOVED_SHARE, "moving the slider did not change the picture"
    after = _outline(middle, hidden)
    moved = (after & ~dilate(before, 4)) | (before & ~dilate(after, 4))
    assert moved.mean() > MOVED_SHARE, "moving the slider did not move the arm"
    assert page.errors == []


def test_served_page_draws_the_run_and_the_slider_moves_it(open_page: OpenPage, irb2000: dlsik.Robot,
                                                            wrist_run: dlsik.Recording) -> None:
    with view(irb2000, wrist_run, port=0) as handle:
        assert handle.url.startswith("http://127.0.0.1:")
        open_page.open(handle.url)
        last = int(open_page.page.locator("#dlsik-time").get_attribute("max"))
        assert last == len(wrist_run) - 1
        _check_draws_and_moves(open_page, last // 2)
    assert handle.closed


def test_exported_page_opens_from_a_file_url(open_page: OpenPage, irb2000: dlsik.Robot,
                                             wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    path = export_html(irb2000, tmp_path / "run.html", wrist_run)
    open_page.open(path.resolve().as_uri())
    _check_draws_and_moves(open_page, len(wrist_run) // 2)


def test_the_arm_turns_red_at_the_singularity(open_page: OpenPage, irb2000: dlsik.Robot,
                                             wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    path = export_html(irb2000, tmp_path / "run.html", wrist_run)
    open_page.open(path.resolve().as_uri())
    k = int(np.argmin(wrist_run.sigma_min))
    open_page.move_slider(k)
    gauge = open_page.page.locator("#dlsik-gauge .dlsik-gauge-text").inner_text()
    assert "inside the damping band" in gauge
    pixels = open_page.scene_pixels()
    red = (pixels[..., 0] > 150) & (pixels[..., 1] < 90) & (pixels[..., 2] < 90)
    assert red.mean() > ARM_SHARE / 2
    open_page.move_slider(0)
    assert "outside the band" in open_page.page.locator("#dlsik-gauge .dlsik-gauge-text").inner_text()
    pixels = open_page.scene_pixels()
    red = (pixels[..., 0] > 150) & (pixels[..., 1] < 90) & (pixels[..., 2] < 90)
    assert red.mean() < ARM_SHARE / 10
    assert open_page.errors == []


def test_ik_batch_targets_are_coloured_by_success(open_page: OpenPage, irb2000: dlsik.Robot, tmp_path: Path) -> None:
    reachable = irb2000.fk(irb2000.random_configurations(3, seed=3))
    unreachable = reachable[:1].copy()
    unreachable[0, :3, 3] = (0.0, 0.0, 8.0)  # far beyond the arm's reach
    targets = np.concatenate([reachable, unreachable])
    batch = dlsik.solve_ik_batch(irb2000, targets)
    assert batch.success.tolist() == [True, True, True, False]
    path = export_html(irb2000, tmp_path / "ik.html", ik=batch, targets=targets)
    open_page.open(path.resolve().as_uri())
    colours = open_page.page.evaluate(
        "dlsikViewer.state.targets.children.filter(o => o.type === 'Mesh').map(o => o.material.color.toArray())")
    dominant = ["green" if g > 2 * r else "red" if r > 2 * g else "other" for r, g, _ in colours]
    assert dominant == ["green", "green", "green", "red"]
    assert open_page.errors == []


def test_run_selector_fetches_another_run_from_the_server(open_page: OpenPage, irb2000: dlsik.Robot,
                                                          wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    wrist_run.save(tmp_path / "a__dls.npz")
    stopped = dlsik.Trajectory.line(irb2000.fk(wrist_run.q[0]), irb2000.fk(wrist_run.q[0]), 0.05)
    dlsik.track(irb2000, stopped, wrist_run.q[-1], dt=1e-3).save(tmp_path / "b__still.npz")
    with view_folder(irb2000, tmp_path, port=0) as handle:
        open_page.open(handle.url)
        first = open_page.scene_pixels()
        open_page.page.locator("#dlsik-run").select_option(label="b__still")
        open_page.page.wait_for_function("dlsikViewer.state.scene.name === 'b__still'")
        second = open_page.scene_pixels()
        assert changed_fraction(first, second) > MOVED_SHARE
        assert open_page.errors == []
    export = export_folder(None, tmp_path, tmp_path / "runs.html")
    assert export.read_text(encoding="utf-8").count('"kind":"recording"') == 2


def test_urdf_meshes_are_drawn_and_move(open_page: OpenPage, mesh_urdf: Path, tmp_path: Path) -> None:
    meshes = mesh_urdf.parents[1] / "meshes"
    (meshes / "missing.stl").write_bytes((meshes / "cube.stl").read_bytes())
    robot = dlsik.Robot.from_urdf(mesh_urdf, tip="tool")
    q = np.array([[0.0, 0.0], [1.2, -0.8]])
    path = export_html(robot, tmp_path / "urdf.html", q=q)
    open_page.open(path.resolve().as_uri())
    drawn = open_page.page.evaluate("dlsikViewer.viewer.scene_tree.find(['dlsik', 'robot']).object.children.length")
    assert drawn == 4  # three cubes and the tool's box
    _check_draws_and_moves(open_page, 1)


def test_play_advances_and_pause_holds(open_page: OpenPage, irb2000: dlsik.Robot, wrist_run: dlsik.Recording,
                                       tmp_path: Path) -> None:
    path = export_html(irb2000, tmp_path / "run.html", wrist_run)
    open_page.open(path.resolve().as_uri())
    open_page.page.locator("#dlsik-speed").select_option("0.25")
    open_page.page.locator("#dlsik-play").click()
    open_page.page.wait_for_function("dlsikViewer.state.k > 10", timeout=15_000)
    open_page.page.locator("#dlsik-play").click()
    assert open_page.page.locator("#dlsik-play").inner_text() == "play"
    held = open_page.page.evaluate("dlsikViewer.state.k")
    open_page.page.wait_for_timeout(300)
    assert open_page.page.evaluate("dlsikViewer.state.k") == held
    assert open_page.errors == []


def test_the_tip_ellipsoid_is_drawn_on_demand(open_page: OpenPage, irb2000: dlsik.Robot, tmp_path: Path) -> None:
    path = export_html(irb2000, tmp_path / "pose.html")
    open_page.open(path.resolve().as_uri())
    without = open_page.scene_pixels()
    open_page.page.locator("#dlsik-ellipsoid").check()
    with_ellipsoid = open_page.scene_pixels()
    assert changed_fraction(without, with_ellipsoid) > 10 * MOVED_SHARE
    open_page.page.locator("#dlsik-ellipsoid").uncheck()
    assert changed_fraction(without, open_page.scene_pixels()) < MOVED_SHARE / 10
    assert open_page.errors == []


def test_a_click_on_a_panel_seeks_to_its_time(open_page: OpenPage, irb2000: dlsik.Robot,
                                              wrist_run: dlsik.Recording, tmp_path: Path) -> None:
    path = export_html(irb2000, tmp_path / "run.html", wrist_run)
    open_page.open(path.resolve().as_uri())
    plot = open_page.page.locator("#dlsik-panels canvas").first
    box = plot.bounding_box()
    # the time axis spans x = 40 .. width - 8 of the 360-wide canvas: its middle is at 196
    plot.click(position={"x": 196 * box["width"] / 360, "y": box["height"] / 2})
    k = open_page.page.evaluate("dlsikViewer.state.k")
    assert abs(k - (len(wrist_run) - 1) / 2) <= 3
    assert open_page.page.locator("#dlsik-time").input_value() == str(k)
    assert open_page.errors == []
