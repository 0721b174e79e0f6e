"""``dlsik view``: the 3D web viewer of a robot and its recorded runs, on localhost or as one HTML file."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from dlsik.cli import main
from dlsik.cli._robot import expanded_urdf, resolve_robot, robot_options
from dlsik.errors import DlsikError
from dlsik.model import Robot

if TYPE_CHECKING:
    from dlsik.view import ViewerHandle

__all__ = ["serve_runs", "view_command"]

_DEFAULT_PORT = 8765
_MAX_TARGET_BYTES = 2**30  # 8 million poses: far more than a page can show


def _robot(robot_name: str | None, urdf: str | None, base: str | None, tip: str | tuple[str, ...] | None,
           recording: str | None) -> Robot:
    """The robot named on the command line; with only --recording, the built-in one it was made on."""
    if robot_name is None and urdf is None and recording is not None:
        robot_name = _recorded_robot(Path(recording))
    return resolve_robot(robot_name, urdf, base, tip)


def _recorded_robot(path: Path) -> str | None:
    """The built-in robot a recording (or a folder's first one) names, or None."""
    from dlsik.clik import Recording
    from dlsik.model.registry import list_robots

    first = path if path.is_file() else next(iter(sorted(path.glob("*.npz"))), None)
    if first is None:
        return None
    name = _checked_recording(first).robot_name
    return name if name in list_robots() else None


def _checked_recording(path: Path) -> Any:
    """The Recording saved at ``path``; a file that is not one is an error about --recording."""
    from dlsik.cli._robot import OptionError
    from dlsik.clik import Recording

    try:
        return Recording.load(path)
    except DlsikError as exc:
        raise OptionError(f"--recording: {str(exc).removeprefix('path: ')}") from exc


@main.command("view")
@robot_options
@click.option("--recording", type=click.Path(exists=True), default=None, metavar="FILE.npz|DIR",
              help="A saved Recording to play, or a folder of them (a run selector).")
@click.option("--targets", type=click.Path(exists=True, dir_okay=False), default=None, metavar="FILE.npy",
              help="Target poses (4, 4) or (B, 4, 4) in a .npy file: solve IK for them and show the answers; "
                   "with several --tip, (k, 4, 4) or (B, k, 4, 4): a pose per tip, in the order of the tips.")
@click.option("--reach", "reach", type=click.Path(exists=True, file_okay=False), default=None,
              metavar="DIR/map.zarr",
              help="A reach map of this robot (from `dlsik reach`): its reached voxels drawn beside the arm, "
                   "coloured by reachability or by sigma_min (at most 20,000 points).")
@click.option("--export", "export", type=click.Path(dir_okay=False), default=None, metavar="FILE.html",
              help="Write a self-contained page (opens without a server) and exit.")
@click.option("--port", type=click.IntRange(0, 65535), default=_DEFAULT_PORT, show_default=True,
              help="Port to listen on (0: any free one).")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on (loopback by default; the viewer has no authentication).")
@click.option("--eps-band", type=float, default=None,
              help="The damping band eps: the arm's colour and the gauge show sigma_min against it "
                   "(default: the recording's own, else 0.04).")
@click.option("--obstacles", "obstacles", type=click.Path(dir_okay=False), default=None, metavar="FILE",
              help="Obstacles in the base frame (a JSON or YAML file of named shapes): drawn with the robot's "
                   "collision shapes, and the closest-point segments of their pairs.")
@click.option("--verbose", is_flag=True, default=False,
              help="Log each request the server refuses or fails (and each dropped connection) as one line on stderr.")
def view_command(robot_name: str | None, urdf: str | None, base: str | None, tip: tuple[str, ...],
                 recording: str | None, targets: str | None, reach: str | None, export: str | None, port: int,
                 host: str, eps_band: float | None, verbose: bool, obstacles: str | None = None) -> None:
    """Show ROBOT (or --urdf PATH --tip LINK) and a recorded run or IK answers in a 3D web viewer.

    With several --tip the whole kinematic tree is drawn (every branch, axes on every tip),
    and --targets holds a pose per tip.

    Starts a server on http://HOST:PORT/ and prints the URL; no display is needed: open the
    URL in a browser on this machine (or forward the port, e.g. ssh -L PORT:127.0.0.1:PORT).
    Ctrl-C stops it. With --export FILE.html, writes the page as one file and exits.
    Exit status: 0 ok; 2 bad arguments or input (a recording, a map or targets that cannot be
    read or are of another robot, an --eps-band, a port in use, a missing viewer extra); 3 an
    --export the system refuses to write.
    """
    from dlsik import view as viewer

    if export is not None:
        from dlsik.cli._paths import writable_file

        writable_file(export, "--export")  # before the scene is built
    robot = _robot(robot_name, urdf, base, tip, recording)
    from dlsik.cli._obstacles import load_obstacles

    scene = load_obstacles(obstacles)
    if urdf is not None:
        urdf = expanded_urdf(urdf)  # the viewer reads URDF (its meshes), not xacro
    if targets is not None and recording is not None:
        raise click.UsageError("give --recording or --targets, not both")
    folder = recording is not None and Path(recording).is_dir()
    if recording is not None and not folder:
        _checked_recording(Path(recording))  # before the page is built: the error names --recording
    if reach is not None and folder:
        raise click.UsageError("--reach shows one map beside one run: give a recording file, not a folder")
    # a DlsikError is bad input (exit 2; dlsik.cli names the option: "eps_band: ..." -> "--eps-band: ...")
    ik, poses = _solve(robot, targets) if targets is not None else (None, None)
    shown = {"eps_band": eps_band, "urdf": urdf, "base": base, "ik": ik, "targets": poses, "reach": reach,
             "obstacles": scene}
    if export is not None:
        if folder:
            path = viewer.export_folder(robot, recording, export, eps_band=eps_band, urdf=urdf, base=base,
                                        obstacles=scene)
        else:
            path = viewer.export_html(robot, export, recording, **shown)
        click.echo(f"wrote {path} ({path.stat().st_size / 2**20:.1f} MiB); open it in a browser, no server needed")
        return
    if folder:
        handle = viewer.view_folder(robot, recording, eps_band=eps_band, host=host, port=port, urdf=urdf, base=base,
                                    verbose=verbose, obstacles=scene)
    else:
        handle = viewer.view(robot, recording, host=host, port=port, verbose=verbose, **shown)
    _serve_until_interrupted(handle, robot.name)


def _solve(robot: Robot, targets: str) -> tuple[Any, Any]:
    """The IK answers for the target poses saved at ``targets`` (.npy), and the poses.

    A tree (several tips) takes (k, 4, 4) or (B, k, 4, 4): every tip's target, in the order of the tips.
    """
    from dlsik.clik._arrayfile import read_npy
    from dlsik.ik import solve_ik_batch
    from dlsik.validation import check_array

    k = len(robot.tips)
    try:
        poses = read_npy(targets, "targets", max_bytes=_MAX_TARGET_BYTES)
        if k > 1:
            poses = check_array(poses, "targets", [(k, 4, 4), (None, k, 4, 4)]).reshape(-1, k, 4, 4)
            return solve_ik_batch(robot, {t: poses[:, i] for i, t in enumerate(robot.tips)}), poses
        poses = check_array(poses, "targets", [(4, 4), (None, 4, 4)]).reshape(-1, 4, 4)
    except DlsikError as exc:
        raise click.BadParameter(str(exc), param_hint="--targets") from exc
    return solve_ik_batch(robot, poses), poses


def _serve_until_interrupted(handle: ViewerHandle, what: str) -> None:
    click.echo(f"dlsik viewer of {what}: {handle.url}")
    click.echo("open it in a browser on this machine (or forward the port); Ctrl-C stops the server", err=True)
    handle.wait()


def serve_runs(robot: Robot | None, folder: str | Path, *, port: int = _DEFAULT_PORT, host: str = "127.0.0.1",
               eps_band: float | None = None, base: str | None = None) -> None:
    """Serve a folder of recordings with a run selector until Ctrl-C (for ``dlsik reproduce --view``).

    ``robot=None``: the built-in robot the recordings name. Errors (no recordings, a recording
    of another robot, a port in use) are :class:`dlsik.DlsikError`: one line, exit status 2.
    """
    from dlsik.view import view_folder

    handle = view_folder(robot, folder, eps_band=eps_band, host=host, port=port, base=base)
    _serve_until_interrupted(handle, f"the runs in {folder}")
