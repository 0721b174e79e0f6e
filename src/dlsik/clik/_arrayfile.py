"""Reading ``.npz`` and ``.npy`` files from someone else: headers first, data only once they add up.

A file is untrusted. Before any array is allocated, the zip directory and every member's
``.npy`` header (NumPy's own header reader, which evaluates no code) are checked against each
other and against the size of the file:

- the file is a zip archive of ``NAME.npy`` members (no duplicates, stored or deflated, not
  encrypted), each lying inside the file;
- a member's declared size is at most what its compressed bytes can expand to
  (``MAX_DEFLATE_RATIO`` times them; deflate cannot do more than about 1032 times);
- its header (format 1.0 or 2.0) describes a plain array of numbers, booleans or text (no
  Python objects, no records, nothing complex; never unpickled) whose byte count, header included, is exactly the
  member's declared size.

The caller then checks the names, shapes and dtypes it expects (:attr:`NpzArchive.headers`)
and the total size it accepts, and only then reads the arrays (:meth:`NpzArchive.read`).
Every failure is an :class:`~dlsik.errors.InputError` naming the file and the member.
"""

from __future__ import annotations

import io
import math
import tokenize
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Self

import numpy as np
from numpy.lib import format as npy_format

from dlsik.errors import InputError

__all__ = ["MAX_DEFLATE_RATIO", "ArrayHeader", "NpzArchive", "read_npy"]

MAX_DEFLATE_RATIO = 1100
"""A deflated member may expand at most this many times (deflate's own limit is about 1032)."""

MAX_HEADER_BYTES = 10_000
"""The largest ``.npy`` header read (NumPy's default limit for untrusted files)."""

MAX_MEMBERS = 1000
"""An archive with more members than this is not one dlsik wrote."""

_NPY_MAGIC = b"\x93NUMPY"
_KINDS = "biufU"  # booleans, integers, floating point and text: what dlsik's files hold
_READ_ERRORS = (ValueError, OSError, EOFError, zipfile.BadZipFile, zlib.error, NotImplementedError)
_HEADER_ERRORS = (ValueError, TypeError, SyntaxError, KeyError, OverflowError, RecursionError, MemoryError,
                  tokenize.TokenError)  # what numpy's parser of the header text may raise on any text


@dataclass(frozen=True)
class ArrayHeader:
    """What a ``.npy`` header says of its array, read without reading the array.

    Attributes:
        shape: the array's shape; dtype: its element type (plain numbers, booleans or text);
        fortran: the data is in column-major order.
        nbytes: the size of its data [bytes]; offset: where the data starts [bytes].
    """

    shape: tuple[int, ...]
    dtype: np.dtype
    fortran: bool
    nbytes: int
    offset: int


def read_header(fp: IO[bytes], where: str) -> ArrayHeader:
    """The header of the ``.npy`` array at the start of ``fp`` (read up to the data), checked.

    Raises:
        InputError: no ``.npy`` magic, an unreadable or over-long header, a format other than
            1.0 and 2.0, a negative dimension, or a dtype that is not plain numbers, booleans or text.
    """
    try:
        version = npy_format.read_magic(fp)
    except _HEADER_ERRORS + _READ_ERRORS as exc:
        raise InputError(f"{where}: not a .npy array ({_reason(exc)})") from None
    readers = {(1, 0): npy_format.read_array_header_1_0, (2, 0): npy_format.read_array_header_2_0}
    if version not in readers:
        raise InputError(f"{where}: .npy format version {version[0]}.{version[1]} is not read (1.0 and 2.0 are)")
    # the header's length is checked here, before numpy reads (and allocates) that many bytes
    prefix = _read_exactly(fp, 2 if version == (1, 0) else 4, where, "the .npy header length")
    length = int.from_bytes(prefix, "little")
    if length > MAX_HEADER_BYTES:
        raise InputError(f"{where}: the .npy header claims {length} bytes, more than the {MAX_HEADER_BYTES} read")
    text = _read_exactly(fp, length, where, "the .npy header")
    try:
        shape, fortran, dtype = readers[version](io.BytesIO(prefix + text), max_header_size=MAX_HEADER_BYTES)
    except _HEADER_ERRORS + _READ_ERRORS as exc:
        raise InputError(f"{where}: the .npy header cannot be read ({_reason(exc)})") from None
    if any(d < 0 for d in shape):
        raise InputError(f"{where}: the .npy header gives a negative dimension, shape {shape}")
    if math.prod(max(int(d), 1) for d in shape) * max(dtype.itemsize, 1) >= 2**63:  # even with a zero in it
        raise InputError(f"{where}: the .npy header gives shape {shape}, too large for any array")
    if dtype.hasobject or dtype.fields is not None or dtype.subdtype is not None or dtype.kind not in _KINDS:
        raise InputError(f"{where}: expected an array of real numbers, booleans or text, got dtype {dtype}")
    return ArrayHeader(tuple(int(d) for d in shape), dtype, bool(fortran), math.prod(shape) * dtype.itemsize,
                       int(fp.tell()))


def _read_exactly(fp: IO[bytes], count: int, where: str, what: str) -> bytes:
    """``count`` bytes (a small, checked count) from ``fp``; an InputError when the file ends first."""
    try:
        data = fp.read(count)
    except _READ_ERRORS as exc:
        raise InputError(f"{where}: {what} cannot be read ({_reason(exc)})") from None
    if len(data) != count:
        raise InputError(f"{where}: the file ends inside {what} ({len(data)} of {count} bytes)")
    return data


