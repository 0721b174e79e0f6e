"""What makes one call of ``robot.distances(q, scene)`` cheap (benchmarks/distances.py).

As for ``Robot.fk`` (:mod:`dlsik.model._fastpath`): the compiled overload of the group-minima
kernel, compiled without reference counting (:func:`dlsik.model._fastpath.njit_uncounted`),
is called without numba's type dispatch (``entry_point``), and it checks q itself and returns a
status: 0 done, 1 q not finite, 2 q of the wrong size. On anything but 0 the caller takes its
validating path, which raises. Nothing checks the argument types: callers pass exactly the
types of the first call (the robot's arrays, a float64 q with ndim 1, the packed pair list's
int64 ``ci`` and float64 ``cf`` and ``st``, the scene's int64 kinds (M,) and float64 rows
(M, 16), all C-contiguous; q of any layout).

``CHAIN`` takes ``(F, jtype, q, ci, cf, sk, sr, st)``, ``TREE`` takes ``(P, q, ci, cf, sk, sr, st)``;
each is found on its first call (the module attribute swaps itself).
"""

from __future__ import annotations

from typing import Any

from dlsik._typing import FloatArray, IntArray
from dlsik.model import _collision_kernels as CK
from dlsik.model._fastpath import _strided, njit_uncounted, resolve

__all__ = ["CHAIN", "TREE", "chain_minima", "tree_minima"]


def _chain_minima(F: FloatArray, jtype: IntArray, q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray,
                  sr: FloatArray, st: FloatArray) -> int:
    """:func:`dlsik.model._collision_kernels.group_minima` with its own check of q (status codes above)."""
    if q.shape[0] != jtype.shape[0]:
        return 2
    return 0 if CK.group_minima(F, jtype, q, ci, cf, sk, sr, st) else 1


def _tree_minima(P: FloatArray, q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray, sr: FloatArray,
                 st: FloatArray) -> int:
    """:func:`dlsik.model._collision_kernels.tree_group_minima` with its own check of q."""
    if q.shape[0] != int(P[0, 3, 2]):
        return 2
    return 0 if CK.tree_group_minima(P, q, ci, cf, sk, sr, st) else 1


chain_minima = njit_uncounted(_chain_minima)
tree_minima = njit_uncounted(_tree_minima)


def _bootstrap_chain(F: FloatArray, jtype: IntArray, q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray,
                     sr: FloatArray, st: FloatArray) -> int:
    global CHAIN
    CHAIN = resolve(chain_minima, F, jtype, _strided(q), ci, cf, sk, sr, st)
    return int(CHAIN(F, jtype, q, ci, cf, sk, sr, st))


def _bootstrap_tree(P: FloatArray, q: FloatArray, ci: IntArray, cf: FloatArray, sk: IntArray, sr: FloatArray,
                    st: FloatArray) -> int:
    global TREE
    TREE = resolve(tree_minima, P, _strided(q), ci, cf, sk, sr, st)
    return int(TREE(P, q, ci, cf, sk, sr, st))


CHAIN: Any = _bootstrap_chain
TREE: Any = _bootstrap_tree
