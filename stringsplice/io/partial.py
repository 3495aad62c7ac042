"""The resumable part of a long sweep: finished rows in a hidden sidecar next to the output.

A simulated sweep (``sweep --simulate -o FILE``) takes minutes to hours, so finished kinks
must survive an interrupt, a kill or a crash. The parent process, the only writer, appends
each finished row to ``DIR/.FILE.partial`` as one JSON line, flushed and fsynced; the first
line is a header naming the sweep (grid, string, scene, simulate options). A rerun with the
same output and the same header reads the rows back, skips those kinks, and appends the
rest; a different header is refused (another sweep's rows must never mix in). When every
kink is done the output is written whole, atomically (``new_file``), and only then is the
sidecar removed (:func:`discard`). While a sweep runs it holds an exclusive lock (flock) on
``DIR/.FILE.partial.lock``, so a second sweep with the same output is refused, not mixed
in. A line cut short by a kill is dropped on reading, and the sidecar is
rewritten without it (a temporary file, fsynced, ``os.replace``: the conventions of
:mod:`.atomic`) before anything is appended. Floats are written as repr (they round-trip
exactly), NaN as null.

The sidecar is input like any other: the sidecar and the lock are opened without following
a symbolic link and only if they are regular files (a FIFO, a device or a link is refused
in one line); the sidecar is read only up to MAX_BYTES, a line longer than MAX_LINE is not
parsed, and each row is checked (``check``, e.g. ``kinksweep.checked_row``): a line that is
not UTF-8, not JSON, nested too deep, not an object or fails the check is dropped, so its
kink is computed again and the row never reaches the output.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .atomic import OutputPathError, check_interrupted, check_output_path
from .inputs import open_private, read_bounded

SUFFIX = ".partial"
#: The largest sidecar read (a row is about 400 bytes: 2.5 million kinks' rows).
MAX_BYTES = 1 << 30
#: A longer line is no row of ours (and deep nesting costs recursion): dropped unparsed.
MAX_LINE = 1 << 16
#: A row check: the row to keep (its JSON values, NaN for null) or None to drop it.
RowCheck = Callable[[dict[str, Any]], "dict[str, Any] | None"]


class PartialMismatch(OutputPathError):
    """The sidecar holds rows of a different sweep (other grid, string or options)."""


class PartialBusy(OutputPathError):
    """Another sweep with the same output is running (it holds the sidecar's lock)."""


def sidecar_path(target: str | os.PathLike[str]) -> Path:
    """``DIR/.NAME.partial`` for the output ``DIR/NAME``; for a NAME so long that the lock's
    name (``.NAME.partial.lock``) would pass the 255 bytes file systems allow, NAME is cut
    to 100 characters and followed by ``~`` and 16 hex digits of its SHA-256 (the same
    name on every run, so a rerun still finds it)."""
    import hashlib

    p = Path(target)
    name = p.name
    if len(os.fsencode(f".{name}{SUFFIX}.lock")) > 255:
        digest = hashlib.sha256(os.fsencode(name)).hexdigest()[:16]
        name = f"{name[:100]}~{digest}"
    return p.parent / f".{name}{SUFFIX}"


def lock_path(target: str | os.PathLike[str]) -> Path:
    """``DIR/.NAME.partial.lock``: held (flock) by the sweep writing ``DIR/NAME``."""
    side = sidecar_path(target)
    return side.with_name(side.name + ".lock")


def discard(target: str | os.PathLike[str]) -> None:
    """Remove the sidecar and its lock file (once the output is in place)."""
    for p in (sidecar_path(target), lock_path(target)):
        with contextlib.suppress(FileNotFoundError):
            p.unlink()


def _encode(row: dict[str, Any]) -> str:
    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
             for k, v in row.items()}
    return json.dumps(clean, sort_keys=True, allow_nan=False)


def _decode(row: dict[str, Any]) -> dict[str, Any]:
    return {k: (math.nan if v is None else v) for k, v in row.items()}


