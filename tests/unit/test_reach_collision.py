"""Collision-free maps: ``dlsik.reach.compute(..., collision=...)`` counts only solutions clear
of collision, the same answers on every engine and as ``solve_ik_batch(..., collision=...)``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik import reach
from dlsik.geometry import Plane, Scene, Sphere
from dlsik.ik._compiled import batch_arguments
from dlsik.reach import _collide
from dlsik.reach.block import block_targets, solve_block, start_configurations
from dlsik.reach.compute import _rotations
from dlsik.reach.engines import run_local
from dlsik.reach.grid import make_grid
from dlsik.reach.settings import make_settings

SMALL = {"resolution": 0.25, "task": "position", "attempts": 4, "chunk": 3}
D_MIN = 0.01


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


def _table(z: float = -0.03) -> Scene:
    # below the UR5's shoulder (its capsule clears z = -0.03 by 22 mm at the mid configuration)
    return Scene({"table": Plane([0.0, 0.0, z], [0.0, 0.0, 1.0])})


@pytest.fixture(scope="module")
def table() -> dlsik.Collision:
    return dlsik.Collision(_table(), min_distance=D_MIN)


@pytest.fixture(scope="module")
def free_map(ur5: dlsik.Robot, table: dlsik.Collision) -> reach.ReachMap:
    return reach.compute(ur5, collision=table, **SMALL)


@pytest.fixture(scope="module")
def plain_map(ur5: dlsik.Robot) -> reach.ReachMap:
    return reach.compute(ur5, **SMALL)


def test_a_table_leaves_fewer_voxels_reached(free_map: reach.ReachMap, plain_map: reach.ReachMap) -> None:
    free, plain = free_map.solutions > 0, plain_map.solutions > 0
    assert free.sum() < plain.sum()
    assert not (free & ~plain).any()  # a voxel reached only with collision is never gained
    below = free_map.z < -0.03 - D_MIN  # every tip position under the table is in it
    assert plain[:, :, below].any() and not free[:, :, below].any()


def _grid(m: reach.ReachMap) -> Any:
    s = m.settings
    return make_grid(None, s.resolution, s.chunk, plane=None, orientations=1, origin=np.array(m.attrs["grid"]["origin"]),
                     reach=m.attrs["grid"]["reach"], memory_limit=2**30)


def test_every_solution_kept_is_clear_of_collision(ur5: dlsik.Robot, table: dlsik.Collision,
                                                   free_map: reach.ReachMap) -> None:
    s = free_map.settings
    grid = _grid(free_map)
    R = _rotations(s)
    check = _collide.free_check_of(ur5, s.collision)
    head = batch_arguments(ur5, **s.solver).head()
    kept, dropped = 0, 0
    for block in list(grid.blocks())[:12]:
        Q, found = _collide.solve_free(ur5, check, head, grid.centres(block), grid.flat_indices(block), R, False)
        ok = found >= 0
        if ok.any():
            d = ur5.distances(Q[ok], table.scene)  # the robot's own answer, all pairs
            names = d.pairs
            checked = [i for i, (a, b) in enumerate(names) if b != "table" or a != "base_link"]
            assert d.distance[:, checked].min() >= D_MIN
            kept += int(ok.sum())
        plain = solve_block(ur5, make_settings(**{**s.as_dict(), "collision": None}), grid, block, R)
        dropped += int(plain.arrays["reached"].sum()) - int(ok.sum())
    assert kept > 0 and dropped > 0


def test_the_map_equals_solve_ik_batch_with_collision(ur5: dlsik.Robot, table: dlsik.Collision,
                                                      free_map: reach.ReachMap) -> None:
    s = free_map.settings
    grid = _grid(free_map)
    R = _rotations(s)
    for block in list(grid.blocks())[:6]:
        T = block_targets(grid, block, R)
        ids = grid.flat_indices(block)
        res = dlsik.solve_ik_batch(ur5, T, start_configurations(ur5, ids, s.seed), collision=table, **s.solver)
        got = solve_block(ur5, s, grid, block, R).arrays["reached"].reshape(-1)
        assert np.array_equal(got, res.success)
        assert (res.min_distance[res.success] >= D_MIN).all()


def test_serial_blocks_in_threads_give_the_same_bytes(ur5: dlsik.Robot, table: dlsik.Collision,
                                                      free_map: reach.ReachMap) -> None:
    s = free_map.settings
    grid = _grid(free_map)
    R = _rotations(s)
    blocks = list(grid.blocks())
    one, threaded = [], []
    run_local(ur5, s, grid, R, blocks, one.append, threads=1)
    run_local(ur5, s, grid, R, blocks, threaded.append, threads=2)
    for a, b in zip(one, threaded):
        for k, v in a.arrays.items():
            assert np.array_equal(v, b.arrays[k], equal_nan=v.dtype.kind == "f"), k


def test_the_attributes_say_what_the_check_was(free_map: reach.ReachMap, plain_map: reach.ReachMap) -> None:
    c = free_map.attrs["collision"]
    assert c["enabled"] is True and c["min_distance"] == D_MIN and c["self_collision"] is True
    assert c["scene"]["obstacles"]["table"] == {"type": "plane", "point": [0.0, 0.0, -0.03], "normal": [0.0, 0.0, 1.0]}
    assert plain_map.attrs["collision"] == {"enabled": False}
    assert "collision" not in plain_map.settings.as_dict()  # the key of a map without collision is unchanged


def test_a_stored_map_records_the_check_and_refuses_another(ur5: dlsik.Robot, table: dlsik.Collision,
                                                            free_map: reach.ReachMap, tmp_path: Path) -> None:
    out = tmp_path / "map.zarr"
    stored = reach.compute(ur5, collision=table, out=out, **SMALL)
    assert np.array_equal(stored.solutions, free_map.solutions)
    again = reach.load(out)
    assert again.settings == free_map.settings and again.attrs["collision"]["enabled"] is True
    closer = dlsik.Collision(_table(-0.02), min_distance=D_MIN)
    with pytest.raises(reach.MapMismatchError, match=r"collision\.scene\.obstacles\.table\.point"):
        reach.compute(ur5, collision=closer, out=out, **SMALL)
    with pytest.raises(reach.MapMismatchError, match="collision"):
        reach.compute(ur5, out=out, **SMALL)


def test_a_moved_obstacle_is_recorded_where_it_is(ur5: dlsik.Robot) -> None:
    scene = Scene({"ball": Sphere([0.4, 0.0, 0.3], 0.05)})
    T = np.eye(4)
    T[:3, 3] = (0.0, 0.1, 0.0)
    scene.move("ball", T)
    s = make_settings(resolution=0.25, orientations=None, task="position", plane=None, attempts=4,
                      attempt_iterations=30, pos_tol=1e-5, rot_tol=1e-4, eps=0.04, seed=0, chunk=3,
                      collision=dlsik.Collision(scene))
    assert json.loads(s.collision)["scene"]["obstacles"]["ball"]["center"] == [0.4, 0.1, 0.3]


@pytest.mark.parametrize("bad", ["table", 3, {"min_distance": 0.01}])
def test_collision_must_be_a_collision(ur5: dlsik.Robot, bad: object) -> None:
    with pytest.raises(dlsik.InputError, match="collision: expected"):
        reach.compute(ur5, collision=bad, **SMALL)


@pytest.mark.parametrize(("value", "match"), [
    ({"min_distance": 0.01, "self_collision": True}, r"collision: expected the fields"),
    ({"min_distance": -1.0, "self_collision": True, "scene": None}, r"min_distance"),
    ({"min_distance": 0.01, "self_collision": True,
      "scene": {"obstacles": {"t": {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 0]}}}},
     r"collision\.scene: obstacles\.t\.normal: expected a non-zero normal"),
])
def test_a_crafted_collision_key_is_a_damaged_map(ur5: dlsik.Robot, table: dlsik.Collision, tmp_path: Path,
                                                 value: object, match: str) -> None:
    out = tmp_path / "map.zarr"
    reach.compute(ur5, collision=table, out=out, max_blocks=0, **SMALL)
    meta = json.loads((out / "zarr.json").read_text())
    meta["attributes"]["dlsik_reach"]["key"]["settings"]["collision"] = value
    (out / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(reach.MapDamagedError, match=match):
        reach.load(out)
