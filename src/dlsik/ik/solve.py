"""Position-level IK: :func:`solve_ik` and :func:`solve_ik_batch` (docs/theory.md section 6).

Levenberg-Marquardt on the pose error e = [p_d - p; log(R_d R^T)] with the error-based
damping of Sugihara (2011), Wn = (E + mu) I with E = 1/2 e^T We e and mu adapted on
accepted/rejected steps, joint limits by clamping, and random restarts inside the limits
when an attempt stalls. The iterations run in :mod:`dlsik.ik._kernels`; this module
validates the input once and checks the wall-clock timeout between bursts of attempts. A
float64 (4, 4) target takes the fast path of :mod:`dlsik.ik._first` (its checks and each burst
in one compiled call); anything that path refuses takes the validating path here.

Determinism: attempt k starts from q0 (k = 0) or from a configuration that is a pure function
of (seed, k), so with the same budgets the answer is the same whatever the timing; a solve
stopped by ``timeout`` may have run fewer attempts. :func:`solve_ik_batch` runs every
element with the same seed and budgets as :func:`solve_ik` with ``timeout=None``, so its
answers equal those single solves.

Clocks: the kernels compile (or load from numba's cache) on first use in a process; that
time never counts against a ``timeout`` nor in ``elapsed`` (see :mod:`dlsik._compile`). The
first solve of a process, when numba's cache lacks its kernel, runs interpreted for up to
``_first.INTERPRET_SECONDS`` instead of waiting for the kernel to compile (:func:`dlsik.ik._first.interpret`, same answers): a solve
finished there reports that time as ``elapsed`` (and no ``timeout`` stops it, it is first-use
work); one it does not finish compiles and goes on, its clock started after the compilation.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

import numba as nb

from dlsik._compile import compile_seconds, ensure
from dlsik._typing import ArrayLike, FloatArray
from dlsik.ik import _first
from dlsik.ik import _kernels as K
from dlsik.ik._burst import solve_batch_burst
from dlsik.ik._collision import free_check
from dlsik.ik._setup import (DEFAULT_WEIGHTS, Chain, chain_of, check_budgets, check_q0, check_target, check_targets,
                             check_weights)
from dlsik.ik._targets import POSITION_ONLY
from dlsik.ik.result import BatchIKResult, IKResult, Reason, ik_result
from dlsik.errors import InputError
from dlsik.model import Robot, TreeRobot
from dlsik.validation import FULL_POSE_JOINTS, check_scalar, position_only_by_default

__all__ = ["solve_ik", "solve_ik_batch", "DEFAULTS"]

# Defaults, chosen on the TRAC-IK protocol (benchmarks/ik.py) for UR5, Panda, IRB 140 and
# the IRb2000: short attempts that restart early beat long ones.
DEFAULTS = MappingProxyType({
    "max_iterations": 20_000,   # LM iterations over all attempts (~30 ms for 6 joints)
    "restarts": 1_000,          # attempts after the first
    "attempt_iterations": 30,   # LM iterations per attempt
    "w_bar": 0.1,               # initial value of the adaptive damping mu [units of E]
    "stall_window": 2,          # restart when E falls by less than stall_ratio ...
    "stall_ratio": 0.5,         # ... over stall_window iterations
    "e_gain": 0.1,              # Wn = (e_gain E + mu) I
    "mu_down": 0.25,            # mu *= mu_down on an accepted step
    "mu_up": 8.0,               # mu *= mu_up on a rejected step (back to the last accepted q)
    "polish": 1e-8,             # below this E an attempt is never restarted for slow progress
})
_BURST = 4  # attempts per compiled call between two checks of the clock
_NDARRAY = np.ndarray
_F64 = np.dtype(np.float64)


_PARAMS: dict[tuple[Any, ...], tuple[Chain, FloatArray]] = {}


def _params(chain: Chain, pos_tol: float, rot_tol: float, max_iterations: int, attempt_iterations: int) -> FloatArray:
    """The kernels' parameter vector (K.N_PARAMS,), cached (never written by the kernels)."""
    key = (id(chain), pos_tol, rot_tol, max_iterations, attempt_iterations)
    hit = _PARAMS.get(key)
    # the id of a chain evicted from chain_of's cache may be reused: check identity
    if hit is not None and hit[0] is chain:
        return hit[1]
    if len(_PARAMS) > 256:
        _PARAMS.clear()
    p = np.empty(K.N_PARAMS)
    p[K.P_POS_TOL] = pos_tol
    p[K.P_ROT_TOL] = rot_tol
    p[K.P_WBAR] = DEFAULTS["w_bar"]
    p[K.P_ATTEMPT_ITERS] = attempt_iterations
    p[K.P_MAX_ITERS] = max_iterations
    p[K.P_STALL_WINDOW] = DEFAULTS["stall_window"]
    p[K.P_STALL_RATIO] = DEFAULTS["stall_ratio"]
    p[K.P_E_GAIN] = DEFAULTS["e_gain"]
    p[K.P_MU_DOWN] = DEFAULTS["mu_down"]
    p[K.P_MU_UP] = DEFAULTS["mu_up"]
    p[K.P_POLISH] = DEFAULTS["polish"]
    p[K.P_REACH] = chain.reach
    p[K.P_ORIGIN:K.P_ORIGIN + 3] = chain.origin
    _PARAMS[key] = (chain, p)
    return p


