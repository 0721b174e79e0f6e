"""robot.collision and robot.distances on a small URDF with every geometry kind."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dlsik
from dlsik import geometry as g
from dlsik.errors import UrdfError
from dlsik.model import _collision_kernels as CK
from dlsik.model._mesh_fit import MeshReadError
from dlsik.model.collision import packed_pairs
from collision_urdf import ARM, MESH_LINK, NEAR


@pytest.fixture(scope="module")
def arm() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(ARM, tip="tool")


def test_primitives_are_kept_and_a_bare_link_has_no_shape(arm: dlsik.Robot) -> None:
    m = arm.collision
    kinds = {lc.link: [type(s).__name__ for s in lc.shapes] for lc in m.links}
    assert kinds == {"base": ["Box"], "l1": ["Capsule"], "l2": ["Capsule"], "l3": ["Sphere"], "bare": [],
                     "tool": ["Box"]}
    assert "no <collision> element" in m.link("bare").note
    assert m.link("tool").body == 4  # fixed to the last joint's link
    l2 = m.link("l2").shapes[0]
    np.testing.assert_allclose(sorted([l2.a[0], l2.b[0]]), [0.0, 0.4], atol=1e-12)  # URDF capsule: exact
    assert l2.radius == 0.04


def test_cylinder_capsule_contains_the_cylinder(arm: dlsik.Robot) -> None:
    cap = arm.collision.link("l1").shapes[0]
    rim = [np.array([0.05 * np.cos(t), 0.05 * np.sin(t), z]) for t in np.linspace(0, 2 * np.pi, 13) for z in (0.0, 0.5)]
    for p in rim:
        assert g.distance(g.Sphere(p, 0.0), cap).distance <= 1e-12
    assert cap.radius < 0.06  # and not much larger


def test_exclusions_and_their_reasons(arm: dlsik.Robot) -> None:
    m = arm.collision
    assert m.excluded[("base", "l1")] == "adjacent (one joint apart)"
    assert m.excluded[("l3", "tool")] == "adjacent (one joint apart)"
    assert set(m.self_pairs) == {("base", "l2"), ("base", "l3"), ("base", "tool"), ("l1", "l3"), ("l1", "tool"),
                                 ("l2", "tool")}


def _sphere_to_cylinder(ball: g.Sphere, T: np.ndarray, *, radius: float, z0: float, z1: float) -> float:
    """Distance of a sphere (apart) to the cylinder on T's z axis between z0 and z1."""
    c = T[:3, :3].T @ (ball.center - T[:3, 3])
    axial = max(z0 - c[2], c[2] - z1, 0.0)
    radial = max(float(np.hypot(c[0], c[1])) - radius, 0.0)
    return float(np.hypot(axial, radial)) - ball.radius


def test_distances_equal_the_placed_shapes(arm: dlsik.Robot) -> None:
    q = np.array([0.3, 0.7, -1.1, 0.4])
    scene = dlsik.Scene({"ball": g.Sphere([0.3, 0.2, 0.6], 0.05)})
    d = arm.distances(q, scene)
    frames = {name: arm.fk(q, frame=name) for name in arm.frame_names}
    placed = {lc.link: [s.placed(frames[lc.link]) for s in lc.shapes] for lc in arm.collision.links}
    for (a, b), value in zip(d.pairs, d.distance):
        other = [scene.shape(b)] if b in scene else placed[b]
        ref = min(g.distance(x, y).distance for x in placed[a] for y in other)
        if a == "l1" and isinstance(other[0], g.Sphere):
            # l1's capsule has its cylinder's flat ends: against a sphere, the distance to the
            # capsule between them is the distance to the cylinder itself
            # (rounded out by at most 1e-9 m, as the fit rounds its flat ends)
            ref = _sphere_to_cylinder(other[0], frames["l1"], radius=0.05, z0=0.0, z1=0.5)
            assert ref - 1e-9 <= value <= ref + 1e-12
            continue
        assert value == pytest.approx(ref, abs=1e-12)
    assert ("l3", "ball") in d.pairs


def test_batch_equals_one_by_one(arm: dlsik.Robot) -> None:
    scene = dlsik.Scene({"table": g.Plane([0, 0, 0.02], [0, 0, 1])})
    Q = arm.random_configurations(50, seed=3)
    D = arm.distances(Q, scene).distance
    assert D.shape == (50, len(arm.distances(Q[0], scene).pairs))
    for q, row in zip(Q, D):
        np.testing.assert_array_equal(arm.distances(q, scene).distance, row)


