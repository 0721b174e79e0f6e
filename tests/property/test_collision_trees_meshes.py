"""The conservative guarantee on trees: dlsik's distance never exceeds coal's distance between
the URDF's own collision geometry, for every self pair (arm-to-arm ones included) and a ball,
at random configurations: Baxter (example-robot-data: cylinders, boxes, spheres and COLLADA
meshes) and the dual-Panda test tree with the Panda's collision meshes on both arms.

coal's mesh (BVH) distance is 0 when meshes cross, so the property is d_dlsik <= max(d_coal, 0).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import geometry as g

coal = pytest.importorskip("coal")
pytest.importorskip("pinocchio")
pytest.importorskip("trimesh")
pytest.importorskip("collada")
from dlsik.bench.data import erd_robots  # noqa: E402
from dlsik.bench.mesh_arms import MeshDistances  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from collision_tree_urdf import TIPS, dual_panda  # noqa: E402

SETTINGS = settings(max_examples=10, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
_TREES: dict[str, tuple[dlsik.Robot, MeshDistances]] = {}


def _tree(name: str, tmp: Path) -> tuple[dlsik.Robot, MeshDistances]:
    if name not in _TREES:
        root = erd_robots()
        if root is None:
            pytest.skip("example-robot-data is not installed")
        if name == "baxter":
            urdf = root / "baxter_description/urdf/baxter.urdf"
            robot = dlsik.Robot.from_urdf(urdf, tip=("left_gripper", "right_gripper"))
        else:
            urdf = tmp / "dual_panda_meshes.urdf"
            urdf.write_text(dual_panda(root / "panda_description/meshes/collision"))
            robot = dlsik.Robot.from_urdf(urdf, tip=TIPS)
        _TREES[name] = (robot, MeshDistances(robot, urdf, {}))
    return _TREES[name]


UNIT = st.lists(st.floats(0.0, 1.0), min_size=17, max_size=17).map(np.array)
CENTRE = st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(0.0, 1.4)).map(np.array)


@pytest.mark.parametrize("name", ["baxter", "dual_panda"])
@SETTINGS
@given(u=UNIT, centre=CENTRE, radius=st.floats(0.02, 0.15))
def test_tree_model_never_above_the_mesh_distance(name: str, u: np.ndarray, centre: np.ndarray, radius: float,
                                                 tmp_path_factory: pytest.TempPathFactory) -> None:
    robot, meshes = _tree(name, tmp_path_factory.mktemp(name))
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    q = lo + u[: robot.dof] * (hi - lo)
    d = robot.distances(q, dlsik.Scene({"ball": g.Sphere(centre, radius)}))
    ref = meshes.pairs(q, d.pairs, {"ball": (coal.Sphere(radius), coal.Transform3s(np.eye(3), centre))})
    known = np.isfinite(ref)
    assert known.sum() >= len(d.pairs) // 2
    arm_to_arm = [k for k, (a, b) in enumerate(d.pairs) if {a.split("_")[0], b.split("_")[0]} == {"left", "right"}]
    assert arm_to_arm and known[arm_to_arm].any()  # the arms are checked against each other, in coal too
    bad = d.distance[known] > np.maximum(ref[known], 0.0) + 1e-9
    assert not bad.any(), [(p, x, y) for p, x, y, b in zip(np.array(d.pairs)[known], d.distance[known], ref[known], bad) if b]
