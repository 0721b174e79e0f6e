"""The repository stands alone: every file it cites exists in it.

Scanned: the Python and Markdown files of src/, tests/, benchmarks/, examples/, docs/ and the
README. A cited ``*.md`` name or ``docs/...`` path must exist relative to the repository root
or to the citing file's folder (Markdown links between pages of docs/). The names of the
design notes the project was started from, which were never part of it, must not appear at
all: their content is docs/theory.md (sections 1-8), docs/architecture.md and
docs/benchmarks.md.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCANNED = ("src", "tests", "benchmarks", "examples", "docs")
SKIPPED_DIRS = {"__pycache__", ".hypothesis", ".pytest_cache"}

# Outputs that commands write, named in help texts and reports; not files of the repository.
GENERATED = {"report.md"}
# Pages that other parts of the project add (the servo, reproduction, viewer and reach work);
# accepted while they are missing, checked like any other file once they exist.
PENDING: set[str] = set()  # pages written on another branch, cited before they land (none now)

# the old notes, spelt in pieces so that this file does not cite them itself
OLD_NOTES = tuple(name + ".md" for name in ("meth" "ods", "ST" "YLE", "irb" "2000", "DE" "SIGN"))
OLD_PATTERN = re.compile(r"(?<![\w.-])(" + "|".join(re.escape(n) for n in OLD_NOTES) + r")\b|" + "shared" + "/reference")
MD_REF = re.compile(r"(?<![\w/.:@-])((?:[\w.-]+/)*[\w-][\w.-]*\.md)(?![\w-])")
DOCS_REF = re.compile(r"(?<![\w/.:@-])(docs/[\w./-]*[\w/])")


def _files() -> list[Path]:
    found = [ROOT / "README.md"]
    for top in SCANNED:
        for path in sorted((ROOT / top).rglob("*")):
            if path.suffix in (".py", ".md") and path.is_file() and not (SKIPPED_DIRS & set(path.parts)) \
                    and not any(part.endswith(".egg-info") for part in path.parts):
                found.append(path)
    return found


def references(text: str) -> list[str]:
    """The ``*.md`` names and ``docs/`` paths cited in ``text``, in order."""
    return [m.group(1) for m in MD_REF.finditer(text)] + [m.group(1).rstrip("/.") for m in DOCS_REF.finditer(text)]


def missing(ref: str, citing: Path) -> bool:
    """True when ``ref``, cited in the file ``citing``, names no file or folder of the repository."""
    if Path(ref).name in GENERATED:
        return False
    for base in (ROOT, citing.parent):
        target = (base / ref).resolve()
        if target.exists():
            return False
        rel = target.relative_to(ROOT).as_posix() if target.is_relative_to(ROOT) else None
        if rel in PENDING:
            return False
    return True


def test_the_scan_sees_the_repository() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in _files()}
    assert {"README.md", "docs/theory.md", "src/dlsik/damping.py", "benchmarks/ik.py"} <= names


def test_the_checker_catches_a_missing_file_and_an_old_note() -> None:
    citing = ROOT / "src" / "dlsik" / "damping.py"
    page, nowhere = "theory" + ".md", "docs/" + "nowhere" + ".md"  # spelt in pieces: this file cites neither
    assert references(f"see docs/theory.md section 2 and {nowhere}") == ["docs/theory.md", nowhere,
                                                                          "docs/theory.md", nowhere]
    assert not missing("docs/theory.md", citing) and missing(nowhere, citing)
    assert missing(page, citing)  # a bare page name means the repository root outside docs/
    assert not missing(page, ROOT / "docs" / ("index" + ".md"))  # but a page beside it inside docs/
    assert OLD_PATTERN.search("(" + OLD_NOTES[0] + " section 4)") and OLD_PATTERN.search("shared" + "/reference/x")
    assert not OLD_PATTERN.search("docs/benchmarks.md")


@pytest.mark.parametrize("path", _files(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_cited_file_exists(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    bad = sorted({ref for ref in references(text) if missing(ref, path)})
    assert not bad, f"{path.relative_to(ROOT)} cites files that are not in the repository: {bad}"


@pytest.mark.parametrize("path", _files(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_old_note_is_cited(path: Path) -> None:
    lines = [f"{i}: {line.strip()}" for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if OLD_PATTERN.search(line)]
    assert not lines, f"{path.relative_to(ROOT)} cites notes outside the repository (docs/theory.md etc.):\n" + \
        "\n".join(lines)


@pytest.mark.parametrize("path", sorted((ROOT / "benchmarks").glob("*.py")), ids=lambda p: p.name)
def test_benchmarks_import_only_installed_packages(path: Path) -> None:
    """A benchmark runs from the installed package: no sys.path change, no import from tests/."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr == "path" and isinstance(node.value, ast.Name):
            assert node.value.id != "sys", f"{path.name}:{node.lineno} changes sys.path"
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            local = [n for n in names if n.split(".")[0] in {"tests", "kinematics_paths", "conftest"}]
            assert not local, f"{path.name}:{node.lineno} imports {local} from the test suite"