def test_group_minima_equal_the_full_kernel(arm: dlsik.Robot) -> None:
    # robot.distances takes shortcuts (plain capsule values first, flat ends only when they
    # can matter; a plane's value without its points): the minima must equal the full answers
    scene = dlsik.Scene({"ball": g.Sphere([0.3, 0.2, 0.5], 0.08), "table": g.Plane([0, 0, 0.03], [0.1, 0, 1])})
    packed = packed_pairs(arm, scene)
    sk, sr = scene.arrays()
    st = packed.new_work()
    for q in arm.random_configurations(200, seed=5):
        assert CK.distances(arm._F, arm._jtype, q, packed.ci, packed.cf, sk, sr, st)
        pair = packed.work(st).pair[:, 0]
        full = [pair[packed.table.group == k].min() for k in range(len(packed.names))]
        np.testing.assert_allclose(arm.distances(q, scene).distance, full, rtol=0, atol=1e-12)


def test_moving_an_obstacle_changes_the_next_call(arm: dlsik.Robot) -> None:
    scene = dlsik.Scene({"ball": g.Sphere([0.0, 0.0, 2.0], 0.1)})
    q = np.zeros(4)
    before = arm.distances(q, scene).distance
    T = np.eye(4)
    T[:3, 3] = [0.2, 0.0, -1.4]
    scene.move("ball", T)
    after = arm.distances(q, scene).distance
    moved = arm.distances(q, dlsik.Scene({"ball": g.Sphere([0.2, 0.0, 0.6], 0.1)})).distance
    np.testing.assert_allclose(after, moved, atol=1e-15)
    assert not np.array_equal(after, before)


def test_gradient_matches_finite_differences(arm: dlsik.Robot) -> None:
    scene = dlsik.Scene({"ball": g.Sphere([0.5, 0.3, 0.4], 0.05)})
    q = np.array([0.3, 0.7, -1.1, 0.4])
    packed = packed_pairs(arm, scene)
    m = arm.collision
    S = m.shapes.kinds.shape[0]
    sk, sr = scene.arrays()
    st = packed.new_work()
    assert CK.distances(arm._F, arm._jtype, q, packed.ci, packed.cf, sk, sr, st)
    work, table = packed.work(st), packed.table
    for p in range(table.pairs.shape[0]):
        i, j = table.pairs[p]
        row = np.empty(4)
        assert tuple(packed.bodies[p]) == (m.shapes.body[i], m.shapes.body[j] if j < S else -1)
        CK.distance_gradient(work.frames, arm._jtype, packed.bodies[p, 0], packed.bodies[p, 1], work.pair[p].copy(), row)
        h = 1e-7
        fd = np.empty(4)
        for k in range(4):
            dq = np.zeros(4)
            dq[k] = h
            fd[k] = (arm.distances(q + dq, scene).distance[table.group[p]]
                     - arm.distances(q - dq, scene).distance[table.group[p]]) / (2 * h)
        np.testing.assert_allclose(row, fd, atol=1e-6)


def test_pickled_robot_keeps_its_collision_model(arm: dlsik.Robot) -> None:
    q = np.array([0.1, 0.2, 0.3, 0.4])
    fresh = dlsik.Robot.from_urdf_string(ARM, tip="tool")
    before = pickle.loads(pickle.dumps(fresh))  # not built yet: built from the URDF after unpickling
    arm.collision
    again = pickle.loads(pickle.dumps(arm))  # built: travels fitted
    assert again._collision_spec.urdf is None and before._collision_spec.urdf is not None
    np.testing.assert_array_equal(again.distances(q).distance, arm.distances(q).distance)
    np.testing.assert_array_equal(before.distances(q).distance, arm.distances(q).distance)
    assert again.collision.excluded == arm.collision.excluded


def test_an_unknown_srdf_link_raises(tmp_path) -> None:
    srdf = tmp_path / "toy.srdf"
    srdf.write_text('<robot name="toy"><disable_collisions link1="base" link2="l9" reason="x"/></robot>')
    with pytest.raises(UrdfError, match=r"srdf: <disable_collisions> .*unknown link 'l9'; links of the URDF: base, l1"):
        dlsik.Robot.from_urdf_string(ARM, tip="tool", srdf=srdf)


def test_srdf_pairs_are_excluded(tmp_path) -> None:
    srdf = tmp_path / "toy.srdf"
    srdf.write_text('<robot name="toy"><disable_collisions link1="tool" link2="base" reason="Never"/></robot>')
    robot = dlsik.Robot.from_urdf_string(ARM, tip="tool", srdf=srdf)
    assert robot.collision.excluded[("base", "tool")] == "disabled in the SRDF"


def test_an_unreadable_mesh_raises_naming_the_link(tmp_path) -> None:
    bad = tmp_path / "broken.stl"
    bad.write_bytes(b"not a mesh at all")
    urdf = tmp_path / "m.urdf"
    urdf.write_text(MESH_LINK.format(filename="broken.stl"))
    robot = dlsik.Robot.from_urdf(urdf, tip="b")
    with pytest.raises(MeshReadError, match=r"link 'b' <collision> .*cannot read mesh"):
        robot.collision


