"""The viewer's collision drawing: the robot's collision shapes and the obstacles where dlsik has
them, a recording's held pairs as red closest-point segments, played back in a real browser."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from conftest import OpenPage, changed_fraction

import dlsik
from dlsik.geometry import Plane, Scene, Sphere, distance
from dlsik.geometry.shapes import Box, Capsule
from dlsik.view import export_html
from dlsik.view._content import robot_part
from dlsik.view._scene import recording_scene

Q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])  # a Panda above its table, clear of the ball
LINE = np.array([0.3, 0.0, 0.0])


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


@pytest.fixture(scope="module")
def scene(panda: dlsik.Robot) -> Scene:
    p = panda.fk(Q0)[:3, 3]
    return Scene({"ball": Sphere(p + 0.5 * LINE + np.array([0.0, 0.0, 0.02]), 0.05),
                  "table": Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])})


@pytest.fixture(scope="module")
def guarded_run(panda: dlsik.Robot, scene: Scene) -> dlsik.Recording:
    """0.6 s along a line through a ball: the collision constraints hold the hand off it."""
    T1 = panda.fk(Q0)
    T1[:3, 3] += LINE
    traj = dlsik.Trajectory.line(panda.fk(Q0), T1, 0.6)
    return dlsik.track(panda, traj, Q0, dt=1e-3, collision=dlsik.Collision(scene, min_distance=0.01))


def _matrix(flat: list[float]) -> np.ndarray:
    return np.array(flat, dtype=float).reshape(4, 4).T


def _placed(part_shape: dict, frames: np.ndarray):  # type: ignore[no-untyped-def]
    """The shape the page draws: its canonical geometry placed by frames[frame] @ offset."""
    T = frames[part_shape["frame"]] @ _matrix(part_shape["offset"])
    if part_shape["shape"] == "sphere":
        return Sphere(T[:3, 3], part_shape["radius"])
    if part_shape["shape"] == "box":
        return Box(T, part_shape["size"])
    half = 0.5 * part_shape["length"] * T[:3, 1]
    return Capsule(T[:3, 3] - half, T[:3, 3] + half, part_shape["radius"])


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_the_drawn_shapes_are_the_robot_s_own(name: str) -> None:
    robot = dlsik.load_robot(name)
    part = robot_part(robot, None, None)
    assert len(part["collision"]) == robot.collision.shapes.kinds.shape[0] > 0
    ball = Sphere([0.3, 0.2, 0.4], 0.05)
    for q in (robot.mid_configuration(), robot.mid_configuration() + 0.4):
        frames = np.concatenate([robot.base[None], robot.frames(q)])  # the page's frames: base, then robot.frames
        d = robot.distances(q, Scene({"ball": ball}))
        for link in {s["link"] for s in part["collision"]}:
            drawn = min(distance(_placed(s, frames), ball).distance for s in part["collision"] if s["link"] == link)
            assert drawn == pytest.approx(d.distance[d.pairs.index((link, "ball"))], abs=1e-6)


def test_a_tree_s_drawn_shapes_are_its_own() -> None:
    """Both arms of the dual-Panda test tree: each drawn link's distance to a ball is the model's."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
    from collision_tree_urdf import TIPS, dual_panda

    robot = dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)
    part = robot_part(robot, None, None)
    links = {s["link"] for s in part["collision"]}
    assert any(link.startswith("left_") for link in links) and any(link.startswith("right_") for link in links)
    ball = Sphere([0.3, 0.2, 0.9], 0.05)
    for q in (robot.mid_configuration(), robot.mid_configuration() + 0.3):
        frames = np.concatenate([robot.base[None], robot.frames(q)])
        d = robot.distances(q, Scene({"ball": ball}))
        for link in links:
            drawn = min(distance(_placed(s, frames), ball).distance for s in part["collision"] if s["link"] == link)
            assert drawn == pytest.approx(d.distance[d.pairs.index((link, "ball"))], abs=1e-9)


