"""Reading tracked data (``stringsplice.tracked``): a CSV with a header naming the columns
``t,x,y`` (any order, other columns ignored) and no ``s``, one row per tracked point, each
frame's rows in order from the free end. A CSV that names ``s`` is a (t, s) grid, read by
``stringsplice.io.external``. Read as ``external`` reads a CSV (``external.csv_text``):
a regular file of at most ``external.CSV_MAX_BYTES``, compressed or not (.csv.gz,
.csv.bz2, .csv.xz), UTF-8, a byte-order mark dropped."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np

from ..errors import DataError
from ..tracked import Track
from . import external
from .inputs import HEAD_BYTES, is_csv_name

COLUMNS = ("t", "x", "y")


def _header(p: Path) -> list[str] | None:
    """The first row's names (stripped), from the file's first bytes; None if there is
    none (empty, not text, a first line longer than those bytes)."""
    try:
        text = external.csv_text(p, head=True)
        limit = min(HEAD_BYTES, external.CSV_MAX_BYTES)  # what csv_text read at most
        if "\n" not in text and "\r" not in text and len(text.encode()) + 6 >= limit:
            return None  # the first line goes on past what was read (a BOM, a cut char)
        row = next(csv.reader(io.StringIO(text, newline="")), None)
    except (DataError, OSError, csv.Error):
        return None
    return None if row is None else [h.strip() for h in row]


def is_tracked_csv(path: str | os.PathLike[str]) -> bool:
    """True for a regular file named *.csv (or .csv.gz, ...) whose header names t, x and
    y but not s."""
    p = Path(path)
    if not is_csv_name(p) or not p.is_file():
        return False
    cols = _header(p)
    return cols is not None and "s" not in cols and all(c in cols for c in COLUMNS)


def read_tracked(path: str | os.PathLike[str]) -> Track:
    """The tracked points of ``path`` (module docstring), in file order. Raises DataError
    (one line, naming the file and the row)."""
    p = Path(path)
    text = external.csv_text(p)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        cols = [h.strip() for h in next(reader, [])]
        if not all(c in cols for c in COLUMNS):
            raise DataError(f"{p}: a tracked CSV needs a header naming t, x and y")
        where = [cols.index(c) for c in COLUMNS]
        values: list[list[float]] = []
        for row in reader:
            if not row:
                continue
            if len(row) != len(cols):
                raise DataError(f"{p}: line {reader.line_num} holds {len(row)} fields, "
                                f"the header {len(cols)}")
            try:
                values.append([float(row[i]) for i in where])
            except ValueError:
                raise DataError(f"{p}: line {reader.line_num}: t, x or y is not a "
                                "number") from None
    except csv.Error as e:
        raise DataError(f"{p}: not a readable text CSV file ({type(e).__name__})") from None
    if not values:
        raise DataError(f"{p}: no rows after the header")
    a = np.array(values, dtype=np.float64)
    return Track(a[:, 0], a[:, 1], a[:, 2], source=str(p))
