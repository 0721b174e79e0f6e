"""``.xacro`` robot descriptions, expanded to URDF text by the ``xacro`` package.

**A xacro file is code.** xacro evaluates every ``${...}`` with Python's ``eval`` (it blocks
only names that start with ``__``, which does not stop a file from reaching ``os.system``),
substitutes environment variables (``$(env)``, ``$(optenv)``) and reads any file it names
(``xacro:include``, ``xacro.load_yaml``). dlsik therefore loads a xacro **untrusted** by
default, with xacro's own macro expansion but with these evaluations replaced:

- ``${...}`` is evaluated by :mod:`dlsik.model._xacro_eval`: arithmetic, comparisons and
  conditions on numbers, strings and the file's properties, math functions, lists and
  indexing, ``xacro.arg``; no other Python (no ``python.*``, no attributes of Python objects,
  no calls but the listed functions), with bounded sizes;
- ``$(arg)``, ``$(find)`` and ``$(eval)`` (with the same evaluator) work; ``$(env)``,
  ``$(optenv)`` and ``$(cwd)`` are refused;
- files are read only inside the xacro file's own folder and the folders of its packages
  (``packages=``, the ROS 2 package index, or a package found above the file by its
  ``package.xml``, see below): ``xacro:include`` and ``xacro.load_yaml`` of anything else are
  refused, symbolic links included (paths are resolved first).

What is refused raises :class:`dlsik.errors.UnsafeXacroError` (a :class:`dlsik.UrdfError`)
before it runs. ``trusted=True`` (CLI: ``--trust-xacro``) runs full xacro, as ``xacro`` on
the command line does: use it only for files you trust. Untrusted mode bounds the size of
each value, not the time or memory of a macro expansion.

``$(find pkg)`` names a ROS package's folder. It resolves, in order, through ``packages``
(a mapping given by the caller), the ROS 2 package index (``ament_index_python``) when it is
installed, and the folders above the xacro file, nearest first: one holding a
``package.xml`` whose ``<name>`` is ``pkg``, or holding a folder ``pkg`` with such a
``package.xml`` (a workspace); else, by its name alone, a folder named ``pkg`` above the
file or beside one of the folders above it. Untrusted, a folder is taken by its name alone
only within ``GUESS_LEVELS`` (3) levels above the file's folder, and never ``/``, a top-level
folder, the home folder or a folder above it (so that ``$(find etc)`` or ``$(find home)``
reads nothing); untrusted reads never enter a hidden file or folder (a name starting with
``.``) either. A package that none of these finds is an :class:`dlsik.UrdfError` that says
how to pass it (``packages=``, CLI ``--package NAME=PATH``).
"""

from __future__ import annotations

import glob
import os
import re
import threading
from collections.abc import Callable, Iterator, Mapping
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any

from dlsik.errors import UnsafeXacroError, UrdfError
from dlsik.model._xacro_eval import SAFE_NAMES, TRUSTED_HINT, Namespace, evaluate
from dlsik.model.urdf import check_urdf_path

__all__ = ["expand_xacro", "from_xacro"]

_LOCK = threading.Lock()  # xacro keeps its state in module globals
_NAME = re.compile(rb"<name>\s*([^<\s]+)\s*</name>")
_GLOB = re.compile(r"[*[?]")


def _package_xml_name(folder: Path) -> str | None:
    try:
        match = _NAME.search((folder / "package.xml").read_bytes()[:1_000_000])
    except OSError:
        return None
    return match.group(1).decode(errors="replace") if match else None


class _Sandbox:
    """The folders an untrusted xacro may read: its own, and its packages' as they are found."""

    def __init__(self, path: Path, packages: Mapping[str, str | Path]) -> None:
        self.file = path
        self.roots = [path.resolve().parent]
        self.roots += [Path(p).resolve() for p in packages.values()]

    def allow(self, folder: str | Path) -> None:
        self.roots.append(Path(folder).resolve())

    def check(self, path: str | Path, what: str) -> None:
        """Refuse to read ``path`` unless it lies (after resolving links) in an allowed folder."""
        try:
            real = Path(path).resolve()
        except (OSError, RuntimeError, ValueError):
            real = None
        inside = [r for r in self.roots if real is not None and (real == r or real.is_relative_to(r))]
        if any(not any(part.startswith(".") for part in real.relative_to(r).parts) for r in inside):  # type: ignore[union-attr]
            return
        folders = ", ".join(str(r) for r in self.roots)
        raise UnsafeXacroError(
            f"xacro: untrusted mode refuses {what} {str(path)!r}: not in the xacro's folder or its packages "
            f"({folders}), or hidden (a name starting with '.'); give its package with packages={{'NAME': '/path'}} (CLI: --package NAME=PATH), or "
            f"{TRUSTED_HINT}")


