"""Reading tracked data (``stringsplice.tracked``): a CSV with a header naming the columns
``t,x,y`` (any order, other columns ignored) and no ``s``, one row per tracked point, each
frame's rows in order from the free end. A CSV that names ``s`` is a (t, s) grid, read by
``stringsplice.io.external``. Told apart and read as any CSV is (``formats.sniff``,
``formats.csv_text``): a regular file of at most ``formats.CSV_MAX_BYTES``, compressed or
not (.csv.gz, .csv.bz2, .csv.xz), UTF-8, a byte-order mark dropped."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np

from ..errors import DataError
from ..tracked import Track
from .formats import csv_text, is_tracked_csv

__all__ = ["COLUMNS", "is_tracked_csv", "read_tracked"]

COLUMNS = ("t", "x", "y")


def read_tracked(path: str | os.PathLike[str]) -> Track:
    """The tracked points of ``path`` (module docstring), in file order. Raises DataError
    (one line, naming the file and the row)."""
    p = Path(path)
    text = csv_text(p)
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
