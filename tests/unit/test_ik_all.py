"""solve_ik_all: every distinct solution of one target, checked against independent counts.

The counts come from methods that share nothing with solve_ik_all's seeding: the UR5 in
closed form (Hawkins 2013), the PUMA 560 by roboticstoolbox's ikine_a, the IRb2000 by a dense
restart search (tests/unit/analytic_ik.py). Targets are FK of random configurations inside
the limits, kept when generic (solutions well apart, none within 1e-3 rad of a limit).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from analytic_ik import (
    dense_solutions,
    generic_targets,
    inside_count,
    puma_solutions,
    ur5_solutions,
    wrapped_distance,
)

import dlsik
from dlsik.errors import InputError
from dlsik.ik._pieper import pieper_seeds, wrist_geometry
from dlsik.ik.all import solve_ik_all


def _check_verified(robot: dlsik.Robot, T: np.ndarray, sols: list, pos_tol: float = 1e-5,
                    rot_tol: float = 1e-4, distinct_tol: float = 1e-3) -> None:
    """Each answer within the tolerances (FK of its own q), inside the limits, and distinct."""
    for s in sols:
        assert s.success and s.reason == "converged"
        F = robot.fk(s.q)
        assert np.linalg.norm(F[:3, 3] - T[:3, 3]) <= pos_tol
        assert dlsik.spatial.rotation_angle(F, T) <= rot_tol
        assert robot.within_limits(s.q)
    for i, a in enumerate(sols):
        for b in sols[:i]:
            assert wrapped_distance(a.q, b.q) >= distinct_tol


def _covers(sols: list, S: np.ndarray, robot: dlsik.Robot, inside_only: bool = True) -> None:
    """Every independent solution with a representative inside the limits is among the answers."""
    from analytic_ik import _has_inside

    for s in S:
        if inside_only and not _has_inside(robot, s):
            continue
        assert min(wrapped_distance(s, r.q) for r in sols) < 1e-6, s


def _count_case(name: str, solver, count: int, seed: int) -> None:
    robot = dlsik.load_robot(name)
    for q, T, S in generic_targets(robot, solver, count, seed):
        sols = solve_ik_all(robot, T, q0=q)
        assert len(sols) == inside_count(robot, S), (q, [s.q for s in sols], S)
        _check_verified(robot, T, sols)
        _covers(sols, S, robot)
        assert wrapped_distance(sols[0].q, q) < 1e-6  # the target's own q is nearest to itself


def test_ur5_finds_the_closed_form_solutions() -> None:
    """The UR5 (no spherical wrist: random starts) has all 8 on generic targets (+-360 deg limits)."""
    _count_case("ur5", ur5_solutions, 6, seed=100)


def test_ur5_all_eight_when_the_closed_form_has_eight() -> None:
    """On generic targets with 8 real closed-form solutions (the generic count), all 8 are found."""
    robot = dlsik.load_robot("ur5")
    eight = [(q, T) for q, T, S in generic_targets(robot, ur5_solutions, 12, seed=300) if len(S) == 8][:4]
    assert len(eight) == 4
    assert [len(solve_ik_all(robot, T, q0=q)) for q, T in eight] == [8] * 4


def test_puma560_matches_roboticstoolbox_ikine_a() -> None:
    pytest.importorskip("roboticstoolbox")
    _count_case("puma560", puma_solutions, 6, seed=100)


def test_irb2000_matches_a_dense_restart_search() -> None:
    _count_case("irb2000", dense_solutions, 4, seed=100)


def test_all_eight_branches_when_the_limits_allow() -> None:
    """Without limits in the way (the Puma's limits removed), the 8 closed-form branches all appear."""
    puma = dlsik.load_robot("puma560")
    joints = [dlsik.Joint(j.name, "continuous", origin=j.origin, axis=j.axis, offset=j.offset) for j in puma.joints]
    free = dlsik.Robot(joints, base=puma.base, tool=puma.tool, name="puma_free")
    q = np.array([0.3, 0.5, -1.0, 0.7, 0.9, -0.4])
    sols = solve_ik_all(free, free.fk(q), q0=q)
    assert len(sols) == 8
    _check_verified(free, free.fk(q), sols)


def test_pieper_seeds_are_exact_and_found_from_geometry() -> None:
    """The closed form puts each seed on the pose to rounding, on any spherical-wrist 6R model."""
    for name in ("irb2000", "puma560", "irb140"):
        robot = dlsik.load_robot(name)
        F, jtype = robot.chain
        g = wrist_geometry(F, jtype, robot.lower, robot.upper)
        assert g is not None, name
        q = robot.random_configurations(1, seed=7)[0]
        T = robot.fk(q)
        S = pieper_seeds(g, T)
        assert 1 <= len(S) <= 8
        assert max(np.abs(robot.fk(s) - T).max() for s in S) < 1e-12
        assert min(wrapped_distance(s, q) for s in S) < 1e-9


def test_arms_without_a_spherical_wrist_are_told_apart() -> None:
    for name in ("ur5", "panda"):
        robot = dlsik.load_robot(name)
        F, jtype = robot.chain
        assert wrist_geometry(F, jtype, robot.lower, robot.upper) is None, name


def test_seven_joint_arm_gives_several_verified_solutions() -> None:
    panda = dlsik.load_robot("panda")
    q = panda.random_configurations(1, seed=4)[0]
    T = panda.fk(q)
    sols = solve_ik_all(panda, T, q0=q, max_solutions=8)
    assert 2 <= len(sols) <= 8
    _check_verified(panda, T, sols)


def test_sorted_by_distance_to_q0_and_truncated() -> None:
    robot = dlsik.load_robot("ur5")
    q = robot.random_configurations(1, seed=11)[0]
    T = robot.fk(q)
    sols = solve_ik_all(robot, T, q0=q)
    d = [np.linalg.norm(s.q - q) for s in sols]
    assert d == sorted(d)
    two = solve_ik_all(robot, T, q0=q, max_solutions=2)
    assert len(two) == 2
    assert all(np.allclose(a.q, b.q) for a, b in zip(two, sols[:2]))


def test_whole_turns_are_not_distinct_and_the_nearest_turn_is_returned() -> None:
    """The UR5's joints span two turns: each solution once, in the turn nearest to q0."""
    robot = dlsik.load_robot("ur5")
    q = robot.random_configurations(1, seed=12)[0]
    T = robot.fk(q)
    for ref in (q, q - np.sign(q) * 2 * math.pi):
        sols = solve_ik_all(robot, T, q0=ref)
        assert len(sols) == len(solve_ik_all(robot, T, q0=q))
        for s in sols:
            for i in range(6):
                other = s.q[i] - 2 * math.pi * np.sign(s.q[i] - ref[i])
                if robot.lower[i] <= other <= robot.upper[i]:
                    assert abs(s.q[i] - ref[i]) <= abs(other - ref[i]) + 1e-12


def test_unreachable_target_gives_an_empty_list() -> None:
    for name in ("puma560", "ur5"):
        robot = dlsik.load_robot(name)
        T = np.eye(4)
        T[:3, 3] = (5.0, 0.0, 0.0)
        assert solve_ik_all(robot, T) == []


def test_position_target_samples_the_families() -> None:
    """A (3,) target frees the orientation: several distinct configurations, each on the point."""
    robot = dlsik.load_robot("puma560")
    p = robot.fk(np.array([0.2, 0.6, -1.2, 0.3, 0.5, 0.1]))[:3, 3]
    sols = solve_ik_all(robot, p, max_solutions=5)
    assert len(sols) == 5
    for s in sols:
        assert np.linalg.norm(robot.fk(s.q)[:3, 3] - p) <= 1e-5 and s.rotation_error == 0.0


def test_deterministic() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(robot.random_configurations(1, seed=13)[0])
    a, b = solve_ik_all(robot, T, seed=2), solve_ik_all(robot, T, seed=2)
    assert [s.q.tolist() for s in a] == [s.q.tolist() for s in b]


def test_method_restarts_agrees_with_the_closed_form() -> None:
    robot = dlsik.load_robot("irb2000")
    q = np.array([0.3, 0.2, -0.3, 0.8, 0.7, -0.5])
    T = robot.fk(q)
    closed = solve_ik_all(robot, T, q0=q, method="pieper")
    sampled = solve_ik_all(robot, T, q0=q, method="restarts", starts=512)
    assert len(closed) == len(sampled) >= 2
    assert all(wrapped_distance(a.q, b.q) < 1e-6 for a, b in zip(closed, sampled))


@pytest.mark.parametrize("kwargs, message", [
    ({"max_solutions": 0}, "max_solutions"),
    ({"max_solutions": 1.5}, "max_solutions"),
    ({"starts": -1}, "starts"),
    ({"distinct_tol": 0.0}, "distinct_tol"),
    ({"distinct_tol": float("nan")}, "distinct_tol"),
    ({"method": "ikfast"}, "method"),
    ({"method": 3}, "method"),
    ({"timeout": -1.0}, "timeout"),
    ({"pos_tol": 0.0}, "pos_tol"),
    ({"seed": -1}, "seed"),
    ({"q0": np.zeros(5)}, "q0"),
    ({"weights": np.zeros(6)}, "weights"),
    ({"xyzw": 1}, "xyzw"),
])
def test_bad_options_raise_naming_the_argument(kwargs: dict, message: str) -> None:
    robot = dlsik.load_robot("puma560")
    with pytest.raises(InputError, match=message):
        solve_ik_all(robot, robot.fk(np.zeros(6)), **kwargs)


def test_bad_target_and_robot_raise() -> None:
    robot = dlsik.load_robot("puma560")
    with pytest.raises(InputError, match="target"):
        solve_ik_all(robot, np.zeros(5))
    with pytest.raises(InputError, match="target"):
        solve_ik_all(robot, {"tip": np.eye(4)})
    with pytest.raises(InputError, match="robot"):
        solve_ik_all("puma560", np.eye(4))
    from tree_cases import DUAL, DUAL_TIPS

    tree = dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)
    with pytest.raises(InputError, match="robot: several tips: not yet supported by solve_ik_all"):
        solve_ik_all(tree, np.eye(4))


