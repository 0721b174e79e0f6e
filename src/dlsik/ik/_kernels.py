"""Compiled Levenberg-Marquardt position IK with random restarts (docs/theory.md section 6).

One attempt iterates, from a start configuration q,

    e  = [p_d - p(q); log(R_d R(q)^T)]                (6,)   [m; rad]
    E  = 1/2 e^T We e                                         (Chan & Lawrence 1988)
    dq = (J^T We J + Wn)^-1 J^T We e,  Wn = (e_gain E + mu) I  (n,)   (Sugihara 2011)
    q <- clamp(q + dq) into [lower, upper]; continuous joints wrapped to (-pi, pi]

with J the (6, n) geometric Jacobian of the tip in the base frame, solved by a Cholesky
factorisation (symmetric positive definite since mu > 0) over the m rows of non-zero weight
only: in joint space (n x n) when m >= n, else in task space (m x m, see ``_lm_step``); without
a rotation weight the rotation error is not computed. Sugihara's constant w_bar is made
adaptive as in classic Levenberg-Marquardt: mu starts at w_bar, is multiplied by mu_down
after a step that lowers E and by mu_up after one that does not (the step is then retried
from the last accepted q), so near a solution the iteration becomes Gauss-Newton and
converges fast even where J is nearly singular.

An attempt ends when the masked errors meet the tolerances (checked on the FK of the very q
returned), when its cost stops falling (``stall_window`` iterations without a
``stall_ratio`` decrease while E is above ``polish``), or after ``attempt_iterations``.
Attempt 0 starts from q0; attempt k >= 1 from a configuration drawn uniformly within the
limits by a counter-based generator keyed by (seed, k), so a solve is a pure function of its
inputs and can be split into bursts of attempts (the wall-clock timeout is checked in Python
between bursts) without changing its answer.

The masked errors are the norms of the components of e whose weight is non-zero:
position [m] over the first three, rotation [rad] over the last three (with every rotation
weight non-zero it is the rotation angle of R_d R^T).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.model._kernels import fk_jac_tip
from dlsik.ik._log_error import log_error_to, target_quaternion
from dlsik.ik._step6 import joint_step6
from dlsik.spatial import _nb_log_pose_error

__all__ = ["solve_attempts", "solve_batch", "start_configuration", "new_state", "project_rows", "UNREACHABLE"]

# slots of the per-solve state vector carried between bursts of attempts
ST_BEST, ST_POS, ST_ROT, ST_ITER, ST_ATTEMPTS = range(5)
N_STATE = 5
# params vector layout (float64): see solve_attempts
(P_POS_TOL, P_ROT_TOL, P_WBAR, P_ATTEMPT_ITERS, P_MAX_ITERS, P_STALL_WINDOW, P_STALL_RATIO,
 P_E_GAIN, P_MU_DOWN, P_MU_UP, P_POLISH, P_REACH, P_ORIGIN) = range(13)
N_PARAMS = 16
UNREACHABLE = -2  # solve_attempts' answer for a target beyond the reach ball

# bounds of the adaptive part of the damping, mu [units of E]
MU_MIN = 1e-12
MU_MAX = 1e6

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@nb.njit(cache=True, inline="always")
def _mix64(x: np.uint64) -> np.uint64:
    """splitmix64 finaliser: a bijective 64-bit hash."""
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


@nb.njit(cache=True)
def start_configuration(seed: int, attempt: int, lo: FloatArray, hi: FloatArray, q: FloatArray) -> None:
    """q (n,) uniform in [lo, hi], a pure function of (seed, attempt)."""
    key = _mix64(np.uint64(seed) * _GOLDEN + np.uint64(attempt))
    for i in range(q.shape[0]):
        h = _mix64(key + np.uint64(i + 1) * _GOLDEN)
        u = float(h >> np.uint64(11)) * (1.0 / 9007199254740992.0)  # 53 bits -> [0, 1)
        q[i] = lo[i] + u * (hi[i] - lo[i])


@nb.njit(cache=True, inline="always")
def _project(q: FloatArray, lower: FloatArray, upper: FloatArray, wrap: IntArray) -> None:
    """Clamp bounded joints into [lower, upper]; wrap continuous ones to (-pi, pi]."""
    for i in range(q.shape[0]):
        if wrap[i]:
            x = q[i]
            if x > math.pi or x <= -math.pi:
                x -= 2.0 * math.pi * math.floor((x + math.pi) / (2.0 * math.pi))
                if x <= -math.pi:  # rounding at the boundary
                    x += 2.0 * math.pi
            q[i] = x
        elif q[i] < lower[i]:
            q[i] = lower[i]
        elif q[i] > upper[i]:
            q[i] = upper[i]


@nb.njit(cache=True)
def project_rows(Q: FloatArray, lower: FloatArray, upper: FloatArray, wrap: IntArray) -> bool:
    """Project each row of Q (B, n) into the limits in place; False (untouched) if Q is not finite."""
    for v in Q.ravel():
        if not math.isfinite(v):
            return False
    for b in range(Q.shape[0]):
        _project(Q[b], lower, upper, wrap)
    return True


@nb.njit(cache=True, inline="always")
def _masked_errors(e: FloatArray, we: FloatArray) -> tuple[float, float, float]:
    """(position error [m], rotation error [rad], cost E = 1/2 e^T We e) over non-zero weights."""
    pe = 0.0
    re = 0.0
    cost = 0.0
    for i in range(6):
        if we[i] > 0.0:
            s = e[i] * e[i]
            cost += we[i] * s
            if i < 3:
                pe += s
            else:
                re += s
    return math.sqrt(pe), math.sqrt(re), 0.5 * cost


@nb.njit(cache=True, inline="always")
def _active_rows(we: FloatArray, rows: IntArray, wr: FloatArray) -> int:
    """The task rows of non-zero weight: their indices in rows[:m] and weights in wr[:m]; m."""
    m = 0
    for k in range(6):
        if we[k] > 0.0:
            rows[m] = k
            wr[m] = we[k]
            m += 1
    return m


@nb.njit(cache=True, inline="always")
def _keep_rows(J: FloatArray, e: FloatArray, rows: IntArray, m: int, Jr: FloatArray, er: FloatArray) -> None:
    """Jr[:m], er[:m] <- the active rows of J (6, n) and e (6,)."""
    for r in range(m):
        k = rows[r]
        er[r] = e[k]
        for i in range(J.shape[1]):
            Jr[r, i] = J[k, i]


@nb.njit(cache=True, inline="always")
def _cholesky_solve(A: FloatArray, s: int, b: FloatArray) -> None:
    """b[:s] <- A^-1 b for the symmetric positive definite A[:s, :s] given in its lower triangle,
    by A = L L^T in place (the diagonal of L kept as its reciprocals: s divisions in all)."""
    for j in range(s):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        inv = 1.0 / math.sqrt(d)
        A[j, j] = inv
        for i in range(j + 1, s):
            t = A[i, j]
            for k in range(j):
                t -= A[i, k] * A[j, k]
            A[i, j] = t * inv
    for i in range(s):  # L y = b
        t = b[i]
        for k in range(i):
            t -= A[i, k] * b[k]
        b[i] = t * A[i, i]
    for i in range(s - 1, -1, -1):  # L^T x = y
        t = b[i]
        for k in range(i + 1, s):
            t -= A[k, i] * b[k]
        b[i] = t * A[i, i]


@nb.njit(cache=True, inline="always")
def _task_step(J: FloatArray, e: FloatArray, w: FloatArray, m: int, n: int, lam: float, A: FloatArray,
               g: FloatArray, y: FloatArray) -> None:
    """g <- J^T (J J^T + lam W^-1)^-1 e over m rows (see _lm_step)."""
    for a in range(m):
        y[a] = e[a]
        for b in range(a + 1):
            t = 0.0
            for i in range(n):
                t += J[a, i] * J[b, i]
            A[a, b] = t
        A[a, a] += lam / w[a]
    _cholesky_solve(A, m, y)
    for i in range(n):
        t = 0.0
        for a in range(m):
            t += J[a, i] * y[a]
        g[i] = t


@nb.njit(cache=True, inline="always")
def _joint_step(J: FloatArray, e: FloatArray, w: FloatArray, m: int, n: int, lam: float, A: FloatArray,
                g: FloatArray, y: FloatArray) -> None:
    """g <- (J^T W J + lam I)^-1 J^T W e over m rows (see _lm_step)."""
    for r in range(m):
        y[r] = w[r] * e[r]
    for i in range(n):
        t = 0.0
        for r in range(m):
            t += J[r, i] * y[r]
        g[i] = t
        for j in range(i + 1):
            t = 0.0
            for r in range(m):
                t += J[r, i] * w[r] * J[r, j]
            A[i, j] = t
        A[i, i] += lam
    _cholesky_solve(A, n, g)


@nb.njit(cache=True, inline="always")
def _lm_step(J: FloatArray, e: FloatArray, w: FloatArray, m: int, lam: float, A: FloatArray, g: FloatArray,
             y: FloatArray) -> None:
    """g <- (J^T W J + lam I)^-1 J^T W e over the m active rows (J (m, n), e, w (m,) of them).

    With fewer rows than joints (m < n: a position-only task, a redundant arm) the same step
    in task space, g = J^T (J J^T + lam W^-1)^-1 e (m x m), from the identity
    (J^T W J + lam I)^-1 J^T W = J^T (W J J^T + lam I)^-1 W; else in joint space (n x n). Both
    by Cholesky (positive definite since lam > 0); A (>= max(m, n) square) and y (>= m) scratch.
    One loop of each kind, of variable length: copies specialised to the common sizes (m = 3, 6)
    made the first solve in a fresh process compile about three times longer (cold start). The
    one exception, m = n = 6 (a 6-joint arm's full pose, the batch's common case), calls the
    straight-line :func:`dlsik.ik._step6.joint_step6`, a function of its own (compiled once).
    """
    n = J.shape[1]
    if m < n:
        _task_step(J, e, w, m, n, lam, A, g, y)
    elif m == 6 and n == 6:  # a 6-joint arm's full pose: the same step on scalars (ik/_step6.py)
        joint_step6(J, e, w, lam, g)
    else:
        _joint_step(J, e, w, m, n, lam, A, g, y)


@nb.njit(cache=True, inline="always")
def _copy(src: FloatArray, dst: FloatArray) -> None:
    """dst[:] = src for equal 1-D shapes, as a loop: a slice assignment would compile numba's
    shape-mismatch error path (string formatting), several seconds of first-use compilation."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@nb.njit(cache=True, inline="always")
