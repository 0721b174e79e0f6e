"""Recording.save and Recording.load: the same path rule, a consistent recording, and files from
anyone refused with a DlsikError that names the field, before their arrays are allocated."""

from __future__ import annotations

import dataclasses
import pickle
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from recording_files import N, edited, members, npy_bytes, small_recording, write_members

import dlsik
from dlsik.clik.recording import Recording
from dlsik.errors import InputError, NonFiniteError, ShapeError


@pytest.fixture()
def good(tmp_path: Path) -> Path:
    return small_recording().save(tmp_path / "good.npz")


def _same(a: Recording, b: Recording) -> None:
    for f in dataclasses.fields(Recording):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
        elif isinstance(x, dlsik.clik.LimitReport):
            np.testing.assert_array_equal(x.samples, y.samples)
            assert x.total == y.total
        else:
            assert x == y, f.name


# ---- the path rule (issue 21) -------------------------------------------------------------------

def test_save_and_load_agree_on_a_path_without_the_suffix(tmp_path: Path) -> None:
    rec = small_recording()
    assert rec.save(tmp_path / "x") == tmp_path / "x.npz"
    _same(Recording.load(tmp_path / "x"), rec)
    _same(Recording.load(str(tmp_path / "x")), rec)
    assert rec.save(tmp_path / "run.v2").name == "run.v2.npz"
    _same(Recording.load(tmp_path / "run.v2"), rec)


def test_a_recording_under_another_name_still_loads(good: Path, tmp_path: Path) -> None:
    other = tmp_path / "copy.bin"
    other.write_bytes(good.read_bytes())
    _same(Recording.load(other), small_recording())


def test_a_missing_file_names_both_paths_tried(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"path: cannot read a recording from '.*/nope' or '.*/nope\.npz': no such file"):
        Recording.load(tmp_path / "nope")


# ---- round trip ------------------------------------------------------------------------------------

def test_other_layouts_and_dtypes_come_back_as_float64(tmp_path: Path) -> None:
    rec = small_recording()
    odd = dataclasses.replace(rec, q=np.asfortranarray(rec.q), dq=rec.dq.astype(np.float32),
                              speed_scale=np.ones(N, dtype=np.int32))
    back = Recording.load(odd.save(tmp_path / "odd"))
    assert back.q.dtype == back.dq.dtype == back.speed_scale.dtype == np.float64
    np.testing.assert_array_equal(back.q, rec.q)
    np.testing.assert_array_equal(back.dq, rec.dq.astype(np.float32))
    assert back.q.flags.c_contiguous


def test_a_recording_without_the_optional_fields_round_trips(tmp_path: Path) -> None:
    rec = dataclasses.replace(small_recording(), pose_des=None, saturated=None, lam2_levels=None)
    back = Recording.load(rec.save(tmp_path / "lean"))
    assert back.pose_des is None and back.saturated is None and back.lam2_levels is None


def test_the_obstacles_as_they_stood_round_trip_and_rebuild_a_scene(tmp_path: Path) -> None:
    rec = small_recording()
    back = Recording.load(rec.save(tmp_path / "scene"))
    assert back.obstacle_names == ("ball", "table") and back.obstacle_kinds.dtype == np.int64
    np.testing.assert_array_equal(back.obstacle_rows, rec.obstacle_rows)
    assert back.scenes_change()
    at = back.scene_at(3)
    assert at.names == ("ball", "table")
    np.testing.assert_allclose(at.shape("ball").center, [0.43, 0.0, 0.3])
    np.testing.assert_allclose(back.scene_at(-1).shape("ball").center, [0.46, 0.0, 0.3])
    with pytest.raises(InputError, match=r"k: expected a sample index in 0\.\.6 \(or -7\.\.-1\), got 7"):
        back.scene_at(7)


