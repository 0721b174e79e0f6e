"""Fuzz the URDF loader: mutated real URDFs load a correct model or raise UrdfError, within 2 s.

Mutations (one to three per example): drop, duplicate or rewire a ``<link>``/``<joint>`` (which
makes cycles, self-loops, second parents and missing links), drop a joint's sub-element, set an
attribute to a non-finite, huge, tiny, malformed or random value, change a joint's type. The
oracle: ``Robot.from_urdf_string`` either raises :class:`dlsik.UrdfError` or returns a model
whose FK equals an independent composition of the mutated XML (below, numpy + scipy only)
and, where Pinocchio loads the same text, Pinocchio's FK. Each call must end within 2 s (an
interval timer turns a hang into a failure).

Deterministic in CI (``derandomize=True``, a fixed number of examples); ``DLSIK_FUZZ=long``
(``make fuzz``) runs many more with fresh random seeds.
"""

from __future__ import annotations

import copy
import math
import os
import signal
import sys
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

import dlsik
from dlsik.errors import UrdfError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from kinematics_paths import erd_robots

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=2000 if LONG else 40, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
BUDGET_S = 2.0

TOY = """<robot name="toy"><link name="base_link"/><link name="l1"/><link name="l2"/><link name="tool0"/>
<link name="finger"/>
<joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.3" rpy="0.1 0 0"/>
<axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
<joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
<limit lower="0" upper="0.5" velocity="1" effort="1"/></joint>
<joint name="j3" type="continuous"><parent link="l2"/><child link="tool0"/><origin xyz="0 0.1 0" rpy="0 0.4 0.2"/>
<axis xyz="0 1 1"/></joint>
<joint name="g" type="revolute"><parent link="l2"/><child link="finger"/><limit lower="0" upper="1" velocity="1"/></joint>
</robot>"""


def _seeds() -> list[tuple[str, str, str]]:
    seeds = [("toy", TOY, "tool0")]
    erd = erd_robots()
    for name, rel, tip in (("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0"),
                           ("panda", "panda_description/urdf/panda.urdf", "panda_hand")):
        if erd is not None and (erd / rel).is_file():
            seeds.append((name, (erd / rel).read_text(), tip))
    return seeds


SEEDS = _seeds()
VALUES = ["nan", "inf", "-inf", "1e308", "-1e400", "1e-320", "abc", "", "1 2", "0 0 0", "1e6", "3.5", "-0",
          "0.1 0.2 0.3", "1e300 0 0", "0 nan 0", "1 inf 0", "2 -1 0.5"]
ATTRS = [("origin", "xyz"), ("origin", "rpy"), ("axis", "xyz"), ("limit", "lower"), ("limit", "upper"),
         ("limit", "velocity"), ("parent", "link"), ("child", "link")]
TYPES = ["fixed", "revolute", "continuous", "prismatic", "floating", "planar", "banana", ""]
MUTATION = st.tuples(st.sampled_from(["drop", "duplicate", "rewire", "drop_sub", "value", "type"]),
                     st.integers(0, 10**6), st.integers(0, 10**6), st.sampled_from(VALUES))


def _mutate(root: Any, kind: str, a: int, b: int, value: str) -> None:
    elements = [e for e in root if e.tag in ("link", "joint")]
    joints = [e for e in elements if e.tag == "joint"]
    links = [e.get("name") for e in elements if e.tag == "link"]
    if kind == "drop":
        root.remove(elements[a % len(elements)])
    elif kind == "duplicate":
        root.append(copy.deepcopy(elements[a % len(elements)]))
    elif kind == "rewire" and joints:
        j = joints[a % len(joints)]
        end = j.find("parent" if b % 2 else "child")
        if end is not None:
            end.set("link", links[b % len(links)] if b % 7 else "ghost")
    elif kind == "drop_sub" and joints:
        j = joints[a % len(joints)]
        if len(j):
            j.remove(j[b % len(j)])
    elif kind == "value" and joints:
        j = joints[a % len(joints)]
        tag, attr = ATTRS[b % len(ATTRS)]
        sub = j.find(tag)
        if sub is None:
            sub = etree.SubElement(j, tag)
        sub.set(attr, value)
    elif kind == "type" and joints:
        joints[a % len(joints)].set("type", TYPES[b % len(TYPES)])


@contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    """Fail (not hang) when the body runs longer than ``seconds``."""
    def expired(signum: int, frame: Any) -> None:
        raise TimeoutError(f"the URDF loader ran longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# ------------------------------------------------------------------ independent reference FK


def _rpy(rpy: list[float]) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z = Rz Ry Rx


def _reference_fk(root: Any, tip: str, q: dict[str, float]) -> np.ndarray:
    """Root-to-tip product of origin @ motion for the first joint whose child is each link."""
    by_child = {}
    for j in root:
        if j.tag == "joint":
            by_child.setdefault(j.find("child").get("link"), j)
    T = np.eye(4)
    link = tip
    while link in by_child:
        j = by_child[link]
        o = j.find("origin")
        A = np.eye(4)
        if o is not None:
            A[:3, 3] = [float(v) for v in (o.get("xyz") or "0 0 0").split()]
            A[:3, :3] = _rpy([float(v) for v in (o.get("rpy") or "0 0 0").split()])
        M = np.eye(4)
        if j.get("type") != "fixed":
            axis_el = j.find("axis")
            axis = np.array([float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()])
            axis = axis / np.linalg.norm(axis)
            if j.get("type") == "prismatic":
                M[:3, 3] = axis * q[j.get("name")]
            else:
                from scipy.spatial.transform import Rotation

                M[:3, :3] = Rotation.from_rotvec(axis * q[j.get("name")]).as_matrix()
        T = A @ M @ T
        link = j.find("parent").get("link")
    return T


def _pinocchio_fk(text: str, robot: dlsik.Robot, tip: str, q: np.ndarray) -> np.ndarray | None:
    """Pinocchio's FK of the same text (other joints locked at zero), or None where it refuses."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    try:
        model = pin.buildModelFromXML(text)
        lock = [i for i in range(1, model.njoints) if model.names[i] not in robot.joint_names]
        model = pin.buildReducedModel(model, lock, pin.neutral(model)) if lock else model
        if tuple(model.names[1:]) != robot.joint_names or not model.existFrame(tip):
            return None
        pq = []
        for joint, qi in zip(list(model.joints)[1:], q, strict=True):
            pq += [math.cos(qi), math.sin(qi)] if joint.nq == 2 else [qi]
        data = model.createData()
        pin.framesForwardKinematics(model, data, np.array(pq))
        return data.oMf[model.getFrameId(tip)].homogeneous
    except Exception:  # Pinocchio refuses the text (its own rules): nothing to compare
        return None


@pytest.fixture(scope="module", autouse=True)
def _warm() -> None:
    """Compile the kernels once, so that no 2 s budget includes compile time."""
    for _, text, tip in SEEDS:
        dlsik.Robot.from_urdf_string(text, tip=tip).fk(np.zeros(dlsik.Robot.from_urdf_string(text, tip=tip).dof))


@pytest.mark.parametrize("seed", SEEDS, ids=[s[0] for s in SEEDS])
@FUZZ
@given(mutations=st.lists(MUTATION, min_size=1, max_size=3))
def test_mutated_urdf_loads_correctly_or_raises_urdf_error(seed: tuple[str, str, str], mutations: list) -> None:
    _, text, tip = seed
    root = etree.fromstring(text.encode())
    for mutation in mutations:
        _mutate(root, *mutation)
    xml = etree.tostring(root).decode()
    t0 = time.perf_counter()
    try:
        with _time_limit(BUDGET_S), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            robot = dlsik.Robot.from_urdf_string(xml, tip=tip)
    except UrdfError as exc:
        assert str(exc).startswith(("urdf:", "tip:", "base:")), str(exc)
        return
    assert time.perf_counter() - t0 < BUDGET_S
    assert np.all(robot.lower <= robot.upper) and np.all(robot.velocity_limits > 0)
    rng = np.random.default_rng(len(xml))
    for q in robot.random_configurations(3, seed=int(rng.integers(1000))):
        T = robot.fk(q)
        assert np.isfinite(T).all()
        scale = max(1.0, float(np.abs(T[:3, 3]).max()))
        ref = _reference_fk(root, tip, dict(zip(robot.joint_names, q, strict=True)))
        np.testing.assert_allclose(T, ref, atol=1e-9 * scale)
        pin_T = _pinocchio_fk(xml, robot, tip, q)
        if pin_T is not None:
            np.testing.assert_allclose(T, pin_T, atol=1e-9 * scale)
