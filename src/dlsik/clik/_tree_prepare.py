"""Compiled first part of a tree's servo step: FK and Jacobians of every frame task, pose errors
and commanded twists (docs/trees.md, "In the servo step").

A tree's step has K frame slots: the k0 bodies of the main task (its tips, m0 = 6 k0 rows,
stacked), then the bodies of the lower frame levels (tips at lower priority, and
:class:`dlsik.tasks.Frame` links). Slot s has a desired pose ``T_des[s]`` (4, 4) and twist
``twist_des[s]`` (6,); with W the joint frames of :func:`dlsik.model._tree_kernels.joint_frames`
(one pass over the tree for all slots)::

    e_s = [p_d - p; e_o(R_d, R)],   v_s = v_d,s + diag(k_p I3, k_o I3) e_s

The main task's rows J (m0, n) and v (m0,) go to ``ws``, a lower frame level's to its level
blocks (:func:`dlsik.clik._layout.level_blocks`), and every slot's error to ``e`` (6 K).

``ws`` (float64): k_p, k_o, mode, K, k0, the zero offset (3); T (16, scratch); J (m0, n);
v (m0,); W (n, 3, 4); a frame's Jacobian (6, n, scratch); the slots' body indices (K,); a
frame's twist (6, scratch).
A lower frame level's data in ``cfg`` (at its R_DATA offset): k_p, k_o, rows per body (6: pose,
3: position), c (bodies), then c slot indices.
"""

from __future__ import annotations

import math

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._kernel import BAD_Q, BAD_TWIST, OK, _pose_status
from dlsik.clik._layout import R_DATA, R_KIND, S_L, S_M, int_row, level_blocks
from dlsik.clik._levels import FRAME
from dlsik.model._tree_kernels import body_jacobian, body_pose, joint_frames, tree_view
from dlsik.singular._views import view1, view2, view3
from dlsik.spatial import _nb_pose_error

__all__ = ["tree_prepare", "tree_ws_size", "TW_KP", "TW_KO", "TW_MODE", "TW_K", "TW_K0", "TW_J",
           "tw_bodies"]

TW_KP, TW_KO, TW_MODE, TW_K, TW_K0, TW_OFF, TW_T = 0, 1, 2, 3, 4, 5, 8
TW_J = TW_T + 16


def tree_ws_size(n: int, m0: int, K: int) -> int:
    """Length of a tree step's ``ws`` for n joints, m0 main rows and K frame slots."""
    return TW_J + m0 * n + m0 + 12 * n + 6 * n + K + 6


@nb.njit(cache=True, inline="always")
def tw_bodies(n: int, m0: int) -> int:
    """Offset in ``ws`` of the slots' body indices."""
    return TW_J + m0 * n + m0 + 18 * n


@nb.njit(cache=True, error_model="numpy")
def _slot(tree: object, W: FloatArray, b: int, T_des: FloatArray, twist_des: FloatArray, kp: float,
          ko: float, mode: int, T: FloatArray, off: FloatArray, J: FloatArray, row: int, e: FloatArray,
          v: FloatArray) -> None:
    """Body b's pose into T, its Jacobian into J[row:row + 6], its error e (6,) and twist v (6,)."""
    body_pose(tree, W, b, T)
    body_jacobian(tree, W, b, T, off, J, row)
    _nb_pose_error(T, T_des, mode, e)
    for i in range(3):
        v[i] = twist_des[i] + kp * e[i]
        v[3 + i] = twist_des[3 + i] + ko * e[3 + i]


@nb.njit(cache=True, error_model="numpy")
def tree_prepare(P: FloatArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray, ws: FloatArray,
                 ci: IntArray, cfg: FloatArray, st: FloatArray, e: FloatArray, n: int, m0: int) -> int:
    """Fill the main task's J, v in ``ws``, the lower frame levels' rows and every slot's error e
    (6 K,); return OK or a bad-input status (BAD_Q, BAD_POSE, NOT_RIGID, BAD_TWIST)."""
    tree = tree_view(P)
    K = int(ws[TW_K])
    k0 = int(ws[TW_K0])
    W = view3(ws, TW_J + m0 * n + m0, n, 3, 4)
    if not joint_frames(tree, q, W):
        return BAD_Q
    for s in range(K):
        status = _pose_status(T_des[s])
        if status != OK:
            return status
        for i in range(6):
            if not math.isfinite(twist_des[s, i]):
                return BAD_TWIST
    T = view2(ws, TW_T, 4, 4)
    off = view1(ws, TW_OFF, 3)
    J = view2(ws, TW_J, m0, n)
    v = view1(ws, TW_J + m0 * n, m0)
    bodies = view1(ws, tw_bodies(n, m0), K)
    mode = int(ws[TW_MODE])
    kp = ws[TW_KP]
    ko = ws[TW_KO]
    for t in range(k0):
        _slot(tree, W, int(bodies[t]), T_des[t], twist_des[t], kp, ko, mode, T, off, J, 6 * t,
              e[6 * t : 6 * t + 6], v[6 * t : 6 * t + 6])
    L = ci[S_L]
    M = ci[S_M]
    J6 = view2(ws, TW_J + m0 * n + m0 + 12 * n, 6, n)
    v6 = view1(ws, tw_bodies(n, m0) + K, 6)
    for lev in range(1, L):
        irow = int_row(lev)
        if ci[irow + R_KIND] != FRAME:
            continue
        d = ci[irow + R_DATA]
        rows = int(cfg[d + 2])
        lb = level_blocks(st, lev, n, M, m0)
        for c in range(int(cfg[d + 3])):
            s = int(cfg[d + 4 + c])
            _slot(tree, W, int(bodies[s]), T_des[s], twist_des[s], cfg[d], cfg[d + 1], mode, T, off, J6, 0,
                  e[6 * s : 6 * s + 6], v6)
            for i in range(rows):  # rows 6: the pose; 3: the position only
                for j in range(n):
                    lb.J[rows * c + i, j] = J6[i, j]
                lb.v[rows * c + i] = v6[i]
    return OK