def _parse(line: bytes) -> Any:
    """A sidecar line's JSON value, or None if it is not UTF-8 JSON of reasonable size."""
    if len(line) > MAX_LINE:
        return None
    try:
        return json.loads(line.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None


def has_index(row: dict[str, Any]) -> dict[str, Any] | None:
    """The least check: an object with a non-negative integer ``index``."""
    i = row.get("index")
    return row if type(i) is int and i >= 0 else None


class PartialSweep:
    """The sidecar of the sweep ``header`` whose output is ``target``.

    ``rows`` maps a grid index to its finished row (a dict of JSON values, including
    ``index``), those read back only if ``check`` keeps them (module docstring). Use as a
    context manager; :meth:`add` appends a row durably.
    """

    def __init__(self, target: str | os.PathLike[str], header: dict[str, Any],
                 force: bool = False, check: RowCheck = has_index) -> None:
        self.target = Path(target)
        self.path = sidecar_path(target)
        self.header = json.loads(_encode(header))
        self.force = force
        self.check = check
        self.rows: dict[int, dict[str, Any]] = {}
        self._f: Any = None

    def __enter__(self) -> PartialSweep:
        check_output_path(self.target, self.force)
        self._lock()
        try:
            if os.path.lexists(self.path) and not self.force:
                self.rows = self._read()
            self._rewrite()  # header and good rows only: a torn last line is gone
            self._f = os.fdopen(open_private(self.path, append=True), "a", encoding="utf-8")
        except BaseException:
            self._unlock()
            raise
        return self

    def _lock(self) -> None:
        """Hold ``DIR/.FILE.partial.lock`` (flock, exclusive): one sweep per output at a
        time; the lock goes with the process, however it ends (the file stays, hidden,
        until :func:`discard`)."""
        import fcntl

        self._lockf = os.fdopen(open_private(lock_path(self.target)), "r+b", buffering=0)
        try:
            fcntl.flock(self._lockf.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lockf.close()
            raise PartialBusy(f"another sweep is writing {str(self.target)!r} (its finished "
                              f"kinks go to {str(self.path)!r}); wait for it") from None

    def _unlock(self) -> None:
        lockf = getattr(self, "_lockf", None)
        if lockf is not None and not lockf.closed:
            lockf.close()  # closing releases the flock

    def _read(self) -> dict[int, dict[str, Any]]:
        lines = read_bounded(self.path, MAX_BYTES, "the sidecar").split(b"\n")
        header = _parse(lines[0])
        if header is None:
            return {}  # cut short before the header was complete: nothing to keep
        if header != self.header:
            raise PartialMismatch(
                f"{str(self.path)!r} holds the finished kinks of a different sweep (other "
                "grid, string or simulate options); rerun with the same options to resume, "
                "or pass --force to start over")
        rows: dict[int, dict[str, Any]] = {}
        seen: set[int] = set()
        for line in lines[1:-1]:  # the last piece is "" or a line a kill cut short
            row = _parse(line)
            kept = self.check(_decode(row)) if isinstance(row, dict) else None
            if kept is None:
                continue
            if kept["index"] in seen:  # a sweep writes each kink once: a second row is
                rows.pop(kept["index"], None)  # planted or damage; run that kink again
                continue
            seen.add(kept["index"])
            rows[kept["index"]] = kept
        return rows

    def _rewrite(self) -> None:
        text = "".join(_encode(r) + "\n" for r in [self.header, *self.rows.values()])
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=self.path.name + ".",
                                   suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise

    def add(self, row: dict[str, Any]) -> None:
        """Append one finished row (with its ``index``), durably, and remember it."""
        check_interrupted()
        self._f.write(_encode(row) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())
        self.rows[int(row["index"])] = _decode(json.loads(_encode(row)))


    def _close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None
        self._unlock()

    def __exit__(self, *exc: Any) -> None:
        self._close()
