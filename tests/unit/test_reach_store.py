"""Zarr maps: what is stored, resuming an interrupted run, refusing other settings, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import zarr

import dlsik
from dlsik import reach
from dlsik.reach import engines

SMALL = {"resolution": 0.3, "orientations": 6, "attempts": 3, "chunk": 3}


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@pytest.fixture(scope="module")
def reference(ur5: dlsik.Robot) -> reach.ReachMap:
    return reach.compute(ur5, **SMALL)


def test_stored_map_has_the_arrays_axes_and_attributes(ur5: dlsik.Robot, reference: reach.ReachMap,
                                                       tmp_path: Path) -> None:
    out = tmp_path / "map.zarr"
    m = reach.compute(ur5, **SMALL, out=out)
    assert m.complete and m.equals(reference) and reach.load(out).equals(reference)
    g = zarr.open_group(str(out), mode="r")
    assert g["reachability"].shape == reference.shape and g["sigma_min"].chunks == (3, 3, 3)
    assert np.array_equal(g["x"][...], reference.x) and np.array_equal(g["z"][...], reference.z)
    meta = g.attrs["dlsik_reach"]
    assert meta["complete"] is True and meta["robot"]["name"] == ur5.name
    assert {"robot", "grid", "orientation_set", "solver", "versions"} <= set(meta)
    assert meta["solver"]["restarts"] == 2 and meta["versions"]["dlsik"] == dlsik.__version__


def test_stopped_run_resumes_only_the_missing_blocks(ur5: dlsik.Robot, reference: reach.ReachMap,
                                                     tmp_path: Path) -> None:
    out = tmp_path / "map.zarr"
    part = reach.compute(ur5, **SMALL, out=out, max_blocks=5)
    assert not part.complete and part.stats is not None and part.stats.blocks == 5
    assert np.isnan(part.reachability).any()
    rest = reach.compute(ur5, **SMALL, out=out)
    assert rest.stats is not None and rest.stats.skipped == 5 and rest.stats.blocks == 27 - 5
    assert rest.complete and rest.equals(reference)


def test_crashed_run_keeps_what_it_wrote(ur5: dlsik.Robot, reference: reach.ReachMap, tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "map.zarr"
    real = engines.solve_block
    calls = []

    def crash_on_the_fourth(*args: object, **kwargs: object) -> object:
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt  # stands for Ctrl-C or a killed process
        return real(*args, **kwargs)

    monkeypatch.setattr(engines, "solve_block", crash_on_the_fourth)
    with pytest.raises(KeyboardInterrupt):
        reach.compute(ur5, **SMALL, out=out)
    monkeypatch.setattr(engines, "solve_block", real)
    assert int(np.sum(zarr.open_group(str(out), mode="r")["done"][...])) == 3
    again = reach.compute(ur5, **SMALL, out=out)
    assert again.stats is not None and again.stats.skipped == 3 and again.equals(reference)


def test_other_settings_on_an_existing_map_are_refused(ur5: dlsik.Robot, tmp_path: Path) -> None:
    out = tmp_path / "map.zarr"
    reach.compute(ur5, **SMALL, out=out)
    with pytest.raises(reach.MapMismatchError, match=r"other settings \(settings.eps: stored 0.04, asked 0.05\)"):
        reach.compute(ur5, **SMALL, out=out, eps=0.05)
    with pytest.raises(reach.MapMismatchError, match=r"robot: stored '[0-9a-f]+', asked"):
        reach.compute(dlsik.load_robot("irb140"), **SMALL, out=out)
    assert reach.load(out).complete  # untouched


def test_a_directory_of_other_data_is_refused(ur5: dlsik.Robot, tmp_path: Path) -> None:
    out = tmp_path / "other.zarr"
    zarr.open_group(str(out), mode="w").attrs["something"] = 1
    with pytest.raises(reach.MapMismatchError, match="expected a dlsik map or a new directory"):
        reach.compute(ur5, **SMALL, out=out)
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "notes.txt").write_text("mine")
    with pytest.raises(reach.MapMismatchError, match="expected a dlsik map or a new directory"):
        reach.compute(ur5, **SMALL, out=plain)


def test_an_empty_directory_is_a_new_map(ur5: dlsik.Robot, reference: reach.ReachMap, tmp_path: Path) -> None:
    (tmp_path / "new").mkdir()
    assert reach.compute(ur5, **SMALL, out=tmp_path / "new").equals(reference)


def test_unwritable_output_is_a_refusal_of_the_system(ur5: dlsik.Robot, tmp_path: Path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(reach.MapAccessError, match="out: expected a writable directory for .*a_file/map.zarr") as info:
        reach.compute(ur5, **SMALL, out=blocker / "map.zarr")
    assert isinstance(info.value, OSError) and isinstance(info.value, dlsik.DlsikError)


@pytest.mark.parametrize("resolution", [0.0, -0.1])
def test_resolution_must_be_positive(ur5: dlsik.Robot, resolution: float) -> None:
    with pytest.raises(dlsik.InputError, match=rf"resolution: expected a number > 0.0, got {resolution}"):
        reach.compute(ur5, resolution=resolution)


def test_resolution_too_fine_for_the_memory_limit(ur5: dlsik.Robot) -> None:
    with pytest.raises(dlsik.InputError, match=r"memory limit of 8 GiB.*resolution=0.001 m: 2386 x 2386 x 2386 voxels "
                                               r"x 32 orientations would need 2.43e\+03 GiB"):
        reach.compute(ur5, resolution=0.001)


def test_bounds_that_miss_the_reach(ur5: dlsik.Robot) -> None:
    with pytest.raises(dlsik.InputError, match=r"bounds: expected a box that meets the arm's reach .* m from it"):
        reach.compute(ur5, bounds=[[5, 6], [5, 6], [5, 6]])
    with pytest.raises(dlsik.ShapeError, match=r"bounds"):
        reach.compute(ur5, bounds=[[0, 1], [0, 1]])
    with pytest.raises(dlsik.InputError, match=r"bounds: expected lower <= upper"):
        reach.compute(ur5, bounds=[[1, 0], [0, 1], [0, 1]])


def test_other_bad_settings(ur5: dlsik.Robot) -> None:
    with pytest.raises(dlsik.UnknownNameError, match="unknown task 'joint'; expected one of: pose, position, planar"):
        reach.compute(ur5, task="joint")
    with pytest.raises(dlsik.InputError, match="orientations: expected 1 for task='position'"):
        reach.compute(ur5, task="position", orientations=4)
    with pytest.raises(dlsik.InputError, match="attempts: expected an integer >= 1, got 0"):
        reach.compute(ur5, attempts=0)
    with pytest.raises(dlsik.InputError, match="eps: expected a number > 0.0"):
        reach.compute(ur5, eps=-1.0)


ONE_VOXEL = [[0.3, 0.3], [0.0, 0.0], [0.3, 0.3]]


def test_the_memory_check_counts_the_orientation_set_and_the_blocks(ur5: dlsik.Robot) -> None:
    from dlsik.ik._setup import chain_of
    from dlsik.reach.grid import make_grid

    chain = chain_of(ur5)
    want = (r"1 x 1 x 1 voxels x 1000000000 orientations would need 604 GiB "
            r"\(map 0.931, orientation set 559, blocks 44.7 GiB; .*fewer orientations")
    with pytest.raises(dlsik.InputError, match=want):
        make_grid(ONE_VOXEL, 0.1, 16, plane=None, orientations=10**9, origin=chain.origin, reach=chain.reach,
                  memory_limit=8 * 2**30, blocks_in_flight=5)


def test_a_billion_orientations_are_refused_before_anything_is_allocated(ur5: dlsik.Robot) -> None:
    import tracemalloc

    tracemalloc.start()
    try:
        with pytest.raises(dlsik.InputError, match=r"memory limit of 8 GiB.* x 1000000000 orientations would need"):
            reach.compute(ur5, bounds=ONE_VOXEL, resolution=0.1, orientations=10**9)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**26


def _strict(text: str) -> object:
    def refuse(name: str) -> object:
        raise ValueError(f"{name} in JSON")

    return json.loads(text, parse_constant=refuse)


def test_unbounded_joints_give_strict_json(tmp_path: Path) -> None:
    free = dlsik.Robot.from_dh([[1.0, 0.0, 0.0, 0.0], [0.6, 0.0, 0.0, 0.0]], name="free2r")  # no joint limits
    out = tmp_path / "map.zarr"
    m = reach.compute(free, task="position", plane=0.0, resolution=0.4, attempts=2, out=out)
    meta = _strict((out / "zarr.json").read_text())["attributes"]["dlsik_reach"]  # type: ignore[index]
    assert meta["robot"]["lower"] == [None, None] and meta["robot"]["upper"] == [None, None]
    assert m.attrs["robot"]["upper"] == [None, None] and reach.load(out).attrs["robot"]["lower"] == [None, None]