GUESS_LEVELS = 3  # untrusted: folders this many levels above the file's folder may be guessed by name


def _guessable(folder: Path) -> bool:
    """Whether untrusted mode may take ``folder`` for a package by its name alone: not ``/`` or a
    top-level folder, and neither the home folder nor above it."""
    try:
        home = Path.home().resolve()
    except (RuntimeError, OSError):
        home = None
    return len(folder.parts) >= 3 and not (home is not None and home.is_relative_to(folder))


def _ancestor_package(path: Path, pkg: str, *, trusted: bool) -> str | None:
    """The folder of package ``pkg`` above ``path`` (see the module docstring), or None."""
    for level, folder in enumerate(path.resolve().parents):
        if _package_xml_name(folder) == pkg:
            return str(folder)
        if (folder / pkg).is_dir() and _package_xml_name(folder / pkg) == pkg:
            return str(folder / pkg)
        if trusted or level < GUESS_LEVELS:
            for found in (folder, folder / pkg):
                if found.name == pkg and found.is_dir() and (trusted or _guessable(found)):
                    return str(found)
    return None


def _finder(path: Path, packages: Mapping[str, str | Path], sandbox: _Sandbox | None) -> Callable[[str], str]:
    def find(pkg: str) -> str:
        if pkg in packages:
            return str(Path(packages[pkg]).resolve())
        try:
            from ament_index_python.packages import get_package_share_directory

            found = str(get_package_share_directory(pkg))
        except Exception:  # not installed, or not a package of the index
            found = _ancestor_package(path, pkg, trusted=sandbox is None)
        if found is not None:
            if sandbox is not None:
                sandbox.allow(found)
            return found
        guess = _ancestor_package(path, pkg, trusted=True) if sandbox is not None else None
        seen = (f"; the folder {guess} may be it, but untrusted mode does not take it by its name "
                f"alone that far up or that high in the file system" if guess else "")
        where = guess or f"/path/to/{pkg}"
        raise UrdfError(f"xacro: cannot find ROS package {pkg!r} of $(find {pkg}) in {path}; "
                        f"pass packages={{{pkg!r}: {where!r}}} (CLI: --package {pkg}={where}){seen}")

    return find


