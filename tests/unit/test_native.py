"""The native built-ins of fk_jacobian / fk / jacobian (dlsik.model._native): the same bits as the
other paths, fresh arrays the caller owns, None (and nothing kept) for what they do not take,
and the fallback where their assumptions do not hold."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from kinematics_paths import skewed_robot

import dlsik
from dlsik.model import _fastpath as fast
from dlsik.model import _native as native
from dlsik.model import robot as robot_module

ROBOTS = ["ur5", "panda", "irb2000"]


def _functions(robot: dlsik.Robot) -> dict[str, object]:
    functions = {kind: native.native_function(robot._Fp, kind) for kind in ("fk_jacobian", "fk", "jacobian")}
    assert all(type(f).__name__ == "builtin_function_or_method" for f in functions.values())
    return functions


@pytest.mark.parametrize("name", ROBOTS + ["mixed"])
def test_native_results_are_bit_identical_to_the_other_paths(name: str) -> None:
    robot = skewed_robot() if name == "mixed" else dlsik.load_robot(name)
    f = _functions(robot)
    Q = robot.random_configurations(20, seed=3)
    Q[0, -1] = 3.0e6  # beyond the fast sine's range: the C library's, as everywhere
    T_ref, J_ref = np.empty((4, 4)), np.empty((6, robot.dof))
    for q in Q:
        assert fast.FK_JAC(robot._Fp, np.repeat(q, 2)[::2], T_ref, J_ref) == 0  # the strided overload
        T, J = f["fk_jacobian"](q)
        assert np.array_equal(T, T_ref) and np.array_equal(J, J_ref)
        assert np.array_equal(f["fk"](q), T_ref) and np.array_equal(f["jacobian"](q), J_ref)
        T_slow, J_slow = robot.fk_jacobian(q.tolist())
        assert np.array_equal(T, T_slow) and np.array_equal(J, J_slow)


def test_the_robot_methods_run_the_native_functions() -> None:
    robot = dlsik.load_robot("ur5")
    q = robot.mid_configuration()
    robot.fk(q), robot.fk(q), robot.jacobian(q), robot.fk_jacobian(q)  # the first fk of a process may not
    for slot in ("_native", "_native_fk", "_native_jac"):
        assert type(getattr(robot, slot)).__name__ == "builtin_function_or_method", slot


def test_outputs_are_fresh_arrays_the_caller_owns() -> None:
    robot = dlsik.load_robot("panda")
    q = robot.mid_configuration()
    f = _functions(robot)
    outputs = [*f["fk_jacobian"](q), *f["fk_jacobian"](q), f["fk"](q), f["fk"](q), f["jacobian"](q),
               f["jacobian"](q)]
    for a in outputs:
        assert type(a) is np.ndarray and a.dtype == np.float64 and a.base is None
        assert a.flags.owndata and a.flags.writeable and a.flags.c_contiguous and a.flags.aligned
        assert sys.getrefcount(a) == 3  # the list, the name a and getrefcount's argument
    for i, a in enumerate(outputs):
        assert not any(np.shares_memory(a, b) for b in outputs[i + 1:])
    pair = f["fk_jacobian"](q)
    assert type(pair) is tuple and sys.getrefcount(pair) == 2
    outputs[0][:] = 0.0  # writing one result changes no other
    assert np.array_equal(outputs[2], f["fk"](q))


def _declined(robot: dlsik.Robot) -> list[tuple[object, ...]]:
    """Argument tuples the built-ins must decline (with None)."""
    n = robot.dof
    q = robot.mid_configuration()
    nan, inf = q.copy(), q.copy()
    nan[1], inf[-1] = np.nan, -np.inf
    raw = np.frombuffer(bytearray(8 * n + 1), dtype=np.float64, offset=1, count=n)

    class Sub(np.ndarray):
        pass

    return [(nan,), (inf,), (np.repeat(q, 2)[::2],), (q[::-1],), (raw,), (q.astype(">f8"),),
            (q.astype(np.float32),), (np.zeros(n, dtype=np.int64),), (q[None, :],), (q[:-1],),
            (np.zeros(n + 1),), (q.view(Sub),), (q.tolist(),), (), (q, q), (None,), (np.float64(1.0),)]


def test_what_does_not_fit_is_declined_and_nothing_is_kept() -> None:
    robot = dlsik.load_robot("ur5")
    f = _functions(robot)
    cases = _declined(robot)
    for args in cases:
        for kind, fn in f.items():
            assert fn(*args) is None, (kind, args)
    for fn in f.values():  # warm, then count: no reference to None nor any array is left behind
        for args in cases:
            fn(*args)
    none_refs, blocks = sys.getrefcount(None), sys.getallocatedblocks()
    for _ in range(200):
        for fn in f.values():
            for args in cases:
                fn(*args)
    # 200 x 3 x 17 = 10,200 calls: one reference or object kept per call would be thousands
    assert abs(sys.getrefcount(None) - none_refs) < 100 and sys.getallocatedblocks() - blocks < 100


def test_declined_input_keeps_every_behaviour_of_the_methods() -> None:
    robot = dlsik.load_robot("ur5")
    q = robot.mid_configuration()
    q[2] = np.nan
    with pytest.raises(dlsik.errors.NonFiniteError, match=r"q: expected finite values, got nan at index 2"):
        robot.fk_jacobian(q)
    with pytest.raises(dlsik.errors.NonFiniteError, match=r"q: expected finite values"):
        robot.jacobian(q)
    with pytest.raises(dlsik.errors.ShapeError, match=r"q"):
        robot.fk(np.zeros(robot.dof + 1))
    Q = robot.random_configurations(3, seed=1)
    assert robot.fk_jacobian(Q)[1].shape == (3, 6, 6) and robot.fk(Q).shape == (3, 4, 4)


def test_without_the_layouts_it_reads_there_is_no_native_function(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where _abi_ok fails (another interpreter or numpy), native_function gives None and the
    methods keep their other paths (same results)."""
    monkeypatch.setattr(native, "_state", {})
    monkeypatch.setattr(native, "_abi_ok", lambda: False)
    robot = skewed_robot()  # a new robot: its built-ins are made on its first calls
    assert native.native_function(robot._Fp, "fk_jacobian") is None
    q = robot.mid_configuration()
    T, J = robot.fk_jacobian(q)
    robot.fk(q), robot.fk(q), robot.jacobian(q)
    assert robot._native is robot._native_fk is robot._native_jac is robot_module._no_native
    T_slow, J_slow = robot.fk_jacobian(q.tolist())
    assert np.array_equal(T, T_slow) and np.array_equal(J, J_slow)
    assert np.array_equal(robot.jacobian(q), J_slow) and np.array_equal(robot.fk(q), T_slow)


