"""The 3D web viewer: a robot, its IK answers and its recorded runs, in a browser.

Optional: ``pip install 'dlsik[viewer]'`` (MeshCat's three.js viewer bundle). Nothing here is
imported by ``import dlsik``; :func:`dlsik.view` imports this package when called.

- :func:`view` serves the page on ``http://127.0.0.1:PORT/`` and returns a
  :class:`ViewerHandle` (``.url``, ``.close()``);
- :func:`export_html` writes the same page as one self-contained file (no server needed);
- :func:`view_folder` / :func:`export_folder` show a folder of recordings with a run selector
  (``dlsik reproduce --view`` opens DIR/recordings this way).

See docs/viewer.md for what the page shows.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path
from typing import Any

from dlsik.clik import Recording
from dlsik.errors import InputError
from dlsik.model import Robot
from dlsik.model.registry import list_robots, load_robot
from dlsik.view._check import check_eps_band
from dlsik.view._collision import check_obstacles
from dlsik.view._content import default_robot, folder_runs, robot_part, single_run
from dlsik.view._page import page_html
from dlsik.view._reachmap import MAX_VOXELS, check_map_robot, load_map, reach_scene
from dlsik.view._scene import DEFAULT_EPS_BAND
from dlsik.view._server import ViewerHandle, serve

__all__ = ["DEFAULT_EPS_BAND", "MAX_VOXELS", "ViewerHandle", "export_folder", "export_html", "view",
           "view_folder"]

_HOST = "127.0.0.1"


def _no_run(index: int) -> dict[str, Any]:
    raise IndexError(index)  # every run of a single view is in the page


def _reach_part(robot: Robot, reach: Any) -> dict[str, Any] | None:
    """The page data of the reach map ``reach`` (a ReachMap or a map.zarr path), checked against ``robot``."""
    if reach is None:
        return None
    m = load_map(reach)
    check_map_robot(robot, m)
    return reach_scene(m)


def _single_page(robot: Robot, recording: Recording | str | Path | None, ik: Any, targets: Any, q: Any,
                 eps_band: float | None, urdf: str | Path | None, base: str | None,
                 reach: Any = None, obstacles: Any = None) -> str:
    eps = check_eps_band(eps_band)
    scene = check_obstacles(obstacles)
    part = robot_part(robot, urdf, base, scene)
    runs = single_run(robot, recording=recording, ik=ik, targets=targets, q=q, eps_band=eps, obstacles=scene)
    return page_html(part, runs, _reach_part(robot, reach))


def view(robot: Robot, recording: Recording | str | Path | None = None, *, ik: Any = None, targets: Any = None,
         q: Any = None, eps_band: float | None = None, host: str = _HOST, port: int = 0,
         urdf: str | Path | None = None, base: str | None = None, reach: Any = None,
         verbose: bool = False, obstacles: Any = None) -> ViewerHandle:
    """Serve the viewer of ``robot`` and return its handle (``handle.url``; ``handle.close()``).

    Args:
        robot: the arm; drawn from its URDF meshes when ``urdf`` (default: ``robot.source``, if
            it is a URDF file) has them, else as cylinders between its joint frames.
        recording: a :class:`dlsik.Recording` or the path of a saved one, played with a time
            slider; it must have been made on this robot (same joint count and names).
        ik: a :class:`dlsik.IKResult` or :class:`dlsik.BatchIKResult`; ``targets`` (4, 4) or
            (B, 4, 4) are its target poses, coloured by success; the slider steps through the answers.
            A tree (several tips): the whole tree is drawn, every branch, with axes on every tip;
            ``targets`` is a dict tip -> (4, 4) or (B, 4, 4), or (k', 4, 4) / (B, k', 4, 4) in the
            order of the targeted tips (``ik.tips``; every tip without ``ik``).
        q: configurations (n,) or (K, n) to show when there is neither (default: "home" or the
            middle of the joint ranges).
        eps_band: the damping band eps of the inverse's schedule [same unit as sigma_min]; the
            arm's colour and the gauge show sigma_min against it. None: the recording's own
            ``eps_band`` when it records one, else ``DEFAULT_EPS_BAND`` (0.04, SigmaBand's default).
        host, port: where to listen; loopback by default; port 0 picks a free one.
        base: with a URDF: the chain's base link, as given to :meth:`dlsik.Robot.from_urdf`.
        reach: a :class:`dlsik.reach.ReachMap` or the path of a stored ``map.zarr`` of this
            robot: its reached voxels (reachability > 0) drawn as points at their centres [m],
            coloured by reachability or by the median sigma_min (a toggle on the page); at most
            ``MAX_VOXELS`` (20,000) of them, evenly thinned above that.
        verbose: log each request the server refuses or fails, and each connection error, as
            one line on stderr (never a traceback); quiet by default.
        obstacles: a :class:`dlsik.Scene` or the path of an obstacle file (JSON or YAML,
            :func:`dlsik.geometry.load_scene`): its obstacles are drawn, and the pairs with
            them get closest-point segments. The robot's collision shapes (``robot.collision``)
            are always drawn (a toggle on the page); a recording made with collision
            avoidance shows per sample its smallest distance and the closest-point segment of
            each pair whose constraint was held, in red (of the closest pair otherwise, in green).

    Raises:
        InputError: the recording or the map is of another robot, the port is in use, bad arguments.
    """
    page = _single_page(robot, recording, ik, targets, q, eps_band, urdf, base, reach, obstacles)
    return serve(page, _no_run, host, port, count=0, verbose=verbose)


def export_html(robot: Robot, path: str | Path, recording: Recording | str | Path | None = None, *, ik: Any = None,
                targets: Any = None, q: Any = None, eps_band: float | None = None,
                urdf: str | Path | None = None, base: str | None = None, reach: Any = None,
                obstacles: Any = None) -> Path:
    """Write the viewer page of :func:`view` to ``path`` as one self-contained HTML file.

    The file opens from disk (``file://``) without a server or a network. Returns the path.
    ``reach``: a reach map to draw beside the robot; ``obstacles``: a scene; as in :func:`view`.
    """
    page = _single_page(robot, recording, ik, targets, q, eps_band, urdf, base, reach, obstacles)
    return _write(path, page)


def _folder_robot(robot: Robot | None, folder: str | Path) -> Robot:
    """``robot``, or the built-in robot the folder's first recording names."""
    if robot is not None:
        return robot
    name = default_robot(folder, list_robots())
    if name is None:
        raise InputError(f"robot: the recordings in {str(folder)!r} do not name a built-in robot; "
                         f"pass the robot they were made on")
    return load_robot(name)


def view_folder(robot: Robot | None, folder: str | Path, *, eps_band: float | None = None,
                host: str = _HOST, port: int = 0, urdf: str | Path | None = None,
                base: str | None = None, verbose: bool = False, obstacles: Any = None) -> ViewerHandle:
    """Serve the recordings (``*.npz``) of ``folder`` with a run selector; each must be of ``robot``.

    ``robot=None``: the built-in robot named by the first recording. This is what
    ``dlsik reproduce --view`` opens (DIR/recordings/<scenario>__<method>.npz). A run whose
    scene cannot be built when the page asks for it is answered with status 500 and a
    one-line reason; ``verbose`` logs it (and every other refused request) on stderr.
    """
    eps = check_eps_band(eps_band)
    robot = _folder_robot(robot, folder)
    scene = check_obstacles(obstacles)
    part = robot_part(robot, urdf, base, scene)
    runs, run = folder_runs(robot, folder, eps_band=eps, inline=False, obstacles=scene)
    runs[0]["scene"] = run(0)  # the first run opens with the page
    return serve(page_html(part, runs), run, host, port, count=len(runs), verbose=verbose)


def export_folder(robot: Robot | None, folder: str | Path, path: str | Path, *,
                  eps_band: float | None = None, urdf: str | Path | None = None,
                  base: str | None = None, obstacles: Any = None) -> Path:
    """Write the recordings of ``folder`` with a run selector to one self-contained HTML file."""
    eps = check_eps_band(eps_band)
    robot = _folder_robot(robot, folder)
    scene = check_obstacles(obstacles)
    part = robot_part(robot, urdf, base, scene)
    runs, _ = folder_runs(robot, folder, eps_band=eps, inline=True, obstacles=scene)
    return _write(path, page_html(part, runs))


def _write(path: str | Path, page: str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page, encoding="utf-8")
    return path


class _CallableModule(types.ModuleType):
    """This package, callable as :func:`view`: ``dlsik.view(robot, recording=...)``."""

    def __call__(self, robot: Robot, recording: Recording | str | Path | None = None, **options: Any) -> ViewerHandle:
        return view(robot, recording, **options)


sys.modules[__name__].__class__ = _CallableModule

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
