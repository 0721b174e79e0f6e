"""Collision-free maps of one tip of a tree: ``dlsik.reach.compute(tree, ..., collision=...)`` and
``dlsik reach --obstacles`` on a tree count only solutions clear of collision, the answers of
``solve_ik_batch(tree, {tip: targets}, collision=...)`` (the dual-Panda test tree with a
capsule per arm link)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from collision_tree_urdf import TIPS, dual_panda

import dlsik
from dlsik import geometry as g
from dlsik.reach import compute
from dlsik.reach.block import start_configurations

LEFT, RIGHT = TIPS
BOUNDS = np.array([[0.25, 1.25], [0.25, 1.0], [0.5, 1.0]])
SMALL = {"resolution": 0.25, "bounds": BOUNDS, "task": "position", "attempts": 2, "seed": 1}
CENTRE, RADIUS = np.array([0.625, 0.625, 0.75]), 0.2  # holds two voxel centres of the map


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


@pytest.fixture(scope="module")
def ball() -> dlsik.Collision:
    return dlsik.Collision(dlsik.Scene({"ball": g.Sphere(CENTRE, RADIUS)}), min_distance=0.01)


@pytest.fixture(scope="module")
def maps(tree: dlsik.Robot, ball: dlsik.Collision):  # type: ignore[no-untyped-def]
    return compute(tree, **SMALL), compute(tree, **SMALL, collision=ball)


def _centres(m) -> np.ndarray:  # type: ignore[no-untyped-def]
    X, Y, Z = np.meshgrid(m.x, m.y, m.z, indexing="ij")
    return np.stack([X, Y, Z], axis=-1)


def test_a_ball_leaves_fewer_voxels_reached_and_none_inside_it(maps) -> None:  # type: ignore[no-untyped-def]
    plain, free = maps
    a, b = plain.solutions > 0, free.solutions > 0
    assert b.sum() < a.sum() and not (b & ~a).any()
    inside = np.linalg.norm(_centres(free) - CENTRE, axis=-1) < RADIUS
    assert a[inside].any() and not b[inside].any()  # without the check the hand is put inside the ball
    assert free.attrs["collision"]["enabled"] and not plain.attrs["collision"]["enabled"]


def test_the_map_holds_the_batch_solver_s_collision_free_answers(tree: dlsik.Robot, ball: dlsik.Collision,
                                                                 maps) -> None:  # type: ignore[no-untyped-def]
    free = maps[1]
    P = _centres(free).reshape(-1, 3)
    T = np.repeat(np.eye(4)[None], P.shape[0], axis=0)
    T[:, :3, 3] = P
    nx, ny, nz = free.x.size, free.y.size, free.z.size
    I, J, K = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    ids = ((I.ravel() * ny + J.ravel()) * nz + K.ravel()).astype(np.uint64)
    solver = {k: v for k, v in free.settings.solver.items() if k != "weights"}
    res = dlsik.solve_ik_batch(tree, {LEFT: T}, start_configurations(tree, ids, free.settings.seed),
                               weights={LEFT: np.array(free.settings.weights)}, collision=ball, **solver)
    np.testing.assert_array_equal(free.reached[..., 0], res.success.reshape(nx, ny, nz))
    assert np.all(res.min_distance[res.success] >= 0.01)


def test_cli_reach_with_obstacles_on_a_tree_counts_free_solutions(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from dlsik.cli import main

    urdf = tmp_path / "dual.urdf"
    urdf.write_text(dual_panda())
    scene = tmp_path / "ball.json"
    scene.write_text(json.dumps({"obstacles": {"ball": {"type": "sphere", "center": CENTRE.tolist(), "radius": RADIUS}}}))
    base = ["reach", "--urdf", str(urdf), "--tip", LEFT, "--tip", RIGHT, "--task", "position", "--resolution", "0.25",
            "--bounds", *map(str, BOUNDS.ravel()), "--attempts", "2", "--seed", "1", "--no-figures", "--no-progress"]
    counts = []
    for extra, out in (([], "a"), (["--obstacles", str(scene)], "b")):
        result = CliRunner().invoke(main, [*base, *extra, "--out", str(tmp_path / out)])
        assert result.exit_code == 0, result.output
        summary = json.loads((tmp_path / out / "summary.json").read_text())
        counts.append(summary)
    assert counts[1]["collision"]["enabled"] and counts[1]["collision"]["scene"]["obstacles"]["ball"]["radius"] == RADIUS
    assert not counts[0]["collision"]["enabled"]
    assert counts[1]["voxels_reached"] < counts[0]["voxels_reached"]
