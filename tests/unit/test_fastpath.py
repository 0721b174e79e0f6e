"""The per-call path of fk / jacobian / fk_jacobian (dlsik.model._fastpath): same results as the
validating path, one compiled signature, the numba details it relies on and their fallbacks."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, NonFiniteError
from dlsik.model import _fastpath as fast

ROBOTS = ["ur5", "panda", "irb2000", "puma560"]


def _layouts(q: np.ndarray) -> list[np.ndarray]:
    """q as C-contiguous, strided, reversed, read-only, unaligned and zero-stride (same values)."""
    ro = q.copy()
    ro.setflags(write=False)
    raw = np.frombuffer(bytearray(8 * q.size + 1), dtype=np.float64, offset=1, count=q.size)
    raw[:] = q
    layouts = [q.copy(), np.repeat(q, 3)[1::3], q[::-1].copy()[::-1], ro, raw]
    assert not raw.flags.aligned
    return layouts


@pytest.mark.parametrize("name", ROBOTS)
def test_fast_and_validating_paths_are_bit_identical(name: str) -> None:
    """A list takes the validating path, an array of any layout the fast one; a batch row the batch kernel."""
    robot = dlsik.load_robot(name)
    Q = robot.random_configurations(20, seed=5)
    TB, JB = robot.fk_jacobian(Q)
    out = (np.empty((4, 4)), np.empty((6, robot.dof)))
    for b, q in enumerate(Q):
        T_slow, J_slow = robot.fk_jacobian(q.tolist())
        for qa in _layouts(q):
            T, J = robot.fk_jacobian(qa)
            assert np.array_equal(T, T_slow) and np.array_equal(J, J_slow)
            assert np.array_equal(robot.fk(qa), T_slow) and np.array_equal(robot.jacobian(qa), J_slow)
            assert robot.fk_jacobian(qa, out=out) is out
            assert np.array_equal(out[0], T_slow) and np.array_equal(out[1], J_slow)
        assert np.array_equal(TB[b], T_slow) and np.array_equal(JB[b], J_slow)
    zero_stride = np.broadcast_to(Q[0, :1], (robot.dof,))
    same = np.full(robot.dof, Q[0, 0]).tolist()
    np.testing.assert_array_equal(robot.jacobian(zero_stride), robot.jacobian(same))


def test_no_specialisation_is_compiled_per_call() -> None:
    robot = dlsik.load_robot("ur5")
    q = robot.random_configurations(1, seed=1)[0]
    out = (np.empty((4, 4)), np.empty((6, 6)))
    kernels = (fast.fk_jac_packed, fast.fk_packed, fast.jac_packed)
    for _ in range(2):
        for qa in _layouts(q) + [np.broadcast_to(q[:1], (6,))]:
            robot.fk_jacobian(qa), robot.fk(qa), robot.jacobian(qa), robot.fk_jacobian(qa, out=out)
    assert [len(k.signatures) for k in kernels] == [1, 1, 1]
    for kernel, resolved in zip(kernels, (fast.FK_JAC, fast.FK, fast.JAC), strict=True):
        assert resolved is kernel.overloads[kernel.signatures[0]].entry_point  # not the dispatcher


def test_the_kernels_are_compiled_without_reference_counting() -> None:
    """Pins numba's ``_nrt=False``: the option is set, and it removes every NRT call from the code."""
    assert fast.fk_jac_packed.targetoptions.get("_nrt") is False
    args = (dlsik.load_robot("ur5")._Fp, np.zeros(6), np.empty((4, 4)), np.empty((6, 6)))
    counted, uncounted = nb.njit(fast._fk_jac_packed), nb.njit(_nrt=False)(fast._fk_jac_packed)
    counted(*args), uncounted(*args)
    assert "NRT_" in counted.inspect_llvm(counted.signatures[0])
    assert "NRT_" not in uncounted.inspect_llvm(uncounted.signatures[0])


@pytest.mark.parametrize("n", [0, 1, 2, 6])
def test_the_first_call_compiles_for_any_layout_whatever_its_length(n: int) -> None:
    """The overload is shared by every robot: a 1-joint robot's first call must not fix it to contiguous q."""
    assert nb.typeof(fast._strided(np.zeros(n))).layout == "A"


def test_entry_point_falls_back_to_the_dispatcher() -> None:
    """Without ``overloads`` (or an overload without ``entry_point``) the callable itself is used."""
    # a kernel of the same arguments that compiles in a fraction of the FK kernel's time (the
    # lookup is what is tested, not the FK)
    kernel = nb.njit(lambda Fp, q, J: np.int64(Fp.shape[0] + q.shape[0] + J.shape[0]))

    class NoOverloads:
        def __call__(self, *args: object) -> int:
            return kernel(*args)

    class BareOverloads(NoOverloads):
        overloads = {}

    args = (dlsik.load_robot("ur5")._Fp, np.zeros(6), np.empty((6, 6)))
    for dispatcher in (NoOverloads(), BareOverloads()):
        assert fast.entry_point(dispatcher, *args) is dispatcher
    assert fast.entry_point(kernel, *args) is kernel.overloads[kernel.signatures[0]].entry_point


def test_resolve_compiles_with_reference_counting_when_the_option_is_refused() -> None:
    refused = nb.njit(_no_such_option=True)(fast._fk_jac_packed)
    robot = dlsik.load_robot("ur5")
    q = robot.random_configurations(1, seed=2)[0]
    T, J = np.empty((4, 4)), np.empty((6, 6))
    call = fast.resolve(refused, robot._Fp, q, T, J)
    assert call(robot._Fp, q, T, J) == 0
    T_ref, J_ref = robot.fk_jacobian(q.tolist())
    assert np.array_equal(T, T_ref) and np.array_equal(J, J_ref)


