"""Compiled Levenberg-Marquardt position IK towards several tips of a tree at once (docs/trees.md).

The single-target iteration of :mod:`dlsik.ik._kernels` on the stacked task: for the k
targeted tips (bodies b_1 .. b_k of the tree)

    e  = [e_1; ...; e_k],  e_t = [p_d,t - p_t(q); log(R_d,t R_t(q)^T)]      (6k,)  [m; rad]
    J  = [J_1; ...; J_k]   (6k, n): each tip's geometric Jacobian over all the tree's joints
    E  = 1/2 e^T We e,     dq = (J^T We J + Wn)^-1 J^T We e,  Wn = (e_gain E + mu) I

with the same adaptive mu, clamping, stall test and counter-based restarts, and one more
thing: a step that would carry joints past their limits is redone with those joints held at
their limits (the others take the LM step towards the error that remains,
:func:`_limit_step`), where the chain's solver clamps. On the two-arm trees of
``benchmarks/trees.py`` this raised the first attempt's success from the mid configuration
from 35 to 61 % (dual Panda) and 48 to 74 % (TALOS upper body) and cut the median iterations
of a solve from 50 to 10 and 35 to 8 (the 99th percentile from 573 to 184 and 544 to 148). An attempt
succeeds when every tip's masked errors are within pos_tol and rot_tol (checked on the FK of
the q returned). Every other restart (odd attempts) is partial: when the best configuration
so far solves some tips but not all, the joints that serve only unsolved tips are drawn anew
and the others keep their best values, so that one arm already at its target is not thrown
away while the other searches (on the dual-arm test tree this cut the 95th percentile of the
restarts from 79 to 59 and the 99th of the iterations from 1182 to 718). A tip without a target is not in the task: its joints move only as the other
tips need. There is no reach-ball test (a tree's tips share joints: a ball per tip would not
prove a pair unreachable), so a hopeless target runs its budgets.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.ik._kernels import (
    N_STATE, P_ATTEMPT_ITERS, P_E_GAIN, P_MAX_ITERS, P_MU_DOWN, P_MU_UP, P_POLISH, P_POS_TOL, P_ROT_TOL,
    P_STALL_RATIO, P_STALL_WINDOW, P_WBAR, MU_MAX, MU_MIN, ST_ATTEMPTS, ST_BEST, ST_ITER, ST_POS, ST_ROT,
    _cholesky_solve, _copy, _copy2, _masked_errors, _project, new_state, start_configuration,
)
from dlsik.ik._setup import POSE_TOL, _is_pose
from dlsik.model._tree_kernels import TreeArrays, body_jacobian, body_pose, joint_frames, tree_view
from dlsik.spatial import _nb_pose_error

__all__ = ["MultiTask", "REFUSED", "solve_attempts_multi", "solve_start_multi", "solve_batch_multi",
           "solve_batch_burst_multi", "N_STATE"]


class MultiTask(NamedTuple):
    """The stacked task, named once inside the kernel: ``bodies`` (k,) int64, the targeted
    tips' body indices in the tree; ``we`` (6k,) the weights, tip t's at 6t .. 6t + 5, divided
    by the largest; ``limits`` (4, n) and ``wrap`` (n,) as for a chain
    (:class:`dlsik.ik._setup.Chain`); ``params`` (N_PARAMS,) as
    :func:`dlsik.ik._kernels.solve_attempts` (reach unused)."""

    bodies: IntArray
    we: FloatArray
    limits: FloatArray
    wrap: IntArray
    params: FloatArray


@nb.njit(cache=True, inline="always")
def _lm_step_rows(J: FloatArray, e: FloatArray, we: FloatArray, lam: float, A: FloatArray, g: FloatArray,
                  Jw: FloatArray) -> None:
    """g <- (J^T We J + lam I)^-1 J^T We e for J (m, n), by Cholesky of A (n, n) in place (as
    :func:`dlsik.ik._kernels._lm_step` for m = 6). The sums run row by row of J (Jw (m, n)
    scratch: the rows J[k] we[k]), each entry's terms added in the order k = 0 .. m - 1 as the
    dot products over k gave (the same values to the bit), the inner loops over contiguous
    columns."""
    m, n = J.shape
    for i in range(n):
        g[i] = 0.0
        for j in range(i + 1):
            A[i, j] = 0.0
    for k in range(m):
        wk = we[k]
        ek = e[k]
        for i in range(n):
            Jw[k, i] = J[k, i] * wk
        for i in range(n):
            a = Jw[k, i]
            g[i] += a * ek
            for j in range(i + 1):
                A[i, j] += a * J[k, j]
    for i in range(n):
        A[i, i] += lam
    _cholesky_solve(A, g.shape[0], g)


@nb.njit(cache=True, inline="always")
def _limit_step(J: FloatArray, e: FloatArray, we: FloatArray, lam: float, A: FloatArray, g: FloatArray,
                q_acc: FloatArray, lower: FloatArray, upper: FloatArray, wrap: IntArray, J_f: FloatArray,
                e_f: FloatArray, q: FloatArray, Jw: FloatArray) -> bool:
    """When the step q = q_acc + g crosses limits: hold each crossing joint at its limit and
    take the LM step of the other joints towards the error that remains, e - J_c d_c (d_c the
    crossing joints' moves to their limits): the step the clamp would spoil, redone within the
    limits (one active-set pass). Returns whether a joint was held."""
    m, n = J.shape
    held = False
    for k in range(m):
        e_f[k] = e[k]
    for i in range(n):
        if wrap[i]:
            continue
        x = q[i]
        lim = lower[i] if x < lower[i] else (upper[i] if x > upper[i] else x)
        if lim != x:
            held = True
            d = lim - q_acc[i]
            for k in range(m):
                e_f[k] -= J[k, i] * d
    if not held:
        return False
    for k in range(m):
        for i in range(n):
            x = q[i]
            J_f[k, i] = 0.0 if (not wrap[i] and (x < lower[i] or x > upper[i])) else J[k, i]
    _lm_step_rows(J_f, e_f, we, lam, A, g, Jw)
    for i in range(n):
        x = q[i]
        if not wrap[i] and x < lower[i]:
            q[i] = lower[i]
        elif not wrap[i] and x > upper[i]:
            q[i] = upper[i]
        else:
            q[i] = q_acc[i] + g[i]
    return True


@nb.njit(cache=True)
def _evaluate(tree: TreeArrays, task: MultiTask, q: FloatArray, T_des: FloatArray, W: FloatArray, T: FloatArray,
              J: FloatArray, e: FloatArray, tip_err: FloatArray, zero3: FloatArray) -> tuple[float, float, float, bool]:
    """Stacked J (6k, n) and e (6k,) at q; per-tip errors into tip_err (k, 2); returns
    (largest position error [m], largest rotation error [rad], cost E, every tip within tolerance)."""
    joint_frames(tree, q, W)
    pe_max = 0.0
    re_max = 0.0
    cost = 0.0
    ok = True
    pos_tol = task.params[P_POS_TOL]
    rot_tol = task.params[P_ROT_TOL]
    for t in range(task.bodies.shape[0]):
        b = task.bodies[t]
        body_pose(tree, W, b, T)
        body_jacobian(tree, W, b, T, zero3, J, 6 * t)
        e_t = e[6 * t:6 * t + 6]
        _nb_pose_error(T, T_des[t], 2, e_t)
        pe, re, c = _masked_errors(e_t, task.we[6 * t:6 * t + 6])
        tip_err[t, 0] = pe
        tip_err[t, 1] = re
        pe_max = max(pe_max, pe)
        re_max = max(re_max, re)
        cost += c
        ok = ok and pe <= pos_tol and re <= rot_tol
    return pe_max, re_max, cost, ok


@nb.njit(cache=True)
def _keep_solved(tree: TreeArrays, task: MultiTask, q_best: FloatArray, tip_err: FloatArray, q: FloatArray) -> None:
    """A partial restart: q keeps q_best's values for every joint that serves no tip outside
    its tolerances at q_best (the shared joints of a solved and an unsolved tip are kept
    too); the others keep their fresh random values. Nothing is kept while no tip is solved.

    A pure function of (q_best, tip_err), which persist between bursts, so bursts still give
    the answers of one call."""
    n = tree.jtype.shape[0]
    pos_tol = task.params[P_POS_TOL]
    rot_tol = task.params[P_ROT_TOL]
    k = task.bodies.shape[0]
    solved = 0
    for t in range(k):
        if tip_err[t, 0] <= pos_tol and tip_err[t, 1] <= rot_tol:
            solved += 1
    if solved == 0 or solved == k:
        return
    keep = np.ones(n, dtype=np.bool_)
    for t in range(k):
        if tip_err[t, 0] <= pos_tol and tip_err[t, 1] <= rot_tol:
            continue
        j = int(tree.parent[n + task.bodies[t]])
        while j >= 0:
            keep[j] = False
            j = int(tree.parent[j])
    for t in range(k):  # joints shared with a solved tip stay
        if tip_err[t, 0] <= pos_tol and tip_err[t, 1] <= rot_tol:
            j = int(tree.parent[n + task.bodies[t]])
            while j >= 0:
                keep[j] = True
                j = int(tree.parent[j])
    for i in range(n):
        if keep[i]:
            q[i] = q_best[i]


@nb.njit(cache=True)
def solve_attempts_multi(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                         params: FloatArray, T_des: FloatArray, q0: FloatArray, seed: int, first: int, last: int,
                         q_best: FloatArray, state: FloatArray, tip_err: FloatArray) -> int:
    """Attempts ``first .. last - 1`` towards the poses T_des (k, 4, 4) of the tips ``bodies``
    of the packed tree P (:mod:`dlsik.model._tree_kernels`); the attempt that converged or -1.
    ``we``, ``limits``, ``wrap``, ``params``: see :class:`MultiTask`. ``q0`` (n,) within
    limits; ``q_best`` (n,), ``state`` (N_STATE,) as :func:`dlsik.ik._kernels.solve_attempts`
    (errors: the largest over the tips) and ``tip_err`` (k, 2): each tip's position and
    rotation error at q_best."""
    return _attempts(tree_view(P), MultiTask(bodies, we, limits, wrap, params), T_des, q0, seed, first, last,
                     q_best, state, tip_err)


@nb.njit(cache=True)
def _attempts(tree: TreeArrays, task: MultiTask, T_des: FloatArray, q0: FloatArray, seed: int,
              first: int, last: int, q_best: FloatArray, state: FloatArray, tip_err: FloatArray) -> int:
    n = tree.jtype.shape[0]
    m = 6 * task.bodies.shape[0]
    p = task.params
    lower = task.limits[0]
    upper = task.limits[1]
    W = np.empty((n, 3, 4))
    T = np.empty((4, 4))
    J = np.empty((m, n))
    J_acc = np.empty((m, n))
    A = np.empty((n, n))
    e = np.empty(m)
    e_acc = np.empty(m)
    J_f = np.empty((m, n))
    Jw = np.empty((m, n))
    e_f = np.empty(m)
    g = np.empty(n)
    q = np.empty(n)
    q_acc = np.empty(n)
    err = np.empty_like(tip_err)
    zero3 = np.zeros(3)
    per_attempt = int(p[P_ATTEMPT_ITERS])
    budget = int(p[P_MAX_ITERS])
    window = int(p[P_STALL_WINDOW])
    if first == 0:
        new_state(state)
    for attempt in range(first, last):
        if state[ST_ITER] >= budget:
            return -1
        state[ST_ATTEMPTS] += 1.0
        if attempt == 0:
            _copy(q0, q)
        else:
            start_configuration(seed, attempt, task.limits[2], task.limits[3], q)
            if attempt % 2 == 1:
                _keep_solved(tree, task, q_best, tip_err, q)
        mu = p[P_WBAR]
        cost_acc = np.inf
        cost_ref = np.inf
        for it in range(per_attempt):
            if state[ST_ITER] >= budget:
                break
            pe, re, cost, ok = _evaluate(tree, task, q, T_des, W, T, J, e, err, zero3)
            state[ST_ITER] += 1.0
            if cost < state[ST_BEST] or ok:
                state[ST_BEST] = cost
                state[ST_POS] = pe
                state[ST_ROT] = re
                _copy(q, q_best)
                _copy2(err, tip_err)
            if ok:
                return attempt
            if cost < cost_acc:
                cost_acc = cost
                _copy(q, q_acc)
                _copy2(J, J_acc)
                _copy(e, e_acc)
                mu = max(mu * p[P_MU_DOWN], MU_MIN)
            else:
                mu *= p[P_MU_UP]
                if mu > MU_MAX:
                    break
            if it >= window and it % window == 0:
                if cost_acc > p[P_STALL_RATIO] * cost_ref and cost_acc > p[P_POLISH]:
                    break
                cost_ref = cost_acc
            elif it == 0:
                cost_ref = cost_acc
            lam = p[P_E_GAIN] * cost_acc + mu
            _lm_step_rows(J_acc, e_acc, task.we, lam, A, g, Jw)
            for i in range(n):
                q[i] = q_acc[i] + g[i]
            _limit_step(J_acc, e_acc, task.we, lam, A, g, q_acc, lower, upper, task.wrap, J_f, e_f, q, Jw)
            _project(q, lower, upper, task.wrap)
    return -1


@nb.njit(cache=True, parallel=True)
def solve_batch_multi(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                      params: FloatArray, T_des: FloatArray, Q0: FloatArray, seed: int, attempts: int,
                      Q_best: FloatArray, states: FloatArray, tip_err: FloatArray, found: IntArray) -> None:
    """:func:`solve_attempts_multi` for T_des (B, k, 4, 4) on all cores; element b equals a single solve."""
    tree = tree_view(P)
    task = MultiTask(bodies, we, limits, wrap, params)
    for b in nb.prange(T_des.shape[0]):  # (np.int64(0): a literal 0 compiles a variant of _attempts, ~5 s)
        found[b] = _attempts(tree, task, T_des[b], Q0[b], seed, np.int64(0), attempts, Q_best[b], states[b],
                             tip_err[b])


@nb.njit(cache=True, parallel=True)
def solve_batch_burst_multi(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                            params: FloatArray, T_des: FloatArray, Q0: FloatArray, seed: int, first: int, last: int,
                            active: IntArray, Q_best: FloatArray, states: FloatArray, tip_err: FloatArray,
                            found: IntArray) -> None:
    """Attempts ``first .. last - 1`` of the targets ``active``, for time budgets (as
    :func:`dlsik.ik._burst.solve_batch_burst`)."""
    tree = tree_view(P)
    task = MultiTask(bodies, we, limits, wrap, params)
    for k in nb.prange(active.shape[0]):
        b = active[k]
        found[b] = _attempts(tree, task, T_des[b], Q0[b], seed, first, last, Q_best[b], states[b], tip_err[b])


REFUSED = -3  # solve_start_multi's answer for targets it does not take (nothing run)


@nb.njit(cache=True)
def solve_start_multi(P: FloatArray, bodies: IntArray, we: FloatArray, limits: FloatArray, wrap: IntArray,
                      params: FloatArray, T_des: FloatArray, q0: FloatArray, seed: int, first: int, last: int,
                      q_best: FloatArray, state: FloatArray, tip_err: FloatArray) -> int:
    """:func:`solve_attempts_multi` after the checks of the per-call path
    (:func:`dlsik.ik._multi.solve_ik_multi`): with ``first`` 0, every T_des[t] must be a rigid
    transform (the fast accept :func:`dlsik.ik._setup._is_pose` of the validating path), else
    :data:`REFUSED` and nothing runs (the caller then takes the validating path, which raises
    the precise error); q_best starts as q0 (within the limits), tip_err as infinity."""
    if first == 0:
        for t in range(T_des.shape[0]):
            if not _is_pose(T_des[t], POSE_TOL):
                return REFUSED
        _copy(q0, q_best)
        for t in range(tip_err.shape[0]):
            tip_err[t, 0] = np.inf
            tip_err[t, 1] = np.inf
    return _attempts(tree_view(P), MultiTask(bodies, we, limits, wrap, params), T_des, q0, seed, first, last,
                     q_best, state, tip_err)
