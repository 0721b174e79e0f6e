"""robot.collision and robot.distances on a kinematic tree (the dual-Panda test URDF with a
capsule per arm link): its links, the arm-to-arm pairs, the exclusions, batch = single calls."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dlsik
from dlsik import geometry as g
from dlsik.model._mesh_fit import MeshReadError
from collision_tree_urdf import TIPS, dual_panda


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


def test_every_arm_link_of_the_tree_has_its_shape(tree: dlsik.Robot) -> None:
    m = tree.collision
    with_shapes = {lc.link for lc in m.links if lc.shapes}
    assert with_shapes == {f"{s}_panda_{p}" for s in ("left", "right") for p in
                           ("link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand")}
    assert m.link("left_panda_link3").body == tree.joint_names.index("left_panda_joint3") + 1


def test_arm_to_arm_pairs_are_checked(tree: dlsik.Robot) -> None:
    pairs = set(tree.collision.self_pairs)
    assert ("left_panda_hand", "right_panda_hand") in pairs
    assert ("left_panda_link5", "right_panda_link7") in pairs


def test_adjacent_links_and_links_on_one_body_are_excluded(tree: dlsik.Robot) -> None:
    ex = tree.collision.excluded
    assert ex[("left_panda_link3", "left_panda_link4")] == "adjacent (one joint apart)"
    assert ex[("left_panda_link0", "right_panda_link0")] == "same body (fixed together)"  # both on the torso
    # siblings on different branches are two joints apart: kept unless they touch
    assert ("left_panda_link1", "right_panda_link1") in tree.collision.self_pairs


def test_a_tree_distance_equals_the_placed_shapes(tree: dlsik.Robot) -> None:
    q = tree.random_configurations(1, seed=3)[0]
    d = tree.distances(q)
    k = d.pairs.index(("left_panda_hand", "right_panda_hand"))
    m = tree.collision
    shapes = []
    for name in ("left_panda_hand", "right_panda_hand"):
        lc = m.link(name)
        T = tree.fk(q, frame=name)
        shapes.append(lc.shapes[0].placed(T))
    assert abs(d.distance[k] - g.distance(*shapes).distance) < 1e-12


def test_tree_batch_equals_one_by_one(tree: dlsik.Robot) -> None:
    scene = dlsik.Scene({"ball": g.Sphere([0.5, 0.2, 0.9], 0.1), "table": g.Plane([0, 0, 0.3], [0, 0, 1])})
    Q = tree.random_configurations(40, seed=4)
    D = tree.distances(Q, scene).distance
    one = np.array([tree.distances(q, scene).distance for q in Q])
    assert D.shape == (40, len(tree.distances(Q[0], scene).pairs))
    assert np.array_equal(D, one)  # bit for bit


def test_a_pickled_tree_keeps_its_model(tree: dlsik.Robot) -> None:
    q = tree.random_configurations(1, seed=5)[0]
    back = pickle.loads(pickle.dumps(tree))
    assert back.collision.self_pairs == tree.collision.self_pairs
    assert np.array_equal(back.distances(q).distance, tree.distances(q).distance)


def test_an_srdf_on_a_tree_excludes_its_pairs(tmp_path) -> None:
    srdf = tmp_path / "dual.srdf"
    srdf.write_text('<robot name="dual_panda"><disable_collisions link1="left_panda_hand" '
                    'link2="right_panda_hand" reason="Never"/></robot>')
    robot = dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS, srdf=srdf)
    assert robot.collision.excluded[("left_panda_hand", "right_panda_hand")] == "disabled in the SRDF"


def test_an_unreadable_mesh_of_a_tree_raises_naming_the_file(tmp_path) -> None:
    bad = tmp_path / "broken.stl"
    bad.write_bytes(b"not a mesh at all")
    text = dual_panda().replace('<link name="left_panda_link6">',
                                f'<link name="left_panda_link6"><collision><geometry><mesh filename="{bad}"/></geometry>'
                                f'</collision>', 1)
    robot = dlsik.Robot.from_urdf_string(text, tip=TIPS)
    with pytest.raises(MeshReadError, match=r"link 'left_panda_link6' <collision> .*cannot read mesh .*broken\.stl"):
        robot.distances(robot.mid_configuration())
