"""Self-describing HDF5 files for solves and sweeps, written atomically (docs/hdf5-format.md).

Nothing here does mathematics: the engine's results come in and go out unchanged.

Every file has root attributes ``format = "stringsplice"``, ``format_version`` and ``kind``
(``"solve"`` or ``"sweep"``), the parameters and solved constants, the software version, the
command line and the creation time. Each group's axes are HDF5 dimension scales, and every
dataset carries ``units`` and ``long_name``, so that
``xarray.open_dataset(path, engine="h5netcdf", group="snapshots")`` gives dims ``t`` and ``s``.

Writing goes to a temporary file in the target directory, which is fsynced and then moved
into place with ``os.replace``: a failure or Ctrl-C leaves no partial file, and readers of an
old file keep their data. An existing file is replaced only with ``force=True``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import io
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from . import __version__

# re-exported: the output-path helpers live in the light module .atomic
from .atomic import OutputPathError as OutputPathError
from .atomic import OutputWriteError as OutputWriteError
from .atomic import atomic_path as atomic_path
from .atomic import check_interrupted
from .atomic import check_output_dir as check_output_dir
from .atomic import check_output_path as check_output_path
from .errors import StringspliceError
from .pseudosolution import Pseudosolution
from .quantities import INFO
from .splice import Splice

FloatArray = NDArray[np.float64]

FORMAT = "stringsplice"
FORMAT_VERSION = 1
KINDS = ("solve", "sweep")
PAPER = (
    'J. A. Hanna and C. D. Santangelo, "At the end of a moving string" '
    "(the pseudosolution, eqs. fisheq and pulleq)"
)
#: The solved constants stored as root attributes of every solve file, in this order.
SPLICE_NAMES = ("kink", "c", "d2", "phi_e", "phi_b", "E", "phase_shift",
                "accel_prefactor", "half_window")
#: The columns of a sweep, besides ``kink``.
SWEEP_COLUMNS = ("c", "d2", "phi_e", "E")
#: Points of the dense splice-point trajectory (about; the frame times are always included).
TRAJECTORY_POINTS = 1001
#: (t, s) values computed and written per block, so that memory stays bounded.
BLOCK_VALUES = 1 << 20
#: HDF5 chunk length of the sweep's columns.
SWEEP_CHUNK = 1 << 16



class NotAStringspliceFile(StringspliceError, ValueError):
    """An input that is not HDF5, or an HDF5 file that stringsplice did not write."""


class MalformedFile(NotAStringspliceFile):
    """A file tagged ``format = "stringsplice"`` that lacks a group, dataset or attribute
    its kind needs (a hand-made or damaged file)."""


class _Required(dict):  # type: ignore[type-arg]
    """A dict whose missing keys are reported as a malformed file, not a KeyError.
    ``get`` and ``in`` behave as for any dict."""

    def __init__(self, data: Mapping[str, Any], path: Path, what: str) -> None:
        super().__init__(data)
        self._path = path
        self._what = what  # "root attribute", "group", "dataset 'snapshots/"

    def __missing__(self, key: str) -> Any:
        name = f"{self._what}{key}'" if self._what.endswith("/") else f"{self._what} {key!r}"
        raise MalformedFile(f"malformed stringsplice file {str(self._path)!r}: missing {name}")


class _Sink(io.RawIOBase):
    """The temporary file as HDF5 sees it (through h5py's file-object driver), with write
    failures kept from HDF5.

    A write that fails (a full disk) is remembered and reported to HDF5 as done. Were it
    passed on, HDF5 would be left unable to close the file, and closing or merely freeing
    the h5py objects later segfaults (HDF5 2.0: H5D__flush_all_cb on a dataset already
    torn down), so the command died with exit 139. Instead the writers stop at their next
    chunk (:func:`_check_written`), the file closes cleanly (its later writes dropped too),
    and :func:`_new_file` raises :class:`OutputWriteError`; ``atomic_path`` deletes it.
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


def _check_written(f: h5py.File) -> None:
    """Stop a chunked write as soon as a write to ``f`` has failed (see :class:`_Sink`)."""
    sink = _SINKS.get(id(f))
    if sink is not None:
        sink.check()


#: The open files' sinks, by id of the h5py.File (only during _new_file's block).
_SINKS: dict[int, _Sink] = {}


@contextlib.contextmanager
def _new_file(path: str | os.PathLike[str], force: bool, kind: str,
              attrs: Mapping[str, Any]) -> Iterator[h5py.File]:
    """Create the file (a temporary one, moved into place if the block succeeds) with its
    provenance and ``attrs``; a write failure anywhere raises OutputWriteError."""
    with atomic_path(path, force) as tmp:
        sink = _Sink(tmp, path)
        try:
            # track_order: dense attribute storage, so long attributes (command lines) fit.
            with h5py.File(sink, "w", track_order=True) as f:
                _SINKS[id(f)] = sink
                try:
                    _set_attrs(f, _provenance(kind, attrs.get("command_line", "")))
                    _set_attrs(f, {k: v for k, v in attrs.items() if k != "command_line"})
                    yield f
                    _check_written(f)
                finally:
                    del _SINKS[id(f)]
        finally:
            sink.close()
        sink.check()  # the close's own writes (metadata) may have failed too


def _provenance(kind: str, command_line: str) -> dict[str, Any]:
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


def _attr_value(name: str, value: Any) -> Any:
    """An attribute value h5py stores natively and xarray reads back: no bool, no None."""
    if isinstance(value, (bool, np.bool_)):
        return np.int8(value)  # a bool attribute breaks a later to_netcdf()
    if isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)):
        return np.int64(value)
    if isinstance(value, (float, np.floating)):
        return np.float64(value)
    raise TypeError(f"attribute {name!r}: cannot store {type(value).__name__}")


