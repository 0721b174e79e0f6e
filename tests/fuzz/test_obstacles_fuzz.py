"""Fuzz the obstacle files (``dlsik.geometry.load_scene``, ``--obstacles FILE``): whatever a file
holds, it loads as a scene whose shapes are within the schema's bounds and that writes back to
the same arrays, or it is refused with an InputError naming the file; nothing else escapes.

Cases: random bytes and text; a valid file (YAML and JSON) with bytes flipped, cut or inserted;
documents of any JSON/YAML values at the schema's places (fields of any type, unknown keys,
huge and non-finite numbers); YAML built to provoke its reader (aliases, tags, deep nesting).

Deterministic in CI (``derandomize=True``, a fixed number of examples). ``DLSIK_FUZZ=long``
(``make fuzz``) runs many more examples with fresh random seeds.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dlsik import DlsikError, InputError
from dlsik.geometry import Scene, load_scene, scene_from_dict, scene_to_dict
from dlsik.geometry.files import MAX_EXTENT

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_files_fuzz import _mutate, mutations

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=4000 if LONG else 80,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)

GOOD = """\
version: 1
obstacles:
  table: {type: plane, point: [0, 0, -0.03], normal: [0, 0, 1]}
  ball: {type: sphere, center: [0.5, 0.0, 0.4], radius: 0.05}
  post: {type: capsule, a: [0.4, 0.3, 0.0], b: [0.4, 0.3, 0.6], radius: 0.03}
  crate: {type: box, size: [0.2, 0.3, 0.1], center: [0.6, -0.2, 0.05], rpy: [0, 0, 0.3]}
  shelf: {type: box, size: [0.5, 0.2, 0.02], pose: [[1, 0, 0, 0.3], [0, 1, 0, 0.5], [0, 0, 1, 0.8], [0, 0, 0, 1]]}
"""


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("obstacles")


def _check(scene: Scene) -> None:
    """A loaded scene: finite shapes within the bounds, and it writes back to the same arrays."""
    rows = np.asarray(scene.rows)
    assert np.isfinite(rows).all() and np.abs(rows).max(initial=0.0) <= MAX_EXTENT * 2.0
    again = scene_from_dict(json.loads(json.dumps(scene_to_dict(scene))))
    assert again.names == scene.names and np.array_equal(again.rows, scene.rows)


def _load_or_refuse(path: Path) -> Scene | None:
    try:
        scene = load_scene(path)
    except InputError as exc:
        assert str(path) in str(exc)  # every refusal names the file
        return None
    except DlsikError as exc:  # pragma: no cover - a refusal outside InputError is a defect
        raise AssertionError(f"not an InputError: {type(exc).__name__}: {exc}") from exc
    _check(scene)
    return scene


def test_the_good_file_loads(workdir: Path) -> None:
    path = workdir / "good.yaml"
    path.write_text(GOOD)
    assert _load_or_refuse(path) is not None and len(load_scene(path)) == 5


@FUZZ
@given(data=st.one_of(st.binary(max_size=2048), st.text(max_size=512).map(lambda t: t.encode("utf-8"))),
       suffix=st.sampled_from([".yaml", ".json", ".yml", ""]))
def test_random_bytes_load_or_are_refused(workdir: Path, data: bytes, suffix: str) -> None:
    path = workdir / f"random{suffix}"
    path.write_bytes(data)
    _load_or_refuse(path)


@FUZZ
@given(data=st.data(), as_json=st.booleans())
def test_a_damaged_file_loads_or_is_refused(workdir: Path, data: st.DataObject, as_json: bool) -> None:
    raw = (json.dumps(scene_to_dict(scene_from_dict(_good_doc())), indent=1) if as_json else GOOD).encode()
    path = workdir / ("damaged.json" if as_json else "damaged.yaml")
    path.write_bytes(_mutate(raw, data.draw(mutations(len(raw)))))
    _load_or_refuse(path)


def _good_doc() -> dict[str, Any]:
    import yaml

    return yaml.safe_load(GOOD)


NUMBERS = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.floats(-2.0, 2.0), st.sampled_from([1e300, -1e300, 1e-320, 0.0, -0.0]))
VALUES = st.recursive(
    st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=12)),
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=16,
)
FIELD = st.sampled_from(["type", "center", "radius", "a", "b", "size", "rpy", "pose", "point", "normal", "extra"])


@FUZZ
@given(name=st.sampled_from(["table", "ball", "post", "crate", "shelf"]),
       changes=st.dictionaries(FIELD, st.one_of(VALUES, st.lists(NUMBERS, min_size=3, max_size=3)), min_size=1,
                               max_size=3),
       drop=st.sets(FIELD, max_size=2), as_json=st.booleans())
def test_any_field_values_are_checked(workdir: Path, name: str, changes: dict[str, Any], drop: set[str],
                                      as_json: bool) -> None:
    doc = _good_doc()
    spec = doc["obstacles"][name]
    spec.update(changes)
    for key in drop:
        spec.pop(key, None)
    path = workdir / ("fields.json" if as_json else "fields.yaml")
    if as_json:
        path.write_text(json.dumps(doc))  # NaN and Infinity are written as JSON's non-standard words
    else:
        import yaml

        path.write_text(yaml.safe_dump(doc))
    _load_or_refuse(path)


@FUZZ
@given(doc=VALUES, top=st.dictionaries(st.sampled_from(["obstacles", "version", "other"]), VALUES, max_size=3))
def test_any_document_is_checked(doc: Any, top: dict[str, Any]) -> None:
    for d in (doc, top, {"obstacles": doc}):
        try:
            _check(scene_from_dict(d))
        except InputError as exc:
            assert str(exc).startswith("obstacles: ")


YAML_TRICKS = st.sampled_from([
    "a: &x [1, 2]\nobstacles: {b: *x}\n",
    "obstacles: &o {a: *o}\n",
    "obstacles: !!binary aGVsbG8=\n",
    "obstacles: {a: !!set {x, y}}\n",
    "obstacles: {a: {type: sphere, center: [0, 0, 0], radius: !!float 1}}\n",
    "obstacles: {a: {type: sphere, center: [0x10, 0o7, 1_0], radius: 1:30}}\n",
    "obstacles: {a: {type: sphere, center: [.inf, -.inf, .nan], radius: 1}}\n",
    "obstacles: {? [a, b] : 1}\n",
    "--- \nobstacles: {}\n--- \nobstacles: {}\n",
    "obstacles: {a: {type: sphere, center: [0, 0, 0], radius: 1, type: box}}\n",
    "[" * 200 + "]" * 200 + "\n",
    "obstacles:" + " {a:" * 40 + " 1" + "}" * 40 + "\n",
    "%YAML 1.2\n---\nobstacles: {}\n",
    "obstacles: {a: {type: sphere, center: [1e3, 1e-3, 1E+2], radius: 5e-2}}\n",
])


@FUZZ
@given(text=YAML_TRICKS, data=st.data())
def test_yaml_that_provokes_its_reader_is_handled(workdir: Path, text: str, data: st.DataObject) -> None:
    raw = text.encode()
    if data.draw(st.booleans()):
        raw = _mutate(raw, data.draw(mutations(len(raw))))
    path = workdir / "tricks.yaml"
    path.write_bytes(raw)
    _load_or_refuse(path)
