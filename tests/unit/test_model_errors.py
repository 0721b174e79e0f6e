"""Every error message of the model's public boundary (robots, kinematics, registry)."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, ModelError, ModelInputError, NonFiniteError, ShapeError, UnknownNameError

METHODS = ["fk", "jacobian", "fk_jacobian"]


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("q", [np.zeros(5), np.zeros((2, 7)), np.zeros((2, 3, 6)), 0.0, []])
def test_wrong_shape(ur5: dlsik.Robot, method: str, q) -> None:
    with pytest.raises(ShapeError, match=r"q: expected shape \(6,\) or \(\*, 6\), got \("):
        getattr(ur5, method)(q)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_single(ur5: dlsik.Robot, method: str, bad: float) -> None:
    q = np.zeros(6)
    q[3] = bad
    with pytest.raises(NonFiniteError, match=rf"q: expected finite values, got {bad} at index 3"):
        getattr(ur5, method)(q)


@pytest.mark.parametrize("method", METHODS)
def test_non_finite_batch(ur5: dlsik.Robot, method: str) -> None:
    Q = np.zeros((4, 6))
    Q[2, 1] = np.nan
    with pytest.raises(NonFiniteError, match=r"q: expected finite values, got nan at index \(2, 1\)"):
        getattr(ur5, method)(Q)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("q, kind", [("abcdef", "str"), (None, "NoneType"), ([1j] * 6, "dtype complex128"), ({"a": 1}, "dtype object")])
def test_wrong_type(ur5: dlsik.Robot, method: str, q, kind: str) -> None:
    with pytest.raises(InputError, match=rf"q: expected an array of real numbers, got {kind}"):
        getattr(ur5, method)(q)


def test_inputs_are_coerced(ur5: dlsik.Robot) -> None:
    q = [0.1, -1.0, 1.0, 0.2, 0.3, 0.4]
    np.testing.assert_array_equal(ur5.fk(q), ur5.fk(np.array(q)))
    np.testing.assert_array_equal(ur5.fk(np.array(q, dtype=np.float32)), ur5.fk(np.array(q, dtype=np.float32).astype(float)))
    Q = np.asfortranarray(np.tile(q, (3, 1)))
    np.testing.assert_array_equal(ur5.jacobian(Q)[1], ur5.jacobian(np.array(q)))
    np.testing.assert_array_equal(ur5.fk(np.repeat(q, 2)[::2]), ur5.fk(np.array(q)))  # strided
    np.testing.assert_array_equal(ur5.fk(np.zeros(6, dtype=int)), ur5.fk(np.zeros(6)))


def test_bad_point(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"point: expected 'tip', 'wrist' or a \(3,\) offset in the tip frame, got 'elbow'"):
        ur5.jacobian(np.zeros(6), point="elbow")
    with pytest.raises(ShapeError, match=r"point: expected shape \(3,\), got \(2,\)"):
        ur5.jacobian(np.zeros(6), point=[0.0, 1.0])
    with pytest.raises(NonFiniteError, match=r"point: expected finite values, got nan"):
        ur5.jacobian(np.zeros(6), point=[0.0, np.nan, 0.0])


def test_no_wrist_centre() -> None:
    with pytest.raises(InputError, match=r"point: panda has no wrist centre \(wrist_offset is None\)"):
        dlsik.load_robot("panda").jacobian(np.zeros(7), point="wrist")


def test_unknown_robot_lists_the_names() -> None:
    with pytest.raises(UnknownNameError, match=r"unknown robot 'ur10'; robots: irb2000, puma560, irb140, ur5, panda"):
        dlsik.load_robot("ur10")


def test_robot_name_of_wrong_type() -> None:
    with pytest.raises(InputError, match=r"name: expected a robot name \(str\), got int 5"):
        dlsik.load_robot(5)  # type: ignore[arg-type]


def test_unknown_configuration_lists_the_names(ur5: dlsik.Robot) -> None:
    with pytest.raises(UnknownNameError, match=r"unknown configuration 'ready' of ur5; configurations: home, zero, upright"):
        ur5.configuration("ready")


def test_frames_takes_one_configuration(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"q: frames takes one configuration of shape \(6,\), got \(2, 6\)"):
        ur5.frames(np.zeros((2, 6)))


def test_registry_and_model_invariants() -> None:
    assert dlsik.list_robots() == ["irb2000", "puma560", "irb140", "ur5", "panda"]
    robot = dlsik.load_robot("irb2000")
    assert dlsik.load_robot("irb2000") is robot  # immutable, so shared
    for arr in (robot.lower, robot.upper, robot.velocity_limits, robot.chain[0], robot.configuration("home")):
        assert not arr.flags.writeable
    with pytest.raises(AttributeError):
        robot.name = "x"  # type: ignore[misc]


def test_model_errors() -> None:
    """Bad model parameters raise ModelInputError: a ModelError and a ValueError (an input error)."""
    assert issubclass(ModelInputError, ModelError) and issubclass(ModelInputError, ValueError)
    with pytest.raises(ModelInputError, match=r"a robot needs at least one actuated joint, got none"):
        dlsik.Robot([])
    with pytest.raises(ModelInputError, match=r"joint names must be unique, got \['a', 'a'\]"):
        dlsik.Robot([dlsik.Joint("a", "revolute"), dlsik.Joint("a", "revolute")])
    with pytest.raises(ModelInputError, match=r"joint 'a': unsupported type 'ball'; expected one of: revolute, continuous, prismatic"):
        dlsik.Joint("a", "ball")  # type: ignore[arg-type]
    with pytest.raises(ModelInputError, match=r"joint 'a': axis must be a non-zero finite 3-vector, got \[0.0, 0.0, 0.0\]"):
        dlsik.Joint("a", "revolute", axis=np.zeros(3))
    with pytest.raises(ModelInputError, match=r"joint 'a': limits must satisfy lower <= upper, got \[1.0, -1.0\]"):
        dlsik.Joint("a", "revolute", lower=1.0, upper=-1.0)
    with pytest.raises(ModelInputError, match=r"joint 'a': velocity limit must be > 0, got 0"):
        dlsik.Joint("a", "revolute", velocity_limit=0)
    with pytest.raises(ModelInputError, match=r"rows: a DH table needs at least one row, got none"):
        dlsik.Robot.from_dh(np.zeros((0, 4)))
    with pytest.raises(ShapeError, match=r"rows: expected shape \(\*, 4\), got \(2, 3\)"):
        dlsik.Robot.from_dh(np.zeros((2, 3)))
    with pytest.raises(UnknownNameError, match=r"unknown convention 'craig'; expected one of: standard, modified"):
        dlsik.Robot.from_dh(np.zeros((1, 4)), "craig")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"base: expected a homogeneous transform"):
        dlsik.Robot([dlsik.Joint("a", "revolute")], base=2 * np.eye(4))
    with pytest.raises(ModelInputError, match=r"joint 'a': origin must be a finite \(4, 4\) transform, got non-finite values"):
        dlsik.Joint("a", "revolute", origin=np.full((4, 4), np.nan))
    with pytest.raises(InputError, match=r"joints: expected a sequence of dlsik.Joint, got an item of type str"):
        dlsik.Robot(["a"])  # type: ignore[list-item]


def test_random_configurations_seed_is_checked(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"seed: expected an integer >= 0, got -1"):
        ur5.random_configurations(3, seed=-1)
    with pytest.raises(InputError, match=r"seed: expected an integer, got float 1.5"):
        ur5.random_configurations(3, seed=1.5)  # type: ignore[arg-type]
    np.testing.assert_array_equal(ur5.random_configurations(3, seed=7), ur5.random_configurations(3, seed=7))


def test_fast_path_takes_read_only_and_strided_q(ur5: dlsik.Robot) -> None:
    q = ur5.configuration("home")  # read-only
    assert not q.flags.writeable
    T, J = ur5.fk_jacobian(q)
    np.testing.assert_array_equal(T, ur5.fk(q.copy()))
    np.testing.assert_array_equal(J, ur5.jacobian(q.copy(), point="tip"))
    big = np.repeat(q, 3)[1::3]  # strided view of the same values
    np.testing.assert_array_equal(ur5.fk_jacobian(big)[1], J)
    np.testing.assert_array_equal(ur5.fk(big), T)
    assert T.flags.writeable and T.flags.c_contiguous and J.flags.c_contiguous


def test_fast_path_takes_zero_stride_and_byte_swapped_q(ur5: dlsik.Robot) -> None:
    q = np.full(6, 0.3)
    np.testing.assert_array_equal(ur5.fk(np.broadcast_to(np.float64(0.3), (6,))), ur5.fk(q))
    np.testing.assert_array_equal(ur5.jacobian(np.broadcast_to(np.float64(0.3), (6,))), ur5.jacobian(q))
    np.testing.assert_array_equal(ur5.fk_jacobian(q.astype(">f8"))[1], ur5.jacobian(q))


def test_values_beyond_the_representable_range_are_refused() -> None:
    """1e308 translations would overflow the kinematics to inf: refused where the model is built."""
    with pytest.raises(ModelInputError, match=r"joint 'joint2': origin translation expected within \+-1e\+06 m, got"):
        dlsik.Robot.from_dh([[1e308, 0, 0, 0], [0.1, 0, 0, 0]])  # standard DH: row 1 is joint 2's origin
    with pytest.raises(ModelInputError, match=r"joint 'a': lower expected a finite value within \+-1e\+06, got -1e\+300"):
        dlsik.Joint("a", "revolute", lower=-1e300, upper=1.0)
    with pytest.raises(ModelInputError, match=r"joint 'a': offset expected a finite value within \+-1e\+06, got nan"):
        dlsik.Joint("a", "revolute", offset=float("nan"))
    with pytest.raises(ModelInputError, match=r"joint 'a': origin: expected a homogeneous transform"):
        dlsik.Joint("a", "revolute", origin=2 * np.eye(4))
    with pytest.raises(ModelInputError, match=r"tool: translation expected within \+-1e\+06 m, got \[1e\+300, 0.0, 0.0\]"):
        dlsik.Robot([dlsik.Joint("a", "revolute")], tool=[[1, 0, 0, 1e300], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
