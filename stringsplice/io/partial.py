"""The resumable part of a long sweep: finished rows in a hidden sidecar next to the output.

A simulated sweep (``sweep --simulate -o FILE``) takes minutes to hours, so finished kinks
must survive an interrupt, a kill or a crash. The parent process, the only writer, appends
each finished row to ``DIR/.FILE.partial`` as one JSON line, flushed and fsynced; the first
line is a header naming the sweep (grid, string, scene, simulate options). A rerun with the
same output and the same header reads the rows back, skips those kinks, and appends the
rest; a different header is refused (another sweep's rows must never mix in). When every
kink is done the output is written whole, atomically (``new_file``), and only then is the
sidecar removed. A line cut short by a kill is dropped on reading, and the sidecar is
rewritten without it (a temporary file, fsynced, ``os.replace``: the conventions of
:mod:`.atomic`) before anything is appended. Floats are written as repr (they round-trip
exactly), NaN as null.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from .atomic import OutputPathError, check_interrupted, check_output_path

SUFFIX = ".partial"


class PartialMismatch(OutputPathError):
    """The sidecar holds rows of a different sweep (other grid, string or options)."""


def sidecar_path(target: str | os.PathLike[str]) -> Path:
    """``DIR/.NAME.partial`` for the output ``DIR/NAME``."""
    p = Path(target)
    return p.parent / f".{p.name}{SUFFIX}"


def _encode(row: dict[str, Any]) -> str:
    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
             for k, v in row.items()}
    return json.dumps(clean, sort_keys=True, allow_nan=False)


def _decode(row: dict[str, Any]) -> dict[str, Any]:
    return {k: (math.nan if v is None else v) for k, v in row.items()}


class PartialSweep:
    """The sidecar of the sweep ``header`` whose output is ``target``.

    ``rows`` maps a grid index to its finished row (a dict of JSON values, including
    ``index``). Use as a context manager; :meth:`add` appends a row durably.
    """

    def __init__(self, target: str | os.PathLike[str], header: dict[str, Any],
                 force: bool = False) -> None:
        self.target = Path(target)
        self.path = sidecar_path(target)
        self.header = json.loads(_encode(header))
        self.force = force
        self.rows: dict[int, dict[str, Any]] = {}
        self._f: Any = None

    def __enter__(self) -> PartialSweep:
        check_output_path(self.target, self.force)
        if self.path.exists() and not self.force:
            self.rows = self._read()
        self._rewrite()  # header and good rows only: a torn last line is gone
        self._f = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 (closed in __exit__)
        return self

    def _read(self) -> dict[int, dict[str, Any]]:
        with open(self.path, encoding="utf-8") as f:
            lines = f.read().split("\n")
        try:
            header = json.loads(lines[0])
        except json.JSONDecodeError:
            return {}  # cut short before the header was complete: nothing to keep
        if header != self.header:
            raise PartialMismatch(
                f"{str(self.path)!r} holds the finished kinks of a different sweep (other "
                "grid, string or simulate options); rerun with the same options to resume, "
                "or pass --force to start over")
        rows: dict[int, dict[str, Any]] = {}
        for line in lines[1:-1]:  # the last piece is "" or a line a kill cut short
            with contextlib.suppress(json.JSONDecodeError):
                row = json.loads(line)
                rows[int(row["index"])] = _decode(row)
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

    def remove(self) -> None:
        """Delete the sidecar (after the output is in place)."""
        self._close()
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()

    def _close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    def __exit__(self, *exc: Any) -> None:
        self._close()
