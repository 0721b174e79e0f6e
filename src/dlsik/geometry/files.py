"""Obstacle files: a small JSON or YAML file of named shapes in the robot's base frame.

The schema (version 1; lengths in metres, angles in radians)::

    version: 1                  # optional
    obstacles:                  # required: name -> shape, at most MAX_OBSTACLES
      table: {type: plane, point: [0, 0, 0], normal: [0, 0, 1]}    # the solid half-space below
      ball:  {type: sphere, center: [0.5, 0.0, 0.4], radius: 0.05}
      post:  {type: capsule, a: [0.4, 0.3, 0.0], b: [0.4, 0.3, 0.6], radius: 0.03}
      crate: {type: box, size: [0.2, 0.3, 0.1], center: [0.6, -0.2, 0.05], rpy: [0, 0, 0.3]}
      shelf: {type: box, size: [0.5, 0.2, 0.02], pose: [[1, 0, 0, 0.3], [0, 1, 0, 0.5], [0, 0, 1, 0.8], [0, 0, 0, 1]]}

``type`` is one of sphere, capsule, box, plane (:mod:`dlsik.geometry.shapes`). A box is
placed either by ``center`` and optional ``rpy`` (roll, pitch, yaw about the fixed x, y, z
axes, as URDF's ``<origin rpy>``: R = Rz(yaw) Ry(pitch) Rx(roll)) or by a 4x4 ``pose``; its
``size`` holds full side lengths, as URDF's ``<box size>``. A plane's ``normal`` points out of
the solid and must be non-zero. Every key is checked: an unknown or missing key, a duplicate
key, a value of the wrong kind, NaN or infinity, a coordinate or size beyond ``MAX_EXTENT``
raise :class:`dlsik.InputError` naming the file, the line (YAML; JSON when its text is also
read by the YAML reader, which holds for ordinary JSON) and the field, e.g.
``obstacles.yaml:4: obstacles.ball.radius: expected a length in [0, 1000] m, got -0.1``.
A file is read whole and refused beyond ``MAX_FILE_BYTES``; YAML aliases and tags are refused.

:func:`load_scene` reads a file (also :meth:`dlsik.Scene.from_file`); :func:`scene_from_dict`
checks an already parsed document the same way; :func:`scene_to_dict` writes a scene as placed
now in the same schema (boxes by their exact 4x4 pose), which reads back to equal arrays.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.errors import InputError
from dlsik.geometry.scene import Scene
from dlsik.geometry.shapes import MIN_NORMAL, Box, Capsule, Plane, Shape, Sphere

__all__ = ["MAX_EXTENT", "MAX_FILE_BYTES", "MAX_NAME", "MAX_OBSTACLES", "load_scene", "scene_from_dict",
           "scene_to_dict"]

MAX_FILE_BYTES = 1 << 20  # an obstacle file is a few lines; anything larger is not one
MAX_OBSTACLES = 1000
MAX_NAME = 100  # characters of an obstacle name
MAX_EXTENT = 1e3  # [m] largest |coordinate|, radius or side: a kilometre is beyond any workcell
_NAME = re.compile(r"[A-Za-z0-9_.\-]+\Z")
_FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {  # type -> (required, optional)
    "sphere": (("center", "radius"), ()),
    "capsule": (("a", "b", "radius"), ()),
    "box": (("size",), ("center", "rpy", "pose")),
    "plane": (("point", "normal"), ()),
}
_TOP = ("obstacles", "version")

Lines = dict[tuple[Any, ...], int]
Where = Callable[[tuple[Any, ...]], str]


class _Refused(Exception):
    """A field's problem: its path and the message (turned into an InputError with the place)."""

    def __init__(self, path: tuple[Any, ...], message: str) -> None:
        super().__init__(message)
        self.path = path
        self.message = message