def test_obstacles_are_drawn_where_the_scene_has_them(panda: dlsik.Robot, scene: Scene) -> None:
    part = robot_part(panda, None, None, scene)
    ball, table = part["obstacles"]
    assert ball["name"] == "ball" and ball["shape"] == "sphere" and ball["radius"] == 0.05
    np.testing.assert_allclose(_matrix(ball["offset"])[:3, 3], scene.shape("ball").center, atol=1e-7)
    assert table["shape"] == "plane" and np.allclose(_matrix(table["offset"])[:3, 2], [0, 0, 1])


def test_a_recording_s_held_pairs_have_red_segments(panda: dlsik.Robot, scene: Scene,
                                                    guarded_run: dlsik.Recording) -> None:
    rec = guarded_run
    assert rec.collision_active is not None and rec.collision_active.any()
    data = recording_scene(panda, rec, name="run", eps_band=0.04, obstacles=scene)["collision"]
    assert [tuple(p) for p in data["pairs"]] == list(rec.collision_pairs) and data["missing"] == []
    np.testing.assert_allclose(np.array(data["min_distance"], dtype=float), rec.min_distance, rtol=1e-5)
    for k in np.flatnonzero(rec.collision_active.any(axis=1))[::25]:
        rows = data["segments"][k]
        held = [r for r in rows if r[6] == 1]
        assert len(held) == int(rec.collision_active[k].sum())
        for r in held:  # each segment joins two closest points: its length is the pair's distance
            assert np.linalg.norm(np.subtract(r[3:6], r[0:3])) < 0.1 + 1e-4  # within the influence distance
    own = recording_scene(panda, rec, name="run", eps_band=0.04)["collision"]
    assert own["missing"] == [] and own["segments"] == data["segments"]  # the recording carries its scene
    assert [o["name"] for o in own["obstacles"][0]] == ["ball", "table"] and len(own["obstacles"]) == 1
    bare = dataclasses.replace(rec, obstacle_names=(), obstacle_kinds=None, obstacle_rows=None)
    without = recording_scene(panda, bare, name="run", eps_band=0.04)["collision"]
    assert without["missing"] == ["ball", "table"]  # the pairs with obstacles cannot be placed without the scene
    assert "obstacles" not in without


@pytest.fixture(scope="module")
def rolling_run(panda: dlsik.Robot) -> dlsik.Recording:
    """0.4 s along a line while a ball rolls past the hand at 0.25 m/s."""
    p = panda.fk(Q0)[:3, 3]
    scene = Scene({"ball": Sphere(p + (0.15, -0.05, 0.0), 0.04)})

    def roll(t: float, s: Scene) -> None:
        pose = np.eye(4)
        pose[1, 3] = 0.25 * t
        s.move("ball", pose)

    T1 = panda.fk(Q0)
    T1[:3, 3] += (0.1, 0.0, 0.0)
    traj = dlsik.Trajectory.line(panda.fk(Q0), T1, 0.4)
    return dlsik.track(panda, traj, Q0, collision=dlsik.Collision(scene, min_distance=0.01), scene_motion=roll)


