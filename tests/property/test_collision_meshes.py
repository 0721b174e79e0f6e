"""The conservative guarantee on real arms: dlsik's distance never exceeds coal's distance
between the URDF's own collision meshes, for self pairs and for an obstacle, at random
configurations (Panda, UR5, iiwa14 from their URDFs; the built-in Panda and UR5).

coal's mesh (BVH) distance is 0 when meshes cross, so the property is d_dlsik <= max(d_coal, 0).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import geometry as g

coal = pytest.importorskip("coal")
pytest.importorskip("pinocchio")
pytest.importorskip("trimesh")
from dlsik.bench.mesh_arms import MeshDistances, mesh_arm  # noqa: E402

SETTINGS = settings(max_examples=12, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
_ARMS: dict[str, tuple[dlsik.Robot, MeshDistances]] = {}


def _arm(name: str, builtin: bool = False) -> tuple[dlsik.Robot, MeshDistances]:
    key = name + ("-builtin" if builtin else "")
    if key not in _ARMS:
        found = mesh_arm(name)
        if found is None:
            pytest.skip(f"the {name} URDF and meshes are not installed")
        robot, urdf, packages = found
        meshes = MeshDistances(robot, urdf, packages)
        if builtin:
            robot = dlsik.load_robot(name)
            if name == "ur5":  # the URDF's base_link is the built-in base turned half a turn about z
                meshes.base = np.diag([-1.0, -1.0, 1.0, 1.0])
        _ARMS[key] = (robot, meshes)
    return _ARMS[key]


def _check(name: str, builtin: bool, u: np.ndarray, centre: np.ndarray, radius: float) -> None:
    robot, meshes = _arm(name, builtin)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    q = lo + u[: robot.dof] * (hi - lo)
    base = getattr(meshes, "base", np.eye(4))
    world = base[:3, :3] @ centre
    scene = dlsik.Scene({"ball": g.Sphere(centre, radius)})
    d = robot.distances(q, scene)
    obstacle = {"ball": (coal.Sphere(radius), coal.Transform3s(np.eye(3), world))}
    ref = meshes.pairs(q, d.pairs, obstacle)
    known = np.isfinite(ref)
    assert known.sum() >= len(d.pairs) // 2  # most pairs have meshes on both sides in coal
    bad = d.distance[known] > np.maximum(ref[known], 0.0) + 1e-9
    assert not bad.any(), [(p, x, y) for p, x, y, b in zip(np.array(d.pairs)[known], d.distance[known], ref[known], bad) if b]


UNIT = st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).map(np.array)
CENTRE = st.tuples(st.floats(-0.7, 0.7), st.floats(-0.7, 0.7), st.floats(0.0, 1.0)).map(np.array)


@pytest.mark.parametrize("name", ["panda", "ur5", "iiwa14"])
@SETTINGS
@given(u=UNIT, centre=CENTRE, radius=st.floats(0.01, 0.15))
def test_urdf_model_never_above_the_mesh_distance(name: str, u: np.ndarray, centre: np.ndarray, radius: float) -> None:
    _check(name, False, u, centre, radius)


@pytest.mark.parametrize("name", ["panda", "ur5"])
@SETTINGS
@given(u=UNIT, centre=CENTRE, radius=st.floats(0.01, 0.15))
def test_builtin_model_never_above_the_mesh_distance(name: str, u: np.ndarray, centre: np.ndarray, radius: float) -> None:
    _check(name, True, u, centre, radius)