def _reason(found: int, iterations: int, max_iterations: int, attempts: int, restarts: int) -> Reason:
    if found >= 0:
        return "converged"
    if found == K.UNREACHABLE:
        return "unreachable"
    if iterations >= max_iterations:
        return "max_iterations"
    if attempts >= restarts + 1:
        return "max_restarts"
    return "timeout"


def _restarts(found: int, attempts: int) -> int:
    """Attempts after the first: the converged attempt's index, else those started minus one."""
    return found if found >= 0 else max(attempts - 1, 0)


# the reasons in the order of _reason's tests, for _batch_reasons' indices
_REASON_NAMES = np.array(["converged", "unreachable", "max_iterations", "max_restarts", "timeout"], dtype=object)


def _batch_reasons(found: np.ndarray, iterations: np.ndarray, started: np.ndarray, max_iterations: int,
                   restarts: int) -> tuple[tuple[Reason, ...], np.ndarray]:
    """:func:`_reason` and :func:`_restarts` of each element of a batch (B,), as whole-array
    operations: a Python loop over the elements cost about 2 us each, 10-25 % of a batch's
    wall clock for a 6-joint arm."""
    pick = np.select([found >= 0, found == K.UNREACHABLE, iterations >= max_iterations, started >= restarts + 1],
                     [0, 1, 2, 3], default=4)
    used = np.where(found >= 0, found, np.maximum(started - 1, 0)).astype(np.int64)
    return tuple(_REASON_NAMES[pick].tolist()), used


def _clock() -> float:
    """Wall-clock seconds without the time spent compiling kernels (monotonic)."""
    return time.perf_counter() - compile_seconds()


def _check_flag(value: Any, name: str) -> bool:
    if value is True or value is False:
        return value
    raise InputError(f"{name}: expected True or False, got {type(value).__name__} {value!r}")


_LOADED: set[int] = set()  # ids of the kernels loaded in this process (module-level: never freed)


_ASK = "pass weights=(1, 1, 1, w, w, w) to weight the orientation too"


def _label(robot: Any) -> str:
    return f"robot {getattr(robot, 'name', '?')!r}"


def _ready(dispatcher: Any, args: tuple[Any, ...]) -> None:
    """Compile or load ``dispatcher`` for these (validated) arguments, once per process.

    Called only when ``id(dispatcher)`` is not in ``_LOADED`` (the callers test that first), so
    a warm call computes no numba types, builds no signature and takes no lock.
    """
    ensure(dispatcher, tuple(nb.typeof(a) for a in args), exclusive=False)
    _LOADED.add(id(dispatcher))


