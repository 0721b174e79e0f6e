"""The viewer page: one self-contained HTML file, the same whether served or exported.

Everything the page needs is inlined: MeshCat's viewer bundle (three.js with its loaders and
controls, from the installed ``meshcat`` package), the page's own scripts and styles (from
``dlsik/view/assets``) and the scene data as JSON. It loads nothing from the network, so it
opens from a ``file://`` URL as it does from the local server. A folder of runs served live may
leave runs out of the page (``{"name", "url"}``) to be fetched when selected.
"""

from __future__ import annotations

import html
import importlib.util
import json
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from dlsik.errors import DlsikError

__all__ = ["fill", "meshcat_bundle", "page_html", "to_json"]


@lru_cache(maxsize=1)
def meshcat_bundle() -> str:
    """The text of MeshCat's browser bundle ``viewer/dist/main.min.js`` (exports ``Viewer``, ``THREE``).

    Found without importing ``meshcat`` (whose Python side pulls in zmq, tornado and IPython,
    none of which the page needs).
    """
    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        raise DlsikError("the viewer needs its optional dependency meshcat: pip install 'dlsik[viewer]'")
    path = Path(next(iter(spec.submodule_search_locations))) / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise DlsikError(f"meshcat is installed without its browser bundle ({path}); reinstall meshcat")
    return path.read_text(encoding="utf-8")


def _asset(name: str) -> str:
    return resources.files("dlsik.view").joinpath("assets", name).read_text(encoding="utf-8")


_SCRIPT_SAFE = str.maketrans({"<": "\\u003c", ">": "\\u003e", "&": "\\u0026",
                               "\u2028": "\\u2028", "\u2029": "\\u2029"})
"""Characters that JSON may hold as they are but an inline ``<script>`` may not, as JSON escapes."""

_MARKER = re.compile(r"\{(title|css|data|panels_js|viewer_js|meshcat_js)\}")
"""The template's slots: each is filled once, and filled text is never searched again."""


def to_json(value: Any) -> str:
    """``value`` as strict JSON (no NaN) that is safe to inline in an HTML ``<script>``.

    ``<``, ``>`` and ``&`` are written as ``\\u003c``, ``\\u003e`` and ``\\u0026``, so no name
    can close the script (``</script>``) or open an HTML comment (``<!--``) that swallows the
    rest of the page; U+2028 and U+2029 are escaped too, as older JavaScript parsers end a
    line at them. The escapes are JSON: ``json.loads`` reads the same value back.
    """
    return json.dumps(value, allow_nan=False, separators=(",", ":")).translate(_SCRIPT_SAFE)


def fill(template: str, parts: dict[str, str]) -> str:
    """``template`` with each ``{name}`` slot of ``parts`` replaced, in one pass.

    A slot's text is inserted as it is and never searched for other slots, so a name that
    reads ``{css}`` or a script that holds ``{data}`` stays what it is.
    """
    return _MARKER.sub(lambda m: parts[m.group(1)], template)


def page_html(robot: dict[str, Any], runs: list[dict[str, Any]], reach: dict[str, Any] | None = None) -> str:
    """The page for ``robot`` (``_scene.robot_scene``) and ``runs`` (``[{"name", "scene" | "url"}]``),
    with the reach map's voxels (``_reachmap.reach_scene``) when ``reach`` is given.

    The title is HTML-escaped text, the data escaped JSON (:func:`to_json`); the template is
    filled in one pass (:func:`fill`), whatever the names hold.
    """
    if not runs:
        raise DlsikError("the viewer page needs at least one run to show")
    parts = {
        "title": html.escape(str(robot["name"])),
        "css": _asset("viewer.css"),
        "data": to_json({"robot": robot, "runs": runs, "reach": reach}),
        "panels_js": _asset("panels.js"),
        "viewer_js": _asset("viewer.js"),
        "meshcat_js": meshcat_bundle(),
    }
    return fill(_asset("page.html"), parts)
