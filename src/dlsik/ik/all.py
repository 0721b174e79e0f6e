"""Every solution of one target: :func:`solve_ik_all` (docs/ik_all.md).

A 6R arm has up to 16 joint configurations for a tip pose, 8 with a spherical wrist: shoulder
front/back, elbow up/down, wrist flipped or not. :func:`solve_ik_all` finds them in two
stages:

1. **Seeds.** For a 6-joint revolute arm whose axes 4, 5, 6 meet in one point (a spherical
   wrist, found from the model's geometry, :mod:`dlsik.ik._pieper`) and a full-pose target,
   Pieper's decomposition gives every branch in closed form: the wrist centre's position fixes
   q1, q2, q3 (up to 4 arm branches), the orientation then fixes q4, q5, q6 (2 wrist branches
   each). For any other arm (no spherical wrist such as the UR5, redundant or short arms) or a
   target with free axes (a zero weight), the seeds are random configurations inside the
   limits, seeded by ``seed``.
2. **Polish and verify.** Every seed inside the limits starts one attempt of the numeric
   solver (:func:`dlsik.solve_ik_batch` with no restarts); a converged answer is refined by
   Gauss-Newton steps ``q += J_m^+ e_m`` over the weighted rows m of the pose error
   ``e = [p_d - p; log(R_d R^T)]`` (so that answers of one branch agree to far below
   ``distinct_tol``), and kept when it is within ``pos_tol`` and ``rot_tol`` on the FK of q
   itself, inside the joint limits and, with ``collision=``, collision-free.

**Distinct.** Two answers are the same solution when their configuration distance

    d(q_a, q_b) = sqrt(sum_i delta_i^2),   delta_i = wrap(q_a,i - q_b,i)  (revolute joints),
                                            delta_i = q_a,i - q_b,i       (prismatic joints [m]),

is below ``distinct_tol``, where wrap maps an angle to (-pi, pi]: a revolute joint at q and at
q + 2 pi puts its link in the same place, so whole turns never make solutions distinct (the
UR5's +-360 deg joints give 8 solutions, not 8 x 2^6). Of each solution the configuration
returned is the one inside the limits nearest to the reference (``q0``, else the middle of
the range) joint by joint: ``q_i + 2 pi k_i`` with the k_i that minimises
``|q_i + 2 pi k_i - ref_i|`` within the limits.

**Order.** Nearest to the reference first, by ``|q - ref|`` (continuous joints wrapped), and at
most ``max_solutions`` of them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.errors import InputError
from dlsik.ik._collision import FreeCheck, free_check
from dlsik.ik._pieper import WristGeometry, pieper_seeds, wrist_geometry
from dlsik.ik._setup import Chain, chain_of, check_budgets, check_q0, check_target, check_weights
from dlsik.ik.result import IKResult
from dlsik.ik.solve import _ASK, DEFAULTS, _clock, _label, solve_ik_batch
from dlsik.model.tree import require_chain
from dlsik.spatial import _nb_pose_error
from dlsik.validation import FULL_POSE_JOINTS, check_choice, check_int, check_scalar, position_only_by_default

__all__ = ["METHODS", "RANDOM_STARTS", "solve_ik_all"]

METHODS = ("auto", "pieper", "restarts")
RANDOM_STARTS = 256  # random seeds when the closed form does not apply (the UR5: all 8 found)
_TWO_PI = 2.0 * math.pi
_REFINE_STEPS = 8
_CHUNK = 32  # seeds per call of the numeric solver between two looks at the clock


class _Found(NamedTuple):
    """A converged, verified answer of the polish."""

    q: FloatArray
    position_error: float
    rotation_error: float
    iterations: int
    min_distance: float | None


def _wrist(chain: Chain) -> WristGeometry | None:
    """The robot's spherical-wrist geometry (or None), found once and kept on the robot."""
    cache = chain.robot._cache
    if "ik.wrist" not in cache:
        cache["ik.wrist"] = wrist_geometry(chain.F, chain.jtype, chain.limits[0], chain.limits[1])
    return cache["ik.wrist"]