def solve_ik(
    robot: Robot,
    target: ArrayLike,
    q0: ArrayLike | None = None,
    *,
    pos_tol: float = 1e-5,
    rot_tol: float = 1e-4,
    timeout: float | None = 5e-3,
    max_iterations: int = DEFAULTS["max_iterations"],
    restarts: int = DEFAULTS["restarts"],
    seed: int = 0,
    weights: ArrayLike | None = None,
    attempt_iterations: int = DEFAULTS["attempt_iterations"],
    xyzw: bool = False,
    collision: Any = None,
) -> IKResult:
    """Joint positions that put the tip of ``robot`` at the pose ``target``.

    Args:
        robot: the arm.
        target: the desired tip pose in the base frame, as a transform T_base_tip (4, 4); a
            position (3,) [m] (orientation free: position-only weights unless ``weights``
            are given); or a position and a quaternion (7,) ``[px, py, pz, qw, qx, qy, qz]``
            (scalar first; normalised).
        q0: start configuration (n,); ``None``: ``robot.mid_configuration()``. It is
            clamped into the limits (continuous joints wrapped) before use.
        pos_tol: success bound on the position error [m].
        rot_tol: success bound on the rotation angle [rad].
        timeout: wall-clock budget [s], checked between bursts of 4 attempts (so it may be
            exceeded by one burst); ``None``: no clock, budgets only (deterministic). The
            compilation of the kernels on first use does not count.
        max_iterations: LM iterations over all attempts.
        restarts: attempts after the first, each from a random configuration in the limits.
        seed: integer >= 0 keying the restart configurations.
        weights: task weights We (6,) >= 0, [x y z | rx ry rz] in the cost E = 1/2 e^T We e;
            a zero weight drops that error component from the cost and from success
            (``(1, 1, 1, 0, 0, 0)``: position only, e.g. for arms with fewer than 6 joints).
            Non-zero values shape the path only; their overall scale does not matter (they
            are divided by the largest). Default ``(1, 1, 1, 0.1, 0.1, 0.1)``, or
            ``(1, 1, 1, 0, 0, 0)`` for a (3,) position target and for an arm of fewer than
            6 joints (which cannot reach every orientation; a
            :class:`dlsik.errors.ReducedTaskWarning` says so once): give ``weights`` with
            non-zero rotation entries to ask for the orientation too.
        attempt_iterations: LM iterations per attempt before a restart.
        xyzw: keyword-only; read a (7,) target's quaternion scalar last,
            ``[px, py, pz, qx, qy, qz, qw]`` (ROS ``geometry_msgs/Pose`` order).
        collision: a :class:`dlsik.Collision`: success also needs every checked pair of the
            robot's collision model and the scene at least ``min_distance`` apart; a converged
            attempt in collision is dropped and the restarts go on. ``IKResult.min_distance``
            gives the smallest distance of the answer [m]. None: no collision check.

    Returns:
        An :class:`IKResult`; failure to converge is reported there, never raised.

    Raises:
        InputError (ShapeError, NonFiniteError): a malformed robot, target, q0, weight,
            tolerance or budget.

    Several tips (a tree, docs/trees.md): ``target`` a dict ``{tip: target, ...}``, each in
    any of the forms above, ``weights`` None, one (6,) or a dict ``{tip: (6,)}``; success
    needs every targeted tip within the tolerances; a tip left out is free. The answer is a
    :class:`dlsik.ik.result.MultiIKResult` (the per-tip errors besides the largest). A name
    that is not a tip raises UnknownNameError listing the tips. ``collision`` works the same
    over the tree's pairs (arm to arm included).
    """
    if type(target) is not _NDARRAY and isinstance(target, Mapping):  # several tips: beside the path below
        return _solve_dict(robot, target, q0, pos_tol=pos_tol, rot_tol=rot_tol, timeout=timeout,
                           max_iterations=max_iterations, restarts=restarts, seed=seed, weights=weights,
                           attempt_iterations=attempt_iterations, xyzw=xyzw, collision=collision)
    t0 = _clock()
    chain = chain_of(robot)
    if collision is None and type(target) is _NDARRAY and target.ndim == 2 and target.dtype == _F64:
        fast = _solve_fast(robot, chain, target, q0, weights, pos_tol, rot_tol, timeout, max_iterations, restarts,
                           seed, attempt_iterations, xyzw, t0)
        if fast is not None:
            return fast
    T_des, position_only = check_target(target, xyzw=_check_flag(xyzw, "xyzw"))
    if weights is None and not position_only and chain.F.shape[0] <= FULL_POSE_JOINTS:  # n < 6 joints
        position_only = position_only_by_default(chain.F.shape[0] - 1, _label(robot), "solve_ik", _ASK)
    q_start = check_q0(q0, chain)
    we = check_weights(weights, position_only=position_only)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    if timeout is not None and not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = check_scalar(timeout, "timeout", low=0.0, low_open=True)
    check = None if collision is None else free_check(robot, collision)
    params = _params(chain, pos_tol, rot_tol, max_iterations, attempt_iterations)
    q_best = q_start.copy()
    state = np.empty(K.N_STATE)
    if id(K.solve_attempts) not in _LOADED:
        _ready(K.solve_attempts, (chain.F, chain.jtype, chain.limits, chain.wrap, T_des, q_start, we,
                                  params, seed, 0, 0, q_best, state))
        t0 = _clock()  # the first call's one-off work (loading, first allocations) is not the solve's
    found, dmin = _run(chain, T_des, q_start, we, params, seed, 0, restarts + 1, q_best, state, check,
                       max_iterations, timeout, t0)
    return _result(q_best, state, found, max_iterations, restarts, t0, dmin)


