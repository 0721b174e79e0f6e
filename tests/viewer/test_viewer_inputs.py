"""The viewer's boundary: what it refuses (with messages that say why) and what it finds."""

from __future__ import annotations

import dataclasses
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import DlsikError, InputError
from dlsik.view import export_html, view, view_folder
from dlsik.view._meshes import resolve_mesh, urdf_visuals


def test_import_dlsik_does_not_import_the_viewer() -> None:
    code = "import sys, dlsik; print('dlsik.view' in sys.modules, 'meshcat' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_dlsik_view_is_the_callable_package(irb2000: dlsik.Robot) -> None:
    with dlsik.view(irb2000, port=0) as handle:
        assert handle.url.startswith("http://127.0.0.1:")
    assert handle.closed
    assert dlsik.view.export_html is export_html


def test_a_recording_with_other_joint_names_is_refused(irb2000: dlsik.Robot, wrist_run: dlsik.Recording) -> None:
    renamed = dataclasses.replace(wrist_run, joint_names=("a", "b", "c", "d", "e", "f"))
    with pytest.raises(InputError, match=r"recording: the recording \('irb2000'\) has joints a, b, c, d, e, f, "
                                         r"but robot 'irb2000' has q1, q2, q3, q4, q5, q6"):
        view(irb2000, renamed, port=0)


def test_a_recording_with_another_joint_count_is_refused(wrist_run: dlsik.Recording) -> None:
    panda = dlsik.load_robot("panda")
    with pytest.raises(InputError, match=r"recording: the recording \('irb2000'\) has 6 joints, "
                                         r"but robot 'panda' has 7"):
        export_html(panda, "unused.html", wrist_run)


def test_a_recording_of_another_robot_is_refused(wrist_run: dlsik.Recording) -> None:
    with pytest.raises(InputError, match=r"made on robot 'irb2000', not on 'puma560'"):
        view(dlsik.load_robot("puma560"), wrist_run, port=0)


def _first_joints(rec: dlsik.Recording, k: int) -> dlsik.Recording:
    """``rec`` as if it had been made on an arm of its first ``k`` joints (every per-joint field cut)."""
    cut = lambda r: dataclasses.replace(r, samples=r.samples[:k], max_excess=r.max_excess[:k])  # noqa: E731
    return dataclasses.replace(rec, q=rec.q[:, :k], dq=rec.dq[:, :k], velocity_limits=rec.velocity_limits[:k],
                               singular_values=rec.singular_values[:, :k], joint_names=rec.joint_names[:k],
                               position_limits=cut(rec.position_limits), speed_limits=cut(rec.speed_limits),
                               saturated=rec.saturated[:, :k], limit_conflict=rec.limit_conflict[:, :k])


def test_a_folder_with_a_foreign_recording_names_it(irb2000: dlsik.Robot, wrist_run: dlsik.Recording,
                                                    tmp_path: Path) -> None:
    wrist_run.save(tmp_path / "ok.npz")
    _first_joints(wrist_run, 5).save(tmp_path / "short.npz")
    with pytest.raises(InputError, match=r"recording short.npz: the recording \('irb2000'\) has 5 joints"):
        view_folder(irb2000, tmp_path, port=0)


def test_a_port_in_use_is_refused(irb2000: dlsik.Robot) -> None:
    busy = socket.socket()
    try:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(InputError, match=rf"port: {port} on 127.0.0.1 is in use; choose another port"):
            view(irb2000, port=port)
    finally:
        busy.close()


@pytest.mark.parametrize("port", [-1, 70000, 1.5, "80"])
def test_a_bad_port_is_refused(irb2000: dlsik.Robot, port: object) -> None:
    with pytest.raises(InputError, match=r"port: expected an integer in 0..65535"):
        view(irb2000, port=port)  # type: ignore[arg-type]


def test_a_bad_eps_band_is_refused(irb2000: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"eps_band: expected a positive finite number, got -0.1"):
        view(irb2000, eps_band=-0.1)


def test_ik_targets_must_match_the_answers(irb2000: dlsik.Robot) -> None:
    q = irb2000.random_configurations(2, seed=1)
    targets = irb2000.fk(q)
    answer = dlsik.IKResult(q=q[0], success=True, position_error=0.0, rotation_error=0.0, iterations=0,
                            restarts=0, reason="converged", elapsed=0.0)
    with pytest.raises(InputError, match=r"targets: expected 1 poses \(one per IK answer\), got 2"):
        export_html(irb2000, "unused.html", ik=answer, targets=targets)


