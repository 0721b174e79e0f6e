"""Obstacle files (``dlsik.geometry.load_scene``, ``--obstacles FILE``): what they hold, and every
refusal naming the file, the line and the field."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import dlsik
from dlsik.cli import main
from dlsik.geometry import Box, Capsule, Plane, Scene, Sphere, load_scene, scene_from_dict, scene_to_dict
from dlsik.geometry.files import MAX_FILE_BYTES, MAX_OBSTACLES

GOOD_YAML = """\
# a workcell
version: 1
obstacles:
  table: {type: plane, point: [0, 0, -0.03], normal: [0, 0, 2]}
  ball:
    type: sphere
    center: [0.5, 0.0, 0.4]
    radius: 5e-2
  post: {type: capsule, a: [0.4, 0.3, 0.0], b: [0.4, 0.3, 0.6], radius: 0.03}
  crate: {type: box, size: [0.2, 0.3, 0.1], center: [0.6, -0.2, 0.05], rpy: [0, 0, 0.3]}
"""


def _write(tmp_path: Path, text: str, name: str = "obstacles.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_yaml_file_gives_its_shapes_in_order(tmp_path: Path) -> None:
    scene = load_scene(_write(tmp_path, GOOD_YAML))
    assert scene.names == ("table", "ball", "post", "crate")
    table, ball, post, crate = (scene.shape(n) for n in scene.names)
    assert isinstance(table, Plane) and np.array_equal(table.normal, [0, 0, 1])
    assert isinstance(ball, Sphere) and ball.radius == 0.05  # a plain 5e-2 is a number, not text
    assert isinstance(post, Capsule) and np.array_equal(post.b, [0.4, 0.3, 0.6])
    assert isinstance(crate, Box) and np.allclose(crate.pose[:2, :2], [[np.cos(0.3), -np.sin(0.3)],
                                                                       [np.sin(0.3), np.cos(0.3)]])


def test_json_and_yaml_of_the_same_document_are_the_same_scene(tmp_path: Path) -> None:
    a = load_scene(_write(tmp_path, GOOD_YAML))
    b = load_scene(_write(tmp_path, json.dumps(scene_to_dict(a), indent=1), "same.json"))
    assert a.names == b.names and np.array_equal(a.kinds, b.kinds) and np.array_equal(a.rows, b.rows)
    assert Scene.from_file(tmp_path / "same.json").names == a.names


def test_a_written_scene_reads_back_exactly_after_a_move() -> None:
    scene = Scene({"crate": Box(np.eye(4), [0.1, 0.2, 0.3]), "ball": Sphere([0.1, 0.2, 0.3], 0.04)})
    T = np.eye(4)
    T[:3, :3] = dlsik.spatial.rot_axis_angle([1.0, 2.0, 3.0], 0.7)
    T[:3, 3] = (0.3, -0.1, 0.2)
    scene.move("crate", T)
    again = scene_from_dict(json.loads(json.dumps(scene_to_dict(scene))))
    assert np.array_equal(again.rows, scene.rows)


@pytest.mark.parametrize(("text", "line", "message"), [
    ("obstacles:\n  ball: {type: sphere, center: [0, 0, 0], radius: -0.1}\n", 2,
     r"obstacles\.ball\.radius: expected a length in \[0, 1000\] m, got -0\.1"),
    ("obstacles:\n  ball:\n    type: sphere\n    center: [0, 0, .nan]\n    radius: 0.1\n", 4,
     r"obstacles\.ball\.center\[2\]: expected a finite number, got nan"),
    ("obstacles:\n  t:\n    type: plane\n    point: [0, 0, 0]\n    normal: [0, 0, 0]\n", 5,
     r"obstacles\.t\.normal: expected a non-zero normal"),
    ("obstacles:\n  b: {type: cone, center: [0, 0, 0]}\n", 2, r"obstacles\.b\.type: expected one of sphere, capsule, box, plane, got 'cone'"),
    ("obstacles:\n  b: {type: sphere, center: [0, 0, 0], radius: 1, colour: red}\n", 2,
     r"obstacles\.b\.colour: unknown field for a sphere; its fields: type, center, radius"),
    ("obstacles:\n  b: {type: capsule, a: [0, 0, 0], radius: 1}\n", 2, r"obstacles\.b: missing field 'b' of a capsule"),
    ("obstacles:\n  b: {type: sphere, center: [0, 0], radius: 1}\n", 2, r"obstacles\.b\.center: expected a list of 3 numbers, got a list of 2"),
    ("obstacles:\n  b: {type: sphere, center: [0, 0, 5000], radius: 1}\n", 2,
     r"obstacles\.b\.center\[2\]: expected a number in \[-1000, 1000\] m, got 5000"),
    ("obstacles:\n  b: {type: sphere, center: [0, 0, '1'], radius: 1}\n", 2, r"obstacles\.b\.center\[2\]: expected a number \[m\], got '1'"),
    ("obstacles:\n  b: {type: box, size: [1, 1, 1], center: [0, 0, 0], pose: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}\n",
     2, r"give a box either 'pose' or 'center'"),
    ("obstacles:\n  b: {type: box, size: [1, 1, 1], pose: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}\n",
     2, r"obstacles\.b\.pose: expected a rigid transform"),
    ("obstacles:\n  b: {type: box, size: [1, -1, 1], center: [0, 0, 0]}\n", 2, r"obstacles\.b\.size\[1\]: expected a side length in \[0, 1000\] m"),
    ("obstacles:\n  a b: {type: sphere, center: [0, 0, 0], radius: 1}\n", 2, r"obstacles\.a b: expected a name of 1 to 100"),
    ("obstacles:\n  a: {type: sphere, center: [0, 0, 0], radius: 1}\n  a: {type: sphere, center: [0, 0, 0], radius: 2}\n",
     3, r"obstacles: duplicate key 'a'"),
    ("shapes: {}\n", 1, r"shapes: unknown key; the keys of an obstacle file: obstacles, version"),
    ("version: 2\nobstacles: {}\n", 1, r"version: expected 1, got 2"),
    ("obstacles: [1, 2]\n", 1, r"obstacles: expected a mapping name -> shape, got a list of 2"),
    ("obstacles:\n  a: &s {type: sphere, center: [0, 0, 0], radius: 1}\n  b: *s\n", 3, r"YAML aliases"),
    ("obstacles:\n  a: !!python/object:os.system {}\n", 2, r"YAML tags"),
    ("obstacles:\n  a: {type: sphere\n", 3, r"not valid YAML"),
])
def test_a_bad_yaml_file_is_refused_with_its_line_and_field(tmp_path: Path, text: str, line: int, message: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(dlsik.InputError, match=rf"^obstacles: {path}:{line}: .*{message}"):
        load_scene(path)


def test_a_bad_json_file_names_the_line_too(tmp_path: Path) -> None:
    text = '{"obstacles": {\n  "ball": {"type": "sphere",\n    "center": [0, 0, 0],\n    "radius": -1}}}\n'
    path = _write(tmp_path, text, "o.json")
    with pytest.raises(dlsik.InputError, match=rf"^obstacles: {path}:4: obstacles\.ball\.radius: expected a length"):
        load_scene(path)
    for bad, why in [('{"obstacles": {}, "obstacles": {}}', "duplicate key 'obstacles'"),
                     ('{"obstacles": {"a": {"type": "sphere", "center": [0, 0, NaN], "radius": 1}}}',
                      "expected finite numbers, got NaN"),
                     ('{"obstacles": {\n}', r":2: not valid JSON")]:
        path.write_text(bad)
        with pytest.raises(dlsik.InputError, match=why):
            load_scene(path)


def test_files_that_are_not_obstacle_files_are_refused(tmp_path: Path) -> None:
    with pytest.raises(dlsik.InputError, match="no such file"):
        load_scene(tmp_path / "missing.yaml")
    with pytest.raises(dlsik.InputError, match="expected a file, got the directory"):
        load_scene(tmp_path)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    with pytest.raises(dlsik.InputError, match=f"at most {MAX_FILE_BYTES} bytes"):
        load_scene(big)
    (tmp_path / "bin.yaml").write_bytes(b"obstacles:\n  \xff: 1\n")
    with pytest.raises(dlsik.InputError, match=r"bin\.yaml:2: expected UTF-8 text"):
        load_scene(tmp_path / "bin.yaml")
    with pytest.raises(dlsik.InputError, match="the file is empty"):
        load_scene(_write(tmp_path, "# nothing\n"))
    many = {"obstacles": {f"s{i}": {"type": "sphere", "center": [0, 0, 0], "radius": 1} for i in range(MAX_OBSTACLES + 1)}}
    with pytest.raises(dlsik.InputError, match=f"at most {MAX_OBSTACLES} obstacles"):
        scene_from_dict(many)
    with pytest.raises(dlsik.InputError, match="path: expected a file path"):
        load_scene(3)  # type: ignore[arg-type]


TABLE = "obstacles:\n  table: {type: plane, point: [0, 0, -0.03], normal: [0, 0, 1]}\n"


def test_dlsik_ik_with_obstacles_solves_clear_of_them(tmp_path: Path) -> None:
    path = _write(tmp_path, TABLE)
    runner = CliRunner()
    ok = runner.invoke(main, ["ik", "ur5", "--xyz", "0.4", "0.1", "0.3", "--position-only", "--obstacles", str(path),
                              "--json"])
    assert ok.exit_code == 0, ok.output
    out = json.loads(ok.output)
    assert out["min_distance"] >= 0.01
    robot = dlsik.load_robot("ur5")
    d = robot.distances(np.array(out["q"]), load_scene(path))
    moving = [i for i, (a, b) in enumerate(d.pairs) if a != "base_link"]
    assert d.distance[moving].min() >= 0.01
    under = runner.invoke(main, ["ik", "ur5", "--xyz", "0.4", "0.1", "-0.2", "--position-only", "--obstacles",
                                 str(path), "--timeout", "0.01"])
    assert under.exit_code == 1 and "min distance" in under.output  # a tip under the table: no free solution
    bad = runner.invoke(main, ["ik", "ur5", "--xyz", "0.4", "0.1", "0.3", "--obstacles",
                               str(_write(tmp_path, "obstacles: {b: {type: sphere}}\n", "bad.yaml"))])
    assert bad.exit_code == 2 and "bad.yaml:1: obstacles.b: missing field 'center'" in bad.output


def test_dlsik_reach_with_obstacles_records_them(tmp_path: Path) -> None:
    path = _write(tmp_path, TABLE)
    args = ["reach", "ur5", "--resolution", "0.3", "--task", "position", "--attempts", "2", "--chunk", "3",
            "--no-progress", "--no-figures"]
    runner = CliRunner()
    res = runner.invoke(main, [*args, "--out", str(tmp_path / "a"), "--obstacles", str(path)])
    assert res.exit_code == 0, res.output
    plain = runner.invoke(main, [*args, "--out", str(tmp_path / "b")])
    assert plain.exit_code == 0, plain.output
    with_table = json.loads((tmp_path / "a" / "summary.json").read_text())
    without = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert with_table["voxels_reached"] < without["voxels_reached"]
    assert with_table["collision"]["scene"]["obstacles"]["table"]["type"] == "plane"
    assert without["collision"] == {"enabled": False}
    other = runner.invoke(main, [*args, "--out", str(tmp_path / "a"), "--obstacles", str(path), "--min-distance", "0.02"])
    assert other.exit_code == 2 and "collision.min_distance: stored 0.01, asked 0.02" in other.output