def test_a_run_without_obstacles_is_written_without_their_fields(tmp_path: Path) -> None:
    rec = dataclasses.replace(small_recording(), obstacle_names=(), obstacle_kinds=None, obstacle_rows=None)
    path = rec.save(tmp_path / "plain")
    assert not any(name.startswith("obstacle") for name in members(path))
    back = Recording.load(path)
    assert back.scene_at(0) is None and not back.scenes_change()


# ---- save refuses what load would refuse (issue 22, item 12) ------------------------------------

@pytest.mark.parametrize(("change", "error", "message"), [
    ({"dt": float("nan")}, InputError, r"recording: dt: expected a positive finite sample time \[s\], got nan"),
    ({"dt": 0.0}, InputError, r"recording: dt: expected a positive finite sample time"),
    ({"gain": ("fast", 1.0)}, InputError, r"recording: gain: expected two finite numbers >= 0 \(k_p, k_o\)"),
    ({"gain": (1.0, 2.0, 3.0)}, InputError, r"recording: gain: expected two finite numbers"),
    ({"q": np.zeros((N, 3), dtype=complex)}, InputError, r"recording: q: expected real numbers, got dtype complex128"),
    ({"q": np.zeros((N - 1, 3))}, ShapeError, r"recording: q: expected shape \(N, n\) with N = 7 as in t, got \(6, 3\)"),
    ({"t": np.arange(N + 2) * 1e-3}, ShapeError, r"recording: q: expected shape \(N, n\) with N = 9 as in t, got \(7, 3\)"),
    ({"pose_des": np.zeros((N, 3, 4))}, ShapeError, r"recording: pose_des: expected shape \(N, 4, 4\) with N = 7 "),
    ({"q": [[0.0] * 3] * N}, InputError, r"recording: q: expected a numpy array, got list"),
    ({"saturated": np.zeros((N, 3))}, InputError, r"recording: saturated: expected booleans, got dtype float64"),
    ({"joint_names": ("a", "b")}, ShapeError, r"recording: joint_names: expected 3 names \(one per column of q\), got 2"),
    ({"t": np.full(N, np.nan)}, NonFiniteError, r"recording: t: expected finite times \[s\], got NaN or inf at sample 0"),
    ({"velocity_limits": np.zeros(3)}, InputError, r"recording: velocity_limits: expected speeds > 0"),
    ({"orientation_mode": "euler"}, InputError, r"recording: orientation_mode: expected one of quaternion, angle-axis"),
    ({"obstacle_names": ("ball",)}, ShapeError,
     r"recording: obstacle_names: expected 2 names \(one per column of obstacle_kinds\), got 1"),
    ({"obstacle_kinds": np.tile([0, 7], (N, 1))}, InputError,
     r"recording: obstacle_kinds: expected shape codes 0\.\.3 \(sphere, capsule, box, plane\), got \[0, 7\]"),
    ({"obstacle_rows": np.full((N, 2, 16), np.inf)}, NonFiniteError,
     r"recording: obstacle_rows: expected finite shapes \[m\], got NaN or inf"),
    ({"obstacle_rows": None}, InputError, r"recording: obstacle_kinds and obstacle_rows: expected both or neither"),
    ({"obstacle_rows": np.zeros((N, 3, 16))}, ShapeError,
     r"recording: obstacle_rows: expected shape \(N, M, 16\) with N = 7 as in t, M = 2 as in obstacle_kinds"),
])
def test_save_refuses_an_inconsistent_recording(tmp_path: Path, change: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        dataclasses.replace(small_recording(), **change).save(tmp_path / "bad")
    assert not (tmp_path / "bad.npz").exists()


# ---- load refuses crafted files (issue 22, items 11 and 12) --------------------------------------

def _refused(path: Path, message: str, error: type = InputError) -> str:
    with pytest.raises(error, match=message) as info:
        Recording.load(path)
    assert isinstance(info.value, dlsik.DlsikError)
    return str(info.value)


def test_a_single_npy_array_is_refused(tmp_path: Path) -> None:
    np.save(tmp_path / "a.npy", np.zeros(3))
    _refused(tmp_path / "a.npy", r"a\.npy' is a single \.npy array, not a \.npz archive of named arrays")


def test_an_empty_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "e.npz").write_bytes(b"")
    _refused(tmp_path / "e.npz", r"e\.npz' is empty, not a \.npz archive")


