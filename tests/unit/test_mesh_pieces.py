"""The capsules fitted to a mesh (several parts, flat ends) enclose it: every point of the
surface lies inside their union, as robot.distances sees it; a flat end raises a distance
only to a value the clipped capsule justifies."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

import dlsik
from dlsik import geometry as g
from dlsik.model import _collision_bounds as B
from collision_urdf import MESH_LINK

trimesh = pytest.importorskip("trimesh")


def _l_shape() -> "trimesh.Trimesh":
    """An L of two boxes (30 x 6 x 6 cm and 6 x 6 x 20 cm): one capsule around it is loose."""
    a = trimesh.creation.box((0.3, 0.06, 0.06))
    b = trimesh.creation.box((0.06, 0.06, 0.2))
    b.apply_translation((0.12, 0.0, 0.13))
    return trimesh.util.concatenate([a, b])


def _robot(tmp_path, mesh: "trimesh.Trimesh") -> dlsik.Robot:
    path = tmp_path / "part.stl"
    mesh.export(path)
    urdf = tmp_path / "m.urdf"
    urdf.write_text(MESH_LINK.format(filename="part.stl"))
    return dlsik.Robot.from_urdf(urdf, tip="b")


@pytest.mark.parametrize("make", [_l_shape, lambda: trimesh.creation.annulus(0.05, 0.09, 0.04),
                                  lambda: trimesh.creation.icosphere(2, 0.07)])
def test_every_surface_point_is_inside_the_union(tmp_path, make) -> None:
    robot = _robot(tmp_path, make())
    mesh = trimesh.load(tmp_path / "part.stl", force="mesh")  # as stored: STL keeps float32 vertices
    lc = robot.collision.link("b")
    assert lc.shapes
    points, _ = trimesh.sample.sample_surface(mesh, 400, seed=3)
    points = np.vstack([points, mesh.vertices])
    scene = dlsik.Scene({"p": g.Sphere([0.0, 0.0, 0.0], 0.0)})
    q = np.zeros(1)
    worst = -np.inf
    for p in points:
        T = np.eye(4)
        T[:3, 3] = p
        scene.move("p", T)
        worst = max(worst, float(robot.distances(q, scene).distance[0]))
    assert worst <= 1e-9


def test_the_l_shape_gets_several_capsules_and_a_tighter_fit(tmp_path) -> None:
    robot = _robot(tmp_path, _l_shape())
    lc = robot.collision.link("b")
    assert len(lc.shapes) >= 2
    # a point 5 cm off the inner corner of the L: one capsule around the L would swallow it
    scene = dlsik.Scene({"p": g.Sphere([0.05, 0.0, 0.1], 0.0)})
    assert robot.distances(np.zeros(1), scene).distance[0] > 0.0


def test_a_flat_end_bound_is_a_distance_to_the_clipped_capsule() -> None:
    rng = np.random.default_rng(0)
    a, b, r, e_a, e_b = np.zeros(3), np.array([0.0, 0.0, 0.2]), 0.05, 0.01, 0.02
    row = np.zeros(16)
    row[0:3], row[3:6], row[6] = a, b, r
    row[B.CLIPPED], row[B.CLIPPED + 1], row[B.CLIPPED + 2] = 1.0, e_a, e_b
    # the clipped capsule, densely sampled: points of the capsule between the two planes
    X = rng.uniform([-r, -r, -r], [r, r, 0.2 + r], size=(200000, 3))
    t = np.clip(X[:, 2] / 0.2, 0.0, 1.0)
    inside = (np.linalg.norm(X - t[:, None] * b, axis=1) <= r) & (X[:, 2] >= -e_a) & (X[:, 2] <= 0.2 + e_b)
    solid = X[inside]
    for _ in range(30):
        c = rng.uniform(-0.3, 0.5, 3)
        rad = rng.uniform(0.0, 0.05)
        other = np.zeros(16)
        other[0:3] = other[3:6] = c
        other[6] = rad
        out = np.zeros(10)
        g_out = g.distance(g.Capsule(a, b, r), g.Sphere(c, rad))
        out[0] = g_out.distance
        B.clip_bounds(row, 0, other, out, False)
        true = np.linalg.norm(solid - c, axis=1).min() - rad
        assert out[0] >= g_out.distance
        assert out[0] <= true + 2e-3  # never above the clipped solid's distance (sampling: 2 mm)
        np.testing.assert_allclose(out[4:7] - out[1:4], out[0] * out[7:10], atol=1e-12)


def test_the_compiled_direction_search_is_scipys_nelder_mead() -> None:
    """_direction_search steps as scipy's Nelder-Mead does with the same simplex and tolerances."""
    from scipy.optimize import minimize

    from dlsik.model import _mesh_pieces as MP
    from dlsik.model._mesh_fit import _frame

    rng = np.random.default_rng(4)
    for _ in range(4):
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        V = MP._hull_points(rng.normal(size=(200, 3)) * [0.1, 0.03, 0.02] @ rot)
        u0 = rot[0] / np.linalg.norm(rot[0])
        e1, e2 = _frame(u0)
        x0, x1, f = MP._direction_search(V, u0, e1, e2, 40)
        ref = minimize(lambda x: MP._direction_cost(V, u0, e1, e2, x[0], x[1]), np.zeros(2), method="Nelder-Mead",
                       options={"maxiter": 40, "xatol": 1e-4, "fatol": 1e-7,
                                "initial_simplex": [[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]]})
        assert np.allclose([x0, x1], ref.x, rtol=0, atol=1e-12) and abs(f - ref.fun) <= 1e-15