def test_the_layouts_it_reads_are_those_of_this_interpreter_and_numpy() -> None:
    assert native._abi_ok()


FIRST_CALL = """
import time, numpy as np, dlsik
from dlsik import _compile
robot = dlsik.load_robot("ur5")
q = robot.mid_configuration()
t0 = time.perf_counter()
T, J = robot.fk_jacobian(q)
took = time.perf_counter() - t0
print(type(robot._native).__name__, _compile.compiled_count(), _compile.compile_seconds() / took)
"""


def test_compiling_a_built_in_is_announced_and_timed_like_a_kernel(tmp_path: Path) -> None:
    """numba reports no compile event for a cfunc: dlsik._compile.compiling stands in for it, so
    that the notice shows and a first call's time counts as compile time (as solve_ik's clock needs)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), DLSIK_COMPILE_NOTICE="1")
    res = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, capture_output=True, text=True, timeout=600,
                         check=True)
    kind, count, share = res.stdout.split()
    assert kind == "builtin_function_or_method" and int(count) >= 1
    assert float(share) > 0.9  # the compilation is nearly all of the call, and counted whole
    assert res.stderr.count("compiling kernels (first use only") == 1


DUAL = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"


def _dual() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=("left_panda_hand_tcp", "right_panda_hand_tcp"))


def test_a_tree_s_native_stacked_kinematics_equal_the_batched_kernel_bit_for_bit() -> None:
    tree = _dual()
    Q = tree.random_configurations(20, seed=5)
    Q[0, 3] = 3.0e6
    T_ref, J_ref = tree.fk_jacobian(Q)  # the batched kernel
    for b, q in enumerate(Q):
        T, J = tree.fk_jacobian(q)
        assert T.tobytes() == T_ref[b].tobytes() and J.tobytes() == J_ref[b].tobytes()
        assert T.shape == (2, 4, 4) and J.shape == (12, tree.dof) and T.flags.owndata and J.flags.owndata
    assert type(tree._native_tree).__name__ == "builtin_function_or_method"
    first, second = tree.fk_jacobian(Q[1]), tree.fk_jacobian(Q[1])
    assert not np.shares_memory(first[0], second[0]) and not np.shares_memory(first[1], second[1])


def test_a_tree_s_native_function_declines_what_does_not_fit_and_nothing_is_kept() -> None:
    tree = _dual()
    f = native.native_tree_function(tree._tree, tree._tip_bodies, tree.dof)
    assert f is not None
    cases = _declined(tree)
    for args in cases:
        assert f(*args) is None, args
    none_refs, blocks = sys.getrefcount(None), sys.getallocatedblocks()
    for _ in range(300):
        for args in cases:
            f(*args)
    assert abs(sys.getrefcount(None) - none_refs) < 100 and sys.getallocatedblocks() - blocks < 100
    q = tree.mid_configuration()
    q[4] = np.nan
    with pytest.raises(dlsik.errors.NonFiniteError, match=r"q: expected finite values, got nan at index 4"):
        tree.fk_jacobian(q)