def _set_attrs(obj: h5py.HLObject, attrs: Mapping[str, Any]) -> None:
    for k, v in attrs.items():
        obj.attrs[k] = _attr_value(k, v)


def _describe(ds: h5py.Dataset, name: str) -> None:
    long_name, units = INFO[name]
    ds.attrs["long_name"] = long_name
    ds.attrs["units"] = units


def _scale(group: h5py.Group, name: str, values: FloatArray) -> h5py.Dataset:
    ds = group.create_dataset(name, data=values)
    _describe(ds, name)
    ds.make_scale(name)
    return ds


def _variable(group: h5py.Group, name: str, scales: Sequence[h5py.Dataset],
              data: FloatArray | None = None, **kwargs: Any) -> h5py.Dataset:
    shape = tuple(len(s) for s in scales)
    if data is None:
        ds = group.create_dataset(name, shape=shape, dtype=np.float64, **kwargs)
    else:
        ds = group.create_dataset(name, data=data, **kwargs)
    _describe(ds, name)
    # a scale on every axis (a variable with only some labelled axes makes xarray refuse)
    for i, sc in enumerate(scales):
        ds.dims[i].attach_scale(sc)
    return ds


# ---------------------------------------------------------------------------- solve files


def splice_attrs(splice: Splice, digits: int | None = None) -> dict[str, Any]:
    """Root attributes for one kink's constants: float64 values, and, for a high-precision
    splice, each value also as a decimal string ``<name>_decimal`` of ``digits`` digits."""
    flt = splice.as_float()
    out: dict[str, Any] = {n: float(getattr(flt, n)) for n in SPLICE_NAMES}
    p = splice.params
    out.update(mu=p.mu, mu_tilde=p.mu_tilde, length=p.length, precision=splice.precision)
    if splice.precision == "high":
        import mpmath

        n = 40 if digits is None else digits
        out["digits"] = n
        for name in SPLICE_NAMES:
            out[f"{name}_decimal"] = mpmath.nstr(getattr(splice, name), n, strip_zeros=False)
    return out


