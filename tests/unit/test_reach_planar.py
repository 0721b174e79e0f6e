"""Maps of a planar 2R arm against its analytic reachable annulus and singular circles."""

from __future__ import annotations

import numpy as np
import pytest
from reach_arms import L1, L2, planar_2r, planar_2r_sigma_min

from dlsik import reach

R_IN, R_OUT = abs(L1 - L2), L1 + L2
# wide band: at 0.04 the band is ~2 mm thick about each circle, thinner than a 4 cm voxel
EPS = 0.25


@pytest.fixture(scope="module")
def planar_map() -> reach.ReachMap:
    return reach.compute(planar_2r(), resolution=0.04, task="position", plane=0.0, chunk=16, eps=EPS)


def _radius(m: reach.ReachMap) -> np.ndarray:
    X, Y = np.meshgrid(m.x, m.y, indexing="ij")
    return np.hypot(X, Y)


def test_grid_is_one_layer_over_the_reach(planar_map: reach.ReachMap) -> None:
    assert planar_map.z.tolist() == [0.0]
    assert planar_map.x.min() > -R_OUT and planar_map.x.max() < R_OUT
    assert planar_map.x.max() > R_OUT - 0.04


def test_reached_exactly_in_the_annulus(planar_map: reach.ReachMap) -> None:
    r = _radius(planar_map)
    inside = (r > R_IN + 1e-4) & (r < R_OUT - 1e-4)
    outside = (r < R_IN - 1e-4) | (r > R_OUT + 1e-4)
    got = planar_map.reachability[:, :, 0]
    assert np.all(got[inside] == 1.0)
    assert np.all(got[outside] == 0.0)
    assert inside.sum() > 1000


def test_sigma_min_matches_the_analytic_value(planar_map: reach.ReachMap) -> None:
    r = _radius(planar_map)
    away = (r > R_IN + 0.02) & (r < R_OUT - 0.02)
    got = planar_map.sigma_min[:, :, 0][away]
    np.testing.assert_allclose(got, planar_2r_sigma_min(r[away]), atol=1e-4)
    assert np.all(np.isnan(planar_map.sigma_min[:, :, 0][r > R_OUT + 1e-4]))


def test_damping_band_lies_on_the_singular_circles(planar_map: reach.ReachMap) -> None:
    r = _radius(planar_map)
    analytic = planar_2r_sigma_min(r)
    band = planar_map.in_band[:, :, 0] == 1
    reached = planar_map.reachability[:, :, 0] == 1.0
    # every banded voxel is near one of the circles r = L1 - L2 and r = L1 + L2
    near_circle = (np.abs(r - R_IN) < 0.15) | (np.abs(r - R_OUT) < 0.15)
    assert band.sum() > 10 and np.all(near_circle[band])
    clear = reached & (np.abs(analytic - EPS) > 2e-3)
    assert np.array_equal(band[clear], analytic[clear] < EPS)


def test_manipulability_is_the_analytic_determinant(planar_map: reach.ReachMap) -> None:
    r = _radius(planar_map)
    away = (r > R_IN + 0.02) & (r < R_OUT - 0.02)
    s2 = np.sqrt(1 - ((r[away] ** 2 - L1**2 - L2**2) / (2 * L1 * L2)) ** 2)
    np.testing.assert_allclose(planar_map.manipulability[:, :, 0][away], L1 * L2 * s2, atol=1e-4)


def test_margin_is_normalised_by_the_joint_range(planar_map: reach.ReachMap) -> None:
    m = planar_map.margin[:, :, 0]
    ok = ~np.isnan(m)
    assert np.all((m[ok] >= 0.0) & (m[ok] <= 0.5))


def test_planar_task_of_a_3r_arm_matches_its_wrist_annulus() -> None:
    """3R planar arm, task (x, y, yaw): yaw phi is reachable at p iff the wrist p - l3 (cos phi, sin phi)
    lies in the annulus |l1 - l2| <= |w| <= l1 + l2 of the first two links."""
    import math

    import dlsik

    l1, l2, l3 = 0.5, 0.4, 0.3
    arm = dlsik.Robot.from_dh([[l1, 0, 0, 0], [l2, 0, 0, 0], [l3, 0, 0, 0]], lower=[-math.pi] * 3,
                              upper=[math.pi] * 3, name="planar3r")
    m = reach.compute(arm, resolution=0.1, task="planar", orientations=8, plane=0.0, attempts=32)
    few = reach.compute(arm, resolution=0.1, task="planar", orientations=8, plane=0.0, attempts=8)
    phi = 2 * np.pi * np.arange(8) / 8
    X, Y = np.meshgrid(m.x, m.y, indexing="ij")
    wx = X[..., None] - l3 * np.cos(phi)
    wy = Y[..., None] - l3 * np.sin(phi)
    w = np.hypot(wx, wy)
    clear = (np.abs(w - abs(l1 - l2)) > 1e-3) & (np.abs(w - (l1 + l2)) > 1e-3)
    want = (w > abs(l1 - l2)) & (w < l1 + l2)
    got = m.reached[:, :, 0, :]
    assert np.array_equal(got[clear], want[clear])
    assert 0.0 < m.reachability.mean() < 1.0
    # fewer starts: a lower bound (8 starts miss a few of the ~2000 reachable targets, never add one)
    assert np.all(few.reached <= m.reached) and few.solutions.sum() >= 0.98 * m.solutions.sum()