def _run(chain: Chain, T_des: FloatArray, q_start: FloatArray, we: FloatArray, params: FloatArray, seed: int,
         first: int, attempts: int, q_best: FloatArray, state: FloatArray, check: Any, max_iterations: int,
         timeout: float | None, t0: float) -> tuple[int, float | None]:
    """Attempts ``first ..`` of one solve in bursts of _BURST, the clock and the collision check
    between bursts; returns (the converged attempt or -1 or UNREACHABLE, the answer's distance)."""
    found = -1
    dmin = None  # with collision=: the smallest distance of the answer [m]
    while first < attempts:
        last = min(first + _BURST, attempts)
        found = K.solve_attempts(chain.F, chain.jtype, chain.limits, chain.wrap, T_des, q_start, we,
                                 params, seed, first, last, q_best, state)
        first = last
        if found >= 0 and check is not None:
            free, dmin = check(q_best)
            if not free:
                first = found + 1  # a solution in collision: forget it, go on with the next restart
                state[K.ST_BEST] = math.inf
                found = -1
        if found != -1 or state[K.ST_ITER] >= max_iterations:
            break
        if timeout is not None and _clock() - t0 > timeout:
            break
    if check is not None and found < 0:  # the answer is the best unconverged configuration
        dmin = check(q_best)[1]
    return found, dmin


def _result(q_best: FloatArray, state: FloatArray, found: int, max_iterations: int, restarts: int, t0: float,
            dmin: float | None) -> IKResult:
    """The IKResult of a solve from its kernel state (one ``tolist``: cheaper than five indexings)."""
    _, pe, re, iterations, started = state.tolist()  # the slots ST_BEST, ST_POS, ST_ROT, ST_ITER, ST_ATTEMPTS
    iterations = int(iterations)
    started = int(started)
    if found >= 0:
        return ik_result(q_best, True, pe, re, iterations, found, "converged", _clock() - t0, dmin)
    return ik_result(q_best, False, pe, re, iterations, _restarts(found, started),
                     _reason(found, iterations, max_iterations, started, restarts), _clock() - t0, dmin)


_FITS: dict[int, Chain] = {}  # chains whose arrays have the types _first.SOLVE_START takes (by id)


