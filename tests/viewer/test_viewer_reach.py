"""A reach map in the viewer: the drawn voxels and colours against the map, the refusals, the CLI flag."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from reach_maps import L1, L2, PLANAR_H, planar_2r, planar_map, ur5_map

import dlsik
from dlsik import reach
from dlsik.cli import main
from dlsik.view import export_html
from dlsik.view._reachmap import MAX_VOXELS, NAN_GREY, RAMP, check_map_robot, reach_scene


@pytest.fixture(scope="module")
def arm() -> dlsik.Robot:
    return planar_2r()


@pytest.fixture(scope="module")
def pmap(arm: dlsik.Robot) -> reach.ReachMap:
    return planar_map(arm)


@pytest.fixture(scope="module")
def ur5_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return ur5_map(tmp_path_factory.mktemp("ur5") / "map.zarr")


def _xyz(scene: dict) -> np.ndarray:
    return np.asarray(scene["positions"]).reshape(-1, 3)


def test_points_are_the_annulus_voxel_centres(pmap: reach.ReachMap) -> None:
    scene = reach_scene(pmap)
    p = _xyz(scene)
    r = np.hypot(p[:, 0], p[:, 1])
    half = PLANAR_H / np.sqrt(2)  # a voxel meets the annulus when its centre is within half a diagonal
    assert np.all(p[:, 2] == 0.0)
    assert np.all((r > abs(L1 - L2) - half) & (r < L1 + L2 + half))
    X, Y = np.meshgrid(pmap.x, pmap.y, indexing="ij")
    rr = np.hypot(X, Y)
    inside = (rr > abs(L1 - L2) + 1e-4) & (rr < L1 + L2 - 1e-4)
    want = {(round(x, 5), round(y, 5)) for x, y in zip(X[inside], Y[inside], strict=True)}
    assert want <= {(x, y) for x, y in p[:, :2].tolist()}
    assert scene["shown"] == scene["reached"] == int(np.count_nonzero(pmap.reachability > 0)) == len(p)


def test_colours_follow_reachability_and_sigma_min(pmap: reach.ReachMap) -> None:
    scene = reach_scene(pmap)
    by_reach = np.asarray(scene["colour_reach"]).reshape(-1, 3)
    by_sigma = np.asarray(scene["colour_sigma"]).reshape(-1, 3)
    full = np.asarray(scene["reachability"]) == 1.0
    assert full.mean() > 0.9
    np.testing.assert_allclose(by_reach[full], np.broadcast_to(RAMP[-1], by_reach[full].shape), atol=1e-4)
    s = np.asarray(scene["sigma_min"], dtype=float)
    assert scene["sigma_max"] == pytest.approx(np.nanmax(pmap.sigma_min), rel=1e-6)
    np.testing.assert_allclose(by_sigma[np.argmax(s)], RAMP[-1], atol=1e-4)  # the best voxel: top of the ramp
    low = np.argmin(s)  # near a singular circle: sigma_min small, colour near the bottom of the ramp
    assert s[low] < 0.2 * scene["sigma_max"]
    assert np.linalg.norm(by_sigma[low] - RAMP[0]) < np.linalg.norm(by_sigma[low] - RAMP[-1])


def test_nan_sigma_min_is_grey(pmap: reach.ReachMap) -> None:
    sigma = pmap.sigma_min.copy()
    i, j, k = np.argwhere(pmap.reachability > 0)[0]
    sigma[i, j, k] = np.nan
    scene = reach_scene(dataclasses.replace(pmap, arrays={**pmap.arrays, "sigma_min": sigma}))
    assert scene["sigma_min"][0] is None
    assert scene["colour_sigma"][:3] == list(NAN_GREY)


def test_above_the_cap_the_points_are_an_even_deterministic_subset(pmap: reach.ReachMap) -> None:
    full, capped = reach_scene(pmap), reach_scene(pmap, max_voxels=50)
    assert MAX_VOXELS == 20_000 and capped["cap"] == 50
    assert capped["shown"] == 50 and capped["reached"] == full["reached"] > 50
    p, q = _xyz(full), _xyz(capped)
    assert {tuple(v) for v in q.tolist()} <= {tuple(v) for v in p.tolist()}
    assert q[0].tolist() == p[0].tolist() and q[-1].tolist() == p[-1].tolist()
    assert capped == reach_scene(pmap, max_voxels=50)
    with pytest.raises(dlsik.DlsikError, match="max_voxels: expected a positive integer, got 0"):
        reach_scene(pmap, max_voxels=0)


def test_a_map_of_another_robot_is_refused(pmap: reach.ReachMap, arm: dlsik.Robot, tmp_path: Path) -> None:
    refused = "reach: the map was computed on robot 'planar2r', not on 'ur5'"
    with pytest.raises(dlsik.DlsikError, match=refused):
        export_html(dlsik.load_robot("ur5"), tmp_path / "x.html", reach=pmap)
    renamed = dlsik.Robot.from_dh([[L1, 0.0, 0.0, 0.0], [L2, 0.0, 0.0, 0.0]], name="planar2r",
                                  joint_names=["a", "b"])
    with pytest.raises(ValueError, match=r"reach: the map of 'planar2r' has joints .* robot .* has a, b"):
        check_map_robot(renamed, pmap)
    with pytest.raises(dlsik.DlsikError, match="reach: expected a dlsik.reach.ReachMap .*, got int"):
        export_html(arm, tmp_path / "x.html", reach=3)


def test_export_inlines_the_map(pmap: reach.ReachMap, arm: dlsik.Robot, tmp_path: Path) -> None:
    text = export_html(arm, tmp_path / "map.html", reach=pmap).read_text(encoding="utf-8")
    data = json.loads(re.search(r"window\.DLSIK = (\{.*?\});</script>", text, re.S).group(1))
    assert data["reach"] == reach_scene(pmap)


def _cli(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, ["view", *args])
    return result.exit_code, result.output


def test_cli_reach_flag_exports_the_map(ur5_store: Path, tmp_path: Path) -> None:
    code, out = _cli("ur5", "--reach", str(ur5_store), "--export", str(tmp_path / "ur5.html"))
    assert code == 0, out
    text = (tmp_path / "ur5.html").read_text(encoding="utf-8")
    data = json.loads(re.search(r"window\.DLSIK = (\{.*?\});</script>", text, re.S).group(1))
    assert data["reach"] == reach_scene(reach.load(ur5_store))
    assert data["reach"]["shown"] > 0


def test_cli_refuses_the_map_of_another_robot(ur5_store: Path, tmp_path: Path) -> None:
    code, out = _cli("irb2000", "--reach", str(ur5_store), "--export", str(tmp_path / "x.html"))
    assert code == 2  # bad input
    assert "Error: reach: the map was computed on robot 'ur5', not on 'irb2000'" in out
    assert not (tmp_path / "x.html").exists()


def test_cli_refuses_a_map_beside_a_folder_of_recordings(ur5_store: Path, tmp_path: Path) -> None:
    code, out = _cli("ur5", "--recording", str(tmp_path), "--reach", str(ur5_store))
    assert code == 2
    assert "--reach shows one map beside one run: give a recording file, not a folder" in out
