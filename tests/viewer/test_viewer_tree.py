"""The viewer of a kinematic tree (several tips): every branch drawn, every tip's target shown.

The scene data first (the frames and how they connect are the tree's own kinematics), then the
page in the real headless Chromium: every link of both arms is placed between its frames, the
right arm's links cover pixels of their own, and the targets of both tips are drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import OpenPage

import dlsik
from dlsik.errors import InputError, UnknownNameError
from dlsik.view import export_html
from dlsik.view._content import robot_part, single_run

DUAL = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
TIPS = ("left_panda_hand_tcp", "right_panda_hand_tcp")


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=TIPS)


@pytest.fixture(scope="module")
def solved(tree: dlsik.Robot) -> tuple[object, np.ndarray]:
    T = tree.fk(tree.random_configurations(3, seed=4))
    return dlsik.solve_ik_batch(tree, {TIPS[0]: T[:, 0], TIPS[1]: T[:, 1]}), T


def _matrices(flat: list[list[float]]) -> np.ndarray:
    return np.swapaxes(np.array(flat, dtype=float).reshape(-1, 4, 4), 1, 2)


def test_the_frames_are_the_tree_s_and_hang_from_their_parent_joints(tree: dlsik.Robot) -> None:
    part = robot_part(tree, None, None)
    n = tree.dof
    assert part["tips"] == list(TIPS) and part["tip_frames"] == [n + 1, n + 2]
    assert len(part["parents"]) == n + 2
    right_first = tree.joint_names.index("right_panda_joint1")
    assert part["parents"][right_first] == 2  # the right arm's first joint hangs from torso_pitch (frame 2)
    q = tree.random_configurations(1, seed=2)[0]
    scene = single_run(tree, recording=None, ik=None, targets=None, q=q, eps_band=None)[0]["scene"]
    frames = _matrices(scene["frames"][0])
    np.testing.assert_allclose(frames[1:], tree.frames(q), atol=1e-5)
    np.testing.assert_allclose(frames[part["tip_frames"]], tree.fk(q), atol=1e-5)
    for t, path in enumerate(scene["signals"]["tips"]):
        np.testing.assert_allclose(path[0], tree.fk(q)[t, :3, 3], atol=1e-5)


def test_every_tip_s_target_is_drawn_with_its_tip_name(tree: dlsik.Robot, solved: tuple[object, np.ndarray]) -> None:
    res, T = solved
    scene = single_run(tree, recording=None, ik=res, targets={TIPS[0]: T[:, 0], TIPS[1]: T[:, 1]},
                       q=None, eps_band=None)[0]["scene"]
    assert [d["tip"] for d in scene["targets"]] == list(TIPS) * 3
    np.testing.assert_allclose(_matrices([d["pose"] for d in scene["targets"]]), T.reshape(-1, 4, 4), atol=1e-6)
    assert all(d["success"] for d in scene["targets"])


def test_targets_for_a_name_that_is_not_a_tip_are_refused(tree: dlsik.Robot,
                                                          solved: tuple[object, np.ndarray]) -> None:
    res, T = solved
    with pytest.raises(UnknownNameError, match=r"targets: .* got 'elbow'; tips of dual_panda: left_panda_hand_tcp, "
                                               r"right_panda_hand_tcp"):
        single_run(tree, recording=None, ik=res, targets={TIPS[0]: T[:, 0], "elbow": T[:, 1]}, q=None, eps_band=None)
    with pytest.raises(InputError, match=r"targets: expected shape \(2, 4, 4\) or \(\*, 2, 4, 4\), got \(3, 4, 4\)"):
        single_run(tree, recording=None, ik=res, targets=T[:, 0], q=None, eps_band=None)


def test_the_page_draws_every_branch_and_both_targets(open_page: OpenPage, tree: dlsik.Robot,
                                                      solved: tuple[object, np.ndarray], tmp_path: Path) -> None:
    res, T = solved
    path = export_html(tree, tmp_path / "tree.html", ik=res, targets={TIPS[0]: T[:, 0], TIPS[1]: T[:, 1]})
    open_page.open(path.resolve().as_uri())
    page = open_page.page
    assert page.evaluate("dlsikViewer.links.length") == tree.dof + 2
    assert page.evaluate("dlsikViewer.tipFrames") == [tree.dof + 1, tree.dof + 2]
    # every link spans its frame and its parent's (the tree's connections, not the frame order)
    ends = page.evaluate("""dlsikViewer.links.map(function (m, i) {
        const a = dlsikViewer.state.scene.frames[0][dlsikViewer.parents[i]], b = dlsikViewer.state.scene.frames[0][i + 1];
        const mid = [(a[12] + b[12]) / 2, (a[13] + b[13]) / 2, (a[14] + b[14]) / 2];
        const len = Math.hypot(b[12] - a[12], b[13] - a[13], b[14] - a[14]);
        return [m.position.x - mid[0], m.position.y - mid[1], m.position.z - mid[2], m.visible,
                Math.abs(m.scale.y - len), len];
    })""")
    drawn_links = [e for e in ends if e[5] > 1e-6]  # a zero-length link (coincident frames) is not drawn
    F = np.vstack([tree.base[None], tree.frames(res.q[0])])[:, :3, 3]  # type: ignore[attr-defined]
    parents = robot_part(tree, None, None)["parents"]
    spans = [np.linalg.norm(F[f + 1] - F[parents[f]]) for f in range(len(parents))]
    assert len(drawn_links) == sum(d > 1e-6 for d in spans) >= 12  # the torso's and both arms' links
    for dx, dy, dz, visible, stretch, _ in drawn_links:
        assert visible and stretch < 1e-6 and abs(dx) + abs(dy) + abs(dz) < 1e-5
    # the targets: a ball and axes per tip per solution
    assert page.evaluate("dlsikViewer.state.targets.children.length") == 2 * 2 * T.shape[0]
    drawn = open_page.scene_pixels()
    right = [i for i, name in enumerate(tree.joint_names) if name.startswith("right")] + [tree.dof + 1]
    page.evaluate(f"{right}.forEach(function (i) {{ dlsikViewer.links[i].visible = false; }}); "
                  "dlsikViewer.viewer.set_dirty()")
    without_right = open_page.scene_pixels()
    # the arm's links are thin sticks (about 0.2 % of the page once the camera frames the whole
    # robot); rendering is deterministic, so an arm that is not drawn changes no pixel at all
    assert np.mean(np.abs(drawn - without_right).max(axis=2) > 24) > 0.0005, "the right arm is not drawn"
    assert "tips left_panda_hand_tcp, right_panda_hand_tcp" in page.locator("#dlsik-title").inner_text()
    assert open_page.errors == []


def test_cli_view_exports_a_tree_with_a_target_per_tip(tree: dlsik.Robot, tmp_path: Path) -> None:
    from dlsik.cli import main

    T = tree.fk(tree.random_configurations(2, seed=5))
    np.save(tmp_path / "targets.npy", T)
    args = ["view", "--urdf", str(DUAL), "--tip", TIPS[0], "--tip", TIPS[1], "--targets", str(tmp_path / "targets.npy"),
            "--export", str(tmp_path / "tree.html")]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "tree.html").stat().st_size > 0
    np.save(tmp_path / "bad.npy", T[0, 0])  # one pose: a tree takes one per tip
    args[args.index("--targets") + 1] = str(tmp_path / "bad.npy")
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2 and "--targets" in result.output and "(2, 4, 4)" in result.output


def test_a_reach_map_of_a_tree_is_shown_beside_it(tree: dlsik.Robot, tmp_path: Path) -> None:
    from dlsik.reach import compute
    from dlsik.view._reachmap import reach_scene

    m = compute(tree, resolution=0.3, bounds=np.array([[0.3, 1.2], [0.3, 1.2], [0.4, 1.0]]), task="position",
                attempts=1, hold=TIPS[1])
    page = export_html(tree, tmp_path / "map.html", reach=m).read_text(encoding="utf-8")
    shown = reach_scene(m)
    assert m.solutions.sum() > 0 and f'"reached":{shown["reached"]},' in page and f'"shown":{shown["shown"]}' in page