def test_a_recording_s_moving_obstacles_are_drawn_where_they_stood(panda: dlsik.Robot,
                                                                    rolling_run: dlsik.Recording) -> None:
    rec = rolling_run
    data = recording_scene(panda, rec, name="run", eps_band=0.04, max_frames=50)["collision"]
    shown = np.unique(np.linspace(0, len(rec) - 1, 50).round().astype(np.int64))
    assert len(data["obstacles"]) == len(shown) == len(data["segments"])
    for j in (0, len(shown) // 2, len(shown) - 1):
        (ball,) = data["obstacles"][j]
        centre = rec.scene_at(int(shown[j])).shape("ball").center
        np.testing.assert_allclose(_matrix(ball["offset"])[:3, 3], centre, atol=1e-7)
        closest = data["closest"][j]
        d = panda.distances(rec.q[shown[j]], rec.scene_at(int(shown[j])))
        assert closest == pytest.approx(float(d.distance.min()), abs=2e-6)


def test_the_page_plays_the_collision_fields_back(open_page: OpenPage, panda: dlsik.Robot, scene: Scene,
                                                  guarded_run: dlsik.Recording, tmp_path: Path) -> None:
    path = export_html(panda, tmp_path / "guarded.html", guarded_run, obstacles=scene)
    page = open_page.open(path.resolve().as_uri())
    counts = page.page.evaluate("[dlsikViewer.collision.shapes.length, dlsikViewer.collision.obstacles.length]")
    assert counts == [len(robot_part(panda, None, None)["collision"]), 2]
    k = int(np.flatnonzero(guarded_run.collision_active.any(axis=1))[0])
    page.move_slider(k)
    page.settle()
    held = page.page.evaluate("dlsikViewer.collision.held")
    assert held == int(guarded_run.collision_active[k].sum()) > 0
    red = page.page.evaluate("Array.from(dlsikViewer.collision.segments.geometry.attributes.color.array.slice(0, 3))")
    assert red == pytest.approx([0.9, 0.05, 0.05], abs=1e-6)
    note = page.page.locator("#dlsik-collision-note").text_content()
    assert note.startswith(f"min distance {guarded_run.min_distance[k] * 1e3:.1f} mm") and "held" in note
    shown = page.scene_pixels()
    page.page.locator("#dlsik-collision").uncheck()
    hidden = page.scene_pixels()
    assert changed_fraction(shown, hidden) > 0.002, "the shapes and obstacles are not drawn"
    free = int(np.flatnonzero(~guarded_run.collision_active.any(axis=1))[0])
    page.page.locator("#dlsik-collision").check()
    page.move_slider(free)
    page.settle()
    assert page.page.evaluate("dlsikViewer.collision.held") == 0
    assert page.errors == []


def test_the_page_moves_a_recording_s_obstacles(open_page: OpenPage, panda: dlsik.Robot,
                                                rolling_run: dlsik.Recording, tmp_path: Path) -> None:
    path = export_html(panda, tmp_path / "rolling.html", rolling_run)
    page = open_page.open(path.resolve().as_uri())
    where = "Array.from(dlsikViewer.collision.run[0].matrix.elements.slice(12, 15))"
    frames = page.page.evaluate("dlsikViewer.state.scene.frames.length")
    centres = []
    for j in (0, frames - 1):
        page.move_slider(j)
        page.settle()
        assert page.page.evaluate("[dlsikViewer.collision.run.length, dlsikViewer.collision.obstacles.length]") == [1, 0]
        centres.append(page.page.evaluate(where))
    np.testing.assert_allclose(centres[0], rolling_run.scene_at(0).shape("ball").center, atol=1e-6)
    np.testing.assert_allclose(centres[1], rolling_run.scene_at(-1).shape("ball").center, atol=1e-6)
    assert centres[1][1] - centres[0][1] > 0.09  # 0.25 m/s for 0.4 s
    assert page.errors == []


def test_dlsik_view_draws_an_obstacle_file(tmp_path: Path) -> None:
    import json

    from click.testing import CliRunner

    from dlsik.cli import main

    cell = tmp_path / "cell.yaml"
    cell.write_text("obstacles:\n  ball: {type: sphere, center: [0.4, 0.0, 0.4], radius: 0.05}\n"
                    "  table: {type: plane, point: [0, 0, 0], normal: [0, 0, 1]}\n")
    out = tmp_path / "cell.html"
    res = CliRunner().invoke(main, ["view", "panda", "--obstacles", str(cell), "--export", str(out)])
    assert res.exit_code == 0, res.output
    page = out.read_text(encoding="utf-8")
    data = json.loads(page.split("window.DLSIK = ", 1)[1].split(";</script>", 1)[0])
    assert [o["name"] for o in data["robot"]["obstacles"]] == ["ball", "table"]
    assert data["runs"][0]["scene"]["collision"]["closest"][0] is not None  # the closest pair's segment
    cell.write_text("obstacles:\n  ball: {type: sphere, center: [0.4, 0.0], radius: 0.05}\n")
    bad = CliRunner().invoke(main, ["view", "panda", "--obstacles", str(cell), "--export", str(out)])
    assert bad.exit_code == 2 and "cell.yaml:2: obstacles.ball.center: expected a list of 3 numbers" in bad.output