def _into_limits(Q: FloatArray, chain: Chain, ref: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Each row's whole-turn representative inside the limits nearest to ``ref`` (see the
    module docstring), and which rows have one for every joint (Q (K, n))."""
    lower, upper, wrap = chain.limits[0], chain.limits[1], chain.wrap.astype(bool)
    revolute = chain.jtype == 0
    out = Q.copy()
    ok = np.ones(Q.shape[0], dtype=bool)
    for i in range(Q.shape[1]):
        if wrap[i]:
            out[:, i] = np.remainder(Q[:, i] + math.pi, _TWO_PI) - math.pi
            continue
        if not revolute[i]:
            ok &= (Q[:, i] >= lower[i]) & (Q[:, i] <= upper[i])
            continue
        # the k minimising |q + 2 pi k - ref| and the k range inside [lower, upper]
        k = np.round((ref[i] - Q[:, i]) / _TWO_PI)
        k_lo = np.ceil((lower[i] - Q[:, i]) / _TWO_PI - 1e-12)
        k_hi = np.floor((upper[i] - Q[:, i]) / _TWO_PI + 1e-12)
        k = np.clip(k, k_lo, k_hi)
        out[:, i] = Q[:, i] + _TWO_PI * k
        ok &= (k_lo <= k_hi) & (out[:, i] >= lower[i] - 1e-9) & (out[:, i] <= upper[i] + 1e-9)
        out[:, i] = np.clip(out[:, i], lower[i], upper[i])
    return out, ok


def _distance(Q: FloatArray, q: FloatArray, revolute: np.ndarray) -> FloatArray:
    """Configuration distances (K,) of the rows of Q to q, revolute differences wrapped."""
    d = Q - q
    d[:, revolute] = np.remainder(d[:, revolute] + math.pi, _TWO_PI) - math.pi
    return np.sqrt(np.einsum("ki,ki->k", d, d))


def _check_options(max_solutions: Any, starts: Any, distinct_tol: Any, timeout: Any, method: Any) -> tuple[
        int, int | None, float, float | None, str]:
    max_solutions = check_int(max_solutions, "max_solutions", low=1)
    starts = None if starts is None else check_int(starts, "starts", low=0)
    distinct_tol = check_scalar(distinct_tol, "distinct_tol", low=0.0, low_open=True)
    timeout = None if timeout is None else check_scalar(timeout, "timeout", low=0.0, low_open=True)
    if not isinstance(method, str):
        raise InputError(f"method: expected one of {', '.join(METHODS)}, got {type(method).__name__} {method!r}")
    return max_solutions, starts, distinct_tol, timeout, check_choice(method, "method", METHODS)


def solve_ik_all(
    robot: Any,
    target: ArrayLike,
    *,
    max_solutions: int = 16,
    q0: ArrayLike | None = None,
    pos_tol: float = 1e-5,
    rot_tol: float = 1e-4,
    weights: ArrayLike | None = None,
    timeout: float | None = None,
    starts: int | None = None,
    seed: int = 0,
    attempt_iterations: int = DEFAULTS["attempt_iterations"],
    distinct_tol: float = 1e-3,
    method: str = "auto",
    xyzw: bool = False,
    collision: Any = None,
) -> list[IKResult]:
    """The distinct solutions of one target, each verified, nearest to ``q0`` first.

    Args:
        robot: the arm (a chain).
        target: the tip pose, as for :func:`dlsik.solve_ik`: (4, 4), (3,) position or (7,)
            position + quaternion (scalar first; ``xyzw=True``: scalar last).
        max_solutions: at most this many solutions (>= 1), the nearest to the reference.
        q0: the reference configuration (n,) of the order (projected into the limits); None:
            the middle of the joint range. Also the first seed of the random starts.
        pos_tol: each solution's bound on the position error [m].
        rot_tol: each solution's bound on the rotation angle [rad].
        weights: task weights (6,) as in :func:`dlsik.solve_ik`; a zero weight frees an axis,
            and the solutions then form continuous families of which the answer is a sample.
        timeout: wall-clock budget of the whole search [s], checked between chunks of 32 seeds
            (the closed-form seeds come first, and the first chunk always runs); None: no
            clock (the answer is then a pure function of the arguments).
        starts: random seeds besides the closed-form ones; None: 0 when the closed form applies
            (a 6R arm with a spherical wrist and a full-pose target), else 256.
        seed: integer >= 0 keying the random seeds.
        attempt_iterations: Levenberg-Marquardt iterations of each polish.
        distinct_tol: two answers closer than this (configuration distance, whole turns of
            revolute joints removed; see :mod:`dlsik.ik.all`) are the same solution.
        method: ``"auto"`` (the closed form when it applies, else random starts), ``"pieper"``
            (the closed form only; an arm without a spherical wrist raises) or ``"restarts"``.
        xyzw: read a (7,) target's quaternion scalar last.
        collision: a :class:`dlsik.Collision`: only collision-free solutions are kept.

    Returns:
        A list of :class:`dlsik.IKResult` (all with ``success`` True; ``restarts`` 0;
        ``elapsed`` the time of the whole search), sorted by ``|q - ref|``; empty when no
        solution was found (an unreachable target, or none inside the limits).

    Raises:
        InputError (ShapeError, NonFiniteError, RangeError): a malformed robot, target, q0,
            weight, tolerance, count or method; a dict of targets (several tips).
    """
    t0 = _clock()
    if type(target) is not np.ndarray and isinstance(target, Mapping):
        raise InputError("target: solve_ik_all takes one target (4, 4), (3,) or (7,), got a dict of tips")
    require_chain(robot, "solve_ik_all")
    chain = chain_of(robot)
    max_solutions, starts, distinct_tol, timeout, method = _check_options(
        max_solutions, starts, distinct_tol, timeout, method)
    if xyzw is not True and xyzw is not False:
        raise InputError(f"xyzw: expected True or False, got {type(xyzw).__name__} {xyzw!r}")
    T_des, position_only = check_target(target, xyzw=xyzw)
    if weights is None and not position_only and chain.F.shape[0] <= FULL_POSE_JOINTS:  # n < 6 joints
        position_only = position_only_by_default(chain.F.shape[0] - 1, _label(robot), "solve_ik_all", _ASK)
    we = check_weights(weights, position_only=position_only)
    pos_tol, rot_tol, _, _, seed, attempt_iterations = check_budgets(pos_tol, rot_tol, 1, 0, seed, attempt_iterations)
    ref = chain.q_mid if q0 is None else check_q0(q0, chain)
    geometry = _wrist(chain) if method != "restarts" and bool(np.all(we > 0.0)) else None
    if method == "pieper" and geometry is None:
        why = "a target with free axes (a zero weight)" if np.any(we <= 0.0) else \
            f"{robot.name} is not a 6R arm whose axes 4, 5 and 6 meet in one point"
        raise InputError(f"method: 'pieper' needs a spherical-wrist 6R arm and a full-pose target ({why}); "
                         f"valid choices: {', '.join(METHODS)}")
    seeds = [np.empty((0, chain.q_mid.shape[0]))]
    if geometry is not None:
        mapped, inside = _into_limits(pieper_seeds(geometry, T_des, ref), chain, ref)
        seeds.append(mapped[inside])
    count = starts if starts is not None else (0 if geometry is not None else RANDOM_STARTS)
    if count:
        seeds.append(ref[None])
        seeds.append(robot.random_configurations(count, seed=seed))
    Q0 = np.ascontiguousarray(np.concatenate(seeds))
    options = {"pos_tol": pos_tol, "rot_tol": rot_tol, "max_iterations": attempt_iterations, "restarts": 0,
               "seed": seed, "weights": we, "attempt_iterations": attempt_iterations, "collision": collision}
    deadline = None if timeout is None else t0 + timeout
    found = _polish(robot, T_des, Q0, deadline, options, free_check(robot, collision), distinct_tol)
    return _distinct(found, chain, ref, distinct_tol, max_solutions, _clock() - t0)


def _polish(robot: Any, T_des: FloatArray, Q0: FloatArray, deadline: float | None, options: dict[str, Any],
            check: FreeCheck | None, tol: float) -> list[_Found]:
    """One attempt of the numeric solver from each seed, in chunks of ``_CHUNK`` seeds (the
    closed-form ones first) with the clock checked in between; one verified answer per
    solution (closer than ``tol`` to a kept one: the same solution)."""
    kept: list[_Found] = []
    revolute = robot.chain[1] == 0
    for first in range(0, Q0.shape[0], _CHUNK):
        if deadline is not None and first and _clock() > deadline:
            break
        chunk = Q0[first:first + _CHUNK]
        batch = solve_ik_batch(robot, np.repeat(T_des[None], chunk.shape[0], axis=0), chunk, **options)
        ok = batch.success & np.all(np.isfinite(batch.q), axis=1)
        for b in np.flatnonzero(ok):
            if kept and _distance(np.stack([k.q for k in kept]), batch.q[b], revolute).min() < tol:
                continue  # an answer of a solution already kept (most are, with random starts)
            found = _verified(robot, T_des, batch, int(b), options["weights"] > 0.0, check)
            if found is not None and (not kept or _distance(np.stack([k.q for k in kept]), found.q,
                                                            revolute).min() >= tol):
                kept.append(found)
    return kept


def _verified(robot: Any, T_des: FloatArray, batch: Any, b: int, mask: np.ndarray,
              check: FreeCheck | None) -> _Found | None:
    """Answer b of a batch refined (see :func:`_refine`), or None when it lies outside the limits;
    with a collision check, the refined q only when it is collision-free as well."""
    q0 = batch.q[b]
    if not robot.within_limits(q0):
        return None
    pos, rot = float(batch.position_error[b]), float(batch.rotation_error[b])
    d = None if batch.min_distance is None else float(batch.min_distance[b])
    q, pos_r, rot_r = _refine(robot, T_des, q0, mask, pos, rot)
    if q is not q0 and check is not None:
        free, d_r = check(q)
        if not free:
            return _Found(q0.copy(), pos, rot, int(batch.iterations[b]), d)
        d = d_r
    return _Found(q.copy(), pos_r, rot_r, int(batch.iterations[b]), d)


def _masked_errors(robot: Any, T_des: FloatArray, q: FloatArray, mask: np.ndarray) -> tuple[FloatArray, FloatArray]:
    """The pose error e (6,) [p_d - p; log(R_d R^T)] at q with the free axes zeroed, and J (6, n)."""
    T, J = robot.fk_jacobian(q)
    e = np.empty(6)
    _nb_pose_error(T, T_des, 2, e)
    e[~mask] = 0.0
    return e, J


def _refine(robot: Any, T_des: FloatArray, q: FloatArray, mask: np.ndarray, pos: float,
            rot: float) -> tuple[FloatArray, float, float]:
    """Gauss-Newton steps ``q += J_m^+ e_m`` (the weighted rows) from a converged answer, so that
    answers of one branch agree far below ``distinct_tol``: the refined q when it stays inside
    the limits and its errors are no larger, else q as it came; with its masked errors."""
    x = q.copy()
    for _ in range(_REFINE_STEPS):
        e, J = _masked_errors(robot, T_des, x, mask)
        if float(np.abs(e).max()) < 1e-14:
            break
        x = x + np.linalg.lstsq(J[mask], e[mask], rcond=1e-10)[0]
    e = _masked_errors(robot, T_des, x, mask)[0]
    pos_new, rot_new = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
    if np.all(np.isfinite(x)) and robot.within_limits(x) and pos_new <= pos and rot_new <= rot:
        return x, pos_new, rot_new
    return q, pos, rot


def _distinct(found: list[_Found], chain: Chain, ref: FloatArray, tol: float,
              max_solutions: int, elapsed: float) -> list[IKResult]:
    """One answer per solution (the first found of each), mapped nearest to ``ref``, sorted."""
    revolute = chain.jtype == 0
    kept: list[_Found] = []
    for item in found:
        if not kept or _distance(np.stack([k.q for k in kept]), item.q, revolute).min() >= tol:
            kept.append(item)
    if not kept:
        return []
    Q, ok = _into_limits(np.stack([k.q for k in kept]), chain, ref)
    wrap = chain.wrap.astype(bool)
    d = Q - ref
    d[:, wrap] = np.remainder(d[:, wrap] + math.pi, _TWO_PI) - math.pi
    dist = np.sqrt(np.einsum("ki,ki->k", d, d))
    order = [k for k in np.argsort(dist, kind="stable") if ok[k]][:max_solutions]
    return [IKResult(Q[k].copy(), True, kept[k].position_error, kept[k].rotation_error, kept[k].iterations, 0,
                     "converged", elapsed, kept[k].min_distance) for k in order]
