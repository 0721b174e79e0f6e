"""Damaged maps: every kind of damage to a block is found by its checksums, recomputed and reported;
a damaged layout is refused; nothing is decoded that announces more than its settings imply."""

from __future__ import annotations

import json
import os
import shutil
import struct
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import zarr
from click.testing import CliRunner

import dlsik
from dlsik import reach
from dlsik.cli import main

SMALL = {"resolution": 0.3, "orientations": 6, "attempts": 3, "chunk": 3}
BLOCK = (1, 1, 1)  # a block of reached voxels near the base: every array has a chunk file there
CHUNK = "reachability/c/1/1/1"


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@pytest.fixture(scope="module")
def stored(ur5: dlsik.Robot, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, reach.ReachMap]:
    out = tmp_path_factory.mktemp("ref") / "map.zarr"
    return out, reach.compute(ur5, **SMALL, out=out)


@pytest.fixture()
def copy(stored: tuple[Path, reach.ReachMap], tmp_path: Path) -> Path:
    out = tmp_path / "map.zarr"
    shutil.copytree(stored[0], out)
    return out


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _random(p: Path) -> None:
    p.write_bytes(np.random.default_rng(5).bytes(p.stat().st_size))


def _huge_frame(p: Path) -> None:
    """A zstd frame header that announces 30 GiB of data (decoding it would allocate that)."""
    p.write_bytes(bytes.fromhex("28b52ffd") + bytes([0xE0]) + struct.pack("<Q", 30 * 2**30) + p.read_bytes()[6:])


def _alter(out: Path) -> None:
    zarr.open_group(str(out), mode="r+")["reachability"][3, 3, 3] = 0.123  # a value in BLOCK, checksum kept


DAMAGE: dict[str, Callable[[Path], None]] = {
    "missing": lambda out: (out / CHUNK).unlink(),
    "truncated": lambda out: _truncate(out / CHUNK),
    "empty": lambda out: (out / CHUNK).write_bytes(b""),
    "random": lambda out: _random(out / CHUNK),
    "huge frame": lambda out: _huge_frame(out / CHUNK),
    "altered": _alter,
    "checksum random": lambda out: _random(out / "checksums/c/1/1/1/0/0"),
    "checksum missing": lambda out: (out / "checksums/c/1/1/1/0/0").unlink(),
    "reached truncated": lambda out: _truncate(out / "reached/c/1/1/1/0"),
}


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_a_damaged_block_is_recomputed_and_reported(ur5: dlsik.Robot, stored: tuple[Path, reach.ReachMap],
                                                    copy: Path, kind: str) -> None:
    DAMAGE[kind](copy)
    m = reach.compute(ur5, **SMALL, out=copy)
    assert m.stats is not None and m.stats.blocks == 1 and m.stats.skipped == 26
    assert len(m.stats.repaired) == 1 and m.stats.repaired[0].startswith(f"block {BLOCK}: ")
    assert m.complete and m.equals(stored[1]) and reach.load(copy).equals(stored[1])


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_load_refuses_a_damaged_block(copy: Path, kind: str) -> None:
    DAMAGE[kind](copy)
    with pytest.raises(reach.MapDamagedError, match=r"has 1 damaged block\(s\) \(block \(1, 1, 1\): .*recomputes"):
        reach.load(copy)


def test_a_damaged_done_flag_only_recomputes_its_block(ur5: dlsik.Robot, stored: tuple[Path, reach.ReachMap],
                                                       copy: Path) -> None:
    _random(copy / "done/c/1/1/1")
    m = reach.compute(ur5, **SMALL, out=copy)
    assert m.stats is not None and m.stats.blocks == 1 and "done flag" in m.stats.repaired[0]
    assert m.equals(stored[1])


def test_damaged_coordinates_are_rewritten(ur5: dlsik.Robot, stored: tuple[Path, reach.ReachMap],
                                           copy: Path) -> None:
    _random(copy / "rotations/c/0/0/0")
    (copy / "x/c/0").unlink()
    m = reach.compute(ur5, **SMALL, out=copy)
    assert m.stats is not None and m.stats.blocks == 0
    assert [r.split(":")[0] for r in m.stats.repaired] == ["x", "rotations"]
    assert reach.load(copy).equals(stored[1])


def _edit_meta(path: Path, **changes: object) -> None:
    meta = json.loads(path.read_text())
    meta.update(changes)
    path.write_text(json.dumps(meta))


