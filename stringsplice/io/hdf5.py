"""The writer core shared by every stringsplice file: atomic creation, provenance, attribute
conversion and self-describing datasets (docs/hdf5-format.md).

Nothing here does mathematics: the engine's results come in and go out unchanged.

Every file has root attributes ``format = "stringsplice"``, ``format_version`` and ``kind``
(``"solve"``, ``"sweep"`` or ``"simulate"``), the software version, the command line and the
creation time. Each group's axes are HDF5 dimension scales, and every dataset carries
``units`` and ``long_name`` (from :mod:`.names`), so that
``xarray.open_dataset(path, engine="h5netcdf", group="snapshots")`` gives dims ``t`` and ``s``.

:func:`new_file` is the one way a file is written: to a temporary file in the target
directory, which is fsynced and then moved into place (``.atomic``): a failure or Ctrl-C
leaves no partial file, and readers of an old file keep their data. An existing file is
replaced only with ``force=True``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import io
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from .._version import __version__
from .atomic import OutputWriteError, atomic_path, deferred
from .names import INFO

FloatArray = NDArray[np.float64]

FORMAT = "stringsplice"
FORMAT_VERSION = 1
PAPER = (
    'J. A. Hanna and C. D. Santangelo, "At the end of a moving string" '
    "(the pseudosolution, eqs. fisheq and pulleq)"
)


class Sink(io.RawIOBase):
    """The temporary file as HDF5 sees it (through h5py's file-object driver), with write
    failures kept from HDF5.

    A write that fails (a full disk) is remembered and reported to HDF5 as done. Were it
    passed on, HDF5 would be left unable to close the file, and closing or merely freeing
    the h5py objects later segfaults (HDF5 2.0: H5D__flush_all_cb on a dataset already
    torn down), so the command died with exit 139. Instead the writers stop at their next
    chunk (:meth:`Output.check`), the file closes cleanly (its later writes dropped too),
    and :func:`new_file` raises :class:`OutputWriteError`; ``atomic_path`` deletes it.
    """

    def __init__(self, path: Path, target: str | os.PathLike[str]) -> None:
        super().__init__()
        self._f = open(path, "r+b", buffering=0)  # noqa: SIM115 (closed in close())
        self.target = target
        self.error: OSError | None = None

    def readable(self) -> bool:
        return True

    def writable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return True

    def seek(self, pos: int, whence: int = os.SEEK_SET) -> int:
        return self._f.seek(pos, whence)

    def tell(self) -> int:
        return self._f.tell()

    def readinto(self, buffer: Any) -> int:
        view = memoryview(buffer).cast("B")
        got = self._f.readinto(view) or 0
        view[got:] = bytes(len(view) - got)  # past the end (or a dropped write): zeros
        return len(view)

    def _write_raw(self, view: memoryview) -> None:
        done = 0
        while done < len(view):
            n = self._f.write(view[done:]) or 0
            if n == 0:  # never for a regular file; do not spin
                raise OSError(errno.EIO, os.strerror(errno.EIO))
            done += n

    def write(self, data: Any) -> int:
        view = memoryview(data).cast("B")
        start = self._f.tell()
        if self.error is None:
            try:
                self._write_raw(view)
                return len(view)
            except OSError as e:
                self.error = e
        self._f.seek(start + len(view))
        return len(view)

    def truncate(self, size: int | None = None) -> int:
        if self.error is None:
            try:
                return self._f.truncate(size)
            except OSError as e:
                self.error = e
        return self._f.tell() if size is None else size

    def flush(self) -> None:
        pass  # unbuffered; atomic_path fsyncs

    def close(self) -> None:
        if not self.closed:
            try:
                self._f.close()
            except OSError as e:
                self.error = self.error or e
        super().close()

    def check(self) -> None:
        """Raise OutputWriteError if a write has failed."""
        if self.error is not None:
            raise OutputWriteError(self.target, self.error) from self.error


@dataclass(frozen=True)
class Output:
    """An HDF5 file being written by :func:`new_file`: the h5py ``file`` and its ``sink``.
    Writers call :meth:`check` between chunks, so a full disk stops them early."""

    file: h5py.File
    sink: Sink

    def check(self) -> None:
        """Raise OutputWriteError if a write to the file has failed (see :class:`Sink`)."""
        self.sink.check()


@contextlib.contextmanager
def new_file(path: str | os.PathLike[str], force: bool, kind: str,
             attrs: Mapping[str, Any]) -> Iterator[Output]:
    """Create the file (a temporary one, moved into place if the block succeeds) with its
    provenance and ``attrs``; a write failure anywhere raises OutputWriteError."""
    # deferred: h5py objects live in this block and HDF5 calls back into Sink, so an
    # interrupt only sets the flag here and the writers raise it between chunks (raised
    # inside a Sink call, it failed HDF5's write and freeing the file later segfaulted)
    with atomic_path(path, force) as tmp, deferred():
        sink = Sink(tmp, path)
        try:
            # track_order: dense attribute storage, so long attributes (command lines) fit.
            with h5py.File(sink, "w", track_order=True) as f:
                out = Output(f, sink)
                set_attrs(f, provenance(kind, attrs.get("command_line", "")))
                set_attrs(f, {k: v for k, v in attrs.items() if k != "command_line"})
                yield out
                out.check()
        finally:
            sink.close()
        sink.check()  # the close's own writes (metadata) may have failed too


def provenance(kind: str, command_line: str) -> dict[str, Any]:
    created = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "kind": kind,
        "title": f"stringsplice {kind}",
        "source": f"stringsplice {__version__}",
        "stringsplice_version": __version__,
        "references": PAPER,
        "command_line": command_line,
        "created": created,
        "history": f"{created}: {command_line}" if command_line else created,
    }


def text_value(value: str) -> str:
    """``value`` as UTF-8 text HDF5 can hold. A name from the command line or the file
    system whose bytes are not text in the locale's encoding reaches Python with lone
    surrogates (PEP 383: b"\\xff" as "\\udcff"; under LC_ALL=C without UTF-8 mode, every
    non-ASCII byte), which h5py cannot encode. Their bytes are restored and read as UTF-8:
    a UTF-8 name ("tö") comes back as typed, a byte that is not UTF-8 as "\\xff"."""
    try:
        value.encode("utf-8")
        return value
    except UnicodeEncodeError:
        raw = value.encode("utf-8", "surrogateescape")
        return raw.decode("utf-8", "backslashreplace")


def attr_value(name: str, value: Any) -> Any:
    """An attribute value h5py stores natively and xarray reads back: no bool, no None."""
    if isinstance(value, (bool, np.bool_)):
        return np.int8(value)  # a bool attribute breaks a later to_netcdf()
    if isinstance(value, str):
        return text_value(value)
    if isinstance(value, (int, np.integer)):
        return np.int64(value)
    if isinstance(value, (float, np.floating)):
        return np.float64(value)
    raise TypeError(f"attribute {name!r}: cannot store {type(value).__name__}")


def set_attrs(obj: h5py.HLObject, attrs: Mapping[str, Any]) -> None:
    for k, v in attrs.items():
        obj.attrs[k] = attr_value(k, v)


def describe(ds: h5py.Dataset, name: str,
             table: Mapping[str, tuple[str, str]] = INFO) -> None:
    """Give ``ds`` the ``long_name`` and ``units`` of ``name`` in ``table``."""
    long_name, units = table[name]
    ds.attrs["long_name"] = long_name
    ds.attrs["units"] = units


def scale(group: h5py.Group, name: str, values: FloatArray,
          table: Mapping[str, tuple[str, str]] = INFO) -> h5py.Dataset:
    """A described dimension scale ``name`` holding ``values``."""
    ds = group.create_dataset(name, data=values)
    describe(ds, name, table)
    ds.make_scale(name)
    return ds


def variable(group: h5py.Group, name: str, scales: Sequence[h5py.Dataset],
             data: FloatArray | None = None,
             table: Mapping[str, tuple[str, str]] = INFO, **kwargs: Any) -> h5py.Dataset:
    """A described dataset ``name`` with a dimension scale attached on every axis; empty
    (float64, shaped by ``scales``) if ``data`` is None."""
    shape = tuple(len(s) for s in scales)
    if data is None:
        ds = group.create_dataset(name, shape=shape, dtype=np.float64, **kwargs)
    else:
        ds = group.create_dataset(name, data=data, **kwargs)
    describe(ds, name, table)
    # a scale on every axis (a variable with only some labelled axes makes xarray refuse)
    for i, sc in enumerate(scales):
        ds.dims[i].attach_scale(sc)
    return ds
