"""The README describes the repository as it is: the "Layout" section against the tree, the
"What is in it" table against the layers, the "Documentation" table against docs/."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
SRC = ROOT / "src" / "dlsik"


def _section(title: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", README, flags=re.DOTALL | re.MULTILINE)
    assert match, f"README.md has no section {title!r}"
    return match.group(1)


def _folders(parent: Path) -> set[str]:
    return {p.name for p in parent.iterdir() if p.is_dir() and not p.name.startswith((".", "_"))}


def _layers() -> set[str]:
    """The public top-level modules and folders of src/dlsik (the layers of docs/architecture.md)."""
    names = {p.stem for p in SRC.glob("*.py")} | _folders(SRC)
    return {n for n in names if not n.startswith("_")}


def _layout_paths() -> list[str]:
    block = re.search(r"```\n(.*?)```", _section("Layout"), flags=re.DOTALL)
    assert block, "the Layout section has no code block"
    return [line.split()[0] for line in block.group(1).splitlines() if line and not line[0].isspace()]


def _rows(title: str) -> list[list[str]]:
    lines = [ln for ln in _section(title).splitlines() if ln.startswith("|")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines[2:]]  # after the header


def test_every_layout_path_exists() -> None:
    missing = [p for p in _layout_paths() if not (ROOT / p).exists()]
    assert missing == [], f"README Layout lists what does not exist: {missing}"


def test_layout_lists_every_folder_of_the_package_and_the_tests() -> None:
    listed = set(_layout_paths())
    for parent in ("src/dlsik", "tests"):
        absent = sorted(f"{parent}/{n}/" for n in _folders(ROOT / parent) if f"{parent}/{n}/" not in listed)
        assert absent == [], f"README Layout leaves out {absent}"
    for top in ("src/dlsik/", "benchmarks/", "examples/", "docs/"):
        assert top in listed


def test_layout_names_every_top_level_module() -> None:
    block = re.search(r"```\n(.*?)```", _section("Layout"), flags=re.DOTALL).group(1)  # type: ignore[union-attr]
    entry = re.search(r"^src/dlsik/ .*?(?=^\S)", block, flags=re.DOTALL | re.MULTILINE)  # with its continuation lines
    assert entry, "README Layout has no src/dlsik/ entry"
    package = entry.group(0)
    modules = sorted(p.stem for p in SRC.glob("*.py") if not p.stem.startswith("_"))
    absent = [m for m in modules if not re.search(rf"\b{m}\b", package)]
    assert absent == [], f"the src/dlsik/ entry of README Layout leaves out the modules {absent}"


def test_the_module_table_has_one_row_per_layer() -> None:
    rows = _rows("What is in it")
    names = [r[0] for r in rows]
    assert len(names) == len(set(names)), f"a layer has two rows: {names}"
    seen: dict[str, list[str]] = {}
    for layer, module, _ in rows:
        for top in set(re.findall(r"`dlsik\.(\w+)", module)):
            seen.setdefault(top, []).append(layer)
    for layer in sorted(_layers()):
        assert len(seen.get(layer, [])) == 1, f"dlsik.{layer} is named in the rows {seen.get(layer, [])}, not one"


def test_every_name_in_the_module_table_exists() -> None:
    from dlsik.cli import main

    for layer, module, _ in _rows("What is in it"):
        for dotted in re.findall(r"`(dlsik\.[\w.]+)", module):
            parts = dotted.split(".")
            obj = importlib.import_module("dlsik")
            for i, part in enumerate(parts[1:], 1):
                if not hasattr(obj, part):
                    importlib.import_module(".".join(parts[: i + 1]))
                obj = getattr(obj, part)
        for command in re.findall(r"`dlsik (\w+)", module):
            assert command in main.commands, f"row {layer!r}: no command `dlsik {command}`"


def test_the_documentation_table_lists_every_page() -> None:
    listed = {re.search(r"\(docs/([\w]+\.md)\)", r[0]).group(1) for r in _rows("Documentation")}  # type: ignore[union-attr]
    pages = {p.name for p in (ROOT / "docs").glob("*.md") if p.stem != "index"}  # the home page is the site itself
    assert listed == pages