def test_a_text_file_is_refused_without_numpy_s_pickle_message(tmp_path: Path) -> None:
    (tmp_path / "notes.npz").write_text("q1 q2 q3\n0.1 0.2 0.3\n", encoding="utf-8")
    text = _refused(tmp_path / "notes.npz", r"notes\.npz' is not a \.npz archive \(a zip of \.npy arrays\)")
    assert "pickle" not in text


def test_a_list_header_is_refused(good: Path, tmp_path: Path) -> None:
    path = write_members(tmp_path / "list.npz", {**members(good), "__meta__.npy": npy_bytes(np.array("[1, 2]"))})
    _refused(path, r"list\.npz': __meta__: expected a JSON object, got a list")


def test_a_missing_array_is_refused(good: Path, tmp_path: Path) -> None:
    parts = members(good)
    del parts["q.npy"]
    _refused(write_members(tmp_path / "noq.npz", parts), r"noq\.npz': lacks the arrays q of a recording")


def test_a_missing_header_is_refused(good: Path, tmp_path: Path) -> None:
    parts = members(good)
    del parts["__meta__.npy"]
    _refused(write_members(tmp_path / "nometa.npz", parts), r"is not a dlsik recording \(no __meta__ header\)")


def test_an_unknown_array_is_refused(good: Path, tmp_path: Path) -> None:
    path = write_members(tmp_path / "extra.npz", {**members(good), "payload.npy": npy_bytes(np.zeros(3))})
    _refused(path, r"extra\.npz': unknown arrays 'payload'; a recording holds t, q, dq")


def test_a_header_that_asks_for_22_gib_is_refused_before_allocating(good: Path, tmp_path: Path) -> None:
    parts = members(good)
    parts["q.npy"] = parts["q.npy"].replace(b"(7, 3)", b"(3000000000, 1)")
    path = write_members(tmp_path / "huge.npz", parts)
    tracemalloc.start()
    try:
        _refused(path, r"member 'q\.npy': its header asks for 22\.4 GiB \(shape \(3000000000, 1\), float64\), "
                       r"but the member holds \d+ bytes")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20


def test_a_recording_larger_than_max_bytes_is_refused_before_reading(tmp_path: Path) -> None:
    big = small_recording(samples=40_000)  # 40,000 samples x 3 joints and 2 obstacles: about 20 MB as float64
    path = big.save(tmp_path / "big")
    with pytest.raises(InputError, match=r"big\.npz': the recording would take 0\.02 GiB in memory, more than "
                                         r"max_bytes = 0\.00 GiB; pass a larger max_bytes"):
        Recording.load(path, max_bytes=2**20)
    assert len(Recording.load(path)) == 40_000


def test_a_member_that_claims_more_than_deflate_can_hold_is_refused(good: Path, tmp_path: Path) -> None:
    path = tmp_path / "liar.npz"
    raw = bytearray(good.read_bytes())
    # the central directory entry of the first member: its uncompressed size (offset 24 in the entry)
    at = raw.rfind(b"PK\x01\x02")
    while raw.rfind(b"PK\x01\x02", 0, at) >= 0:
        at = raw.rfind(b"PK\x01\x02", 0, at)
    raw[at + 24:at + 28] = (2**31).to_bytes(4, "little")
    path.write_bytes(bytes(raw))
    _refused(path, r"the member claims 2\.0 GiB from .* of compressed data, more than they can hold")


