"""Independent inverse kinematics for the tests of solve_ik_all: every solution of a pose.

- the UR5 in closed form (Hawkins, "Analytic inverse kinematics for the Universal Robots
  UR-5/UR-10 arms", 2013), written from the standard DH table of dlsik.robots.ur5;
- the PUMA 560 from roboticstoolbox's ``ikine_a`` (its links set to dlsik's DH table);
- any arm by a dense restart search (many random starts, tight tolerances, clustered).

Each candidate is kept only when the FK of dlsik's model puts it on the pose (1e-9), and the
counts are of distinct solutions (whole turns of revolute joints removed) that have a
representative inside the joint limits.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["dense_solutions", "generic_targets", "inside_count", "puma_solutions", "ur5_solutions", "wrapped_distance"]


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def _verified(robot, T: np.ndarray, candidates: list[np.ndarray], tol: float = 1e-9) -> np.ndarray:
    good = [q for q in candidates if np.all(np.isfinite(q)) and np.abs(robot.fk(q) - T).max() < tol]
    return np.array(good).reshape(-1, robot.dof)


def ur5_solutions(robot, T: np.ndarray) -> np.ndarray:
    """The UR5's real solutions (K, 6) of the flange pose T, K <= 8 (Hawkins 2013)."""
    from dlsik.robots.ur5 import DH

    a2, a3, d4, d6 = DH[1][0], DH[2][0], DH[3][2], DH[5][2]
    alphas = [row[1] for row in DH]
    ds = [row[2] for row in DH]
    As = [row[0] for row in DH]

    def A(i: int, theta: float) -> np.ndarray:
        return _dh(theta, ds[i], As[i], alphas[i])

    p05 = T @ np.array([0.0, 0.0, -d6, 1.0])
    r = math.hypot(p05[0], p05[1])
    if r < abs(d4):
        return np.zeros((0, 6))
    out = []
    for s1 in (1.0, -1.0):
        t1 = math.atan2(p05[1], p05[0]) + s1 * math.acos(d4 / r) + math.pi / 2
        c5 = (T[0, 3] * math.sin(t1) - T[1, 3] * math.cos(t1) - d4) / d6
        if abs(c5) > 1.0:
            continue
        for s5 in (1.0, -1.0):
            t5 = s5 * math.acos(c5)
            T60 = np.linalg.inv(T)
            X, Y = T60[:3, 0], T60[:3, 1]
            sn = math.sin(t5)
            if abs(sn) < 1e-12:
                continue
            t6 = math.atan2((-X[1] * math.sin(t1) + Y[1] * math.cos(t1)) / sn,
                            (X[0] * math.sin(t1) - Y[0] * math.cos(t1)) / sn)
            T14 = np.linalg.inv(A(0, t1)) @ T @ np.linalg.inv(A(4, t5) @ A(5, t6))
            p = T14[:3, 3]
            # the planar 2R arm of joints 2 and 3 moves frame 4's origin in frame 1's x-y plane
            c3 = (p[0] ** 2 + p[1] ** 2 - a2 ** 2 - a3 ** 2) / (2 * a2 * a3)
            if abs(c3) > 1.0:
                continue
            for s3 in (1.0, -1.0):
                t3 = s3 * math.acos(c3)
                t2 = math.atan2(p[1], p[0]) - math.atan2(a3 * math.sin(t3), a2 + a3 * math.cos(t3))
                T34 = np.linalg.inv(A(1, t2) @ A(2, t3)) @ T14
                t4 = math.atan2(T34[1, 0], T34[0, 0])
                out.append(np.array([t1, t2, t3, t4, t5, t6]))
    return _verified(robot, T, out)


def puma_solutions(robot, T: np.ndarray) -> np.ndarray:
    """The PUMA 560's solutions (K, 6) of T by roboticstoolbox's ikine_a (8 configurations)."""
    import roboticstoolbox as rtb

    from dlsik.robots.puma560 import DH

    puma = rtb.models.DH.Puma560()
    for link, (a, alpha, d, offset) in zip(puma.links, DH):
        link.a, link.alpha, link.d, link.offset = a, alpha, d, offset
    out = []
    for shoulder in "lr":
        for elbow in "ud":
            for wrist in "nf":
                sol = puma.ikine_a(T, config=shoulder + elbow + wrist)
                if sol.success:
                    out.append(np.array(sol.q, dtype=float))
    return _verified(robot, T, out)


def dense_solutions(robot, T: np.ndarray, starts: int = 2000, seed: int = 12345) -> np.ndarray:
    """Solutions (K, n) of T found from ``starts`` random starts (tight tolerances), clustered."""
    import dlsik

    Q0 = robot.random_configurations(starts, seed=seed)
    batch = dlsik.solve_ik_batch(robot, np.repeat(T[None], starts, axis=0), Q0, restarts=0, pos_tol=1e-9,
                                 rot_tol=1e-9, attempt_iterations=200, max_iterations=200)
    return _cluster(batch.q[batch.success], tol=1e-3)


def wrapped_distance(a: np.ndarray, b: np.ndarray) -> float:
    d = np.remainder(a - b + math.pi, 2 * math.pi) - math.pi
    return float(np.linalg.norm(d))


def _cluster(Q: np.ndarray, tol: float) -> np.ndarray:
    reps: list[np.ndarray] = []
    for q in Q:
        if all(wrapped_distance(q, r) >= tol for r in reps):
            reps.append(q)
    return np.array(reps).reshape(-1, Q.shape[1])


def _has_inside(robot, q: np.ndarray, margin: float = 0.0) -> bool:
    """Whether each joint has a whole-turn representative of q inside [lower + margin, upper - margin]."""
    for v, lo, hi in zip(q, robot.lower, robot.upper):
        k_lo, k_hi = math.ceil((lo + margin - v) / (2 * math.pi)), math.floor((hi - margin - v) / (2 * math.pi))
        if k_lo > k_hi:
            return False
    return True


def inside_count(robot, Q: np.ndarray) -> int:
    """Distinct solutions (whole turns removed) of Q with a representative inside the limits."""
    return sum(_has_inside(robot, q) for q in _cluster(Q, 1e-6))


def generic_targets(robot, solver, count: int, seed: int, margin: float = 1e-3,
                    spread: float = 0.05) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``count`` (q, T, solutions) from FK of random q inside the limits whose independent
    solutions are generic: pairwise at least ``spread`` apart, and each either inside the
    limits by ``margin`` or outside them by ``margin`` (so no count depends on rounding)."""
    out = []
    rng_seed = seed
    while len(out) < count:
        q = robot.random_configurations(1, seed=rng_seed)[0]
        rng_seed += 1
        T = robot.fk(q)
        S = solver(robot, T)
        S = _cluster(S, 1e-6)
        if any(wrapped_distance(a, b) < spread for i, a in enumerate(S) for b in S[:i]):
            continue
        if any(_has_inside(robot, s, -margin) != _has_inside(robot, s, margin) for s in S):
            continue
        out.append((q, T, S))
    return out