@contextmanager
def _patched(module: Any, **values: Any) -> Iterator[None]:
    saved = {name: getattr(module, name) for name in values}
    for name, value in values.items():
        setattr(module, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(module, name, value)


@contextmanager
def _patched_find(find: Callable[[str], str]) -> Iterator[None]:
    import xacro.substitution_args as sa

    table = getattr(sa, "_eval_dict", {})  # $(eval find('pkg')) takes the same route
    saved = table.get("find")
    table["find"] = find
    try:
        with _patched(sa, _eval_find=find):
            yield
    finally:
        table["find"] = saved


def _table_lookup(table: Any) -> Callable[[str], Any]:
    """A property of xacro's scope ``table`` and its parents, never one of xacro's global symbols."""
    import xacro

    def lookup(name: str) -> Any:
        t = table
        while isinstance(t, xacro.Table):
            if dict.__contains__(t, name):
                return t[name]  # xacro evaluates a lazy property here, through this module again
            t = t.parent
        raise KeyError(name)

    return lookup


def _member(base: Any, name: str) -> Any:
    """``base.name`` for xacro's namespaces (``xacro:include ns=``) and loaded YAML mappings."""
    import xacro

    if isinstance(base, xacro.Table):
        try:
            return _table_lookup(base)(name)
        except KeyError:
            raise NameError(f"name {name!r} is not defined in the namespace") from None
    if isinstance(base, xacro.YamlDictWrapper):
        return base[name]
    raise UnsafeXacroError(f"xacro: untrusted mode refuses the attribute {name!r} of a {type(base).__name__}; "
                           f"{TRUSTED_HINT}")


def _untrusted(sandbox: _Sandbox, find: Callable[[str], str]) -> ExitStack:
    """Patch xacro's evaluation, substitution and file reading for an untrusted file."""
    import xacro
    import xacro.substitution_args as sa

    original_extension, original_parse, original_load_yaml = xacro.eval_extension, xacro.parse, xacro.load_yaml

    def load_yaml(filename: Any) -> Any:
        if not isinstance(filename, str):
            raise UnsafeXacroError(f"xacro: xacro.load_yaml expected a file name (str), got {type(filename).__name__}")
        sandbox.check(os.path.join(xacro.root_dir, xacro.abs_filename_spec(filename)), "xacro.load_yaml of")
        return original_load_yaml(filename)

    def fatal(*args: Any) -> Any:
        raise xacro.XacroException(" ".join(SAFE_NAMES["str"](a) for a in args))

    names = dict(SAFE_NAMES)
    names["xacro"] = Namespace("xacro", {
        "arg": lambda name: xacro.substitution_args_context["arg"][SAFE_NAMES["str"](name)],
        "load_yaml": load_yaml, "fatal": fatal,
    })

    def safe_eval(expr: str, symbols: Any, locals: Any = None) -> Any:
        return evaluate(expr, _table_lookup(symbols), names, attribute=_member)

    def eval_extension(s: str) -> Any:
        if s.strip() == "$(cwd)":
            raise UnsafeXacroError(f"xacro: untrusted mode refuses $(cwd) (the working directory); {TRUSTED_HINT}")
        if not s.startswith("$(eval "):
            try:
                parts = [a.split() for a in sa._collect_args(s)]
            except Exception:  # malformed: xacro's own message says why
                parts = []
            for p in parts:
                if p and p[0] in ("env", "optenv"):
                    raise UnsafeXacroError(f"xacro: untrusted mode refuses $({' '.join(p)}) (environment "
                                           f"variables); {TRUSTED_HINT}")
        return original_extension(s)

    def eval_substitution(s: str, context: dict[str, Any]) -> str:  # $(eval ...)
        args = context.setdefault("arg", {})

        def lookup(name: str) -> Any:
            return sa.convert_value(args[name], "auto")

        local = dict(names, true=True, false=False, find=find,
                     arg=lambda name: sa.convert_value(args[SAFE_NAMES["str"](name)], "auto"))
        return str(evaluate(s, lookup, local))

    def include_files(filename_spec: str, symbols: Any) -> Iterator[str]:
        spec = str(xacro.abs_filename_spec(str(xacro.eval_text(filename_spec, symbols))))
        pattern = _GLOB.search(spec)
        if pattern:
            sandbox.check(os.path.dirname(spec[:pattern.start()]) or ".", "a xacro:include glob in")
            filenames = sorted(glob.glob(spec))
            if not filenames:
                xacro.warning(xacro.include_no_matches_msg.format(spec))
        else:
            filenames = [spec]
        for filename in filenames:
            sandbox.check(os.path.join(xacro.root_dir, filename), "xacro:include of")
            xacro.all_includes.append(filename)
            yield filename

    def parse(inp: Any, filename: Any = None) -> Any:
        if inp is None:
            sandbox.check(os.path.join(xacro.root_dir, str(filename)), "reading")
        return original_parse(inp, filename)

    needed = [(xacro, n) for n in ("safe_eval", "eval_extension", "get_include_files", "parse", "Table",
                                   "YamlDictWrapper", "abs_filename_spec", "eval_text")]
    needed += [(sa, n) for n in ("_eval", "_collect_args", "convert_value")]
    missing = [n for module, n in needed if not hasattr(module, n)]
    if missing:  # another xacro than the one this was written for: refuse rather than run it unguarded
        raise UrdfError(f"xacro: untrusted mode does not know this xacro package (no {', '.join(missing)}); "
                        f"{TRUSTED_HINT}")
    stack = ExitStack()
    try:
        stack.enter_context(_patched(xacro, safe_eval=safe_eval, eval_extension=eval_extension,
                                     get_include_files=include_files, parse=parse))
        stack.enter_context(_patched(sa, _eval=eval_substitution))
    except BaseException:
        stack.close()  # never leave xacro half patched
        raise
    return stack


def _dlsik_error(exc: BaseException) -> UrdfError | None:
    """The first :class:`UrdfError` among ``exc``'s wrapped, cause and context exceptions."""
    seen: set[int] = set()
    todo: list[BaseException | None] = [exc]
    while todo:
        e = todo.pop(0)
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        if isinstance(e, UrdfError):
            return e
        todo += [getattr(e, "exc", None), e.__cause__, e.__context__]
    return None


def _where(exc: BaseException) -> str:
    """`` (in FILE, expression '...')``: where xacro was when ``exc`` was raised."""
    import xacro

    expression = None
    e: Any = exc
    while e is not None:  # the innermost expression xacro was evaluating
        found = re.search(r"when evaluating expression '(.*)'", str(getattr(e, "suffix", "") or ""), re.S)
        expression = found.group(1) if found else expression
        e = getattr(e, "exc", None)
    files = [f for f in (xacro.filestack or []) if f]
    parts = ([f"in {files[-1]}"] if files else []) + ([f"expression {expression[:80]!r}"] if expression else [])
    return f" ({', '.join(parts)})" if parts else ""


def expand_xacro(path: str | Path, *, mappings: Mapping[str, str] | None = None,
                 packages: Mapping[str, str | Path] | None = None, trusted: bool = False) -> str:
    """The URDF text of the xacro file ``path`` with arguments ``mappings`` (``name:=value``).

    ``packages`` maps ROS package names to folders for ``$(find pkg)``. ``trusted=False``
    (the default) evaluates the file untrusted, as the module docstring says; ``trusted=True``
    runs full xacro (a xacro file is code: only for files you trust).

    Raises:
        UnsafeXacroError: untrusted, the file asks for Python beyond the allowed expressions,
            the environment, or a file outside its folder and packages.
        UrdfError: the file is missing, ``xacro`` is not installed, a package cannot be found,
            or xacro reports an error (its message is kept).
    """
    p = check_urdf_path(path)
    if not isinstance(trusted, bool):
        raise UrdfError(f"trusted: expected True or False, got {type(trusted).__name__} {trusted!r}")
    try:
        import xacro
    except ImportError:
        raise UrdfError(f"xacro: {p} needs the 'xacro' package: pip install xacro") from None
    args = {str(k): str(v) for k, v in (mappings or {}).items()}
    packages = dict(packages or {})
    sandbox = None if trusted else _Sandbox(p, packages)
    find = _finder(p, packages, sandbox)
    with _LOCK:
        try:
            with _patched_find(find), (ExitStack() if sandbox is None else _untrusted(sandbox, find)):
                doc = xacro.process_file(str(p), mappings=args)
            return str(doc.toxml())
        except Exception as exc:  # xacro raises XacroException, NameError, IOError, ...
            cause = _dlsik_error(exc)
            if cause is exc and not isinstance(exc, UnsafeXacroError):
                raise
            if cause is not None:
                raise type(cause)(f"{cause}{_where(exc)}") from None
            raise UrdfError(f"xacro: cannot expand {p}: {type(exc).__name__}: {' '.join(str(exc).split())}"
                            f"{_where(exc)}") from exc


def from_xacro(cls: Any, path: str | Path, tip: str, base: str | None, mappings: Mapping[str, str] | None,
               kwargs: dict[str, Any]) -> Any:
    """``Robot.from_xacro``: expand, then build as :meth:`dlsik.Robot.from_urdf_string`."""
    from dlsik.model.loaders import from_data

    packages = kwargs.pop("packages", None)
    trusted = kwargs.pop("trusted", False)
    text = expand_xacro(path, mappings=mappings, packages=packages, trusted=trusted)
    folder = Path(path).resolve().parent  # the expanded text's relative mesh paths start beside the xacro file
    return from_data(cls, text.encode(), str(path), tip, base, str(path), kwargs, packages=packages, folder=folder)
