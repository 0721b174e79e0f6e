"""Fuzz kinematic trees: random URDF trees and random tip sets load a correct tree or raise from the
DlsikError tree.

A random tree of links (each below an earlier one) with fixed, revolute, continuous and
prismatic joints, random origins and axes (sometimes zero or non-finite), and a random tuple
of tips (sometimes repeated, an ancestor of another, the base or an unknown name). The oracle:
``Robot.from_urdf_string(xml, tip=tips)`` either raises a :class:`dlsik.DlsikError` or returns
a model whose tip poses equal an independent numpy composition of the XML along each tip's
path, whose every frame's pose is the same composition, and whose Jacobian columns are zero
exactly for the joints off each tip's path.

Deterministic in CI (``derandomize=True``, a fixed number of examples); ``DLSIK_FUZZ=long``
runs many more with fresh random seeds.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=1500 if LONG else 40, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

TYPES = ("fixed", "revolute", "continuous", "prismatic")
VALUE = st.one_of(st.floats(-1.0, 1.0), st.sampled_from([0.0, 1e-9, float("nan"), float("inf"), 1e7]))


@st.composite
def trees(draw: st.DrawFn) -> dict:
    """Links 0 .. m-1 (link 0 the root), joint i-1 from parent[i] to link i, and a tip tuple."""
    m = draw(st.integers(2, 10))
    parent = [None] + [draw(st.integers(0, i - 1)) for i in range(1, m)]
    joints = []
    for i in range(1, m):
        poison = draw(st.integers(0, 30)) == 0
        xyz = [draw(VALUE if poison else st.floats(-0.5, 0.5)) for _ in range(3)]
        rpy = [draw(st.floats(-3.2, 3.2)) for _ in range(3)]
        axis = [draw(VALUE if poison else st.floats(-1.0, 1.0)) for _ in range(3)]
        joints.append({"type": draw(st.sampled_from(TYPES[1:] if draw(st.integers(0, 3)) else TYPES)), "xyz": xyz, "rpy": rpy, "axis": axis})
    names = [f"l{i}" for i in range(m)]
    leaves = [n for i, n in enumerate(names) if i not in parent]
    if draw(st.integers(0, 3)) > 0:  # mostly distinct leaves: a tree loads; else anything
        tips = tuple(draw(st.lists(st.sampled_from(leaves), min_size=1, max_size=4, unique=True)))
    else:
        tips = tuple(draw(st.lists(st.sampled_from(names + ["nope"]), min_size=1, max_size=4)))
    return {"parent": parent, "joints": joints, "tips": tips, "names": names}


def _xml(tree: dict) -> str:
    out = ['<robot name="fuzz">'] + [f'<link name="{n}"/>' for n in tree["names"]]
    for i, j in enumerate(tree["joints"], 1):
        f = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
        limit = '<limit lower="-1.5" upper="1.5" velocity="1"/>' if j["type"] in ("revolute", "prismatic") else ""
        out.append(f'<joint name="j{i}" type="{j["type"]}"><parent link="l{tree["parent"][i]}"/><child link="l{i}"/>'
                   f'<origin xyz="{f(j["xyz"])}" rpy="{f(j["rpy"])}"/><axis xyz="{f(j["axis"])}"/>{limit}</joint>')
    return "\n".join(out + ["</robot>"])


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def _origin(j: dict) -> np.ndarray:
    r, p, y = j["rpy"]
    T = np.eye(4)
    T[:3, :3] = _rot(np.array([0, 0, 1.0]), y) @ _rot(np.array([0, 1.0, 0]), p) @ _rot(np.array([1.0, 0, 0]), r)
    T[:3, 3] = j["xyz"]
    return T


def _pose(tree: dict, link: int, q: dict[str, float]) -> np.ndarray:
    """The independent composition base -> link (joint values by name)."""
    path = []
    while link != 0:
        path.append(link)
        link = tree["parent"][link]
    T = np.eye(4)
    for i in reversed(path):
        j = tree["joints"][i - 1]
        T = T @ _origin(j)
        if j["type"] != "fixed":
            axis = np.array(j["axis"]) / np.linalg.norm(j["axis"])
            M = np.eye(4)
            if j["type"] == "prismatic":
                M[:3, 3] = axis * q[f"j{i}"]
            else:
                M[:3, :3] = _rot(axis, q[f"j{i}"])
            T = T @ M
    return T


def _path_joints(tree: dict, link: int) -> set[str]:
    out = set()
    while link != 0:
        if tree["joints"][link - 1]["type"] != "fixed":
            out.add(f"j{link}")
        link = tree["parent"][link]
    return out


@FUZZ
@given(trees(), st.integers(0, 2**32 - 1))
def test_random_trees_load_correctly_or_raise_cleanly(tree: dict, seed: int) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            robot = dlsik.Robot.from_urdf_string(_xml(tree), tip=tree["tips"])
        except DlsikError:
            return
    tips = tree["tips"]
    assert robot.tips == tips
    q = robot.random_configurations(1, seed=seed % 1000)[0]
    values = dict(zip(robot.joint_names, q))
    index = {n: i for i, n in enumerate(tree["names"])}
    T = robot.fk(q)
    J = robot.jacobian(q)
    if len(tips) == 1:
        T, J = T[None], J
    for t, name in enumerate(tips):
        expected = _pose(tree, index[name], values)
        np.testing.assert_allclose(T[t], expected, atol=1e-9)
        on_path = _path_joints(tree, index[name])
        assert on_path <= set(robot.joint_names)
        for c, joint in enumerate(robot.joint_names):
            column = J[6 * t:6 * t + 6, c]
            if joint not in on_path:
                assert not column.any(), (name, joint)
    for frame in robot.frame_names:
        np.testing.assert_allclose(robot.fk(q, frame=frame), _pose(tree, index[frame], values), atol=1e-9)
    assert all(p < i for i, p in enumerate(getattr(robot, "parents", range(-1, robot.dof - 1))))