def trajectory_times(frame_times: FloatArray, half_window: float,
                     points: int = TRAJECTORY_POINTS) -> FloatArray:
    """About ``points`` instants over [-T, T] that contain every frame time exactly, so a
    plot can mark the splice point of each snapshot on the trajectory."""
    knots = np.unique(np.concatenate([[-half_window, half_window], frame_times]))
    if knots.size < 2:
        return knots
    per = max(1, int(np.ceil((points - 1) / (knots.size - 1))))
    pieces = [np.linspace(a, b, per + 1)[:-1] for a, b in zip(knots[:-1], knots[1:], strict=True)]
    return np.concatenate([*pieces, knots[-1:]])


def write_solve(
    path: str | os.PathLike[str],
    ps: Pseudosolution,
    *,
    t: FloatArray,
    s: FloatArray,
    names: Sequence[str],
    splice_trajectory: bool = True,
    splice: Splice | None = None,
    digits: int | None = None,
    attrs: Mapping[str, Any] | None = None,
    force: bool = False,
) -> Path:
    """Compute ``ps``'s fields ``names`` on the grid t x s and write them, with the splice
    trajectory, to ``path`` (layout in docs/hdf5-format.md). Returns the path.

    The fields are computed a block of frames at a time (at most about ``BLOCK_VALUES``
    values), so memory does not grow with ``frames``. ``splice`` (default ``ps.splice``) may
    be the high-precision solve whose decimal strings are stored too.
    """
    t = np.asarray(t, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    sp = ps.splice if splice is None else splice
    root: dict[str, Any] = {
        **splice_attrs(sp, digits),
        "scene": ps.scene.name, "scene_vx": ps.scene.vx, "scene_vy": ps.scene.vy,
        "frames": int(t.size), "points": int(s.size),
        "fields": ",".join([*names, *(["splice"] if splice_trajectory else [])]),
        **(attrs or {}),
    }
    with _new_file(path, force, "solve", root) as f:
        f.attrs["title"] = (f"stringsplice pseudosolution, kink {float(sp.kink)!r}, "
                            f"scene {ps.scene.name}")
        if names:
            g = f.create_group("snapshots")
            g.attrs["description"] = "the string at evenly spaced instants over [-T, T]"
            ts, ss = _scale(g, "t", t), _scale(g, "s", s)
            _variable(g, "s_m", [ts], ps.splice_point(t))
            # chunk by frame (a plot reads one frame cheaply); gzip+shuffle saves ~20%
            opts: dict[str, Any] = {"chunks": (1, s.size), "compression": "gzip",
                                    "compression_opts": 4, "shuffle": True}
            dsets = {n: _variable(g, n, [ts, ss], **opts) for n in names}
            step = max(1, BLOCK_VALUES // max(1, s.size))
            for i in range(0, t.size, step):
                check_interrupted()  # one lost in h5py's callbacks stops here
                _check_written(f)  # a full disk stops here, not after every frame
                block = ps.fields(s, t[i:i + step], names)
                for n in names:
                    dsets[n][i:i + step] = block.values[n]
        if splice_trajectory:
            g = f.create_group("splice")
            g.attrs["description"] = "the splice point's trajectory, densely sampled over [-T, T]"
            tt = trajectory_times(t, ps.half_window)
            sm, x, y = ps.splice_trajectory(tt)
            ts = _scale(g, "t", tt)
            for n, v in (("s_m", sm), ("x", x), ("y", y)):
                ds = _variable(g, n, [ts], v)
                if n != "s_m":
                    ds.attrs["long_name"] = f"splice-point {INFO[n][0]}"
    return Path(path)


# ---------------------------------------------------------------------------- sweep files


class SweepWriter:
    """Write a sweep of ``num`` kinks a chunk at a time::

        with SweepWriter(path, num, attrs) as w:
            w.write(start, splice_chunk)   # kinks start, start+1, ...

    Group ``sweep``: ``kink`` (the dimension scale) and one dataset per column of
    SWEEP_COLUMNS. The file appears at ``path`` only when the block ends without error.
    """

    def __init__(self, path: str | os.PathLike[str], num: int,
                 attrs: Mapping[str, Any], force: bool = False) -> None:
        self._cm = _new_file(path, force, "sweep", attrs)
        self._num = int(num)
        self.path = Path(path)
        self._cols: dict[str, h5py.Dataset] = {}
        self._file: h5py.File | None = None

    def __enter__(self) -> SweepWriter:
        f = self._file = self._cm.__enter__()
        try:
            g = f.create_group("sweep")
            g.attrs["description"] = "the solved constants against kink"
            # chunked: the file grows as chunks are written, nothing is reserved up front
            opts: dict[str, Any] = {"chunks": (min(self._num, SWEEP_CHUNK),)}
            ks = g.create_dataset("kink", shape=(self._num,), dtype=np.float64, **opts)
            _describe(ks, "kink")
            ks.make_scale("kink")
            self._cols = {"kink": ks,
                          **{n: _variable(g, n, [ks], **opts) for n in SWEEP_COLUMNS}}
        except BaseException as e:
            self._cm.__exit__(type(e), e, e.__traceback__)
            raise
        return self

    def write(self, start: int, splice: Splice) -> None:
        check_interrupted()  # one lost in h5py's callbacks stops here
        if self._file is not None:
            _check_written(self._file)  # a full disk stops the sweep at the next chunk
        flt = splice.as_float()
        stop = start + int(np.size(flt.kink))
        for n in ("kink", *SWEEP_COLUMNS):
            self._cols[n][start:stop] = getattr(flt, n)

    def __exit__(self, *exc: Any) -> bool | None:
        return self._cm.__exit__(*exc)


# ---------------------------------------------------------------------------- reading


@dataclass
class Contents:
    """What a stringsplice file holds, read whole: root ``attrs``, and per group its
    datasets (``groups[g][name]``, numpy arrays) and their attributes (``info[g][name]``)."""

    path: Path
    kind: str
    attrs: dict[str, Any]
    groups: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    info: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)

    def __contains__(self, group: str) -> bool:
        return group in self.groups


def _plain(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def read(path: str | os.PathLike[str]) -> Contents:
    """Read a file stringsplice wrote. Raises FileNotFoundError if it is missing, and
    :class:`NotAStringspliceFile` if it is not HDF5, is damaged (truncated) or stringsplice
    did not write it. A group, dataset or root attribute looked up in the result but
    missing from the file raises :class:`MalformedFile` naming it."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{str(p)!r} does not exist")
    if p.is_dir() or not h5py.is_hdf5(p):
        raise NotAStringspliceFile(f"{str(p)!r} is not an HDF5 file")
    try:
        return _read(p)
    except (OSError, RuntimeError) as e:  # h5py's errors for a truncated or damaged file
        why = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise NotAStringspliceFile(f"{str(p)!r} is a damaged HDF5 file ({why})") from None


def _read(p: Path) -> Contents:
    with h5py.File(p, "r") as f:
        attrs = {k: _plain(v) for k, v in f.attrs.items()}
        if attrs.get("format") != FORMAT:
            raise NotAStringspliceFile(
                f"{str(p)!r} is an HDF5 file that stringsplice did not write "
                "(no format = 'stringsplice' attribute)"
            )
        kind = attrs.get("kind")
        version = attrs.get("format_version")
        if not isinstance(kind, str) or not kind:  # other kinds may come from newer commands
            raise NotAStringspliceFile(f"{str(p)!r} has no valid 'kind' attribute")
        if not isinstance(version, int) or version > FORMAT_VERSION:
            raise NotAStringspliceFile(
                f"{str(p)!r} has format_version {version!r}; this stringsplice reads "
                f"up to {FORMAT_VERSION}"
            )
        out = Contents(path=p, kind=str(kind), attrs=_Required(attrs, p, "root attribute"),
                       groups=_Required({}, p, "group"), info=_Required({}, p, "group"))
        for gname, g in f.items():
            if not isinstance(g, h5py.Group):
                continue
            out.groups[gname] = _Required({}, p, f"dataset '{gname}/")
            out.info[gname] = _Required({}, p, f"dataset '{gname}/")
            for dname, ds in g.items():
                if isinstance(ds, h5py.Dataset):
                    out.groups[gname][dname] = ds[()]
                    out.info[gname][dname] = {
                        k: _plain(v) for k, v in ds.attrs.items()
                        if k in ("units", "long_name", "description")
                    }
    return out