def _outline(L: float, r: float, e_a: float, e_b: float) -> "cKDTree":
    """The outline of a clipped capsule in its half-plane through the axis, as a dense polyline
    (16,000 points, independent of the kernel's case analysis), in a KD-tree for its nearest
    point (the same point as a brute-force search over them)."""
    h_a, h_b = np.sqrt(r * r - e_a * e_a), np.sqrt(r * r - e_b * e_b)
    arc_a = np.linspace(np.pi / 2, np.pi - np.arcsin(h_a / r), 4000)
    arc_b = np.linspace(np.arcsin(h_b / r), np.pi / 2, 4000)[::-1]
    pts = np.vstack([
        np.c_[np.full(2000, -e_a), np.linspace(0.0, h_a, 2000)],
        np.c_[r * np.cos(arc_a), r * np.sin(arc_a)][::-1],
        np.c_[np.linspace(0.0, L, 4000), np.full(4000, r)],
        np.c_[L + r * np.cos(arc_b), r * np.sin(arc_b)][::-1],
        np.c_[np.full(2000, L + e_b), np.linspace(h_b, 0.0, 2000)],
    ])
    return cKDTree(pts)


def _outline_distance(outline: "cKDTree", t, rho):  # type: ignore[no-untyped-def]
    """Distance from (t, rho) (scalars or arrays of points) to the polyline ``outline``."""
    return outline.query(np.stack([np.asarray(t, float), np.asarray(rho, float)], axis=-1))[0]


