"""Fuzz the per-call kinematics (``robot.fk``, ``robot.jacobian``, ``robot.fk_jacobian`` of one
configuration), whose first path is a compiled built-in that reads the argument's array header
itself (dlsik.model._native): any array or object gives the validated answer, bit for bit the
batched kernels' of a clean copy, or raises from the DlsikError tree; nothing crashes, nothing
returns garbage.

Deterministic in CI (``derandomize=True``); ``DLSIK_FUZZ=long`` runs many more examples with
fresh seeds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dlsik
from dlsik import DlsikError
from layouts import LAYOUTS, relayout

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=2000 if LONG else 80, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

ROBOT = dlsik.load_robot("panda")
N = ROBOT.dof
DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.complex128, np.bool_, ">f8", "<f8",
                          np.float16, np.uint8])
ELEMENTS = st.floats(allow_nan=True, allow_infinity=True, width=64)


@st.composite
def arrays(draw: Any, n: int = N) -> Any:
    """Arrays of n or other lengths, any dtype and order, sliced, read-only, 0-d or 2-d, subclassed."""
    shape = draw(st.sampled_from([(n,), (n,), (n,), (n - 1,), (n + 1,), (), (1, n), (2, n), (n, 1), (0,)]))
    dtype = draw(DTYPES)
    base = draw(hnp.arrays(np.float64, shape, elements=ELEMENTS | st.floats(-4.0, 4.0)))
    with np.errstate(all="ignore"):
        a = base.astype(dtype)
    how = draw(st.sampled_from(LAYOUTS))
    masked = how == "subclass" and draw(st.booleans())
    return relayout(a, how, np.ma.MaskedArray if masked else None)


def _reference(q: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """(T, J) of the batched kernel on a clean float64 copy, or None when q is no finite (n,) vector."""
    if np.iscomplexobj(np.asarray(q)):
        return None
    a = np.array(q, dtype=np.float64)
    if a.shape != (N,) or not np.isfinite(a).all():
        return None
    T, J = ROBOT.fk_jacobian(np.stack([a, a]))
    return T[0], J[0]


@FUZZ
@given(q=arrays())
def test_one_configuration_gives_the_validated_answer_or_a_dlsik_error(q: Any) -> None:
    ref = _reference(q)
    for kind in ("fk_jacobian", "fk", "jacobian"):
        try:
            out = getattr(ROBOT, kind)(q)
        except DlsikError:
            continue
        if np.ndim(q) == 2 and np.shape(q)[1] == N:  # a batch of rows: the batched path's answer
            continue
        assert ref is not None, f"{kind} accepted {q!r}"
        want = {"fk_jacobian": ref, "fk": ref[0], "jacobian": ref[1]}[kind]
        got = out if kind == "fk_jacobian" else (out,)
        for g, w in zip(got, want if kind == "fk_jacobian" else (want,)):
            assert isinstance(g, np.ndarray) and g.dtype == np.float64 and g.flags.c_contiguous and g.flags.owndata
            assert g.tobytes() == w.tobytes()


@pytest.mark.parametrize("bad", [None, "q", object(), 3.0, [[1.0] * 6], {"q": 1}])
def test_objects_that_are_not_arrays_raise_a_dlsik_error(bad: Any) -> None:
    for kind in ("fk_jacobian", "fk", "jacobian"):
        with pytest.raises(DlsikError):
            getattr(ROBOT, kind)(bad)


TREE = dlsik.Robot.from_urdf(Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf",
                             tip=("left_panda_hand_tcp", "right_panda_hand_tcp"))


@FUZZ
@given(q=arrays(TREE.dof))
def test_a_tree_s_stacked_kinematics_give_the_validated_answer_or_a_dlsik_error(q: Any) -> None:
    try:
        T, J = TREE.fk_jacobian(q)
    except DlsikError:
        return
    if np.ndim(q) == 2:
        return
    assert not np.iscomplexobj(np.asarray(q))
    a = np.array(q, dtype=np.float64)
    assert a.shape == (TREE.dof,) and np.isfinite(a).all(), f"accepted {q!r}"
    T_ref, J_ref = TREE.fk_jacobian(np.stack([a, a]))
    assert T.tobytes() == T_ref[0].tobytes() and J.tobytes() == J_ref[0].tobytes()
