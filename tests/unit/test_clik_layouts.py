"""Clik.step takes any array layout without compiling a new kernel specialisation mid-loop."""

from __future__ import annotations

import sys

import numba
import numpy as np
import pytest

import dlsik


def _signature_count() -> int:
    total = 0
    for name, module in list(sys.modules.items()):
        if name.startswith("dlsik.clik") or name.startswith("dlsik.inverse") or name.startswith("dlsik.model"):
            for obj in vars(module).values():
                if isinstance(obj, numba.core.registry.CPUDispatcher):
                    total += len(obj.signatures)
    return total


@pytest.mark.parametrize("limits", [None, "robot"])
def test_strided_read_only_and_list_inputs_reuse_the_compiled_step(limits: str | None) -> None:
    robot = dlsik.load_robot("irb2000")
    q = robot.mid_configuration() + 0.1
    T = robot.fk(q)
    clik = dlsik.Clik(robot, limits=limits)
    ref = clik.step(q.copy(), T, np.zeros(6)).dq
    before = _signature_count()
    strided = np.empty(2 * robot.dof)[::2]
    strided[:] = q
    read_only = q.copy()
    read_only.setflags(write=False)
    T_fortran = np.asfortranarray(T)
    for args in ((strided, T, np.zeros(6)), (read_only, T_fortran, np.zeros(12)[::2]), (list(q), T.tolist(), [0.0] * 6)):
        clik.reset()
        np.testing.assert_allclose(clik.step(*args).dq, ref, rtol=0, atol=1e-12)
    assert _signature_count() == before
