"""Fuzz untrusted xacro evaluation: random and hostile ``${...}`` expressions are never executed
beyond the allowed arithmetic; each gives a plain value or a clean error.

Two oracles. The evaluator alone: for a random expression built from numbers, strings, the
allowed functions, hostile names (``python``, ``__import__``, ``open``, ``os``, ...), attributes,
calls, indexing, comprehensions and lambdas, ``evaluate`` returns a number, string, bool, None,
list or tuple, or raises one of a few exception types; a canary object in the property table
is never touched (no attribute, call, operator or truth test reaches it); each call ends
within 2 s. The whole loader: the same expressions in a xacro file give a model or a
:class:`dlsik.UrdfError`, and a shell command in them never runs (a marker file never appears).

Deterministic in CI (``derandomize=True``, a fixed number of examples); ``DLSIK_FUZZ=long``
(``make fuzz``) runs many more with fresh random seeds.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.errors import DlsikError, UnsafeXacroError, UrdfError

pytest.importorskip("xacro", reason="the xacro package is not installed")
from dlsik.model._xacro_eval import SAFE_NAMES, Namespace, evaluate

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=4000 if LONG else 150,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
FILE_FUZZ = settings(FUZZ, max_examples=600 if LONG else 25)

# what plain Python raises for a malformed or failing expression (wrapped by xacro, then by dlsik)
CLEAN = (UnsafeXacroError, SyntaxError, TypeError, ValueError, ArithmeticError, KeyError, IndexError, NameError,
         AttributeError, RecursionError)
VALUES = (bool, int, float, str, type(None), list, tuple)
ALLOWED = {id(v) for v in SAFE_NAMES.values()} | {id(v) for v in SAFE_NAMES["math"].items.values()}


class Canary:
    """A property whose every use is recorded: the evaluator may hold it, never use it."""

    touched: list[str] = []

    def __getattribute__(self, name: str) -> Any:
        if name != "__class__":  # isinstance() looks at the class: a type check, not a use
            Canary.touched.append(name)
        return object.__getattribute__(self, name)


for _dunder in ("__bool__", "__call__", "__add__", "__mul__", "__eq__", "__lt__", "__getitem__", "__len__",
                "__str__", "__repr__", "__iter__", "__contains__", "__index__", "__int__", "__float__",
                "__neg__", "__pow__", "__mod__", "__hash__"):
    setattr(Canary, _dunder, lambda self, *a, _n=_dunder: Canary.touched.append(_n) or 0)

NAMES = ["L", "s", "items", "canary", "pi", "radians", "sin", "len", "str", "int", "float", "min", "max", "abs",
         "round", "math", "xacro", "python", "os", "open", "eval", "exec", "__import__", "__builtins__", "vars",
         "globals", "getattr", "type", "object", "True", "None"]
ATTRS = ["__class__", "__globals__", "__subclasses__", "mro", "vars", "system", "load_yaml", "arg", "pi", "sin",
         "upper", "format", "__dict__", "environ", "factorial", "_x"]
ATOMS = st.one_of(
    st.sampled_from(NAMES),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["0", "1e308", "1e-320", "10**400", "9**9**9", "2**4097", "0.5", "-0", "1j", "b'x'"]),
    st.sampled_from(["'a'", "'__class__'", "'system'", "'%s'", "'x' * 10**6", "''"]),
)


def _combine(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    two = st.tuples(children, children)
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "//", "%", "**", "==", "<", " in ", " and ",
                                             " or ", " is ", "&", "<<", "@"]), children).map("".join),
        children.map(lambda c: f"({c})"),
        children.map(lambda c: f"-{c}"),
        children.map(lambda c: f"not {c}"),
        st.tuples(children, st.sampled_from(ATTRS)).map(lambda t: f"{t[0]}.{t[1]}"),
        st.tuples(children, st.lists(children, max_size=3)).map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        two.map(lambda t: f"{t[0]}[{t[1]}]"),
        two.map(lambda t: f"{t[0]}[{t[1]}:]"),
        st.lists(children, max_size=3).map(lambda xs: f"[{', '.join(xs)}]"),
        st.tuples(children, children, children).map(lambda t: f"{t[0]} if {t[1]} else {t[2]}"),
        two.map(lambda t: f"[x for x in {t[0]} if {t[1]}]"),
        children.map(lambda c: f"(lambda: {c})()"),
        children.map(lambda c: f"{c}(x=1)"),
        children.map(lambda c: f"f'{{{c}}}'"),
        children.map(lambda c: f"(*{c},)"),
    )


EXPRESSIONS = st.recursive(ATOMS, _combine, max_leaves=12)


def _lookup(name: str) -> Any:
    props: dict[str, Any] = {"L": 0.5, "s": "abc", "items": [1, 2.5, "x"], "canary": Canary()}
    return props[name]


@FUZZ
@given(EXPRESSIONS)
def test_random_expressions_give_values_or_clean_errors(expr: str) -> None:
    Canary.touched.clear()
    start = time.perf_counter()
    try:
        value = evaluate(expr, _lookup)
    except CLEAN:
        value = None
    assert time.perf_counter() - start < 2.0, expr
    # a value, an allowed function or namespace, or the canary itself (looked up, not used)
    assert isinstance(value, (*VALUES, Namespace, Canary)) or id(value) in ALLOWED, (expr, type(value))
    assert Canary.touched == [], (expr, Canary.touched)


@FILE_FUZZ
@given(st.lists(EXPRESSIONS, min_size=1, max_size=3))
def test_random_expressions_in_a_file_load_or_raise_urdf_error(tmp_path: Path, exprs: list[str]) -> None:
    marker = tmp_path / "MARKER"
    body = "".join(f'<link name="p{i}_${{{e}}}"/>' for i, e in enumerate(exprs) if "}" not in e)
    body += f"<link name=\"m${{python.vars(os).system('touch {marker}')}}\"/>" if len(exprs) == 3 else ""
    path = tmp_path / "f.urdf.xacro"
    path.write_text('<?xml version="1.0"?><robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="f">'
                    '<xacro:property name="L" value="0.5"/><xacro:property name="s" value="abc"/>'
                    f'{body}<link name="base"/><link name="tip"/><joint name="j" type="revolute"><parent link="base"/>'
                    '<child link="tip"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>')
    try:
        dlsik.Robot.from_xacro(path, tip="tip", base="base")
    except UrdfError:
        pass
    except DlsikError as exc:  # pragma: no cover - would be a wrong branch of the tree
        raise AssertionError(f"{type(exc).__name__} is not a UrdfError: {exc}") from exc
    assert not marker.exists()