def test_pieper_on_an_arm_without_a_spherical_wrist_raises() -> None:
    robot = dlsik.load_robot("ur5")
    with pytest.raises(InputError, match="method: 'pieper' needs a spherical-wrist 6R arm.*valid choices"):
        solve_ik_all(robot, robot.fk(np.full(6, 0.3)), method="pieper")


def test_exported_lazily_from_dlsik() -> None:
    import subprocess
    import sys

    code = ("import sys, dlsik; assert 'dlsik.ik.all' not in sys.modules; "
            "assert 'solve_ik_all' in dlsik.__all__; from dlsik import solve_ik_all; "
            "assert solve_ik_all is dlsik.ik.all.solve_ik_all")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_collision_keeps_only_the_free_solutions() -> None:
    """A ball on the elbow of q: q's own solution goes, the others stay, each checked apart."""
    from dlsik.geometry import Sphere

    robot = dlsik.load_robot("ur5")
    q = np.array([0.4, -1.2, 1.5, -0.8, 1.1, 0.3])
    T = robot.fk(q)
    elbow = robot.frames(q)[2, :3, 3]
    col = dlsik.Collision(dlsik.Scene({"ball": Sphere(elbow, 0.05)}), min_distance=0.01)
    plain = solve_ik_all(robot, T, q0=q)
    free = solve_ik_all(robot, T, q0=q, collision=col)
    assert wrapped_distance(plain[0].q, q) < 1e-6  # the premise: q's solution without the check
    assert 1 <= len(free) < len(plain)
    assert all(wrapped_distance(s.q, q) > 1e-3 for s in free)
    for s in free:
        assert s.min_distance is not None and s.min_distance >= 0.01
        d = robot.distances(s.q, col.scene)
        assert min(v for v, (a, b) in zip(d.distance, d.pairs) if b == "ball") >= 0.01


