"""The layers of docs/architecture.md import one way only: a module never imports a higher layer.

Imports guarded by ``if TYPE_CHECKING:`` are for annotations only and are not counted.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "dlsik"

# rank of each top-level module or package of dlsik (docs/architecture.md, "Layers")
RANKS = {
    "errors": 0, "validation": 0, "_typing": 0, "_compile": 0, "_namespace": 0,
    "spatial": 1,
    "geometry": 2,
    "model": 3, "robots": 3,
    "singular": 4,
    "damping": 5,
    "inverse": 6,
    "clik": 7, "tasks": 7,
    "ik": 8,
    "trajectory": 9, "experiments": 9,
    "reach": 10,
    "bench": 10, "report": 10, "plotting": 10, "view": 10, "warmup": 10,
    "cli": 11,
}


def _layer(module: str) -> str:
    return module.split(".")[1] if module.startswith("dlsik.") else ""


def _runtime_imports(tree: ast.AST) -> list[tuple[int, str]]:
    guarded: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            guarded.update(id(n) for n in ast.walk(node))
    found = []
    for node in ast.walk(tree):
        if id(node) in guarded:
            continue
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            if node.module == "dlsik":
                found += [(node.lineno, f"dlsik.{a.name}") for a in node.names if a.name in RANKS]
    return found


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if p.name != "__init__.py" or p.parent != SRC)


def test_every_module_has_a_layer() -> None:
    for path in _modules():
        top = path.relative_to(SRC).parts[0].removesuffix(".py")
        assert top in RANKS, f"{path.relative_to(SRC)}: add its layer to RANKS"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_down(path: Path) -> None:
    own = path.relative_to(SRC).parts[0].removesuffix(".py")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for lineno, module in _runtime_imports(tree):
        layer = _layer(module)
        if not layer or layer == own:
            continue
        assert RANKS[layer] <= RANKS[own], (
            f"{path.relative_to(SRC)}:{lineno} imports {module} (layer {layer}, rank {RANKS[layer]}) "
            f"from layer {own} (rank {RANKS[own]})"
        )


def test_a_violation_is_detected() -> None:
    tree = ast.parse("from dlsik.cli import main\nimport dlsik.ik\n")
    assert [m for _, m in _runtime_imports(tree)] == ["dlsik.cli", "dlsik.ik"]