def test_a_sphere_gets_its_exact_distance_to_the_clipped_capsule() -> None:
    """Against a sphere the flat ends give the distance from its centre to the clipped capsule
    (capsule and slab) minus its radius, on both compiled paths (the answer with points and the
    value alone), never less than the capsule's or a plane's own bound."""
    from dlsik.model import _collision_kernels  # noqa: F401  (compiles the bounds' callers)

    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(300):
        L, r = rng.uniform(0.0, 0.2), rng.uniform(0.02, 0.08)
        e_a, e_b = rng.uniform(0.0, r), rng.uniform(0.0, r)
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        a = rng.uniform(-0.1, 0.1, 3)
        u = rot[:, 0]
        b = a + L * u
        row = np.zeros(16)
        row[0:3], row[3:6], row[6] = a, b, r
        row[B.CLIPPED], row[B.CLIPPED + 1], row[B.CLIPPED + 2] = 1.0, e_a, e_b
        c = a + rng.uniform(-0.25, 0.25, 3)
        rad = rng.uniform(0.0, 0.05)
        other = np.zeros(16)
        other[0:3] = other[3:6] = c
        other[6] = rad
        t = float((c - a) @ u)
        rho = float(np.linalg.norm(c - a - t * u))
        inside = (-e_a <= t <= L + e_b) and np.linalg.norm(c - (a + np.clip(t, 0, L) * u)) <= r
        outline = None if inside else _outline(L, r, e_a, e_b)
        for flip in (False, True):
            shapes = (g.Sphere(c, rad), g.Capsule(a, b, r)) if flip else (g.Capsule(a, b, r), g.Sphere(c, rad))
            plain = g.distance(*shapes)
            out = np.r_[plain.distance, plain.point_a, plain.point_b, plain.normal]
            B.clip_bounds(row, 0, other, out, flip)  # flip: the pair (sphere, part)
            value = max(plain.distance, B.clip_value(row, 0, other))
            assert out[0] == pytest.approx(value, abs=1e-15)
            assert out[0] >= plain.distance
            np.testing.assert_allclose(out[4:7] - out[1:4], out[0] * out[7:10], atol=1e-12)
            if inside:
                continue
            ref = float(_outline_distance(outline, t, rho)) - rad
            assert out[0] == pytest.approx(ref, abs=1e-6)
            part = out[4:7] if flip else out[1:4]
            tp = float((part - a) @ u)
            # on the outline, to within the polyline's spacing (at most 50 um)
            assert _outline_distance(outline, tp, float(np.linalg.norm(part - a - tp * u))) <= 5e-5
            checked += 1
    assert checked > 200


def test_a_capsule_against_flat_ends_never_exceeds_the_clipped_capsules_distance() -> None:
    """The tangent bound of a capsule against a clipped capsule lies between the plain capsules'
    distance and the distance of the capsule to the clipped solid (its segment sampled), and it
    is the tighter bound in the cases where a cap bulges off the rim."""
    rng = np.random.default_rng(12)
    raised = 0
    for _ in range(200):
        L, r = rng.uniform(0.0, 0.2), rng.uniform(0.02, 0.08)
        e_a, e_b = rng.uniform(0.0, r), rng.uniform(0.0, r)
        u = np.linalg.qr(rng.normal(size=(3, 3)))[0][:, 0]
        a = rng.uniform(-0.1, 0.1, 3)
        b = a + L * u
        row = np.zeros(16)
        row[0:3], row[3:6], row[6] = a, b, r
        row[B.CLIPPED], row[B.CLIPPED + 1], row[B.CLIPPED + 2] = 1.0, e_a, e_b
        p0, p1 = a + rng.uniform(-0.3, 0.3, 3), a + rng.uniform(-0.3, 0.3, 3)
        rad = rng.uniform(0.0, 0.04)
        other = np.zeros(16)
        other[0:3], other[3:6], other[6] = p0, p1, rad
        plain = g.distance(g.Capsule(a, b, r), g.Capsule(p0, p1, rad)).distance
        value = max(plain, B.clip_value(row, 1, other))
        out = np.r_[plain, np.zeros(9)]
        B.clip_bounds(row, 1, other, out, False)
        assert out[0] == pytest.approx(value, abs=1e-15)
        x = p0 + np.linspace(0.0, 1.0, 801)[:, None] * (p1 - p0)  # the segment, sampled
        t = (x - a) @ u
        rho = np.linalg.norm(x - a - t[:, None] * u, axis=1)
        near = np.linalg.norm(x - (a + np.clip(t, 0, L)[:, None] * u), axis=1) <= r
        inside = (-e_a <= t) & (t <= L + e_b) & near
        if inside.any():
            continue  # the segment enters the clipped solid: only the plain bound holds there
        samples = _outline_distance(_outline(L, r, e_a, e_b), t, rho)
        true = min(samples) - rad
        assert plain - 1e-12 <= value <= true + 1e-6
        # the two plane bounds alone: {u . x >= u . a - e_a} and {-u . x >= -(u . b + e_b)}
        planes = max(u @ a - e_a - (min(u @ p0, u @ p1) - rad), -(u @ b + e_b) - (max(-u @ p0, -u @ p1) + rad))
        raised += value > max(plain, planes) + 1e-4
    assert raised >= 5