def _copy2(src: FloatArray, dst: FloatArray) -> None:
    """dst[:, :] = src for equal 2-D shapes, as a loop (see _copy)."""
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@nb.njit(cache=True)
def new_state(state: FloatArray) -> None:
    """Reset a state vector (N_STATE,): no best yet, nothing run."""
    state[ST_BEST] = np.inf
    state[ST_POS] = np.inf
    state[ST_ROT] = np.inf
    state[ST_ITER] = 0.0
    state[ST_ATTEMPTS] = 0.0


@nb.njit(cache=True)
def _beyond_reach(T_des: FloatArray, we: FloatArray, params: FloatArray) -> bool:
    """Target position outside the ball (origin, reach) holding every tip position."""
    if we[0] <= 0.0 or we[1] <= 0.0 or we[2] <= 0.0:
        return False
    d2 = 0.0
    for i in range(3):
        d = T_des[i, 3] - params[P_ORIGIN + i]
        d2 += d * d
    return math.sqrt(d2) > params[P_REACH] * (1.0 + 1e-9) + params[P_POS_TOL]


@nb.njit(cache=True)
def solve_attempts(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_des: FloatArray,
    q0: FloatArray, we: FloatArray, params: FloatArray, seed: int, first: int, last: int,
    q_best: FloatArray, state: FloatArray,
) -> int:
    """Run attempts ``first .. last - 1`` of one solve; return the attempt that converged or -1.

    A target provably out of reach (see ``_beyond_reach``) returns UNREACHABLE at once with
    the errors of q0 and no iteration counted.

    Args:
        F, jtype: the chain (``robot.chain``).
        limits: (4, n) rows lower, upper (clamping; +-inf for continuous joints) and the
            sampling box lo, hi of the restarts.
        wrap: (n,) 1 for continuous joints.
        T_des: target pose (4, 4) in the base frame.
        q0: the start of attempt 0 (n,), already within limits.
        we: task weights (6,) >= 0.
        params: (N_PARAMS,) pos_tol [m], rot_tol [rad], w_bar, iterations per attempt, total
            iteration budget, stall window, stall ratio, e_gain, mu_down, mu_up, polish (the
            cost E below which an attempt is never declared stuck, so that slow convergence
            near a singular solution can finish), reach [m], reach-ball origin (3,) [m].
        q_best, state: in/out; the best answer so far (lowest cost E) and ``state`` =
            (E_best, position error, rotation error, iterations used, attempts started),
            reset when ``first`` is 0.
    """
    n = jtype.shape[0]
    lower = limits[0]
    upper = limits[1]
    T = np.empty((4, 4))
    J = np.empty((6, n))
    A = np.empty((max(n, 6), max(n, 6)))
    y = np.empty(6)
    rows = np.empty(6, dtype=np.int64)
    wr = np.empty(6)
    e = np.empty(6)
    g = np.empty(n)
    q = np.empty(n)
    q_acc = np.empty(n)
    J_acc = np.empty((6, n))  # the active rows (m) of J and e at q_acc
    e_acc = np.empty(6)
    m = _active_rows(we, rows, wr)
    rotation = m > 0 and rows[m - 1] >= 3  # a rotation row has a non-zero weight
    pos_tol = params[P_POS_TOL]
    rot_tol = params[P_ROT_TOL]
    wbar = params[P_WBAR]
    per_attempt = int(params[P_ATTEMPT_ITERS])
    budget = int(params[P_MAX_ITERS])
    window = int(params[P_STALL_WINDOW])
    ratio = params[P_STALL_RATIO]
    e_gain = params[P_E_GAIN]
    mu_down = params[P_MU_DOWN]
    mu_up = params[P_MU_UP]
    polish = params[P_POLISH]
    if first == 0:
        new_state(state)
    if first == 0 and _beyond_reach(T_des, we, params):
        fk_jac_tip(F, jtype, q0, T, J)
        _nb_log_pose_error(T, T_des, e)
        pe, re, cost = _masked_errors(e, we)
        state[ST_BEST] = cost
        state[ST_POS] = pe
        state[ST_ROT] = re
        _copy(q0, q_best)
        return UNREACHABLE
    etad, dx, dy, dz = target_quaternion(T_des)  # the target's rotation, converted once
    for attempt in range(first, last):
        if state[ST_ITER] >= budget:
            return -1
        state[ST_ATTEMPTS] += 1.0
        if attempt == 0:
            _copy(q0, q)
        else:
            start_configuration(seed, attempt, limits[2], limits[3], q)
        mu = wbar
        cost_acc = np.inf  # cost at the last accepted configuration q_acc
        cost_ref = np.inf
        for it in range(per_attempt):
            if state[ST_ITER] >= budget:
                break
            fk_jac_tip(F, jtype, q, T, J)
            if rotation:
                log_error_to(T, T_des, etad, dx, dy, dz, e)
            else:  # no rotation weight: the position error alone (the rotation rows are masked out)
                for i in range(3):
                    e[i] = T_des[i, 3] - T[i, 3]
                    e[i + 3] = 0.0
            pe, re, cost = _masked_errors(e, we)
            state[ST_ITER] += 1.0
            if cost < state[ST_BEST]:
                state[ST_BEST] = cost
                state[ST_POS] = pe
                state[ST_ROT] = re
                _copy(q, q_best)
            if pe <= pos_tol and re <= rot_tol:
                state[ST_BEST] = cost
                state[ST_POS] = pe
                state[ST_ROT] = re
                _copy(q, q_best)
                return attempt
            if cost < cost_acc:  # accept: relax the damping towards Gauss-Newton
                cost_acc = cost
                _copy(q, q_acc)
                _keep_rows(J, e, rows, m, J_acc, e_acc)
                mu = max(mu * mu_down, MU_MIN)
            else:  # reject: back to q_acc with more damping
                mu *= mu_up
                if mu > MU_MAX:
                    break
            if it >= window and it % window == 0:
                if cost_acc > ratio * cost_ref and cost_acc > polish:
                    break  # stuck in a local minimum: restart
                cost_ref = cost_acc
            elif it == 0:
                cost_ref = cost_acc
            _lm_step(J_acc, e_acc, wr, m, e_gain * cost_acc + mu, A, g, y)
            for i in range(n):
                q[i] = q_acc[i] + g[i]
            _project(q, lower, upper, wrap)
    return -1


@nb.njit(cache=True, parallel=True)
def solve_batch(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_des: FloatArray,
    Q0: FloatArray, we: FloatArray, params: FloatArray, seed: int, attempts: int,
    Q_best: FloatArray, states: FloatArray, found: IntArray,
) -> None:
    """:func:`solve_attempts` over a batch (B, 4, 4) of targets on all cores.

    Element b runs attempts 0 .. attempts - 1 from Q0[b] with the same seed, so it equals a
    single solve of T_des[b]; ``found[b]`` is the converged attempt, -1 or UNREACHABLE.
    """
    for b in nb.prange(T_des.shape[0]):
        found[b] = solve_attempts(  # (np.int64(0): a literal 0 compiles a variant of its own, ~4 s)
            F, jtype, limits, wrap, T_des[b], Q0[b], we, params, seed, np.int64(0), attempts, Q_best[b], states[b]
        )

