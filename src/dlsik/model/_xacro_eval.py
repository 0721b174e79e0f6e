"""A small evaluator for the ``${...}`` expressions of an untrusted xacro file.

xacro evaluates ``${...}`` with Python's ``eval``, which makes a xacro file a program: it can
reach any Python object and run shell commands. An untrusted file is evaluated here instead:
the expression is parsed (:func:`ast.parse`) and only the node types below are evaluated, by
this module's own code; anything else is refused with :class:`dlsik.errors.UnsafeXacroError`
before it runs.

What an expression may use:

- literals: numbers (int, float), strings, ``True``/``False``/``None``; lists and tuples;
- names: the file's properties and macro parameters (looked up in xacro's tables, never in
  its global symbols), the constants and float functions of :mod:`math` (``pi``,
  ``radians(90)``, also as ``math.pi``), ``len``, ``str``, ``float``, ``int``, ``bool``,
  ``abs``, ``min``, ``max``, ``round``, and ``xacro.arg(name)``, ``xacro.fatal(...)`` and
  ``xacro.load_yaml(path)`` (which reads only inside the allowed folders, see
  :mod:`dlsik.model.xacro`);
- operators: ``+ - * / // % **``, unary ``- + not``, ``and or``, comparisons (``== != < <= >
  >= in not in is is not``) and ``a if c else b``;
- ``x.name`` only on a xacro namespace (``xacro:include ns=``), a loaded YAML mapping, or
  ``math``/``xacro``; ``x[i]`` and ``x[i:j]`` on strings, lists, tuples and mappings.

Calls take positional arguments only and only the functions listed. Sizes are bounded so that
a short expression cannot take the machine: an integer has at most ``MAX_INT_BITS`` bits, a
string, list or tuple at most ``MAX_LENGTH`` items, an expression at most ``MAX_EXPRESSION``
characters and ``MAX_DEPTH`` levels of nesting. Names and attributes starting with ``_`` are
never looked up.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from typing import Any

from dlsik.errors import UnsafeXacroError

__all__ = ["MAX_DEPTH", "MAX_EXPRESSION", "MAX_INT_BITS", "MAX_LENGTH", "Namespace", "evaluate", "SAFE_NAMES"]

MAX_INT_BITS = 4096  # largest integer an expression may build
MAX_LENGTH = 100_000  # longest string, list or tuple an expression may build
MAX_EXPRESSION = 10_000  # longest expression text [characters]
MAX_DEPTH = 100  # deepest nesting of an expression's syntax tree

TRUSTED_HINT = ("a xacro file is code: load it with trusted=True (CLI: --trust-xacro) only if you trust "
                "where it comes from")

_MATH_FUNCTIONS = (
    "acos", "acosh", "asin", "asinh", "atan", "atan2", "atanh", "ceil", "copysign", "cos", "cosh",
    "degrees", "erf", "erfc", "exp", "expm1", "fabs", "floor", "fmod", "hypot", "isclose", "isfinite",
    "isinf", "isnan", "lgamma", "log", "log10", "log1p", "log2", "pow", "radians", "remainder", "sin",
    "sinh", "sqrt", "tan", "tanh", "trunc",
)
_MATH_CONSTANTS = ("pi", "e", "tau", "inf", "nan")


class Namespace:
    """A read-only dotted namespace of allowed functions and constants (``math``, ``xacro``)."""

    __slots__ = ("label", "items")

    def __init__(self, label: str, items: Mapping[str, Any]) -> None:
        self.label = label
        self.items = dict(items)

    def __repr__(self) -> str:
        return f"<{self.label}>"


def _refuse(what: str) -> UnsafeXacroError:
    return UnsafeXacroError(f"xacro: untrusted mode refuses {what}; {TRUSTED_HINT}")


def _scalar(x: Any) -> bool:
    return x is None or isinstance(x, (bool, int, float, str))


def _size(x: Any, budget: int) -> int:
    """The items of ``x`` (a string's characters, a list's items, nested), counted up to ``budget``."""
    if isinstance(x, str):
        return len(x)
    if not isinstance(x, (list, tuple)):
        return 1
    total = len(x)
    for item in x:
        if total > budget:
            break
        total += _size(item, budget - total)
    return total


def _checked(x: Any) -> Any:
    """``x`` if it is within the size bounds."""
    if isinstance(x, bool):
        return x
    if isinstance(x, int) and x.bit_length() > MAX_INT_BITS:
        raise _refuse(f"an integer of more than {MAX_INT_BITS} bits")
    if isinstance(x, (str, list, tuple)) and _size(x, MAX_LENGTH) > MAX_LENGTH:
        raise _refuse(f"a {type(x).__name__} of more than {MAX_LENGTH} items")
    return x


def _str(x: Any) -> str:
    if not _scalar(x):
        raise _refuse(f"str() of a {type(x).__name__}")
    return str(x)


def _len(x: Any) -> int:
    if not isinstance(x, (str, list, tuple, dict)):
        raise _refuse(f"len() of a {type(x).__name__}")
    return len(x)


def _number_function(f: Callable[..., Any]) -> Callable[..., Any]:
    def call(*args: Any) -> Any:
        for a in args:
            if not isinstance(a, (int, float)):
                raise _refuse(f"{f.__name__}() of a {type(a).__name__}")
        return f(*args)

    call.__name__ = f.__name__
    return call


def _extremum(f: Callable[..., Any]) -> Callable[..., Any]:
    def call(*args: Any) -> Any:
        values = args[0] if len(args) == 1 and isinstance(args[0], (list, tuple)) else args
        if not values or not all(isinstance(v, (int, float, str)) for v in values):
            raise _refuse(f"{f.__name__}() of anything but numbers or strings")
        return f(values)

    call.__name__ = f.__name__
    return call


def _convert(f: Callable[..., Any]) -> Callable[..., Any]:
    def call(*args: Any) -> Any:
        if len(args) > 1 or not all(_scalar(a) for a in args):
            raise _refuse(f"{f.__name__}() of anything but one number or string")
        return f(*args)

    call.__name__ = f.__name__
    return call


def _math_items() -> dict[str, Any]:
    items: dict[str, Any] = {name: _number_function(getattr(math, name)) for name in _MATH_FUNCTIONS}
    items.update({name: getattr(math, name) for name in _MATH_CONSTANTS})
    return items


SAFE_NAMES: dict[str, Any] = {
    "True": True, "False": False, "None": None,
    "len": _len, "str": _str, "float": _convert(float), "int": _convert(int), "bool": _convert(bool),
    "abs": _number_function(abs), "round": _number_function(round), "min": _extremum(min), "max": _extremum(max),
    **_math_items(),
}
SAFE_NAMES["math"] = Namespace("math", _math_items())
_CALLABLE = {id(v) for v in SAFE_NAMES.values() if callable(v)} | {id(v) for v in SAFE_NAMES["math"].items.values()}


def _pow(a: Any, b: Any) -> Any:
    if isinstance(a, int) and isinstance(b, int) and not isinstance(a, bool) and b > 0:
        if max(a.bit_length(), 1) * b > MAX_INT_BITS:
            raise _refuse(f"an integer power of more than {MAX_INT_BITS} bits")
    return a ** b


def _mul(a: Any, b: Any) -> Any:
    for seq, n in ((a, b), (b, a)):
        if isinstance(seq, (str, list, tuple)) and isinstance(n, int) and len(seq) * max(n, 0) > MAX_LENGTH:
            raise _refuse(f"a {type(seq).__name__} of more than {MAX_LENGTH} items")
    return a * b


def _mod(a: Any, b: Any) -> Any:
    if not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        raise _refuse("'%' on anything but numbers (string formatting)")
    return a % b


_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: _mul, ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv, ast.Mod: _mod, ast.Pow: _pow,
}
_UNARY: dict[type, Callable[[Any], Any]] = {ast.USub: operator.neg, ast.UAdd: operator.pos, ast.Not: operator.not_}
_COMPARE: dict[type, Callable[[Any, Any], Any]] = {
    ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt,
    ast.GtE: operator.ge, ast.Is: operator.is_, ast.IsNot: operator.is_not,
    ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b,
}
_VALUES = (bool, int, float, str, type(None), list, tuple)


class _Evaluator:
    """Evaluates one parsed expression; ``lookup(name)`` gives a property or raises KeyError."""

    def __init__(self, lookup: Callable[[str], Any], names: Mapping[str, Any], attribute: Callable[[Any, str], Any]):
        self.lookup = lookup
        self.names = names
        self.attribute = attribute
        self.allowed = set(_CALLABLE)
        for v in names.values():
            if callable(v):
                self.allowed.add(id(v))
            elif isinstance(v, Namespace):
                self.allowed |= {id(f) for f in v.items.values() if callable(f)}

    def run(self, node: ast.AST, depth: int = 0) -> Any:
        if depth > MAX_DEPTH:
            raise _refuse(f"an expression nested more than {MAX_DEPTH} levels deep")
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            raise _refuse(f"Python syntax {type(node).__name__!r} (only arithmetic, comparisons, conditions, "
                          "properties, math functions, lists, indexing)")
        return _checked(method(node, depth + 1))

    def _Expression(self, node: ast.Expression, d: int) -> Any:
        return self.run(node.body, d)

    def _Constant(self, node: ast.Constant, d: int) -> Any:
        if not isinstance(node.value, (bool, int, float, str, type(None))):
            raise _refuse(f"a {type(node.value).__name__} literal")
        return node.value

    def _Name(self, node: ast.Name, d: int) -> Any:
        name = node.id
        if name.startswith("_"):
            raise _refuse(f"the name {name!r} (names starting with '_')")
        try:
            return self.lookup(name)
        except KeyError:
            pass
        if name in self.names:
            return self.names[name]
        raise _refuse(f"the name {name!r} (not a property of the file nor an allowed function: "
                      "math functions, len, str, float, int, bool, abs, min, max, round, xacro.arg)")

    def _Attribute(self, node: ast.Attribute, d: int) -> Any:
        base = self.run(node.value, d)
        if node.attr.startswith("_"):
            raise _refuse(f"the attribute {node.attr!r} (names starting with '_')")
        if isinstance(base, Namespace):
            if node.attr in base.items:
                return base.items[node.attr]
            raise _refuse(f"{base.label}.{node.attr} (allowed: {', '.join(sorted(base.items))})")
        return self.attribute(base, node.attr)

    def _Subscript(self, node: ast.Subscript, d: int) -> Any:
        base = self.run(node.value, d)
        if not isinstance(base, (str, list, tuple, dict)):
            raise _refuse(f"indexing a {type(base).__name__}")
        index = self.run(node.slice, d)
        if isinstance(base, dict):  # xacro's tables and YAML mappings: looked up as x.name is
            if not isinstance(index, str) or index.startswith("_"):
                raise _refuse(f"the key {index!r} (a mapping takes string keys not starting with '_')")
            return self.attribute(base, index)
        if not isinstance(index, (int, slice)):
            raise _refuse(f"an index of type {type(index).__name__}")
        return base[index]

    def _Slice(self, node: ast.Slice, d: int) -> Any:
        parts = [None if p is None else self.run(p, d) for p in (node.lower, node.upper, node.step)]
        if not all(p is None or (isinstance(p, int) and not isinstance(p, bool)) for p in parts):
            raise _refuse("a slice bound that is not an integer")
        return slice(*parts)

    def _List(self, node: ast.List, d: int) -> Any:
        return [self.run(e, d) for e in node.elts]

    def _Tuple(self, node: ast.Tuple, d: int) -> Any:
        return tuple(self.run(e, d) for e in node.elts)

    def _UnaryOp(self, node: ast.UnaryOp, d: int) -> Any:
        op = _UNARY.get(type(node.op))
        if op is None:
            raise _refuse(f"the operator {type(node.op).__name__}")
        return op(self._value(self.run(node.operand, d)))

    def _BinOp(self, node: ast.BinOp, d: int) -> Any:
        op = _BINARY.get(type(node.op))
        if op is None:
            raise _refuse(f"the operator {type(node.op).__name__}")
        return op(self._value(self.run(node.left, d)), self._value(self.run(node.right, d)))

    def _BoolOp(self, node: ast.BoolOp, d: int) -> Any:
        result: Any = None
        for value in node.values:
            result = self.run(value, d)
            if isinstance(node.op, ast.And) != self._truth(result):
                return result
        return result

    def _Compare(self, node: ast.Compare, d: int) -> Any:
        left = self._value(self.run(node.left, d))
        for op, right_node in zip(node.ops, node.comparators):
            right = self._value(self.run(right_node, d))
            if isinstance(op, (ast.In, ast.NotIn)) and not isinstance(right, (str, list, tuple, dict)):
                raise _refuse(f"'in' on a {type(right).__name__}")
            if not _COMPARE[type(op)](left, right):
                return False
            left = right
        return True

    def _IfExp(self, node: ast.IfExp, d: int) -> Any:
        return self.run(node.body if self._truth(self.run(node.test, d)) else node.orelse, d)

    def _Call(self, node: ast.Call, d: int) -> Any:
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise _refuse("keyword or starred arguments in a call")
        func = self.run(node.func, d)
        if not callable(func) or id(func) not in self.allowed:
            raise _refuse(f"calling a {type(func).__name__} (only the allowed functions can be called)")
        return func(*(self.run(a, d) for a in node.args))

    @staticmethod
    def _truth(x: Any) -> bool:
        if not isinstance(x, (*_VALUES, dict)):
            raise _refuse(f"the truth value of a {type(x).__name__}")
        return bool(x)

    @staticmethod
    def _value(x: Any) -> Any:
        if not isinstance(x, _VALUES):
            raise _refuse(f"an operator on a {type(x).__name__}")
        return x


def _no_attribute(base: Any, attr: str) -> Any:
    raise _refuse(f"the attribute {attr!r} of a {type(base).__name__}")


def evaluate(expr: str, lookup: Callable[[str], Any], names: Mapping[str, Any] = SAFE_NAMES, *,
             attribute: Callable[[Any, str], Any] = _no_attribute) -> Any:
    """The value of the expression ``expr`` under the rules of the module docstring.

    Args:
        expr: the text inside ``${...}``.
        lookup: the value of a property by name; raises ``KeyError`` for an unknown one.
        names: the functions and constants besides the properties (default :data:`SAFE_NAMES`).
        attribute: ``x.name`` for a value ``x`` that is not a :class:`Namespace` (xacro's
            namespaces and YAML mappings); the default refuses.

    Raises:
        UnsafeXacroError: the expression uses something the rules do not allow, or is too
            long, too deep or builds a value too large.
        SyntaxError, NameError, TypeError, ValueError, ZeroDivisionError, ...: the expression
            is malformed or fails as Python would fail (the caller wraps these).
    """
    if not isinstance(expr, str):
        raise _refuse(f"an expression of type {type(expr).__name__}")
    text = expr.strip()
    if len(text) > MAX_EXPRESSION:
        raise _refuse(f"an expression of more than {MAX_EXPRESSION} characters")
    try:
        tree = ast.parse(text, mode="eval")
    except (RecursionError, MemoryError):
        raise _refuse(f"an expression nested more than {MAX_DEPTH} levels deep") from None
    return _Evaluator(lookup, names, attribute).run(tree)