def test_an_unknown_package_raises_naming_it(tmp_path) -> None:
    urdf = tmp_path / "m.urdf"
    urdf.write_text(MESH_LINK.format(filename="package://nowhere_pkg/meshes/b.stl"))
    robot = dlsik.Robot.from_urdf(urdf, tip="b")
    with pytest.raises(UrdfError, match=r"cannot locate package 'nowhere_pkg'.*packages=\{'nowhere_pkg': PATH\}"):
        robot.distances(np.zeros(1))


def test_a_robot_without_geometry_has_no_pairs() -> None:
    robot = dlsik.load_robot("irb2000")
    assert robot.collision.links == ()
    d = robot.distances(np.zeros(robot.dof), dlsik.Scene({"ball": g.Sphere([1, 0, 0], 0.1)}))
    assert d.pairs == () and d.distance.shape == (0,)


def test_a_relative_mesh_becomes_an_enclosing_capsule(tmp_path) -> None:
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.cylinder(radius=0.04, height=0.3, sections=24)
    mesh.apply_translation([0.1, 0.0, 0.0])
    (tmp_path / "meshes").mkdir()
    mesh.export(tmp_path / "meshes" / "part.stl")
    urdf = tmp_path / "m.urdf"
    urdf.write_text(MESH_LINK.format(filename="meshes/part.stl").replace("<geometry>", '<origin xyz="0 0 0.5"/><geometry>'))
    link = dlsik.Robot.from_urdf(urdf, tip="b").collision.link("b")
    (cap,), (source,), (margin,) = link.shapes, link.sources, link.margins
    assert source == "mesh part.stl -> capsule" and 0.0 < margin < 0.02
    for v in mesh.vertices + [0.0, 0.0, 0.5]:
        assert g.distance(g.Sphere(v, 0.0), cap).distance <= 0.0
    assert cap.radius < 0.045


def test_a_xacro_robot_reads_its_collision_elements(tmp_path) -> None:
    pytest.importorskip("xacro")
    path = tmp_path / "toy.urdf.xacro"
    path.write_text(ARM.replace('<robot name="toy">', '<robot name="toy" xmlns:xacro="http://www.ros.org/wiki/xacro">'))
    robot = dlsik.Robot.from_xacro(path, tip="tool")
    assert [type(s).__name__ for s in robot.collision.link("base").shapes] == ["Box"]


def test_bad_q_and_scene_raise(arm: dlsik.Robot) -> None:
    from dlsik.errors import InputError, NonFiniteError

    with pytest.raises(NonFiniteError, match="q: expected finite values"):
        arm.distances(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(NonFiniteError, match="q: expected finite values"):
        arm.distances(np.array([[0.0, 0.0, np.inf, 0.0]]))
    with pytest.raises(InputError, match="scene: expected a dlsik.Scene or None, got dict"):
        arm.distances(np.zeros(4), {"ball": g.Sphere([0, 0, 0], 0.1)})


def test_pairs_touching_at_mid_range_are_excluded() -> None:
    big = ARM.replace('<sphere radius="0.06"/>', '<sphere radius="0.7"/>')  # l3's ball reaches the base
    m = dlsik.Robot.from_urdf_string(big, tip="tool").collision
    assert m.excluded[("base", "l3")] == "touching at the mid-range configuration"
    assert ("base", "l3") not in m.self_pairs


def test_pairs_always_near_are_excluded_and_shown() -> None:
    m = dlsik.Robot.from_urdf_string(NEAR, tip="l3").collision
    why = m.excluded[("base", "l2")]  # 5 mm apart at every q: could never be held 1 cm apart
    assert why == "always near: closer than 10 mm at every one of 1000 sampled configurations (at most 5.0 mm)"
    assert ("base", "l2") not in m.self_pairs
    assert ("base", "l3") in m.self_pairs  # apart at some samples: kept
    assert f"excluded base - l2: {why}" in str(m)


def test_the_fast_single_call_equals_the_validated_one(arm: dlsik.Robot) -> None:
    from dlsik.errors import NonFiniteError, ShapeError

    scene = dlsik.Scene({"ball": g.Sphere([0.5, 0.3, 0.4], 0.05)})
    q = np.array([0.3, 0.7, -1.1, 0.4])
    arm.distances(q, scene)  # the pair list is kept: the next call takes the compiled fast path
    fast = arm.distances(q, scene).distance
    assert np.array_equal(fast, arm.distances(q.tolist(), scene).distance)  # a list: the validating path
    strided = np.zeros(8)[::2]
    strided[:] = q
    assert np.array_equal(fast, arm.distances(strided, scene).distance)
    with pytest.raises(ShapeError, match=r"q: expected shape \(4,\) or \(\*, 4\), got \(5,\)"):
        arm.distances(np.zeros(5), scene)
    with pytest.raises(NonFiniteError, match="q: expected finite values"):
        arm.distances(np.array([0.0, 0.0, np.nan, 0.0]), scene)