@pytest.mark.parametrize(("name", "change", "match"), [
    ("reachability", {"shape": [8, 8, 9]}, r"'reachability': expected shape \[8, 8, 8\], got \[8, 8, 9\]"),
    ("reachability", {"data_type": "int64"}, r"expected data_type 'float64', got 'int64'"),
    ("solutions", {"fill_value": 7}, r"'solutions': unexpected fill_value 7"),
    ("reached", {"codecs": [{"name": "bytes"}, {"name": "numcodecs.pickle"}]}, r"unexpected codecs"),
    ("done", {"chunk_grid": {"name": "regular", "configuration": {"chunk_shape": [3, 3, 3]}}},
     r"'done': expected chunk_grid"),
])
def test_a_damaged_layout_is_refused(ur5: dlsik.Robot, copy: Path, name: str, change: dict[str, object],
                                     match: str) -> None:
    _edit_meta(copy / name / "zarr.json", **change)
    with pytest.raises(reach.MapDamagedError, match=match):
        reach.compute(ur5, **SMALL, out=copy)
    with pytest.raises(reach.MapDamagedError, match=match):
        reach.load(copy)


def test_metadata_that_is_not_strict_json_is_refused(copy: Path) -> None:
    text = (copy / "x" / "zarr.json").read_text().replace('"NaN"', "NaN")
    (copy / "x" / "zarr.json").write_text(text)
    with pytest.raises(reach.MapDamagedError, match=r"map array 'x': expected JSON .*NaN is not JSON"):
        reach.load(copy)


def test_load_checks_the_size_a_map_claims_before_allocating(copy: Path) -> None:
    meta = json.loads((copy / "zarr.json").read_text())
    meta["attributes"]["dlsik_reach"]["key"]["grid"]["shape"] = [100000, 100000, 100000]
    (copy / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(dlsik.InputError, match=r"memory_limit: expected a map within 8 GiB, got .* 100000 x 100000"):
        reach.load(copy)


@pytest.mark.parametrize(("field", "value", "match"), [
    ("settings", {"orientations": 6}, r"settings stored in the map .* are damaged \(expected the fields"),
    ("format", 1, r"expected a map of format 2, got format 1"),
])
def test_load_refuses_crafted_keys(copy: Path, field: str, value: object, match: str) -> None:
    meta = json.loads((copy / "zarr.json").read_text())
    meta["attributes"]["dlsik_reach"]["key"][field] = value
    (copy / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(reach.MapDamagedError, match=match):
        reach.load(copy)


def test_cli_reports_a_damaged_block_in_one_line(copy: Path) -> None:
    _truncate(copy / CHUNK)
    os.rename(copy, copy.parent / "map.zarr.tmp")
    (copy.parent / "out").mkdir()
    os.rename(copy.parent / "map.zarr.tmp", copy.parent / "out" / "map.zarr")
    args = ["reach", "ur5", "--resolution", "0.3", "--orientations", "6", "--attempts", "3", "--chunk", "3",
            "--no-progress", "--no-figures", "--out", str(copy.parent / "out")]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("warning:")]
    assert len(lines) == 1 and "block (1, 1, 1): reachability chunk unreadable" in lines[0]
    assert "Traceback" not in res.output and "1 blocks computed, 26 already stored" in res.stdout
    repaired = json.loads((copy.parent / "out" / "summary.json").read_text())["repaired"]
    assert len(repaired) == 1 and lines[0].endswith(repaired[0])


def test_a_crafted_chunk_of_a_block_not_done_is_never_decoded(ur5: dlsik.Robot, stored: tuple[Path, reach.ReachMap],
                                                               copy: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from zarr.codecs import zstd

    (copy / "done/c/1/1/1").unlink()  # the block reads as not done
    _huge_frame(copy / CHUNK)
    crafted = (copy / CHUNK).read_bytes()
    seen: list[bytes] = []
    real = zstd.ZstdCodec._decode_sync

    def spy(self: object, chunk_bytes: object, chunk_spec: object) -> object:
        seen.append(bytes(chunk_bytes.as_numpy_array()))  # type: ignore[attr-defined]
        return real(self, chunk_bytes, chunk_spec)  # type: ignore[arg-type]

    monkeypatch.setattr(zstd.ZstdCodec, "_decode_sync", spy)
    m = reach.load(copy)
    assert not m.complete and np.all(np.isnan(m.reachability[3:6, 3:6, 3:6])) and seen
    again = reach.compute(ur5, **SMALL, out=copy)
    assert again.stats is not None and again.stats.blocks == 1 and again.equals(stored[1])
    assert crafted not in seen