def _reason(exc: BaseException) -> str:
    text = " ".join(str(exc).split())[:200]
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _read_data(fp: IO[bytes], header: ArrayHeader, where: str) -> np.ndarray:
    """The array of ``header`` from ``fp``, positioned at its data (read into one buffer, no copy)."""
    raw = np.empty(header.nbytes, dtype=np.uint8)
    view, done = memoryview(raw), 0
    try:
        while done < header.nbytes:
            got = fp.readinto(view[done:])  # type: ignore[attr-defined]
            if not got:
                break
            done += got
    except _READ_ERRORS as exc:
        raise InputError(f"{where}: the array data cannot be read ({_reason(exc)})") from None
    if done != header.nbytes:
        raise InputError(f"{where}: the file ends after {done} of the array's {header.nbytes} bytes")
    return raw.view(header.dtype).reshape(header.shape, order="F" if header.fortran else "C")


def read_npy(path: str | Path, where: str, *, max_bytes: int) -> np.ndarray:
    """The array saved at ``path`` with :func:`numpy.save`, read only when its header matches the file.

    Raises:
        InputError: not a ``.npy`` file, a header that does not match the file's size, an
            array larger than ``max_bytes``, or not plain numbers.
    """
    path = Path(path)
    size = path.stat().st_size
    with path.open("rb") as fp:
        if size == 0:
            raise InputError(f"{where}: {str(path)!r} is empty, not a .npy array")
        header = read_header(fp, f"{where}: {str(path)!r}")
        if header.offset + header.nbytes != size:
            raise InputError(f"{where}: {str(path)!r} has a header for {header.nbytes} bytes of data "
                             f"(shape {header.shape}, {header.dtype}), but the file holds {size - header.offset}")
        if header.nbytes > max_bytes:
            raise InputError(f"{where}: {str(path)!r} holds {_size(header.nbytes)}, more than the {_size(max_bytes)} read")
        return _read_data(fp, header, f"{where}: {str(path)!r}")


def _size(nbytes: int) -> str:
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= scale:
            return f"{nbytes / scale:.1f} {unit}"
    return f"{nbytes} bytes"


class NpzArchive:
    """An ``.npz`` file opened for reading, with every member's header checked (see the module).

    ``headers`` maps each member's name (without ``.npy``) to its :class:`ArrayHeader`;
    :meth:`read` reads one array. Use it as a context manager; it closes the file.
    """

    def __init__(self, path: str | Path, where: str) -> None:
        self.path = Path(path)
        self._where = f"{where}: {str(self.path)!r}"
        size = self.path.stat().st_size
        self._zip = self._open(size)
        try:
            self.headers = self._headers(size)
        except BaseException:
            self._zip.close()
            raise

    def _open(self, size: int) -> zipfile.ZipFile:
        with self.path.open("rb") as fp:
            start = fp.read(len(_NPY_MAGIC))
        if size == 0:
            raise InputError(f"{self._where} is empty, not a .npz archive")
        if start == _NPY_MAGIC:
            raise InputError(f"{self._where} is a single .npy array, not a .npz archive of named arrays")
        try:
            return zipfile.ZipFile(self.path)
        except _READ_ERRORS as exc:
            raise InputError(f"{self._where} is not a .npz archive (a zip of .npy arrays): {_reason(exc)}") from None

    def _headers(self, size: int) -> dict[str, ArrayHeader]:
        members = self._zip.infolist()
        if len(members) > MAX_MEMBERS:
            raise InputError(f"{self._where} has {len(members)} members, more than the {MAX_MEMBERS} read")
        headers: dict[str, ArrayHeader] = {}
        for info in members:
            key = info.filename.removesuffix(".npy")
            where = f"{self._where}, member {info.filename!r}"
            if not info.filename.endswith(".npy") or key in headers:
                raise InputError(f"{where}: expected distinct members NAME.npy, got {info.filename!r}")
            self._check_member(info, size, where)
            with self._member(info, where) as fp:
                header = read_header(fp, where)
            if header.offset + header.nbytes != info.file_size:
                raise InputError(f"{where}: its header asks for {_size(header.nbytes)} (shape {header.shape}, "
                                 f"{header.dtype}), but the member holds {_size(max(info.file_size - header.offset, 0))}")
            headers[key] = header
        return headers

    @staticmethod
    def _check_member(info: zipfile.ZipInfo, size: int, where: str) -> None:
        if info.flag_bits & 0x1:
            raise InputError(f"{where}: the member is encrypted")
        if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            raise InputError(f"{where}: compression method {info.compress_type} is not read (stored or deflated are)")
        if info.header_offset + info.compress_size > size:
            raise InputError(f"{where}: the member reaches past the end of the file (a truncated archive)")
        limit = info.compress_size if info.compress_type == zipfile.ZIP_STORED else \
            MAX_DEFLATE_RATIO * info.compress_size + 1024
        if info.file_size > limit:
            raise InputError(f"{where}: the member claims {_size(info.file_size)} from "
                             f"{_size(info.compress_size)} of compressed data, more than they can hold")

    def _member(self, info: zipfile.ZipInfo, where: str) -> IO[bytes]:
        try:
            return self._zip.open(info)
        except _READ_ERRORS as exc:
            raise InputError(f"{where}: cannot be opened ({_reason(exc)})") from None

    def read(self, key: str) -> np.ndarray:
        """The array of member ``key``, as its checked header describes it (a copy, writable)."""
        info = self._zip.getinfo(f"{key}.npy")
        where = f"{self._where}, member {info.filename!r}"
        with self._member(info, where) as fp:
            header = read_header(fp, where)
            array = _read_data(fp, header, where)
            try:
                fp.read(1)  # the end of the member: zipfile checks its CRC here
            except _READ_ERRORS as exc:
                raise InputError(f"{where}: the member is damaged ({_reason(exc)})") from None
        return array

    def close(self) -> None:
        self._zip.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