def test_status_codes() -> None:
    robot = dlsik.load_robot("ur5")
    T, J = np.empty((4, 4)), np.empty((6, 6))
    assert fast.FK_JAC(robot._Fp, np.zeros(6), T, J) == 0
    assert fast.FK_JAC(robot._Fp, np.full(6, np.nan), T, J) == 1
    assert fast.FK_JAC(robot._Fp, np.zeros(5), T, J) == 2
    assert fast.FK_JAC(robot._Fp, np.zeros(6), T, np.empty((6, 5))) == 2
    assert fast.FK_JAC(robot._Fp, J[2], T, J) == 3
    assert fast.JAC(robot._Fp, J[1, ::-1], J) == 3 and fast.FK(robot._Fp, T.ravel()[:6], T) == 3


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@pytest.mark.parametrize("out, got", [
    ((np.empty((4, 4)), np.empty((6, 5))), r"\(6, 5\)"),
    ((np.empty((4, 4), dtype=np.float32), np.empty((6, 6))), "float32"),
    ((np.empty((4, 4)), np.asfortranarray(np.empty((6, 6)))), "float64"),
    ((np.empty((4, 8))[:, ::2], np.empty((6, 6))), "float64"),
    ([np.empty((4, 4)), np.empty((6, 6))], "ndarray"),
])
def test_bad_out_is_refused(ur5: dlsik.Robot, out: object, got: str) -> None:
    expected = (r"out: expected a tuple \(T, J\) of writable C-contiguous float64 arrays "
                r"of shapes \(4, 4\) and \(6, 6\)")
    with pytest.raises(InputError, match=expected + r", got .*" + got):
        ur5.fk_jacobian(np.zeros(6), out=out)  # type: ignore[arg-type]


def test_overlapping_out_is_refused(ur5: dlsik.Robot) -> None:
    buf = np.empty(16 + 36)
    with pytest.raises(InputError, match=r"out: expected T and J that share no memory, got overlapping"):
        ur5.fk_jacobian(np.zeros(6), out=(buf[:16].reshape(4, 4), buf[10:46].reshape(6, 6)))


def test_q_inside_out_is_refused_on_first_and_later_use(ur5: dlsik.Robot) -> None:
    out = (np.zeros((4, 4)), np.zeros((6, 6)))
    msg = r"out: expected arrays that share no memory with q, got an overlap"
    with pytest.raises(InputError, match=msg):
        ur5.fk_jacobian(out[1][3], out=out)
    ur5.fk_jacobian(np.zeros(6), out=out)  # accepted, remembered
    with pytest.raises(InputError, match=msg):
        ur5.fk_jacobian(out[1][2], out=out)
    with pytest.raises(InputError, match=msg):
        ur5.fk_jacobian(out[0].ravel()[4:10], out=out)
    TB = np.zeros((2, 4, 4))
    with pytest.raises(InputError, match=msg):  # the validating path of a batch, too
        ur5.fk_jacobian(TB.reshape(32)[:12].reshape(2, 6), out=(TB, np.empty((2, 6, 6))))
    strided = TB.reshape(2, 16)[:, :6]  # copied by the validation: no overlap left, computed
    assert np.array_equal(ur5.fk_jacobian(strided, out=(TB, np.empty((2, 6, 6))))[0][1], ur5.fk(np.zeros(6)))


def test_non_finite_q_with_reused_out_raises(ur5: dlsik.Robot) -> None:
    out = (np.empty((4, 4)), np.empty((6, 6)))
    ur5.fk_jacobian(np.zeros(6), out=out)
    q = np.zeros(6)
    q[4] = np.inf
    with pytest.raises(NonFiniteError, match=r"q: expected finite values, got inf at index 4"):
        ur5.fk_jacobian(q, out=out)


def test_fk_jacobian_keeps_its_keyword_only_interface(ur5: dlsik.Robot) -> None:
    import inspect

    params = inspect.signature(ur5.fk_jacobian).parameters
    assert list(params) == ["q", "point", "frame", "out"]
    assert [p.kind for p in params.values()][1:] == [inspect.Parameter.KEYWORD_ONLY] * 3
    q = ur5.mid_configuration()
    with pytest.raises(TypeError, match="point, frame and out are keyword-only"):
        ur5.fk_jacobian(q, "tip")
    with pytest.raises(TypeError, match="keyword-only"):
        ur5.fk_jacobian(q, None, None, None)
    T, J = ur5.fk_jacobian(q)
    np.testing.assert_array_equal(ur5.fk_jacobian(q, point="tip")[1], J)
    np.testing.assert_array_equal(ur5.fk_jacobian(q=q)[0], T)
    out = (np.empty((4, 4)), np.empty((6, ur5.dof)))
    assert ur5.fk_jacobian(q, out=out) is out and ur5.fk_jacobian(q, out=out) is out
    np.testing.assert_array_equal(out[1], J)
    assert "Pose (4, 4) and geometric Jacobian" in type(ur5).fk_jacobian.__doc__


def test_fk_jacobian_is_a_call_cpython_can_specialise() -> None:
    code = dlsik.Robot.fk_jacobian.__code__  # what runs; the declared method stays as __wrapped__
    var_args, var_keywords = 0x04, 0x08  # CO_VARARGS, CO_VARKEYWORDS: either would block it too
    assert code.co_kwonlyargcount == 0 and not code.co_flags & (var_args | var_keywords)
    assert dlsik.Robot.fk_jacobian.__wrapped__.__code__.co_kwonlyargcount == 3