def _solve_fast(robot: Robot, chain: Chain, target: FloatArray, q0: Any, weights: Any, pos_tol: Any, rot_tol: Any,
                timeout: Any, max_iterations: Any, restarts: Any, seed: Any, attempt_iterations: Any, xyzw: Any,
                t0: float) -> IKResult | None:
    """:func:`solve_ik` of a float64 (4, 4) target without a collision check, its checks and first
    burst in one compiled call (:mod:`dlsik.ik._first`); None when that call does not take these
    arguments (the caller's validating path then raises or coerces)."""
    if xyzw is not False and xyzw is not True:
        return None
    if weights is None:
        n = chain.F.shape[0] - 1
        position_only = n < FULL_POSE_JOINTS and position_only_by_default(n, _label(robot), "solve_ik", _ASK,
                                                                            stacklevel=3)
        we_in = POSITION_ONLY if position_only else DEFAULT_WEIGHTS
    elif type(weights) is _NDARRAY and weights.ndim == 1 and weights.dtype == _F64:
        we_in = weights
    else:
        return None
    if q0 is None:
        q0 = chain.q_mid
    elif not (type(q0) is _NDARRAY and q0.ndim == 1 and q0.dtype == _F64):
        return None
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    if timeout is not None and not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = check_scalar(timeout, "timeout", low=0.0, low_open=True)
    if _FITS.get(id(chain)) is not chain:
        if not _first.chain_fits(chain):
            return None
        if len(_FITS) > 256:
            _FITS.clear()
        _FITS[id(chain)] = chain
    params = _params(chain, pos_tol, rot_tol, max_iterations, attempt_iterations)
    q_best = np.empty(q0.shape[0])
    state = np.empty(K.N_STATE)
    attempts = restarts + 1
    start = _first.SOLVE_START
    first = 0
    found = -1
    if start is None and _first.cached(chain):  # the kernel loads from numba's cache, off the clock
        start = _first.SOLVE_START = _first.resolve(chain)
        t0 = _clock()
    if start is None:
        # with no compiled kernel in the cache the first solve of the process runs interpreted while
        # that is quick (_first.interpret), the same answer as compiled; one it does not finish goes on compiled
        found, first = _first.interpret(chain.F, chain.jtype, chain.limits, chain.wrap, target, q0, we_in, params,
                                        seed, attempts, max_iterations, q_best, state)
        if found == _first.REFUSED:
            return None
        if found != -1 or first >= attempts or (first > 0 and state[K.ST_ITER] >= max_iterations):
            return _result(q_best, state, found, max_iterations, restarts, t0, None)
        start = _first.SOLVE_START = _first.resolve(chain)
        t0 = _clock()  # the first call's one-off work (interpreting, loading, first allocations) is not the solve's
    while first < attempts:
        last = min(first + _BURST, attempts)
        found = start(chain.F, chain.jtype, chain.limits, chain.wrap, target, q0, we_in, params, seed, first, last,
                      q_best, state)
        if found == _first.REFUSED:  # only ever on the first burst: the same arguments each time
            return None
        first = last
        if found != -1 or state[K.ST_ITER] >= max_iterations:
            break
        if timeout is not None and _clock() - t0 > timeout:
            break
    return _result(q_best, state, found, max_iterations, restarts, t0, None)


