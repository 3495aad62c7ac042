"""What a data file is, in one place (issue 26): every reader of data goes through
``sniff`` here (motions for ``compare``: module ``external``; tow paths and shapes for
``--tow`` and ``--shape``: module ``paths``; tracked data: module ``tracked``) and reads
through the openers below, with the bounds of module ``inputs``.

``sniff`` says, in this order:

* a missing path: FileNotFoundError; not a regular file (a FIFO, a device; a directory is
  allowed, as a zarr store is): DataError, before anything opens it;
* a compressed name (.gz, .bz2, .xz) that is not CSV: refused (HDF5 and netCDF must be
  random-access; decompress first);
* ``"csv"``: a name ending in .csv, or .csv.gz, .csv.bz2, .csv.xz (read by ``csv_text``:
  at most CSV_MAX_BYTES, decompressed and bounded as it decompresses); ``"tracked"`` for a
  CSV whose header names t, x and y but not s, when asked for (``tracked=True``);
* ``"hdf5"``: the HDF5 signature (``h5py.is_hdf5``; a netCDF4 file is HDF5), opened by
  ``open_source`` (links out of the file refused, a damaged file one line);
* ``"xarray"``: anything else (netCDF3, zarr, ...), opened by ``open_xarray``.

A group (``--group``) applies to HDF5 and xarray files only. Adding a format: its kind in
``sniff`` and an opener here, and its branch in the readers that take it.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py

from ..errors import DataError
from .h5input import open_hdf5
from .inputs import HEAD_BYTES, check_compressed, check_input, is_csv_name, read_input

#: The largest CSV file read, and the most it may decompress to (about a million points
#: of t,s,x,y,sigma).
CSV_MAX_BYTES = 100 << 20
#: The kinds ``sniff`` tells apart.
KINDS = ("csv", "tracked", "hdf5", "xarray")
TRACKED_COLUMNS = ("t", "x", "y")


@dataclass(frozen=True)
class Source:
    """A data file and what it is (one of KINDS)."""

    path: Path
    kind: str


def sniff(path: str | os.PathLike[str], group: str | None = None, tracked: bool = False,
          group_flag: str = "--group") -> Source:
    """What ``path`` is (module docstring). FileNotFoundError, or DataError (one line)
    for a path refused, or a group given for a CSV (``group_flag`` names the option)."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{str(p)!r} does not exist")
    check_input(p, directory_ok=True)
    check_compressed(p)
    if is_csv_name(p):
        if group is not None:
            raise DataError(f"{p}: {group_flag} applies to HDF5 and xarray files, not CSV")
        return Source(p, "tracked" if tracked and is_tracked_csv(p) else "csv")
    if not p.is_dir() and h5py.is_hdf5(p):
        return Source(p, "hdf5")
    return Source(p, "xarray")


@contextmanager
def open_source(src: Source) -> Iterator[h5py.File]:
    """An HDF5 source open for reading (``h5input.open_hdf5``); a damaged file, or one
    that fails while read, is a DataError in one line."""
    try:
        with open_hdf5(src.path) as f:
            yield f
    except (OSError, RuntimeError) as e:  # h5py's errors for a damaged file
        raise DataError(f"{src.path}: damaged HDF5 file ({str(e).splitlines()[0]})") from None


def open_xarray(p: Path, group: str | None) -> Any:
    """The dataset xarray opens at ``p`` (and ``group``), or a DataError in one line."""
    try:
        import xarray as xr
    except ModuleNotFoundError:
        raise DataError(f"{p}: not HDF5 or CSV (install xarray to read other formats: "
                        "pip install 'stringsplice[xarray]')") from None
    try:
        return xr.open_dataset(p, group=group)
    except Exception as e:  # xarray raises many kinds for a file no engine opens
        raise DataError(f"{p}: neither HDF5, CSV nor a dataset xarray can open "
                        f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
                        ) from None


def csv_text(p: Path, head: bool = False) -> str:
    """The CSV file's text, read whole but bounded (CSV_MAX_BYTES; decompressed, and
    bounded as it decompresses, for a .csv.gz, .csv.bz2 or .csv.xz: ``inputs.read_input``)
    and decoded as UTF-8, a byte-order mark dropped; with ``head``, its first bytes only
    (for the header; a character cut at the end is dropped)."""
    data = read_input(p, CSV_MAX_BYTES, "CSV file", follow=True, head=head)
    try:
        return data.decode("utf-8-sig", errors="ignore" if head else "strict")
    except UnicodeDecodeError:
        raise DataError(f"{p}: not a text (UTF-8) CSV file") from None


def csv_header(p: Path) -> list[str] | None:
    """The first row's names (stripped), from the file's first bytes; None if there is
    none (empty, not text, a first line longer than those bytes)."""
    try:
        text = csv_text(p, head=True)
        limit = min(HEAD_BYTES, CSV_MAX_BYTES)  # what csv_text read at most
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
    cols = csv_header(p)
    return cols is not None and "s" not in cols and all(c in cols for c in TRACKED_COLUMNS)
