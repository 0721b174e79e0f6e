"""The built-in DH models against the URDFs of the same arms.

``T_urdf(q_urdf) = B T_dh(q_dh) C`` with constant B (base) and C (tool) and the joint mapping
``q_urdf = sign * q_dh``. B and C are fitted here: R_B by Kabsch from the angular Jacobian
columns, R_C from one pose, the translations by least squares; then checked on fresh
configurations.

- UR5 (example-robot-data ``ur5_robot.urdf``, tip ``tool0``): same joint zeros and directions;
  full pose to 1e-10.
- Panda (``panda.urdf``, tip ``panda_link8``): same zeros and directions; full pose to 1e-10.
- IRB 140 (rtb-data ``irb140.urdf``): the URDF shares ABB's joint zero and directions and its
  ``tool0`` has the orientation of the DH flange (B and C are pure translations), but its links
  are not to scale (about 4x the data-sheet lengths, and a 0.02 m offset between axes 4 and 6),
  so only the orientation is compared.
"""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from kinematics_paths import erd_robots, rtb_irb140

ERD = erd_robots()


def _kabsch(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The rotation R minimising |A - R B| (columns are vectors)."""
    U, _, Vt = np.linalg.svd(A @ B.T)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def _fit(urdf: dlsik.Robot, dh: dlsik.Robot, sign: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    Ju = np.hstack([urdf.jacobian(sign * q)[3:] * sign for q in Q])
    Jd = np.hstack([dh.jacobian(q)[3:] for q in Q])
    RB = _kabsch(Ju, Jd)
    Tu, Td = urdf.fk(Q * sign), dh.fk(Q)
    RC = Td[0, :3, :3].T @ RB.T @ Tu[0, :3, :3]
    A = np.vstack([np.hstack([np.eye(3), RB @ Td[k, :3, :3]]) for k in range(len(Q))])
    rhs = np.concatenate([Tu[k, :3, 3] - RB @ Td[k, :3, 3] for k in range(len(Q))])
    bc = np.linalg.lstsq(A, rhs, rcond=None)[0]
    B, C = np.eye(4), np.eye(4)
    B[:3, :3], B[:3, 3] = RB, bc[:3]
    C[:3, :3], C[:3, 3] = RC, bc[3:]
    return B, C


def _urdf_robot(path, tip: str) -> dlsik.Robot:
    if path is None or not path.is_file():
        pytest.skip(f"URDF not installed: {path}")
    return dlsik.Robot.from_urdf(path, tip=tip)


@pytest.mark.parametrize(
    "name, rel, tip",
    [("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0"), ("panda", "panda_description/urdf/panda.urdf", "panda_link8")],
)
def test_full_pose_agrees_up_to_base_and_tool(name: str, rel: str, tip: str) -> None:
    if ERD is None:
        pytest.skip("example-robot-data is not installed")
    urdf = _urdf_robot(ERD / rel, tip)
    dh = dlsik.load_robot(name)
    sign = np.ones(dh.dof)
    B, C = _fit(urdf, dh, sign, dh.random_configurations(4, seed=1))
    for q in dh.random_configurations(20, seed=2):
        assert np.abs(urdf.fk(q) - B @ dh.fk(q) @ C).max() < 1e-10
        Ju, Jd = urdf.jacobian(q), dh.jacobian(q)
        assert np.abs(Ju[3:] - B[:3, :3] @ Jd[3:]).max() < 1e-10


def test_ur5_base_is_a_half_turn_and_tool0_is_the_dh_flange() -> None:
    if ERD is None:
        pytest.skip("example-robot-data is not installed")
    urdf = _urdf_robot(ERD / "ur_description/urdf/ur5_robot.urdf", "tool0")
    dh = dlsik.load_robot("ur5")
    B, C = _fit(urdf, dh, np.ones(6), dh.random_configurations(4, seed=1))
    np.testing.assert_allclose(B, np.diag([-1.0, -1.0, 1.0, 1.0]), atol=1e-10)  # ROS base_link vs UR base
    np.testing.assert_allclose(C, np.eye(4), atol=1e-10)


def test_panda_dh_equals_urdf_exactly() -> None:
    if ERD is None:
        pytest.skip("example-robot-data is not installed")
    urdf = _urdf_robot(ERD / "panda_description/urdf/panda.urdf", "panda_link8")
    dh = dlsik.load_robot("panda")
    for q in dh.random_configurations(10, seed=3):
        assert np.abs(urdf.fk(q) - dh.fk(q)).max() < 1e-12
    np.testing.assert_array_equal(urdf.lower, dh.lower)
    np.testing.assert_array_equal(urdf.upper, dh.upper)
    np.testing.assert_allclose(urdf.velocity_limits, dh.velocity_limits, atol=1e-12)


IRB140_SIGN = np.ones(6)


def test_irb140_orientation_agrees_with_rtb_data_urdf() -> None:
    urdf = _urdf_robot(rtb_irb140(), "tool0")
    dh = dlsik.load_robot("irb140")
    B, C = _fit(urdf, dh, IRB140_SIGN, dh.random_configurations(4, seed=1))
    np.testing.assert_allclose(B[:3, :3], np.eye(3), atol=1e-10)
    np.testing.assert_allclose(C[:3, :3], np.eye(3), atol=1e-10)
    for q in dh.random_configurations(20, seed=2):
        Ru = urdf.fk(IRB140_SIGN * q)[:3, :3]
        assert np.abs(Ru - dh.fk(q)[:3, :3] @ C[:3, :3]).max() < 1e-10
    # the joint zero is the same: upper arm vertical, forearm horizontal along +x
    z = np.zeros(6)
    assert urdf.fk(z)[0, 3] > 0 and dh.fk(z)[0, 3] > 0
    assert abs(urdf.fk(z)[1, 3]) < 1e-12 and abs(dh.fk(z)[1, 3]) < 1e-12
