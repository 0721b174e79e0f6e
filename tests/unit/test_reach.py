"""dlsik.reach: orientation sets, measures, and maps that do not depend on the chunking."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import reach
from dlsik.reach.block import block_targets, start_configurations
from dlsik.reach.grid import Block
from dlsik.reach.metrics import QUANTILES, quantiles_by_row, solution_measures

SMALL = {"resolution": 0.3, "orientations": 6, "attempts": 3}


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


def test_so3_set_is_deterministic_orthonormal_and_uniform() -> None:
    R = reach.so3_set(512)
    assert np.array_equal(R, reach.so3_set(512))
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    # uniform on SO(3): E[R] = 0 and the rotation angle has density (1 - cos t) / pi
    np.testing.assert_allclose(R.mean(axis=0), np.zeros((3, 3)), atol=0.02)
    angle = np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert abs(np.mean(angle) - (np.pi / 2 + 2 / np.pi)) < 0.02


def test_planar_set_turns_about_z() -> None:
    R = reach.planar_set(4)
    np.testing.assert_allclose(R[1], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    assert np.all(R[:, 2, 2] == 1.0)


def test_quantiles_by_row_match_numpy_and_leave_nan_out() -> None:
    rng = np.random.default_rng(3)
    v = rng.normal(size=(50, 9))
    v[rng.random(v.shape) < 0.3] = np.nan
    v[0] = np.nan
    got = quantiles_by_row(v)
    with np.errstate(all="ignore"), pytest.warns(RuntimeWarning):
        want = np.nanquantile(v, QUANTILES, axis=1).T
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15, equal_nan=True)
    assert np.all(np.isnan(got[0]))


@pytest.mark.parametrize("rows", [(0, 1, 2, 3, 4, 5), (0, 1, 2), (0, 1, 5)])
def test_measures_match_numpy_svd(ur5: dlsik.Robot, rows: tuple[int, ...]) -> None:
    q = ur5.random_configurations(200, seed=4)
    sig, man, margin = solution_measures(ur5, q, rows)
    s = np.linalg.svd(ur5.jacobian(q)[:, list(rows)], compute_uv=False)
    np.testing.assert_allclose(sig, s[:, -1], rtol=0, atol=1e-14 * s[:, 0].max())
    np.testing.assert_allclose(man, s.prod(axis=1), rtol=1e-10)
    lo, hi = ur5.lower, ur5.upper
    np.testing.assert_allclose(margin, np.min(np.minimum(q - lo, hi - q) / (hi - lo), axis=1), atol=1e-15)


def test_measures_of_a_singular_configuration(ur5: dlsik.Robot) -> None:
    q = ur5.mid_configuration()[None].copy()
    q[0, 4] = 0.0  # UR5 wrist singularity: joints 4 and 6 aligned
    sig, man, _ = solution_measures(ur5, q, (0, 1, 2, 3, 4, 5))
    assert sig[0] < 1e-12 and man[0] < 1e-12


def test_first_starts_depend_on_the_target_index_only(ur5: dlsik.Robot) -> None:
    ids = np.arange(10, 20, dtype=np.uint64)
    a = start_configurations(ur5, ids, seed=5)
    b = start_configurations(ur5, ids[3:], seed=5)
    assert np.array_equal(a[3:], b)
    assert not np.array_equal(a, start_configurations(ur5, ids, seed=6))
    assert np.all(ur5.within_limits(a))


def test_batch_solver_answer_does_not_depend_on_the_batch(ur5: dlsik.Robot) -> None:
    """What the maps rely on: a target's answer is the same alone, in a block, anywhere in it."""
    m = reach.compute(ur5, **SMALL, max_blocks=0)
    from dlsik.ik._setup import chain_of
    from dlsik.reach.grid import make_grid  # the map's own grid and targets

    chain = chain_of(ur5)
    grid = make_grid(None, 0.3, 16, plane=None, orientations=6, origin=chain.origin, reach=chain.reach,
                     memory_limit=2**30)
    block = next(grid.blocks())
    T = np.concatenate([block_targets(grid, block, m.rotations)[:60], ur5.fk(ur5.random_configurations(60))])
    q0 = start_configurations(ur5, np.arange(120, dtype=np.uint64), 0)
    kw = m.settings.solver
    whole = dlsik.solve_ik_batch(ur5, T, q0, **kw)
    order = np.random.default_rng(1).permutation(120)
    mixed = dlsik.solve_ik_batch(ur5, T[order], q0[order], **kw)
    part = dlsik.solve_ik_batch(ur5, T[40:80], q0[40:80], **kw)
    assert np.array_equal(mixed.q, whole.q[order]) and np.array_equal(part.q, whole.q[40:80])
    assert 0 < whole.success.sum() < 120


def test_map_is_bit_identical_for_any_chunking(ur5: dlsik.Robot) -> None:
    a = reach.compute(ur5, **SMALL, chunk=16)
    b = reach.compute(ur5, **SMALL, chunk=3)
    assert a.complete and b.complete and a.equals(b)
    assert 0.0 < np.mean(a.reachability) < 1.0
    assert np.array_equal(a.solutions, a.reached.sum(axis=-1))


def test_pose_map_summaries_are_consistent(ur5: dlsik.Robot) -> None:
    m = reach.compute(ur5, **SMALL, eps=0.05)
    none = m.solutions == 0
    assert np.all(np.isnan(m.sigma_min[none])) and np.all(~np.isnan(m.sigma_min[~none]))
    q = m.sigma_min_quantiles[~none]
    assert np.all(np.diff(q, axis=-1) >= 0) and np.array_equal(q[:, 2], m.sigma_min[~none])
    assert np.all(m.in_band <= m.solutions)
    assert np.all(m.reachability == m.solutions / 6)


def test_unreachable_voxels_outside_the_reach_ball(ur5: dlsik.Robot) -> None:
    m = reach.compute(ur5, **SMALL)
    from dlsik.ik._setup import chain_of

    chain = chain_of(ur5)
    X, Y, Z = np.meshgrid(m.x, m.y, m.z, indexing="ij")
    far = np.sqrt((X - chain.origin[0]) ** 2 + (Y - chain.origin[1]) ** 2 + (Z - chain.origin[2]) ** 2) > chain.reach
    assert far.any() and np.all(m.reachability[far] == 0.0)


def test_block_shape_and_slices() -> None:
    b = Block((1, 0, 2), (4, 0, 8), (6, 4, 9))
    assert b.shape == (2, 4, 1) and b.slices == (slice(4, 6), slice(0, 4), slice(8, 9))


def test_more_attempts_never_reach_less(ur5: dlsik.Robot) -> None:
    few = reach.compute(ur5, **{**SMALL, "attempts": 1})
    more = reach.compute(ur5, **{**SMALL, "attempts": 4})
    assert np.all(more.reached >= few.reached) and more.solutions.sum() > few.solutions.sum()
