"""A reach map in a real (headless) browser: drawn beside the arm, recoloured and hidden by its toggle."""

from __future__ import annotations

from pathlib import Path

from conftest import OpenPage, changed_fraction
from reach_maps import planar_2r, planar_map

from dlsik.view import export_html

DRAWN_SHARE = 0.01  # the map's points cover at least this share of the canvas
RECOLOURED_SHARE = 0.005  # switching reachability -> sigma_min changes at least this share


def test_the_map_is_drawn_and_its_toggle_changes_the_picture(open_page: OpenPage, tmp_path: Path) -> None:
    arm = planar_2r()
    path = export_html(arm, tmp_path / "map.html", reach=planar_map(arm))
    open_page.open(path.resolve().as_uri())
    assert open_page.page.locator("#dlsik-map-label").is_visible()
    assert "reached voxels" in open_page.page.locator("#dlsik-map-note").inner_text()
    by_reach = open_page.scene_pixels()
    assert by_reach.std() > 5.0, "the canvas is blank (one colour)"
    open_page.page.locator("#dlsik-map").select_option("off")
    off = open_page.scene_pixels()
    assert changed_fraction(by_reach, off) > DRAWN_SHARE, "hiding the map did not change the picture"
    open_page.page.locator("#dlsik-map").select_option("sigma_min")
    by_sigma = open_page.scene_pixels()
    assert changed_fraction(by_sigma, off) > DRAWN_SHARE, "the map coloured by sigma_min is not drawn"
    assert changed_fraction(by_reach, by_sigma) > RECOLOURED_SHARE, "colouring by sigma_min changed nothing"
    assert open_page.errors == []


def test_without_a_map_there_is_no_toggle(open_page: OpenPage, tmp_path: Path) -> None:
    path = export_html(planar_2r(), tmp_path / "plain.html")
    open_page.open(path.resolve().as_uri())
    assert not open_page.page.locator("#dlsik-map-label").is_visible()
    assert open_page.errors == []