def solve_ik_batch(
    robot: Robot,
    targets: ArrayLike,
    q0: ArrayLike | None = None,
    *,
    pos_tol: float = 1e-5,
    rot_tol: float = 1e-4,
    max_iterations: int = DEFAULTS["max_iterations"],
    restarts: int = DEFAULTS["restarts"],
    seed: int = 0,
    weights: ArrayLike | None = None,
    attempt_iterations: int = DEFAULTS["attempt_iterations"],
    timeout: float | None = None,
    target_timeout: float | None = None,
    xyzw: bool = False,
    collision: Any = None,
) -> BatchIKResult:
    """:func:`solve_ik` for each of the targets, on all cores.

    ``targets``: poses (B, 4, 4), positions (B, 3) (position-only weights unless ``weights``
    are given; so are poses for an arm of fewer than 6 joints, as in :func:`solve_ik`) or positions + quaternions (B, 7) ``[p, qw, qx, qy, qz]`` (``xyzw=True``:
    scalar last). ``q0``: ``None`` (the mid configuration), one (n,) start for all, or one
    per target (B, n). Every element uses the same ``seed`` and budgets, so ``result[b]``
    equals ``solve_ik(robot, targets[b], q0[b], timeout=None, ...)``.

    Time budgets (seconds of wall clock, compilation excluded; ``None``: none): ``timeout``
    bounds the whole batch, ``target_timeout`` the time spent on one target (its share of
    the bursts it ran in, see ``BatchIKResult.target_elapsed``). With a budget the attempts
    run in bursts of 4 with the clock checked in between (so a budget may be exceeded by one
    burst); targets stopped by a budget report ``"timeout"``. Without one the batch is a
    single compiled call and the iteration budgets bound the work.

    Several tips: ``targets`` a dict ``{tip: targets (B, ...)}`` (the same B for each), as
    for :func:`solve_ik`; the answer is a :class:`dlsik.ik.result.MultiBatchIKResult`. With
    ``collision``, an element whose answer is in collision resumes from the attempt after it
    (no clock; :mod:`dlsik.ik._multi_collide`), so it equals the single solve.

    ``collision``: a :class:`dlsik.Collision`, as in :func:`solve_ik`: an element whose answer
    is in collision is solved again by :func:`solve_ik` (same seed and budgets, no clock),
    which goes on past that solution; ``min_distance`` (B,) gives each answer's distance.
    """
    if type(targets) is not _NDARRAY and isinstance(targets, Mapping):  # several tips
        return _solve_batch_dict(robot, targets, q0, pos_tol=pos_tol, rot_tol=rot_tol, max_iterations=max_iterations,
                                 restarts=restarts, seed=seed, weights=weights, attempt_iterations=attempt_iterations,
                                 timeout=timeout, target_timeout=target_timeout, xyzw=xyzw, collision=collision)
    t0 = _clock()
    chain = chain_of(robot)
    T_des, position_only = check_targets(targets, xyzw=_check_flag(xyzw, "xyzw"))
    if weights is None and not position_only and chain.F.shape[0] <= FULL_POSE_JOINTS:  # n < 6 joints
        position_only = position_only_by_default(chain.F.shape[0] - 1, _label(robot), "solve_ik_batch", _ASK)
    B = T_des.shape[0]
    Q0 = check_q0(q0, chain, batch=B)
    we = check_weights(weights, position_only=position_only)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    timeout = None if timeout is None else check_scalar(timeout, "timeout", low=0.0, low_open=True)
    if target_timeout is not None:
        target_timeout = check_scalar(target_timeout, "target_timeout", low=0.0, low_open=True)
    check = None if collision is None else free_check(robot, collision)
    params = _params(chain, pos_tol, rot_tol, max_iterations, attempt_iterations)
    Q = Q0.copy()
    states = np.empty((B, K.N_STATE))
    found = np.full(B, -1, dtype=np.int64)
    spent = None
    args = (chain.F, chain.jtype, chain.limits, chain.wrap, T_des, Q0, we, params, seed)
    if B and timeout is None and target_timeout is None:
        if id(K.solve_batch) not in _LOADED:
            _ready(K.solve_batch, (*args, restarts + 1, Q, states, found))
        t0 = _clock()
        K.solve_batch(*args, restarts + 1, Q, states, found)
    elif B:
        if id(solve_batch_burst) not in _LOADED:
            _ready(solve_batch_burst, (*args, 0, 0, np.arange(B, dtype=np.int64), Q, states, found))
            t0 = _clock()
        spent = _bursts(args, restarts + 1, max_iterations, Q, states, found, timeout, target_timeout, t0)
    dmin = None
    if check is not None and B:
        dmin = _resolve_in_collision(robot, check, collision, T_des, Q0, we, Q, states, found, pos_tol=pos_tol,
                                     rot_tol=rot_tol, max_iterations=max_iterations, restarts=restarts, seed=seed,
                                     attempt_iterations=attempt_iterations)
    iterations = states[:, K.ST_ITER].astype(np.int64)
    started = states[:, K.ST_ATTEMPTS].astype(np.int64)
    reasons, used = _batch_reasons(found, iterations, started, max_iterations, restarts)
    return BatchIKResult(Q, found >= 0, states[:, K.ST_POS].copy(), states[:, K.ST_ROT].copy(), iterations,
                         used, reasons, _clock() - t0, spent, dmin)