def test_a_pickled_member_is_never_unpickled(good: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    class Loud:
        def __reduce__(self) -> tuple:
            return (print, ("UNPICKLED",))

    payload = np.empty(1, dtype=object)
    payload[0] = Loud()
    path = write_members(tmp_path / "pickled.npz", {**members(good), "q.npy": npy_bytes(payload)})
    _refused(path, r"member 'q\.npy': expected an array of real numbers, booleans or text, got dtype object")
    assert "UNPICKLED" not in capfd.readouterr().out
    assert pickle.loads(pickle.dumps(Loud())) is None  # the payload does print when unpickled


@pytest.mark.parametrize(("change", "error", "message"), [
    (lambda a, m: a.__setitem__("t", a["t"][:-1]), ShapeError, r"q: expected shape \(N, n\) with N = 6 as in t, got \(7, 3\)"),
    (lambda a, m: m.__setitem__("dt", "NaN"), InputError, r"dt: expected a positive finite sample time \[s\], got 'NaN'"),
    (lambda a, m: m.__setitem__("gain", ["fast", 1]), InputError, r"gain: expected two finite numbers >= 0"),
    (lambda a, m: a.__setitem__("q", a["q"].astype(complex)), InputError,
     r"member 'q\.npy': expected an array of real numbers, booleans or text, got dtype complex128"),
    (lambda a, m: a.__setitem__("q", a["q"].astype(str)), InputError, r"q: expected real numbers, got dtype <U"),
    (lambda a, m: m.__setitem__("format", 99), InputError, r"has recording format 99, expected 1"),
    (lambda a, m: m.__setitem__("code", "import os"), InputError, r"__meta__: unknown keys 'code'"),
    (lambda a, m: m.__setitem__("q", [[0.0]]), InputError, r"__meta__: q must be an array of its own"),
    (lambda a, m: m.__setitem__("position_limits", {"total": 3}), InputError,
     r"position_limits: expected a total of 7 samples \(the length of t\), got 3"),
    (lambda a, m: a.__setitem__("speed_limits.samples", -a["speed_limits.samples"] - 1), InputError,
     r"speed_limits\.samples: expected counts in 0\.\.7"),
    (lambda a, m: m.__setitem__("joint_names", ["a"]), ShapeError, r"joint_names: expected 3 names"),
    (lambda a, m: a.__setitem__("sigma_est", a["sigma_est"][:, :0]), ShapeError,
     r"sigma_est: expected at least one column \(k >= 1\), got \(7, 0\)"),
])
def test_load_refuses_an_inconsistent_file(good: Path, tmp_path: Path, change, error: type, message: str) -> None:
    _refused(edited(good, tmp_path / "bad.npz", change), message, error)


def test_a_nan_in_the_json_header_is_refused(good: Path, tmp_path: Path) -> None:
    def nan_dt(arrays: dict, meta: dict) -> None:
        meta["dt"] = float("nan")  # json.dumps writes NaN, which is not JSON

    _refused(edited(good, tmp_path / "nan.npz", nan_dt), r"__meta__: not a JSON header \(NaN is not JSON\)")


def test_a_npy_header_length_of_2_gib_is_refused_before_reading_it(good: Path, tmp_path: Path) -> None:
    liar = b"\x93NUMPY\x02\x00" + (2**31 - 1).to_bytes(4, "little") + b"{"
    path = write_members(tmp_path / "long_header.npz", {**members(good), "q.npy": liar})
    tracemalloc.start()
    try:
        _refused(path, r"member 'q\.npy': the \.npy header claims 2147483647 bytes, more than the 10000 read")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20


def test_an_empty_array_of_an_impossible_shape_is_refused(good: Path, tmp_path: Path) -> None:
    parts = members(good)
    parts["q.npy"] = parts["q.npy"].replace(b"(7, 3)", f"(0, {2**61})".encode())  # no bytes, yet no array
    path = write_members(tmp_path / "impossible.npz", parts)
    _refused(path, r"member 'q\.npy': the \.npy header gives shape \(0, 2305843009213693952\), too large for any array")
