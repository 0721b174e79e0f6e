"""Fuzz the recording files: whatever bytes a file holds, ``Recording.load`` returns a recording
that saves again, or raises from the DlsikError tree, without allocating what a header asks for.

Cases: random bytes; a valid recording with bytes flipped, cut or inserted; members whose
``.npy`` headers give huge or odd shapes and dtypes; header (``__meta__``) values of any JSON
type. A single ``.npy`` file (``dlsik view --targets``) is fuzzed the same way.

Deterministic in CI (``derandomize=True``, a fixed number of examples). ``DLSIK_FUZZ=long``
(``make fuzz``) runs many more examples with fresh random seeds.
"""

from __future__ import annotations

import io
import json
import os
import sys
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dlsik import DlsikError
from dlsik.clik._arrayfile import read_npy
from dlsik.clik.recording import Recording

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from recording_files import members, npy_bytes, small_recording, write_members  # noqa: E402

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=4000 if LONG else 80,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
PEAK_BYTES = 64 * 2**20  # no case may allocate more than this: far below what the crafted headers ask for


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return small_recording().save(tmp_path_factory.mktemp("good") / "good.npz")


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def _load_or_refuse(path: Path) -> Recording | None:
    """Load ``path`` with its peak memory bounded: a recording that saves again, or None for a DlsikError."""
    tracemalloc.start()
    try:
        rec = Recording.load(path)
    except DlsikError:
        rec = None
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < PEAK_BYTES, f"loading {path.name} took {peak / 2**20:.0f} MiB"
    if rec is not None:
        rec.save(path.with_name("again.npz"))  # what load accepts, save accepts too
    return rec


@FUZZ
@given(data=st.binary(max_size=4096))
def test_random_bytes_are_refused(workdir: Path, data: bytes) -> None:
    path = workdir / "random.npz"
    path.write_bytes(data)
    assert _load_or_refuse(path) is None


@st.composite
def mutations(draw: st.DrawFn, size: int) -> list[tuple[str, int, bytes]]:
    """A few edits of a file of ``size`` bytes: (kind, position, bytes)."""
    kinds = st.sampled_from(["flip", "cut", "insert", "truncate", "overwrite"])
    return draw(st.lists(st.tuples(kinds, st.integers(0, size - 1), st.binary(min_size=1, max_size=16)),
                         min_size=1, max_size=4))


def _mutate(raw: bytes, edits: list[tuple[str, int, bytes]]) -> bytes:
    out = bytearray(raw)
    for kind, at, data in edits:
        at = min(at, max(len(out) - 1, 0))
        if kind == "flip" and out:
            out[at] ^= data[0] or 1
        elif kind == "cut":
            del out[at:at + len(data)]
        elif kind == "insert":
            out[at:at] = data
        elif kind == "truncate":
            del out[at:]
        else:
            out[at:at + len(data)] = data
    return bytes(out)


@FUZZ
@given(data=st.data())
def test_a_damaged_recording_loads_consistently_or_is_refused(good: Path, workdir: Path, data: st.DataObject) -> None:
    raw = good.read_bytes()
    path = workdir / "damaged.npz"
    path.write_bytes(_mutate(raw, data.draw(mutations(len(raw)))))
    _load_or_refuse(path)


@FUZZ
@given(data=st.data())
def test_a_recording_stored_without_compression_and_damaged_is_handled(good: Path, workdir: Path,
                                                                       data: st.DataObject) -> None:
    import zipfile

    plain = write_members(workdir / "plain.npz", members(good), compression=zipfile.ZIP_STORED)
    raw = plain.read_bytes()
    path = workdir / "plain_damaged.npz"
    path.write_bytes(_mutate(raw, data.draw(mutations(len(raw)))))
    _load_or_refuse(path)


HUGE = st.one_of(st.integers(0, 10), st.integers(2**20, 2**40), st.integers(2**62, 2**70), st.just(-1))
DESCRS = st.sampled_from(["<f8", ">f8", "<f4", "<i8", "|b1", "<c16", "|O", "<U10", "|S4", "|V8",
                          "[('a', '<f8')]", "('<f8', (3,))", "<M8[s]", "<f2", "<u8"])


@st.composite
def npy_headers(draw: st.DrawFn) -> bytes:
    """A ``.npy`` member: a header with any shape and dtype (as text numpy's writer would give), a little data."""
    shape = tuple(draw(st.lists(HUGE, min_size=0, max_size=4)))
    descr = draw(DESCRS)
    descr_text = descr if descr.startswith(("[", "(")) else repr(descr)
    header = "{'descr': %s, 'fortran_order': %s, 'shape': %r, }" % (descr_text, draw(st.booleans()), shape)
    if draw(st.integers(0, 9)) == 0:
        header = draw(st.text(max_size=200))  # not a header at all
    text = header.encode("latin-1", "replace")
    text += b" " * (-(len(text) + 11) % 64) + b"\n"
    version = draw(st.sampled_from([(1, 0), (2, 0), (3, 0), (9, 9)]))
    length = len(text).to_bytes(2 if version[0] == 1 else 4, "little")
    return b"\x93NUMPY" + bytes(version) + length + text + draw(st.binary(max_size=256))


FIELDS = ["t", "q", "dq", "pose_des", "saturated", "position_limits.samples", "__meta__", "sigma_est"]


@FUZZ
@given(member=st.sampled_from(FIELDS), npy=npy_headers())
def test_a_member_with_any_header_is_refused_without_allocating_it(good: Path, workdir: Path, member: str,
                                                                   npy: bytes) -> None:
    path = write_members(workdir / "header.npz", {**members(good), f"{member}.npy": npy})
    _load_or_refuse(path)


JSON = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=False), st.text(max_size=20)),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=10), inner, max_size=4)),
    max_leaves=12,
)
META_KEYS = ["format", "dt", "gain", "orientation_mode", "robot_name", "joint_names", "position_limits",
             "speed_limits", "pose_des", "q", "extra"]


@FUZZ
@given(changes=st.dictionaries(st.sampled_from(META_KEYS), JSON, min_size=1, max_size=3),
       whole=st.one_of(st.none(), JSON))
def test_any_json_header_is_checked(good: Path, workdir: Path, changes: dict[str, Any], whole: Any) -> None:
    with np.load(good) as z:
        meta = json.loads(str(z["__meta__"]))
    meta.update(changes)
    text = json.dumps(meta if whole is None else whole)
    path = write_members(workdir / "meta.npz", {**members(good), "__meta__.npy": npy_bytes(np.array(text))})
    rec = _load_or_refuse(path)
    if rec is not None:
        assert rec.dt > 0 and np.isfinite(rec.dt) and len(rec.gain) == 2


@FUZZ
@given(data=st.data())
def test_a_single_npy_file_is_read_or_refused(workdir: Path, data: st.DataObject) -> None:
    buf = io.BytesIO()
    np.save(buf, np.tile(np.eye(4), (3, 1, 1)))
    raw = data.draw(st.one_of(st.just(buf.getvalue()), npy_headers(), st.binary(max_size=512)))
    path = workdir / "targets.npy"
    path.write_bytes(_mutate(raw, data.draw(mutations(len(raw)))) if raw and data.draw(st.booleans()) else raw)
    tracemalloc.start()
    try:
        array = read_npy(path, "targets", max_bytes=2**20)
        assert array.dtype.kind in "biufU"
    except DlsikError:
        pass
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < PEAK_BYTES
