"""Reading a tow path (``t,x,y[,vx,vy,ax,ay]``) or a shape (``s,x,y[,vx,vy]``) from a file.

The same kinds of file ``compare`` reads (module ``external``), told apart by
``formats.sniff``, holding columns rather than a (t, s) grid:

* CSV (a name ending in .csv, or compressed: .csv.gz, .csv.bz2, .csv.xz): a header
  naming the columns (any order, more allowed), one row per sample.
* HDF5 (any file h5py opens): 1-D datasets of those names, at the root or in ``group``.
* Anything else ``xarray.open_dataset`` opens (netCDF3, zarr, ...) holding those names.

Only the layout is checked here (the columns exist and are real numbers, 1-D); ``tow.PathTow``
and ``shapes.SampledShape`` check the values (too few, NaN, order, lengths). Before anything
is read, as ``external`` reads a motion (module ``inputs``): the path must be a regular file
(or a directory, for xarray's stores), not a FIFO or a device; a CSV may hold at most
``formats.CSV_MAX_BYTES``, a dataset declare at most ``external.MAX_VALUES`` values.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import DataError
from ..shapes import SampledShape
from ..tow import MAX_SAMPLES, PathTow
from .external import check_header, csv_rows, dataset_values
from .formats import open_source, open_xarray, sniff

PATH_COLUMNS = (("t", "x", "y"), ("vx", "vy", "ax", "ay"))
SHAPE_COLUMNS = (("s", "x", "y"), ("vx", "vy"))


def read_columns(path: str | os.PathLike[str], required: tuple[str, ...],
                 optional: tuple[str, ...], group: str | None = None,
                 max_rows: int | None = None) -> dict[str, np.ndarray]:
    """The named 1-D columns of ``path`` (module docstring): every one of ``required``,
    those of ``optional`` present; with ``max_rows``, a dataset declaring more values is
    refused unread. FileNotFoundError or DataError (one line)."""
    src = sniff(path, group, group_flag="a group")
    p = src.path
    want = f"need {','.join(required)}" + (f" and optionally {','.join(optional)}"
                                           if optional else "")
    names = (*required, *optional)
    if src.kind == "csv":
        data: dict[str, Any] = _csv(p, required, want)
    elif src.kind == "hdf5":
        with open_source(src) as f:
            if group is not None and not isinstance(f.get(group), h5py.Group):
                raise DataError(f"{p}: no group {group!r}")
            g = f if group is None else f[group]
            data = {k: _values(g[k], k, str(p), max_rows) for k in names if k in g}
    else:
        data = _xarray(p, names, group, max_rows)
    out: dict[str, np.ndarray] = {}
    for k in names:
        if k not in data:
            if k in required:
                raise DataError(f"{p}: no column {k!r} ({want})")
            continue
        v = np.asarray(data[k], dtype=np.float64)
        if v.ndim != 1:
            raise DataError(f"{p}: column {k!r} must be 1-D, not of shape {v.shape}")
        out[k] = v
    return out


def _csv(p: Path, required: tuple[str, ...], want: str) -> dict[str, np.ndarray]:
    cols, rows = csv_rows(p)
    check_header(p, cols, required, want)
    for i, r in enumerate(rows):
        if len(r) != len(cols):
            raise DataError(f"{p}: CSV row {i + 2} holds {len(r)} values, the header "
                            f"{len(cols)}")
    try:
        table = np.array(rows, dtype=np.float64).reshape(len(rows), len(cols))
    except ValueError:
        raise DataError(f"{p}: every CSV row must hold {len(cols)} numbers") from None
    return {n: table[:, i] for i, n in enumerate(cols)}


def _values(ds: Any, name: str, where: str, max_rows: int | None) -> np.ndarray:
    """``dataset_values``, refused unread if it declares more than ``max_rows`` values."""
    size = int(np.prod(getattr(ds, "shape", ()), dtype=object))
    if max_rows is not None and size > max_rows:
        raise DataError(f"{where}: {name!r} declares {size:.3g} values, more than the "
                        f"{max_rows:.0e} samples read")
    return dataset_values(ds, name, where)


def _xarray(p: Path, names: tuple[str, ...], group: str | None,
            max_rows: int | None) -> dict[str, np.ndarray]:
    with open_xarray(p, group) as ds:
        return {k: _values(ds[k], k, str(p), max_rows) for k in names if k in ds}


def read_tow(path: str | os.PathLike[str], group: str | None = None) -> PathTow:
    """The ``PathTow`` of a file's t, x, y [, vx, vy [, ax, ay]]; DataError if refused."""
    c = read_columns(path, *PATH_COLUMNS, group=group, max_rows=MAX_SAMPLES)
    return PathTow(c["t"], c["x"], c["y"], c.get("vx"), c.get("vy"), c.get("ax"),
                   c.get("ay"), source=f"tow path {path}")


def read_shape(path: str | os.PathLike[str], group: str | None = None) -> SampledShape:
    """The ``SampledShape`` of a file's s, x, y [, vx, vy]; DataError if refused."""
    c = read_columns(path, *SHAPE_COLUMNS, group=group)
    return SampledShape(c["s"], c["x"], c["y"], c.get("vx"), c.get("vy"),
                        source=f"shape {path}")
