"""The batch solver's compiled element, for kernels that fuse their own per-target work with it.

:func:`dlsik.solve_ik_batch` validates its input once and runs, for each target b,
:func:`dlsik.ik._kernels.solve_attempts` from the start Q0[b] projected into the limits. A
caller that builds its targets and starts inside its own compiled loop, and works on each
solution there (``dlsik.reach`` computes the measures of a map's solutions in the same
parallel loop as the solves), takes the validated kernel arguments from
:func:`batch_arguments` and calls :func:`solve_element` per target: the same code with the
same arguments as ``solve_ik_batch``, so the same answers bit for bit (the reach tests
compare them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.ik._kernels import _project, solve_attempts
from dlsik.ik._setup import chain_of, check_budgets, check_weights
from dlsik.ik.solve import DEFAULTS, _params
from dlsik.model import Robot

__all__ = ["BatchArguments", "batch_arguments", "solve_element"]


@dataclass(frozen=True)
class BatchArguments:
    """What :func:`solve_element` needs besides the target and start (see ``solve_attempts``).

    ``F``, ``jtype``: the chain; ``limits`` (4, n): clamping bounds and restart box; ``wrap``
    (n,): continuous joints; ``we`` (6,): task weights divided by their largest; ``params``
    (N_PARAMS,): tolerances and budgets; ``seed``; ``attempts``: restarts + 1.
    """

    F: FloatArray
    jtype: IntArray
    limits: FloatArray
    wrap: IntArray
    we: FloatArray
    params: FloatArray
    seed: int
    attempts: int

    def head(self) -> tuple[Any, ...]:
        """(F, jtype, limits, wrap, we, params, seed, attempts): the leading kernel arguments."""
        return (self.F, self.jtype, self.limits, self.wrap, self.we, self.params, self.seed, self.attempts)


def batch_arguments(
    robot: Robot,
    *,
    pos_tol: float = 1e-5,
    rot_tol: float = 1e-4,
    max_iterations: int = DEFAULTS["max_iterations"],
    restarts: int = DEFAULTS["restarts"],
    seed: int = 0,
    weights: ArrayLike | None = None,
    attempt_iterations: int = DEFAULTS["attempt_iterations"],
) -> BatchArguments:
    """The arguments :func:`dlsik.solve_ik_batch` passes its kernel for pose targets (B, 4, 4)
    with these settings (validated as there; raises InputError the same way)."""
    chain = chain_of(robot)
    we = check_weights(weights, position_only=False)
    pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations = check_budgets(
        pos_tol, rot_tol, max_iterations, restarts, seed, attempt_iterations)
    params = _params(chain, pos_tol, rot_tol, max_iterations, attempt_iterations)
    return BatchArguments(chain.F, chain.jtype, chain.limits, chain.wrap, np.ascontiguousarray(we), params,
                          seed, restarts + 1)


@nb.njit(cache=True)
def solve_element(
    F: FloatArray, jtype: IntArray, limits: FloatArray, wrap: IntArray, T_des: FloatArray, q0: FloatArray,
    we: FloatArray, params: FloatArray, seed: int, attempts: int, q_best: FloatArray, state: FloatArray,
) -> int:
    """One element of :func:`dlsik.solve_ik_batch`: project the finite start q0 (n,) into the
    limits (in place), then run attempts 0 .. attempts - 1 towards T_des (4, 4). Returns the
    converged attempt, -1 or UNREACHABLE; q_best (n,) and state (N_STATE,) as ``solve_attempts``."""
    _project(q0, limits[0], limits[1], wrap)
    # (np.int64(0): a literal 0 would compile a variant of solve_attempts of its own)
    return solve_attempts(F, jtype, limits, wrap, T_des, q0, we, params, seed, np.int64(0), attempts, q_best, state)