# spherical-wrist arms of the two other shoulder cases of the closed form (docs/ik_all.md):
# axes 1 and 2 skew (a shoulder offset a1 and d2), and axes 1 and 2 parallel
_PI = math.pi
_SHOULDERS = {
    "general": ((0.15, _PI / 2, 0.5, 0), (0.45, 0, 0.1, 0), (0.05, -_PI / 2, 0.12, 0), (0, _PI / 2, 0.4, 0),
                (0, -_PI / 2, 0, 0), (0, 0, 0.1, 0)),
    "parallel": ((0.4, 0, 0.5, 0), (0.35, _PI / 2, 0.0, 0), (0.05, -_PI / 2, 0.1, 0), (0, _PI / 2, 0.3, 0),
                 (0, -_PI / 2, 0, 0), (0, 0, 0.1, 0)),
}


@pytest.mark.parametrize("case", sorted(_SHOULDERS))
def test_other_shoulder_geometries_match_a_dense_search(case: str) -> None:
    robot = dlsik.Robot.from_dh(_SHOULDERS[case], "standard", lower=[-_PI] * 6, upper=[_PI] * 6, name=case)
    F, jtype = robot.chain
    g = wrist_geometry(F, jtype, robot.lower, robot.upper)
    assert g is not None and g.case == case
    for q, T, S in generic_targets(robot, dense_solutions, 3, seed=10):
        seeds = pieper_seeds(g, T)
        exact = [s for s in seeds if np.abs(robot.fk(s) - T).max() < 1e-12]
        assert len(exact) == len(S)  # one exact seed per solution (the closed form alone finds them all)
        sols = solve_ik_all(robot, T, q0=q)
        assert len(sols) == inside_count(robot, S)
        _check_verified(robot, T, sols)
        _covers(sols, S, robot)