def _dotted(path: tuple[Any, ...]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (("." if out else "") + str(p))
    return out or "(document)"


def _number(value: Any, path: tuple[Any, ...], low: float = -MAX_EXTENT, high: float = MAX_EXTENT,
            what: str = "a number") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Refused(path, f"expected {what} [m], got {_show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise _Refused(path, f"expected a finite {what.removeprefix('a ')}, got {x}")
    if not low <= x <= high:
        raise _Refused(path, f"expected {what} in [{low:g}, {high:g}] m, got {x:g}")
    return x


def _vector(value: Any, path: tuple[Any, ...], size: int = 3, limit: float = MAX_EXTENT) -> np.ndarray:
    if not isinstance(value, list) or len(value) != size:
        raise _Refused(path, f"expected a list of {size} numbers, got {_show(value)}")
    return np.array([_number(v, path + (i,), -limit, limit) for i, v in enumerate(value)])


def _show(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _rpy(rpy: np.ndarray) -> np.ndarray:
    from dlsik.spatial import rot_x, rot_y, rot_z

    return rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])


def _pose(value: Any, path: tuple[Any, ...]) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 4:
        raise _Refused(path, f"expected 4 rows of 4 numbers (a 4x4 transform), got {_show(value)}")
    T = np.array([_vector(row, path + (i,), 4) for i, row in enumerate(value)])
    R = T[:3, :3]
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if err > 1e-6 or abs(float(np.linalg.det(R)) - 1.0) > 1e-6 or np.abs(T[3] - (0, 0, 0, 1)).max() > 1e-6:
        raise _Refused(path, f"expected a rigid transform (orthonormal rotation, det +1, last row 0 0 0 1), "
                       f"got rotation error {err:.3g} and last row {T[3].tolist()}")
    return T


def _shape(spec: Any, path: tuple[Any, ...]) -> Shape:
    if not isinstance(spec, dict):
        raise _Refused(path, f"expected a mapping with a 'type' ({', '.join(_FIELDS)}), got {_show(spec)}")
    kind = spec.get("type")
    if not isinstance(kind, str) or kind not in _FIELDS:
        raise _Refused(path + ("type",), f"expected one of {', '.join(_FIELDS)}, got {_show(kind)}")
    required, optional = _FIELDS[kind]
    for key in spec:
        if key != "type" and key not in required and key not in optional:
            raise _Refused(path + (key,), f"unknown field for a {kind}; its fields: type, "
                           f"{', '.join(required + optional)}")
    for key in required:
        if key not in spec:
            raise _Refused(path, f"missing field {key!r} of a {kind} (fields: {', '.join(required + optional)})")
    length = lambda key: _number(spec[key], path + (key,), 0.0, MAX_EXTENT, "a length")
    if kind == "sphere":
        return Sphere(_vector(spec["center"], path + ("center",)), length("radius"))
    if kind == "capsule":
        return Capsule(_vector(spec["a"], path + ("a",)), _vector(spec["b"], path + ("b",)), length("radius"))
    if kind == "plane":
        normal = _vector(spec["normal"], path + ("normal",))
        if not float(np.linalg.norm(normal)) >= MIN_NORMAL:
            raise _Refused(path + ("normal",), f"expected a non-zero normal (length >= {MIN_NORMAL:g}), got "
                           f"{normal.tolist()}")
        return Plane(_vector(spec["point"], path + ("point",)), normal)
    size = np.array([_number(v, path + ("size", i), 0.0, MAX_EXTENT, "a side length")
                     for i, v in enumerate(_vector_list(spec["size"], path + ("size",)))])
    if "pose" in spec:
        for key in ("center", "rpy"):
            if key in spec:
                raise _Refused(path + (key,), "give a box either 'pose' or 'center' (and 'rpy'), not both")
        T = _pose(spec["pose"], path + ("pose",))
    else:
        if "center" not in spec:
            raise _Refused(path, "missing field 'center' (or 'pose') of a box")
        T = np.eye(4)
        T[:3, 3] = _vector(spec["center"], path + ("center",))
        if "rpy" in spec:
            T[:3, :3] = _rpy(_vector(spec["rpy"], path + ("rpy",), limit=100.0))
    return Box(T, size)


def _vector_list(value: Any, path: tuple[Any, ...]) -> list[Any]:
    if not isinstance(value, list) or len(value) != 3:
        raise _Refused(path, f"expected a list of 3 numbers, got {_show(value)}")
    return value


def _document(doc: Any) -> Scene:
    if not isinstance(doc, dict):
        raise _Refused((), f"expected a mapping with the key 'obstacles', got {_show(doc)}")
    for key in doc:
        if key not in _TOP:
            raise _Refused((key,), f"unknown key; the keys of an obstacle file: {', '.join(_TOP)}")
    if "version" in doc and (isinstance(doc["version"], bool) or doc["version"] != 1):
        raise _Refused(("version",), f"expected 1, got {_show(doc['version'])}")
    if "obstacles" not in doc:
        raise _Refused((), "missing key 'obstacles' (a mapping name -> shape)")
    obstacles = doc["obstacles"]
    if not isinstance(obstacles, dict):
        raise _Refused(("obstacles",), f"expected a mapping name -> shape, got {_show(obstacles)}")
    if len(obstacles) > MAX_OBSTACLES:
        raise _Refused(("obstacles",), f"expected at most {MAX_OBSTACLES} obstacles, got {len(obstacles)}")
    shapes = {}
    for name, spec in obstacles.items():
        if not isinstance(name, str) or not _NAME.match(name) or len(name) > MAX_NAME:
            raise _Refused(("obstacles", str(name)), f"expected a name of 1 to {MAX_NAME} letters, digits, "
                           f"'_', '.' or '-', got {_show(name)}")
        shapes[name] = _shape(spec, ("obstacles", name))
    return Scene(shapes)


def scene_from_dict(doc: Any, name: str = "obstacles") -> Scene:
    """The :class:`dlsik.Scene` of a parsed obstacle document (the file schema, as dicts and
    lists); InputError naming ``name`` and the field."""
    try:
        return _document(doc)
    except _Refused as exc:
        raise InputError(f"{name}: {_dotted(exc.path)}: {exc.message}") from None


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """``scene`` as placed now, in the obstacle file's schema (version 1; boxes by their 4x4 pose)."""
    if not isinstance(scene, Scene):
        raise InputError(f"scene: expected a dlsik.Scene, got {type(scene).__name__}")
    out: dict[str, Any] = {}
    for name in scene.names:
        s = scene.shape(name)
        if isinstance(s, Sphere):
            out[name] = {"type": "sphere", "center": s.center.tolist(), "radius": s.radius}
        elif isinstance(s, Capsule):
            out[name] = {"type": "capsule", "a": s.a.tolist(), "b": s.b.tolist(), "radius": s.radius}
        elif isinstance(s, Box):
            out[name] = {"type": "box", "size": s.size.tolist(), "pose": s.pose.tolist()}
        else:
            out[name] = {"type": "plane", "point": s.point.tolist(), "normal": s.normal.tolist()}
    return {"version": 1, "obstacles": out}


# --- reading a file -------------------------------------------------------------------------

def _read(path: Path, shown: str) -> str:
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError(f"obstacles: no such file: {shown!r}") from None
    except IsADirectoryError:
        raise InputError(f"obstacles: expected a file, got the directory {shown!r}") from None
    except OSError as exc:
        raise InputError(f"obstacles: cannot read {shown!r}: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(f"obstacles: expected a file of at most {MAX_FILE_BYTES} bytes, got {shown!r}, which is larger")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(f"obstacles: {shown}:{line}: expected UTF-8 text, got the byte {data[exc.start]:#04x}") from None


def _json(text: str, shown: str) -> Any:
    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in items:
            if k in out:
                raise InputError(f"obstacles: {shown}: duplicate key {k!r}")
            out[k] = v
        return out

    def constant(word: str) -> Any:
        raise InputError(f"obstacles: {shown}: expected finite numbers, got {word}")

    try:
        return json.loads(text, object_pairs_hook=pairs, parse_constant=constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"obstacles: {shown}:{exc.lineno}: not valid JSON ({exc.msg}, column {exc.colno})") from None
    except RecursionError:
        raise InputError(f"obstacles: {shown}: nested too deeply") from None


_SCALAR_TAGS = {"tag:yaml.org,2002:str", "tag:yaml.org,2002:int", "tag:yaml.org,2002:float",
                "tag:yaml.org,2002:bool", "tag:yaml.org,2002:null"}
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\Z")
_MAX_DEPTH = 16


def _yaml(text: str, shown: str, lines: Lines) -> Any:
    """The document of a YAML text, and the line (1-based) of each path into it in ``lines``."""
    import yaml

    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        at = f":{mark.line + 1}" if mark is not None else ""
        raise InputError(f"obstacles: {shown}{at}: not valid YAML ({exc.problem or exc.context})") from None
    except yaml.YAMLError as exc:
        raise InputError(f"obstacles: {shown}: not valid YAML ({exc})") from None
    except RecursionError:
        raise InputError(f"obstacles: {shown}: nested too deeply") from None
    if node is None:
        raise InputError(f"obstacles: {shown}: the file is empty; expected a mapping with the key 'obstacles'")
    return _plain(node, (), lines, shown, set())


def _plain(node: Any, path: tuple[Any, ...], lines: Lines, shown: str, seen: set[int], at: int = 0) -> Any:
    """Plain values of a YAML node; ``at``: the line of the key the node is the value of."""
    import yaml

    line = node.start_mark.line + 1
    lines[path] = line
    where = f"obstacles: {shown}:{line}: {_dotted(path)}"
    if id(node) in seen:  # an alias: its node is the anchor's, met before
        raise InputError(f"obstacles: {shown}:{at or line}: {_dotted(path)}: YAML aliases (*name) are not "
                         "supported; write the value out")
    seen.add(id(node))
    if len(path) > _MAX_DEPTH:
        raise InputError(f"{where}: nested too deeply")
    if isinstance(node, yaml.MappingNode):
        if node.tag != "tag:yaml.org,2002:map":
            raise InputError(f"{where}: YAML tags ({node.tag}) are not supported")
        out: dict[Any, Any] = {}
        for k, v in node.value:
            if not isinstance(k, yaml.ScalarNode):
                raise InputError(f"obstacles: {shown}:{k.start_mark.line + 1}: {_dotted(path)}: expected text keys")
            key = k.value  # a key is its text as written (an obstacle named 1 is "1")
            if key in out:
                raise InputError(f"obstacles: {shown}:{k.start_mark.line + 1}: {_dotted(path)}: duplicate key {key!r}")
            out[key] = _plain(v, path + (key,), lines, shown, seen, k.start_mark.line + 1)
            lines.setdefault(path + (key,), k.start_mark.line + 1)
        return out
    if isinstance(node, yaml.SequenceNode):
        if node.tag != "tag:yaml.org,2002:seq":
            raise InputError(f"{where}: YAML tags ({node.tag}) are not supported")
        return [_plain(v, path + (i,), lines, shown, seen, line) for i, v in enumerate(node.value)]
    if node.tag not in _SCALAR_TAGS:
        raise InputError(f"{where}: YAML tags ({node.tag}) are not supported")
    if node.tag == "tag:yaml.org,2002:str":
        # YAML 1.1 reads a plain 1e-3 as text; a plain number-like word is a number here
        return float(node.value) if node.style is None and _NUMBER.match(node.value) else node.value
    if node.tag == "tag:yaml.org,2002:null":
        return None
    try:
        return yaml.SafeLoader("").construct_object(node)
    except (ValueError, OverflowError, yaml.YAMLError):
        raise InputError(f"{where}: cannot read the number {node.value!r}") from None


def load_scene(path: str | Path) -> Scene:
    """The :class:`dlsik.Scene` of an obstacle file (``.json``, else YAML; schema in this
    module's description). Raises InputError naming the file, the line and the field."""
    if not isinstance(path, (str, Path)):
        raise InputError(f"path: expected a file path (str or Path), got {type(path).__name__}")
    p = Path(path)
    shown = str(path)
    text = _read(p, shown)
    lines: Lines = {}
    if p.suffix.lower() == ".json":
        doc = _json(text, shown)
        try:  # the lines of the fields: ordinary JSON is YAML too
            again = _yaml(text, shown, lines)
            if again != doc:
                lines.clear()
        except (InputError, RecursionError):
            lines.clear()
    else:
        doc = _yaml(text, shown, lines)
    try:
        return _document(doc)
    except _Refused as exc:
        at = next((lines[exc.path[:k]] for k in range(len(exc.path), -1, -1) if exc.path[:k] in lines), None)
        place = f"{shown}:{at}" if at is not None else shown
        raise InputError(f"obstacles: {place}: {_dotted(exc.path)}: {exc.message}") from None
