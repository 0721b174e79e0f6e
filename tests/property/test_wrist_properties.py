"""The wrist detector on random chains: three axes built to meet are found at their point (in the
tip frame); moved 1 mm off, they make no wrist; any chain loads (the detector never raises)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.spatial import matrix_from_quat

SETTINGS = settings(derandomize=True, deadline=None, max_examples=60)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return matrix_from_quat(q / np.linalg.norm(q))


def _pose(rng: np.random.Generator, reach: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _rotation(rng)
    T[:3, 3] = rng.uniform(-reach, reach, 3)
    return T


def _chain(seed: int, miss: float) -> tuple[dlsik.Robot, np.ndarray]:
    """A 6R chain whose last three axes meet at one point (joint 6's frame origin), except that
    axis 6 is moved ``miss`` [m] sideways; returns it and the point in the tip frame."""
    rng = np.random.default_rng(seed)
    joints = [dlsik.Joint(f"j{i}", "revolute", origin=_pose(rng, 0.5), axis=rng.normal(size=3), lower=-3, upper=3)
              for i in range(3)]
    # joints 4 and 5 turn about axes through the origins of their frames; joint 5's and 6's frames
    # sit at joint 4's origin, so the three axes pass through one point
    for i in range(3, 6):
        origin = np.eye(4)
        origin[:3, :3] = _rotation(rng)
        if i == 3:
            origin[:3, 3] = rng.uniform(-0.5, 0.5, 3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        if i == 5 and miss:
            side = np.cross(axis, rng.normal(size=3))
            origin[:3, 3] = origin[:3, :3] @ (miss * side / np.linalg.norm(side))
        joints.append(dlsik.Joint(f"j{i}", "revolute", origin=origin, axis=axis, lower=-3, upper=3))
    tool = _pose(rng, 0.2)
    robot = dlsik.Robot(joints, base=_pose(rng, 0.3), tool=tool)
    return robot, -tool[:3, :3].T @ tool[:3, 3]  # joint 6's frame origin in the tip frame


@SETTINGS
@given(st.integers(0, 2**31))
def test_axes_built_to_meet_are_found_where_they_meet(seed: int) -> None:
    robot, point = _chain(seed, 0.0)
    assert robot.wrist_offset is not None
    np.testing.assert_allclose(robot.wrist_offset, point, atol=1e-9)


@SETTINGS
@given(st.integers(0, 2**31))
def test_axes_a_millimetre_apart_make_no_wrist(seed: int) -> None:
    robot, _ = _chain(seed, 1e-3)
    assert robot.wrist_offset is None


@SETTINGS
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-3.2, 3.2), st.floats(-1, 1)), min_size=1, max_size=7),
       st.sampled_from([0.0, 1e-13, 1e-7]))
def test_any_dh_chain_loads(rows: list[tuple[float, float, float]], tilt: float) -> None:
    # near-parallel axes (alpha near 0 or pi) included: the detector answers None, never raises
    robot = dlsik.Robot.from_dh([(a, alpha + tilt, d, 0.0) for a, alpha, d in rows])
    assert robot.wrist_offset is None or np.all(np.isfinite(robot.wrist_offset))