def test_a_tiny_timeout_still_gives_only_verified_solutions() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.array([0.4, -1.2, 1.5, -0.8, 1.1, 0.3]))
    sols = solve_ik_all(robot, T, timeout=1e-9)
    assert len(sols) < 8  # the clock stopped the random starts after their first burst
    _check_verified(robot, T, sols)


@pytest.mark.parametrize("name", ["puma560", "irb2000"])
def test_singular_targets_give_q0_first(name: str) -> None:
    """On a singularity a joint is free (q4 with axes 4 and 6 aligned, q1 with the wrist centre
    on axis 1): the closed form takes it from q0, so q0's own configuration comes first."""
    robot = dlsik.load_robot(name)
    for config in robot.configurations:
        q = robot.configuration(config)
        sols = solve_ik_all(robot, robot.fk(q), q0=q)
        assert sols, config
        _check_verified(robot, robot.fk(q), sols)
        assert np.linalg.norm(sols[0].q - q) < 1e-4, config


def test_a_urdf_arm_gets_the_closed_form_from_its_geometry() -> None:
    """rtb-data's KUKA KR 210 URDF: the wrist is found from the axes (whatever the model's
    wrist_offset says), and the closed form's count matches a dense restart search."""
    import warnings

    from dlsik.bench.data import rtbdata_xacro

    root = rtbdata_xacro()
    path = None if root is None else root / "kuka_description" / "kuka_kr210" / "urdf" / "kr210l150.urdf"
    if path is None or not path.is_file():
        pytest.skip("rtb-data's KR 210 URDF is not installed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the URDF's own warnings are not this test's subject
        robot = dlsik.Robot.from_urdf(path, tip="tool0")
    F, jtype = robot.chain
    assert wrist_geometry(F, jtype, robot.lower, robot.upper) is not None
    for q, T, S in generic_targets(robot, dense_solutions, 2, seed=20):
        sols = solve_ik_all(robot, T, q0=q, method="pieper")
        assert len(sols) == inside_count(robot, S)
        _check_verified(robot, T, sols)
        _covers(sols, S, robot)


def test_an_arm_of_fewer_than_six_joints_gets_position_only_solutions_with_a_notice() -> None:
    import warnings

    from dlsik.errors import ReducedTaskWarning

    from few_joint_arms import five_joint_dh

    arm = five_joint_dh()
    T = arm.fk(np.array([0.3, 0.5, -0.8, 0.6, 0.2]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sols = dlsik.solve_ik_all(arm, T)
    assert any(issubclass(w.category, ReducedTaskWarning) for w in caught)
    assert sols and all(s.success for s in sols)
    for s in sols:
        assert np.linalg.norm(arm.fk(s.q)[:3, 3] - T[:3, 3]) < 1e-4
