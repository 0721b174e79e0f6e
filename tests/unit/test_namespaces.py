"""The namespaces of the public modules list their public names only.

The public modules are ``dlsik`` and its layers: every top-level module and subpackage of
``src/dlsik`` whose name does not start with an underscore. ``dir()`` of each shows its
``__all__``, its dunders and its loaded submodules, never an imported helper (``np``, ``Any``,
``dataclass``, ``annotations``) or a private name; every name in ``__all__`` exists.
"""

from __future__ import annotations

import importlib
import types
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "dlsik"


def _public_modules() -> list[str]:
    names = {p.stem if p.is_file() else p.name for p in SRC.iterdir()
             if (p.suffix == ".py" or (p / "__init__.py").exists()) and p.name != "__init__.py"}
    return ["dlsik"] + sorted(f"dlsik.{n}" for n in names if not n.startswith("_"))


def test_the_walk_finds_the_layers() -> None:
    found = _public_modules()
    for name in ("dlsik", "dlsik.tasks", "dlsik.geometry", "dlsik.reach", "dlsik.experiments", "dlsik.clik"):
        assert name in found
    assert not any(n.split(".")[-1].startswith("_") for n in found)


@pytest.mark.parametrize("name", _public_modules())
def test_dir_shows_all_dunders_and_submodules_only(name: str) -> None:
    module = importlib.import_module(name)
    public = set(module.__all__)
    extra = []
    for attr in dir(module):
        if attr in public or (attr.startswith("__") and attr.endswith("__")):
            continue
        value = getattr(module, attr)
        if isinstance(value, types.ModuleType) and value.__name__ == f"{name}.{attr}":
            continue  # a submodule
        extra.append(attr)
    assert extra == [], f"dir({name}) lists names outside __all__: {extra}"


@pytest.mark.parametrize("name", _public_modules())
def test_every_name_in_all_exists(name: str) -> None:
    module = importlib.import_module(name)
    assert len(set(module.__all__)) == len(module.__all__), f"{name}.__all__ repeats a name"
    missing = [attr for attr in module.__all__ if not hasattr(module, attr)]
    assert missing == [], f"{name}.__all__ names what {name} lacks: {missing}"


def test_dir_of_tasks_leaves_out_its_imports() -> None:
    import dlsik.tasks

    shown = dir(dlsik.tasks)
    assert {"np", "Any", "dataclass", "annotations"}.isdisjoint(shown)
    assert {"Posture", "SingularityAvoidance"} <= set(shown)
    assert dlsik.tasks.np is not None  # still importable as before: dir() only lists less


def test_the_lazy_parts_of_dlsik_are_listed() -> None:
    import dlsik

    assert {"view", "geometry", "Scene", "solve_ik", "__version__"} <= set(dir(dlsik))
    assert "annotations" not in dir(dlsik) and "errors" in dir(dlsik)  # a loaded layer is a submodule