def test_the_closed_server_frees_its_port(irb2000: dlsik.Robot) -> None:
    handle = view(irb2000, port=0)
    handle.close()
    with view(irb2000, port=handle.port) as again:
        assert again.port == handle.port


def test_the_export_loads_nothing_from_outside(irb2000: dlsik.Robot, wrist_run: dlsik.Recording,
                                               tmp_path: Path) -> None:
    text = export_html(irb2000, tmp_path / "run.html", wrist_run).read_text(encoding="utf-8")
    assert "<script src" not in text and "<link rel=\"stylesheet\"" not in text
    assert text.count("<script>") == 4  # the bundle, the data, the panels, the viewer: all inline


def test_urdf_meshes_are_found_through_package_uris(mesh_urdf: Path) -> None:
    robot = dlsik.Robot.from_urdf(mesh_urdf, tip="tool")
    visuals, missing = urdf_visuals(mesh_urdf, robot.joint_names)
    placed = {(v["link"], v["shape"], v["frame"]) for v in visuals}
    assert placed == {("base", "mesh", 0), ("link_1", "mesh", 1), ("tool", "box", 2)}
    assert missing == ["link_2"]
    tool = next(v for v in visuals if v["link"] == "tool")
    offset = np.array(tool["offset"]).reshape(4, 4).T  # column-major
    np.testing.assert_allclose(offset[:3, 3], [0.4, 0.0, 0.05])
    assert resolve_mesh("package://demo_pkg/meshes/cube.stl", mesh_urdf.parent) == mesh_urdf.parents[1] / "meshes" / "cube.stl"


def test_urdf_of_another_chain_gives_no_meshes(mesh_urdf: Path) -> None:
    assert urdf_visuals(mesh_urdf, ("q1", "q2")) == ([], ["*"])


def test_a_missing_meshcat_bundle_says_how_to_install(monkeypatch: pytest.MonkeyPatch, irb2000: dlsik.Robot) -> None:
    import importlib.util

    from dlsik.view import _page

    _page.meshcat_bundle.cache_clear()
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "meshcat" else real(name, *a))
    try:
        with pytest.raises(DlsikError, match=r"pip install 'dlsik\[viewer\]'"):
            export_html(irb2000, "unused.html")
    finally:
        monkeypatch.undo()
        _page.meshcat_bundle.cache_clear()


_VISUAL_ARM = """<robot name="r"><link name="base"><visual>{visual}</visual></link><link name="l1"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"""


@pytest.mark.parametrize(("visual", "message"), [
    ('<geometry><cylinder radius="abc" length="1"/></geometry>',
     r"urdf: <cylinder> of link 'base' \(line 1\): radius: expected one number, finite and within \[0, 1e\+06\], got 'abc'"),
    ('<origin xyz="nan 0 0"/><geometry><sphere radius="0.1"/></geometry>',
     r"urdf: <origin> of link 'base' \(line 1\): xyz: expected 3 numbers, finite and within \[-1e\+06, 1e\+06\], got 'nan 0 0'"),
    ('<origin rpy="0 0 inf"/><geometry><box size="1 1 1"/></geometry>', r"<origin> of link 'base' .*: rpy: expected 3 numbers"),
    ('<geometry><box size="1 2"/></geometry>', r"<box> of link 'base' .*: size: expected 3 numbers"),
    ('<geometry><sphere radius="-1"/></geometry>', r"<sphere> of link 'base' .*: radius: expected one number"),
    ('<geometry><mesh filename="m.stl" scale="1 x 1"/></geometry>', r"<mesh> of link 'base' .*: scale: expected 3 numbers"),
])
def test_bad_urdf_visual_values_are_a_urdf_error(tmp_path: Path, visual: str, message: str) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(_VISUAL_ARM.format(visual=visual), encoding="utf-8")
    (tmp_path / "m.stl").write_bytes(b"m".ljust(80) + bytes(4))
    robot = dlsik.Robot.from_urdf(path, tip="l1")
    with pytest.raises(dlsik.errors.UrdfError, match=message):
        export_html(robot, tmp_path / "page.html")


def test_bad_urdf_visual_values_exit_2_on_the_command_line(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from dlsik.cli import main

    path = tmp_path / "arm.urdf"
    path.write_text(_VISUAL_ARM.format(visual='<geometry><cylinder radius="abc" length="1"/></geometry>'),
                    encoding="utf-8")
    result = CliRunner().invoke(main, ["view", "--urdf", str(path), "--tip", "l1", "--export", str(tmp_path / "p.html")])
    assert result.exit_code == 2, result.output
    assert "radius: expected one number" in result.output and "internal error" not in result.output
