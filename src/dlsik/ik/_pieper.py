"""Closed-form seeds of a 6R arm with a spherical wrist: Pieper's arm/wrist decomposition.

The chain is read in the kernels' normalised form (:mod:`dlsik.model._chain`),
``T(q) = F_0 Rz(q_1) F_1 Rz(q_2) ... F_5 Rz(q_6) F_6``, so nothing here knows a robot's
dimensions or its DH convention: any model (DH, URDF, MJCF) whose axes 4, 5 and 6 meet in one
point works.

**Wrist centre.** If axes 4-6 meet in a point c, c is fixed in the frame after joint 3 (it lies
on every wrist axis, so q4, q5, q6 do not move it) and in the tip frame. Its position in the
base frame therefore depends on q1..q3 only, ``c(q) = T_03(q_1, q_2, q_3) w_3``, and the target
gives it: ``c_d = T_d w_tip``. :func:`wrist_geometry` finds c (least squares on the three axes)
and checks it at several random configurations.

**Position: q1, q2, q3.** With ``p = F_0^{-1} c_d`` (axis 1 is then the z axis through the
origin) and ``P(q_2, q_3) = F_1 Rz(q_2) F_2 Rz(q_3) w_3``, the condition ``Rz(q_1) P = p`` holds
for some q1 iff the two quantities a rotation about z keeps agree:

    f_z = P_z - p_z = 0,        f_r = |P - o|^2 - |p - o|^2 = 0,      o = (0, 0, h) on axis 1,

and then ``q_1 = atan2(p_y, p_x) - atan2(P_y, P_x)``. For fixed q3, P moves on a circle about
axis 2, ``P = c_0 + a cos q_2 + b sin q_2`` (a, b orthogonal, of equal length), so both
conditions are linear in (cos q2, sin q2): ``M(q_3) [cos q_2, sin q_2]^T = r(q_3)``. Three cases,
told apart from the geometry (h is the foot on axis 1 of the common normal with axis 2):

- axes 1 and 2 meet (no shoulder offset: the IRb2000, the PUMA 560): with o the meeting
  point f_r does not depend on q2; its roots in q3 (the elbow up/down pair) come first, then
  f_z gives q2 (two values: the shoulder front/back pair);
- axes 1 and 2 parallel: f_z does not depend on q2; its roots first, then f_r gives q2;
- otherwise (general Pieper): eliminate q2 by ``|adj(M) r|^2 - det(M)^2 = 0``, a trigonometric
  polynomial in q3 (the classic quartic in tan(q3/2)); at a root ``(cos q_2, sin q_2) =
  adj(M) r / det M``.

The 1-D roots are found by a dense scan of q3 over a full turn (sign changes refined by
bisection; local minima of |f| close to zero kept too, for near-double roots); the numeric
solver polishes every seed afterwards, so a seed needs only to land in its branch's basin.

**Orientation: q4, q5, q6.** With ``W = R_3^T R_d R_6^T = Rz(q_4) R_4 Rz(q_5) R_5 Rz(q_6)``
(R_3 = rotation of T_03 F_3; R_4, R_5, R_6 the rotations of F_4, F_5, F_6), the axis of joint 6
``v = R_5 e_z`` satisfies ``Rz(q_4) R_4 Rz(q_5) v = W e_z =: d``. Axis 5 in the frame after q4
is ``m = R_4 e_z``; a rotation about m keeps m . x, so ``d . Rz(q_4) m = m . R_4 v``: linear in
(cos q4, sin q4), two roots (the wrist flip). Then q5 turns ``R_4 v`` onto ``Rz(-q_4) d``
about m (the angle between their projections normal to m), and
``Rz(q_6) = (Rz(q_4) R_4 Rz(q_5) R_5)^T W``.

So a generic target has up to 4 x 2 = 8 seeds (up to 16 for arms with a general 3R
positioning structure). Angles come out in (-pi, pi]; the caller maps them into the limits.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dlsik._typing import FloatArray, IntArray

__all__ = ["WristGeometry", "pieper_seeds", "trig_roots", "wrist_geometry"]

_SCAN = 1440  # q3 samples over a full turn (0.25 deg apart)
_CHECKS = 4  # random configurations at which the wrist centre is checked
_ALIGNED = 1e-7  # below this |sin| of the angle of axes 4 and 6, q4 is taken as free (wrist singular)


@dataclass(frozen=True)
class WristGeometry:
    """What the seeds need of a spherical-wrist 6R arm (see the module docstring).

    ``F`` (7, 4, 4): the normalised chain; ``w3`` (3,): the wrist centre in the frame after
    joint 3 (after Rz(q3)); ``w_tip`` (3,): the same point in the tip frame [m]; ``case``:
    ``"meet"`` (axes 1 and 2 meet), ``"parallel"`` (axes 1 and 2 parallel) or ``"general"``;
    ``h``: the height on axis 1 of the point o of f_r.
    """

    F: FloatArray
    w3: FloatArray
    w_tip: FloatArray
    case: str
    h: float


def _rz(q: float) -> FloatArray:
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _partial(F: FloatArray, q: FloatArray, k: int) -> FloatArray:
    """``F_0 Rz(q_1) F_1 ... Rz(q_k)`` (4, 4): the frame after joint k (k = 0: F_0)."""
    T = F[0].copy()
    for i in range(k):
        T = T @ _rz(float(q[i]))
        if i + 1 < k:
            T = T @ F[i + 1]
    return T


def _meeting_point(z: FloatArray, o: FloatArray) -> tuple[FloatArray, float]:
    """The point nearest to the lines (o_k, z_k) (least squares) and its largest distance [m]."""
    P = np.stack([np.eye(3) - np.outer(zk, zk) for zk in z])
    A = P.sum(axis=0)
    if np.linalg.cond(A) > 1e10:
        return np.zeros(3), math.inf  # (nearly) parallel axes meet nowhere
    c = np.linalg.solve(A, np.einsum("kij,kj->i", P, o))
    return c, max(float(np.linalg.norm(Pk @ (c - ok))) for Pk, ok in zip(P, o))


def wrist_geometry(F: FloatArray, jtype: IntArray, lower: FloatArray, upper: FloatArray,
                   tol: float = 1e-6) -> WristGeometry | None:
    """The wrist geometry of a 6R chain whose axes 4, 5, 6 meet in one point, else None.

    The point is found at q = 0 and checked at a few random configurations (seeded): the
    point ``T_03(q) w_3`` must stay on every wrist axis and at ``T(q) w_tip``, within ``tol``
    times the arm's size (1 um on a 1 m arm: the rounding of a URDF's numbers passes, a real
    wrist offset such as the UR5's 0.095 m does not; the polish absorbs what is left).
    """
    if F.shape[0] != 7 or np.any(jtype != 0):
        return None
    scale = max(1.0, float(np.linalg.norm(F[:, :3, 3], axis=1).sum()))
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(lower), lower, -math.pi)
    hi = np.where(np.isfinite(upper), upper, math.pi)
    w3 = w_tip = None
    for trial in range(_CHECKS + 1):
        q = np.zeros(6) if trial == 0 else rng.uniform(lo, hi)
        frames = [_partial(F, q, k) for k in range(7)]  # frames[k]: after Rz(q_k); joint k+1 turns about its z
        tip = frames[6] @ F[6]
        z = np.stack([(frames[k] @ F[k])[:3, 2] for k in (3, 4, 5)])  # axes 4, 5, 6
        o = np.stack([(frames[k] @ F[k])[:3, 3] for k in (3, 4, 5)])
        if w3 is None:
            c, dist = _meeting_point(z, o)
            if dist > tol * scale:
                return None
            T3 = frames[3]
            w3 = np.linalg.solve(T3[:3, :3], c - T3[:3, 3])
            w_tip = tip[:3, :3].T @ (c - tip[:3, 3])
            continue
        c = frames[3][:3, :3] @ w3 + frames[3][:3, 3]
        on_axes = max(float(np.linalg.norm(np.cross(zk, c - ok))) for zk, ok in zip(z, o))
        if on_axes > tol * scale or float(np.linalg.norm(tip[:3, :3] @ w_tip + tip[:3, 3] - c)) > tol * scale:
            return None
    assert w3 is not None and w_tip is not None
    case, h = _shoulder_case(F, tol * scale)
    return WristGeometry(np.array(F), w3, w_tip, case, h)


def _shoulder_case(F: FloatArray, tol: float) -> tuple[str, float]:
    """How axes 1 (z through the origin, in F_0's frame) and 2 lie: "meet", "parallel" or "general"."""
    R, t = F[1][:3, :3], F[1][:3, 3]  # axis 2 in the frame after Rz(q_1): through t along R e_z
    z2 = R[:, 2]
    cross = float(np.hypot(z2[0], z2[1]))
    if cross < 1e-9:
        return "parallel", 0.0
    # the common normal of axis 1 (e_z) and axis 2: minimise |(0, 0, h) - (t + s z2)| over h, s
    A = np.array([[1.0, -z2[2]], [z2[2], -1.0]])
    h, s = np.linalg.solve(A, np.array([t[2], t @ z2]))
    gap = float(np.linalg.norm(np.array([0.0, 0.0, h]) - (t + s * z2)))
    return ("meet" if gap < tol else "general"), float(h)


def trig_roots(alpha: float, beta: float, gamma: float, tol: float = 1e-9) -> list[float]:
    """The angles x in (-pi, pi] with ``alpha cos x + beta sin x = gamma`` (0, 1 or 2 of them).

    With rho = hypot(alpha, beta): ``x = atan2(beta, alpha) +- acos(gamma / rho)``; a ratio
    beyond 1 by less than ``tol`` counts as 1 (a double root); rho = 0 gives none.
    """
    rho = math.hypot(alpha, beta)
    if not rho > 0.0:
        return []
    ratio = gamma / rho
    if abs(ratio) > 1.0 + tol:
        return []
    base, half = math.atan2(beta, alpha), math.acos(max(-1.0, min(1.0, ratio)))
    roots = [_wrap(base + half)]
    if half > 1e-12:
        roots.append(_wrap(base - half))
    return roots


def _wrap(x: float) -> float:
    """x wrapped to (-pi, pi]."""
    y = math.remainder(x, 2.0 * math.pi)
    return math.pi if y == -math.pi else y


def _circle(g: WristGeometry, q3: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``P = c0 + a cos q2 + b sin q2`` for each q3 (K,): c0, a, b (K, 3) in the frame after Rz(q1)."""
    c, s = np.cos(q3), np.sin(q3)
    w = g.w3
    u_local = np.stack([c * w[0] - s * w[1], s * w[0] + c * w[1], np.full_like(q3, w[2])], axis=1)
    R2, t2 = g.F[2][:3, :3], g.F[2][:3, 3]
    u = u_local @ R2.T + t2  # F_2 Rz(q3) w3, in the frame after Rz(q2)
    R1, t1 = g.F[1][:3, :3], g.F[1][:3, 3]
    c0 = t1 + np.outer(u[:, 2], R1[:, 2])
    a = np.outer(u[:, 0], R1[:, 0]) + np.outer(u[:, 1], R1[:, 1])
    b = np.outer(u[:, 1], -R1[:, 0]) + np.outer(u[:, 0], R1[:, 1])
    return c0, a, b


def _rows(g: WristGeometry, p: FloatArray, q3: FloatArray) -> tuple[FloatArray, FloatArray]:
    """M (K, 2, 2) and r (K, 2) of ``M [cos q2, sin q2] = r``: row 0 f_z, row 1 f_r (o at height h)."""
    c0, a, b = _circle(g, q3)
    o = np.array([0.0, 0.0, g.h])
    d0 = c0 - o
    M = np.empty((q3.shape[0], 2, 2))
    M[:, 0, 0], M[:, 0, 1] = a[:, 2], b[:, 2]
    M[:, 1, 0], M[:, 1, 1] = 2.0 * np.einsum("ki,ki->k", d0, a), 2.0 * np.einsum("ki,ki->k", d0, b)
    r = np.empty((q3.shape[0], 2))
    r[:, 0] = p[2] - c0[:, 2]
    rho2 = np.einsum("ki,ki->k", a, a)
    r[:, 1] = float((p - o) @ (p - o)) - np.einsum("ki,ki->k", d0, d0) - rho2
    return M, r


def _scan_roots(f: Callable[[FloatArray], FloatArray], n: int = _SCAN) -> list[float]:
    """Roots of the 2 pi-periodic vectorised f on a full turn: sign changes (bisected) and
    near-zero local minima of |f| (kept as they are, for the polish)."""
    x = np.linspace(-math.pi, math.pi, n, endpoint=False)
    y = f(x)
    scale = float(np.max(np.abs(y))) if y.size else 0.0
    if not scale > 0.0:
        return []
    roots = []
    nxt = np.roll(y, -1)
    for k in np.flatnonzero(np.sign(y) * np.sign(nxt) <= 0):
        a, b = float(x[k]), float(x[k]) + 2.0 * math.pi / n
        fa = float(y[k])
        if fa == 0.0:
            roots.append(a)
            continue
        for _ in range(60):
            mid = 0.5 * (a + b)
            fm = float(f(np.array([mid]))[0])
            if (fm > 0.0) == (fa > 0.0):
                a, fa = mid, fm
            else:
                b = mid
        roots.append(_wrap(0.5 * (a + b)))
    ay = np.abs(y)
    prev = np.roll(ay, 1)
    for k in np.flatnonzero((ay < prev) & (ay <= np.roll(ay, -1)) & (ay < 1e-3 * scale)):
        if np.sign(y[k]) == np.sign(nxt[k]) and np.sign(y[k]) == np.sign(np.roll(y, 1)[k]):
            roots.append(float(x[k]))  # a near-double root without a sign change
    return roots


def _arm_solutions(g: WristGeometry, p: FloatArray) -> list[tuple[float, float]]:
    """The (q2, q3) pairs that put the wrist centre at height and distance of p (frame of F_0)."""
    out: list[tuple[float, float]] = []
    if g.case == "general":
        def G(q3: FloatArray) -> FloatArray:
            M, r = _rows(g, p, q3)
            det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
            cs = np.stack([M[:, 1, 1] * r[:, 0] - M[:, 0, 1] * r[:, 1], M[:, 0, 0] * r[:, 1] - M[:, 1, 0] * r[:, 0]], 1)
            return np.einsum("ki,ki->k", cs, cs) - det * det
        for q3 in _scan_roots(G):
            M, r = _rows(g, p, np.array([q3]))
            det = float(np.linalg.det(M[0]))
            if abs(det) < 1e-14:
                continue
            c, s = np.linalg.solve(M[0], r[0])
            out.append((math.atan2(s, c), q3))
        return out
    free_row, q2_row = (1, 0) if g.case == "meet" else (0, 1)
    for q3 in _scan_roots(lambda q3: _rows(g, p, q3)[1][:, free_row]):
        M, r = _rows(g, p, np.array([q3]))
        for q2 in trig_roots(float(M[0, q2_row, 0]), float(M[0, q2_row, 1]), float(r[0, q2_row]), tol=1e-6):
            out.append((q2, q3))
    return out


def _wrist_solutions(g: WristGeometry, T03: FloatArray, R_d: FloatArray,
                     q4_free: float) -> list[tuple[float, float, float]]:
    """The (q4, q5, q6) for the rotation R_d of the tip, given the frame T_03 after Rz(q3)
    (``q4_free``: q4 where it is free, axes 4 and 6 aligned)."""
    R3 = (T03 @ g.F[3])[:3, :3]
    R4, R5, R6 = g.F[4][:3, :3], g.F[5][:3, :3], g.F[6][:3, :3]
    W = R3.T @ R_d @ R6.T
    d, v = W[:, 2], R5[:, 2]
    m, v4 = R4[:, 2], R4 @ v
    alpha = d[0] * m[0] + d[1] * m[1]
    beta = d[1] * m[0] - d[0] * m[1]
    gamma = float(m @ v4) - d[2] * m[2]
    # alpha, beta are |d x m|-sized (unit vectors): near 0, axes 4 and 6 are (nearly) aligned
    q4s = trig_roots(alpha, beta, gamma, tol=1e-6) if math.hypot(alpha, beta) > _ALIGNED else []
    if not q4s and math.hypot(alpha, beta) <= _ALIGNED:
        q4s = [q4_free]  # axes 4 and 6 aligned (wrist singular): q4 is free, q6 takes up the rest
    out = []
    for q4 in q4s:
        x = _rz(-q4)[:3, :3] @ d
        vp, xp = v4 - (m @ v4) * m, x - (m @ x) * m
        q5 = math.atan2(float(m @ np.cross(vp, xp)), float(vp @ xp))
        Y = (_rz(q4)[:3, :3] @ R4 @ _rz(q5)[:3, :3] @ R5).T @ W
        out.append((q4, q5, math.atan2(Y[1, 0], Y[0, 0])))
    return out


def pieper_seeds(g: WristGeometry, T_d: FloatArray, ref: FloatArray | None = None) -> FloatArray:
    """Closed-form configurations (K, 6) for the tip pose T_d (4, 4); K = 0 when out of reach.

    Angles in (-pi, pi]; not yet mapped into the joint limits nor polished. On a singularity
    where a joint is free (q1 with the wrist centre on axis 1, q4 with axes 4 and 6 aligned)
    it takes its value in ``ref`` (6,) (default zeros), so the seed nearest ``ref`` is given.
    """
    ref = np.zeros(6) if ref is None else ref
    c = T_d[:3, :3] @ g.w_tip + T_d[:3, 3]
    F0 = g.F[0]
    p = F0[:3, :3].T @ (c - F0[:3, 3])
    seeds = []
    for q2, q3 in _arm_solutions(g, p):
        P = g.F[1] @ _rz(q2) @ g.F[2] @ _rz(q3) @ np.append(g.w3, 1.0)
        if math.hypot(p[0], p[1]) < 1e-12 or math.hypot(P[0], P[1]) < 1e-12:
            q1 = float(ref[0])  # the wrist centre on axis 1 (shoulder singular): q1 is free
        else:
            q1 = _wrap(math.atan2(p[1], p[0]) - math.atan2(P[1], P[0]))
        T03 = _partial(g.F, np.array([q1, q2, q3]), 3)
        for q4, q5, q6 in _wrist_solutions(g, T03, T_d[:3, :3], float(ref[3])):
            seeds.append((q1, q2, q3, q4, q5, q6))
    return np.array(seeds, dtype=float).reshape(-1, 6)
