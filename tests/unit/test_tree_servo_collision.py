"""Collision avoidance in the servo step of a kinematic tree (the dual-Panda test tree with a
capsule per arm link): the damper rows follow the tree's paths, arm-to-arm pairs are held,
nothing changes when no pair is near, and steps and recordings report as a chain's do."""

from __future__ import annotations

import numpy as np
import pytest
from collision_tree_urdf import TIPS, dual_panda

import dlsik
from dlsik import geometry as g
from dlsik.clik._tree_collide import tree_distance_gradient
from dlsik.errors import DlsikError, InputError
from dlsik.ik._collision import FreeCheck
from dlsik.model import _collision_kernels as CK
from dlsik.model.collision import _full_table

TOL = 1e-5  # the guarantee: no sample closer than min_distance - TOL
LEFT, RIGHT = TIPS


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


def _zero_twists() -> dict[str, np.ndarray]:
    return {LEFT: np.zeros(6), RIGHT: np.zeros(6)}


def _hands_to_each_other(tree: dlsik.Robot, q0: np.ndarray, duration: float = 1.0) -> dict[str, dlsik.Trajectory]:
    """Each hand on a line to the other hand's start: without collision avoidance they collide."""
    T = tree.fk(q0)
    out = {}
    for i, tip in enumerate(TIPS):
        T1 = T[i].copy()
        T1[:3, 3] = T[1 - i][:3, 3]
        out[tip] = dlsik.Trajectory.line(T[i], T1, duration=duration)
    return out


def _is_arm_to_arm(pair: tuple[str, str]) -> bool:
    return {pair[0].split("_")[0], pair[1].split("_")[0]} == {"left", "right"}


