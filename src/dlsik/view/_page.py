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
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from dlsik.errors import DlsikError

__all__ = ["meshcat_bundle", "page_html", "to_json"]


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


def to_json(value: Any) -> str:
    """``value`` as JSON safe to inline in a ``<script>`` (no NaN, no ``</``)."""
    return json.dumps(value, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")


def page_html(robot: dict[str, Any], runs: list[dict[str, Any]], reach: dict[str, Any] | None = None) -> str:
    """The page for ``robot`` (``_scene.robot_scene``) and ``runs`` (``[{"name", "scene" | "url"}]``),
    with the reach map's voxels (``_reachmap.reach_scene``) when ``reach`` is given."""
    if not runs:
        raise DlsikError("the viewer page needs at least one run to show")
    parts = {
        "{title}": html.escape(robot["name"]),
        "{css}": _asset("viewer.css"),
        "{data}": to_json({"robot": robot, "runs": runs, "reach": reach}),
        "{panels_js}": _asset("panels.js"),
        "{viewer_js}": _asset("viewer.js"),
        "{meshcat_js}": meshcat_bundle(),
    }
    text = _asset("page.html")
    for key in ("{title}", "{css}", "{data}", "{panels_js}", "{viewer_js}"):
        text = text.replace(key, parts[key])
    # last: the bundle is large and must not be searched for the other markers
    return text.replace("{meshcat_js}", parts["{meshcat_js}"])
