"""Names are data: whatever a robot, joint, link or file is called, the page starts and shows it as written.

The template has slots ``{title}``, ``{css}``, ``{data}``, ``{panels_js}``, ``{viewer_js}`` and
``{meshcat_js}``; a name holding one of them, or ``<!--<script>`` (which makes an HTML parser
treat the rest of a script as an escaped comment), must neither stop the page nor change what
another slot holds.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import OpenPage

import dlsik
from dlsik.view import export_folder, export_html
from dlsik.view._page import fill, to_json

ROBOT_NAME = "<!--<script>{css}{data}</script>"
JOINTS = ("{panels_js}", "<!--<script>", "{meshcat_js}\u2028{viewer_js}&amp;")
FILE_STEM = "<!--<script>{title}{data}"


def _arm(tmp_path: Path) -> dlsik.Robot:
    """A 3-joint URDF arm named ROBOT_NAME, whose joints are JOINTS and whose tool is a link "{css}"."""
    esc = lambda s: html.escape(s, quote=True)  # noqa: E731 - XML attribute text
    joints = "".join(
        f'<joint name="{esc(j)}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.3"/><axis xyz="{"0 0 1" if i % 2 == 0 else "0 1 0"}"/>'
        f'<limit lower="-3" upper="3" velocity="2" effort="1"/></joint>'
        for i, j in enumerate(JOINTS))
    links = "".join(f'<link name="l{i}"/>' for i in range(len(JOINTS) + 1))
    text = (f'<robot name="{esc(ROBOT_NAME)}">{links}<link name="{{css}}"/>{joints}'
            f'<joint name="tool" type="fixed"><parent link="l{len(JOINTS)}"/><child link="{{css}}"/>'
            f'<origin xyz="0.1 0 0"/></joint></robot>')
    path = tmp_path / "arm.urdf"
    path.write_text(text, encoding="utf-8")
    return dlsik.Robot.from_urdf(path, tip="{css}")


def _data(page: str) -> dict:
    """The page's data, read back as JSON from its one data script."""
    found = re.findall(r"<script>window\.DLSIK = (.*?);</script>", page, flags=re.S)
    assert len(found) == 1
    return json.loads(found[0])


def test_to_json_escapes_what_an_html_script_cannot_hold() -> None:
    text = to_json({"name": "</script><!--<script>&\u2028\u2029"})
    assert not set(text) & set("<>&\u2028\u2029")
    assert json.loads(text) == {"name": "</script><!--<script>&\u2028\u2029"}


def test_the_template_is_filled_in_one_pass() -> None:
    parts = {"title": "{css}", "css": "{data}", "data": "{title}", "panels_js": "", "viewer_js": "",
             "meshcat_js": "{panels_js}"}
    page = fill("<{title}|{css}|{data}|{panels_js}{viewer_js}|{meshcat_js}>", parts)
    assert page == "<{css}|{data}|{title}||{panels_js}>"


def test_names_with_markers_reach_the_page_as_written(tmp_path: Path) -> None:
    robot = _arm(tmp_path)
    assert robot.name == ROBOT_NAME and robot.joint_names == JOINTS
    page = export_html(robot, tmp_path / "page.html").read_text(encoding="utf-8")
    assert f"<title>dlsik viewer: {html.escape(ROBOT_NAME)}</title>" in page
    data = _data(page)
    assert data["robot"]["name"] == ROBOT_NAME
    assert data["robot"]["joint_names"] == list(JOINTS)
    assert page.count("<script>") == 4 and page.count("</script>") == 4  # no name opened or closed one


@pytest.fixture()
def named_folder(tmp_path: Path) -> tuple[dlsik.Robot, Path]:
    """The arm of :func:`_arm` and a folder with one short recording of it, saved as FILE_STEM.npz."""
    robot = _arm(tmp_path)
    q0 = np.array([0.3, 0.5, -0.4])
    T = robot.fk(q0)
    # holding its start pose; a 3-joint arm: the position task, asked for (no default notice)
    rec = dlsik.track(robot, dlsik.Trajectory.line(T, T, 0.02), q0, dt=1e-3, weights=(1, 1, 1, 0, 0, 0))
    folder = tmp_path / "runs"
    folder.mkdir()
    rec.save(folder / f"{FILE_STEM}.npz")
    return robot, folder


def test_a_page_of_such_names_starts_in_the_browser_and_shows_them(open_page: OpenPage,
                                                                  named_folder: tuple[dlsik.Robot, Path],
                                                                  tmp_path: Path) -> None:
    robot, folder = named_folder
    path = export_folder(robot, folder, tmp_path / "named.html")
    open_page.open(path.resolve().as_uri())
    page = open_page.page
    assert page.title() == f"dlsik viewer: {ROBOT_NAME}"
    assert page.locator("#dlsik-title").inner_text().startswith(f"dlsik: {ROBOT_NAME} (3 joints)")
    assert page.locator("#dlsik-run option").all_inner_texts() == [FILE_STEM]
    assert page.evaluate("DLSIK.robot.joint_names") == list(JOINTS)
    assert page.evaluate("dlsikViewer.state.scene.name") == FILE_STEM
    legend = " ".join(page.locator("#dlsik-panels").all_inner_texts())
    assert "{panels_js}" in legend and "<!--<script>" in legend
    assert open_page.errors == []