def test_both_hands_driven_at_each_other_stay_min_distance_apart(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    col = dlsik.Collision(None, min_distance=0.01, influence=0.1)
    check = FreeCheck(tree, col)
    trajs = _hands_to_each_other(tree, q0)
    free = dlsik.track(tree, trajs, q0)
    assert check.distances(free.q).min() < 0.0  # without the constraint the arms go through each other
    rec = dlsik.track(tree, trajs, q0, collision=col)
    assert check.distances(rec.q).min() >= 0.01 - TOL
    assert rec.min_distance.min() >= 0.01 - TOL
    held = [rec.collision_pairs[k] for k in np.flatnonzero(rec.collision_active.any(axis=0))]
    assert held and all(_is_arm_to_arm(p) for p in held)
    assert not rec.position_limits.exceeded and not rec.speed_limits.exceeded


def test_no_pair_within_the_influence_distance_leaves_the_tree_step_unchanged(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    scene = dlsik.Scene({"far": g.Sphere([3.0, 3.0, 3.0], 0.05)})
    col = dlsik.Collision(scene, self_collision=False, min_distance=0.005, influence=0.01)
    tasks = (dlsik.tasks.Posture(),)
    plain, guarded = dlsik.Clik(tree, tasks=tasks), dlsik.Clik(tree, tasks=tasks, collision=col)
    T = tree.fk(q0)
    T[0, :3, 3] += (0.01, -0.02, 0.01)
    T[1, :3, 3] += (-0.02, 0.01, 0.02)
    poses = {LEFT: T[0], RIGHT: T[1]}
    q = q0.copy()
    for _ in range(30):
        a, b = plain.step(q, poses, _zero_twists()), guarded.step(q, poses, _zero_twists())
        np.testing.assert_allclose(b.dq, a.dq, rtol=0, atol=1e-12)
        assert b.active_pairs == () and b.min_distance > 0.01
        q = q + 1e-3 * a.dq


def test_a_hand_moved_into_a_ball_stops_at_min_distance_and_names_the_pair(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = tree.fk(q0)
    p = T[0][:3, 3]
    scene = dlsik.Scene({"ball": g.Sphere(p + (0.0, -0.15, 0.0), 0.05)})
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    T1 = T[0].copy()
    T1[:3, 3] += (0.0, -0.3, 0.0)
    trajs = {LEFT: dlsik.Trajectory.line(T[0], T1, duration=1.0), RIGHT: dlsik.Trajectory.line(T[1], T[1], duration=1.0)}
    rec = dlsik.track(tree, trajs, q0, collision=col)
    assert FreeCheck(tree, col).distances(rec.q).min() >= 0.01 - TOL
    held = {rec.collision_pairs[k] for k in np.flatnonzero(rec.collision_active.any(axis=0))}
    assert any(b == "ball" and a.startswith("left_") for a, b in held)
    assert np.linalg.norm(rec.frame_error[-1, 0, :3]) > 0.05  # the ball is in the way


def test_a_step_reports_min_distance_and_active_pairs(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = tree.fk(q0)
    scene = dlsik.Scene({"ball": g.Sphere(T[0][:3, 3] + (0.0, -0.07, 0.0), 0.04)})
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    clik = dlsik.Clik(tree, collision=col)
    assert clik.collision is col
    target = T[0].copy()
    target[:3, 3] += (0.0, -0.1, 0.0)
    s = clik.step(q0, {LEFT: target, RIGHT: T[1]}, _zero_twists())
    assert s.min_distance == pytest.approx(float(tree.distances(q0, scene).distance.min()), abs=1e-12)
    assert ("left_panda_hand", "ball") in s.active_pairs


def test_a_start_inside_min_distance_is_driven_out_not_raised(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = tree.fk(q0)
    scene = dlsik.Scene({"ball": g.Sphere(T[0][:3, 3], 0.03)})  # overlaps the left hand's capsule
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    trajs = {LEFT: dlsik.Trajectory.line(T[0], T[0], duration=1.0), RIGHT: dlsik.Trajectory.line(T[1], T[1], duration=1.0)}
    rec = dlsik.track(tree, trajs, q0, collision=col)
    assert rec.min_distance[0] < 0.0
    assert rec.min_distance[-1] > rec.min_distance[0] + 0.02  # pushed apart
    assert not rec.position_limits.exceeded


def test_a_chain_with_frame_tasks_takes_collision_as_the_chain_step_does() -> None:
    panda = dlsik.load_robot("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    scene = dlsik.Scene({"ball": g.Sphere(panda.fk(q0, frame="panda_joint4")[:3, 3] + (0.0, 0.2, 0.0), 0.05)})
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    tasks = (dlsik.tasks.Frame("panda_joint4", position_only=True),)
    T = panda.fk(q0)
    clik = dlsik.Clik(panda, tasks=tasks, collision=col)
    s = clik.step(q0, T, np.zeros(6))
    assert s.min_distance == pytest.approx(float(panda.distances(q0, scene).distance.min()), abs=1e-12)


def _pair_rows(tree: dlsik.Robot, q: np.ndarray, scene: dlsik.Scene) -> tuple[list[tuple[str, str]], np.ndarray, np.ndarray]:
    """The pairs' names, distances (P,) and damper rows dd/dq (P, n) of the tree kernels at q."""
    model = tree.collision
    table, names = _full_table(model, scene)
    S, P, G = model.shapes.kinds.shape[0], table.pairs.shape[0], len(names)
    assert P == G  # one shape per link: a pair is a group
    ci, cf = CK.pack(model.shapes, table, G)
    st = CK.new_work(tree.dof, S, P, G)
    sk, sr = scene.arrays()
    assert CK.tree_distances(tree.tree, q, ci, cf, sk, sr, st)
    work = CK.work_views(st, tree.dof, S, P, G)
    rows = np.zeros((P, tree.dof))
    for p in range(P):
        i, j = table.pairs[p]
        body_b = int(model.shapes.body[j]) if j < S else -1
        tree_distance_gradient(tree.tree, work.frames, int(model.shapes.body[i]), body_b, work.pair[p], rows[p])
    return [names[int(k)] for k in table.group], work.pair[:, 0].copy(), rows


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_damper_row_matches_finite_differences_of_its_distance(tree: dlsik.Robot, seed: int) -> None:
    q = tree.random_configurations(1, seed=seed)[0]
    scene = dlsik.Scene({"ball": g.Sphere([0.6, 0.1, 0.8], 0.1), "post": g.Capsule([0.5, -0.5, 0.2], [0.5, -0.5, 1.4], 0.05),
                         "table": g.Plane([0.0, 0.0, 0.2], [0.0, 0.0, 1.0]), "crate": g.Box(np.eye(4), [0.3, 0.2, 0.1])})
    names, d, rows = _pair_rows(tree, q, scene)
    order = {name: k for k, name in enumerate(tree.distances(q, scene).pairs)}
    h = 1e-6
    fd = np.empty_like(rows)
    for j in range(tree.dof):
        e = np.zeros(tree.dof)
        e[j] = h
        dp, dm = tree.distances(q + e, scene).distance, tree.distances(q - e, scene).distance
        fd[:, j] = [(dp[order[nm]] - dm[order[nm]]) / (2 * h) for nm in names]
    ok = d > 1e-3  # separated pairs: the distance is smooth there
    assert ok.sum() > 100
    np.testing.assert_allclose(rows[ok], fd[ok], rtol=0, atol=2e-6)


def test_a_damper_row_has_zero_columns_off_its_bodies_paths(tree: dlsik.Robot) -> None:
    q = tree.random_configurations(1, seed=5)[0]
    scene = dlsik.Scene({"ball": g.Sphere([0.6, 0.4, 0.8], 0.1)})
    names, _, rows = _pair_rows(tree, q, scene)
    right = [k for k, jn in enumerate(tree.joint_names) if jn.startswith("right_")]
    left = [k for k, jn in enumerate(tree.joint_names) if jn.startswith("left_")]
    k = names.index(("left_panda_hand", "ball"))
    assert np.all(rows[k, right] == 0.0) and np.any(rows[k, left] != 0.0)
    k = names.index(("left_panda_hand", "right_panda_hand"))
    assert np.any(rows[k, right] != 0.0) and np.any(rows[k, left] != 0.0)


def test_bad_collision_input_on_a_tree_raises_naming_the_argument(tree: dlsik.Robot) -> None:
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got int"):
        dlsik.Clik(tree, collision=42)
    weighted = dlsik.DampedInverse(weights=np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5]))
    with pytest.raises(DlsikError, match="inverse: constraint rows \\(collision avoidance\\) need an unweighted"):
        dlsik.Clik(tree, inverse=weighted, collision=dlsik.Collision())
    q0 = tree.mid_configuration()
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got str"):
        dlsik.track(tree, _hands_to_each_other(tree, q0), q0, collision="table")


def test_a_tree_recording_keeps_the_collision_fields(tree: dlsik.Robot, tmp_path) -> None:  # type: ignore[no-untyped-def]
    q0 = tree.mid_configuration()
    rec = dlsik.track(tree, _hands_to_each_other(tree, q0), q0, collision=dlsik.Collision(None))
    assert rec.collision_active.any()
    back = dlsik.Recording.load(rec.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back.min_distance, rec.min_distance)
    np.testing.assert_array_equal(back.collision_active, rec.collision_active)
    assert back.collision_pairs == rec.collision_pairs and ("left_panda_hand", "right_panda_hand") in back.collision_pairs


# a small tree with a prismatic lift under two two-link arms, a capsule per link: the damper rows
# of prismatic and revolute joints, on shared and own joints
LIFT_TREE = """<robot name="lift">
  <link name="base"/><link name="lift"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="la"><collision><origin xyz="0.15 0 0"/><geometry><capsule radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="lb"><collision><origin xyz="0.1 0 0"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision></link>
  <link name="ra"><collision><origin xyz="0.15 0 0"/><geometry><capsule radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="rb"><collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <link name="ltip"/><link name="rtip"/>
  <joint name="z" type="prismatic"><parent link="base"/><child link="lift"/><origin xyz="0 0 0.3"/>
    <axis xyz="0.1 0 1"/><limit lower="-0.2" upper="0.2" velocity="1"/></joint>
  <joint name="l1" type="revolute"><parent link="lift"/><child link="la"/><origin xyz="0 0.15 0.1" rpy="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="2"/></joint>
  <joint name="l2" type="prismatic"><parent link="la"/><child link="lb"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0.2 0"/><limit lower="-0.1" upper="0.1" velocity="1"/></joint>
  <joint name="r1" type="revolute"><parent link="lift"/><child link="ra"/><origin xyz="0 -0.15 0.1" rpy="-0.3 0 0"/>
    <axis xyz="0 0.3 1"/><limit lower="-2" upper="2" velocity="2"/></joint>
  <joint name="r2" type="revolute"><parent link="ra"/><child link="rb"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="2"/></joint>
  <joint name="lt" type="fixed"><parent link="lb"/><child link="ltip"/><origin xyz="0.2 0 0"/></joint>
  <joint name="rt" type="fixed"><parent link="rb"/><child link="rtip"/><origin xyz="0.2 0 0"/></joint>
</robot>"""


def test_rows_of_prismatic_and_shared_joints_match_finite_differences() -> None:
    lift = dlsik.Robot.from_urdf_string(LIFT_TREE, tip=("ltip", "rtip"))
    scene = dlsik.Scene({"ball": g.Sphere([0.4, 0.0, 0.5], 0.08), "floor": g.Plane([0.0, 0.0, 0.05], [0.0, 0.2, 1.0])})
    for seed in range(4):
        q = lift.random_configurations(1, seed=seed)[0]
        names, d, rows = _pair_rows(lift, q, scene)
        order = {name: k for k, name in enumerate(lift.distances(q, scene).pairs)}
        h = 1e-6
        fd = np.empty_like(rows)
        for j in range(lift.dof):
            e = np.zeros(lift.dof)
            e[j] = h
            dp, dm = lift.distances(q + e, scene).distance, lift.distances(q - e, scene).distance
            fd[:, j] = [(dp[order[nm]] - dm[order[nm]]) / (2 * h) for nm in names]
        ok = d > 1e-3
        np.testing.assert_allclose(rows[ok], fd[ok], rtol=0, atol=2e-6)
    names, _, rows = _pair_rows(lift, lift.random_configurations(1, seed=9)[0], scene)
    k = names.index(("lb", "rb"))  # arm to arm: both arms' own joints move the distance ...
    assert all(rows[k, lift.joint_names.index(j)] != 0.0 for j in ("l1", "l2", "r1", "r2"))
    # ... the shared lift translates both closest points alike: its column is the difference, 0
    assert abs(rows[k, lift.joint_names.index("z")]) < 1e-12


def test_a_moved_obstacle_is_seen_by_the_next_tree_step(tree: dlsik.Robot) -> None:
    q0 = tree.mid_configuration()
    T = tree.fk(q0)
    scene = dlsik.Scene({"ball": g.Sphere(T[0][:3, 3] + (0.0, -0.3, 0.0), 0.04)})
    col = dlsik.Collision(scene, self_collision=False)
    clik = dlsik.Clik(tree, collision=col)
    poses = {LEFT: T[0], RIGHT: T[1]}
    far = clik.step(q0, poses, _zero_twists()).min_distance
    move = np.eye(4)
    move[:3, 3] = (0.0, 0.2, 0.0)
    scene.move("ball", move)
    near = clik.step(q0, poses, _zero_twists()).min_distance
    assert near == pytest.approx(float(FreeCheck(tree, col).distances(q0).min()), abs=1e-12)
    assert near < far - 0.15
