"""The shared robot arguments of the CLI, and pickling of robots (for worker processes)."""

from __future__ import annotations

import pickle

import click
import numpy as np
import pytest

import dlsik
from dlsik.cli._robot import resolve_robot


def test_builtin_name_resolves() -> None:
    assert resolve_robot("ur5", None, None, None) is dlsik.load_robot("ur5")


def test_unknown_name_lists_robots() -> None:
    with pytest.raises(click.BadParameter, match="unknown robot 'nope'; robots: .*ur5"):
        resolve_robot("nope", None, None, None)


def test_urdf_needs_tip() -> None:
    with pytest.raises(click.UsageError, match="--urdf needs --tip"):
        resolve_robot(None, "arm.urdf", None, None)


def test_name_and_urdf_exclusive() -> None:
    with pytest.raises(click.UsageError, match="not both"):
        resolve_robot("ur5", "arm.urdf", None, "tool0")


def test_base_without_urdf() -> None:
    with pytest.raises(click.UsageError, match="go with --urdf"):
        resolve_robot("ur5", None, "base_link", None)


def test_missing_file_is_a_usage_error(tmp_path) -> None:
    with pytest.raises(click.BadParameter):
        resolve_robot(None, str(tmp_path / "missing.urdf"), None, "tool0")


@pytest.mark.parametrize("name", dlsik.list_robots())
def test_robot_pickles_to_the_same_model(name: str) -> None:
    robot = dlsik.load_robot(name)
    back = pickle.loads(pickle.dumps(robot))
    q = robot.random_configurations(5, seed=1)
    assert back.joint_names == robot.joint_names and back.name == robot.name
    np.testing.assert_array_equal(back.fk(q), robot.fk(q))
    np.testing.assert_array_equal(back.jacobian(q[0]), robot.jacobian(q[0]))
    np.testing.assert_array_equal(back.lower, robot.lower)
    assert set(back.configurations) == set(robot.configurations)