def _resolve_in_collision(robot: Any, check: Any, collision: Any, T_des: FloatArray, Q0: FloatArray, we: FloatArray,
                          Q: FloatArray, states: FloatArray, found: np.ndarray, **budgets: Any) -> FloatArray:
    """Solve again, by :func:`solve_ik` with no clock, each converged answer that is in collision
    (the single solve goes on past it); returns the answers' smallest distances (B,) [m]."""
    d = check.distances(Q)
    dmin = d.min(axis=1) if d.shape[1] else np.full(Q.shape[0], np.inf)
    for b in np.flatnonzero((found >= 0) & (dmin < check.min_distance)):
        r = solve_ik(robot, T_des[b], Q0[b], timeout=None, weights=we, collision=collision, **budgets)
        Q[b] = r.q
        states[b, K.ST_POS], states[b, K.ST_ROT], states[b, K.ST_ITER] = r.position_error, r.rotation_error, r.iterations
        states[b, K.ST_ATTEMPTS] = r.restarts + 1
        found[b] = r.restarts if r.success else -1
        dmin[b] = r.min_distance
    return dmin


def _solve_dict(robot: Any, target: Mapping[Any, Any], q0: Any, **options: Any) -> IKResult:
    """:func:`solve_ik` for a dict of targets: a chain's one tip is the single-target solve."""
    from dlsik.ik import _multi

    _check_flag(options["xyzw"], "xyzw")
    if not isinstance(robot, TreeRobot):
        chain_of(robot)  # a non-robot raises as for one target
        one, weights = _multi.chain_target(robot, target, options.pop("weights"), "target")
        return solve_ik(robot, one, q0, weights=weights, **options)
    return _multi.solve_ik_multi(robot, target, q0, **options)


def _solve_batch_dict(robot: Any, targets: Mapping[Any, Any], q0: Any, **options: Any) -> BatchIKResult:
    """:func:`solve_ik_batch` for a dict of targets (as :func:`_solve_dict`)."""
    from dlsik.ik import _multi

    _check_flag(options["xyzw"], "xyzw")
    if not isinstance(robot, TreeRobot):
        chain_of(robot)
        many, weights = _multi.chain_target(robot, targets, options.pop("weights"), "targets")
        return solve_ik_batch(robot, many, q0, weights=weights, **options)
    return _multi.solve_ik_batch_multi(robot, targets, q0, **options)


def _bursts(args: tuple[Any, ...], attempts: int, max_iterations: int, Q: FloatArray, states: FloatArray,
            found: np.ndarray, timeout: float | None, target_timeout: float | None, t0: float) -> FloatArray:
    """Run the batch in bursts of attempts under the time budgets; returns the time per target [s]."""
    B = Q.shape[0]
    spent = np.zeros(B)
    active = np.arange(B, dtype=np.int64)
    cores = max(nb.get_num_threads(), 1)
    first = 0
    while first < attempts and active.size:
        last = min(first + _BURST, attempts)
        t_burst = _clock()
        solve_batch_burst(*args, first, last, active, Q, states, found)
        now = _clock()
        spent[active] += (now - t_burst) * min(1.0, cores / active.size)
        first = last
        keep = (found[active] == -1) & (states[active, K.ST_ITER] < max_iterations)
        if target_timeout is not None:
            keep &= spent[active] <= target_timeout
        active = active[keep]
        if timeout is not None and now - t0 > timeout:
            break
    return spent
