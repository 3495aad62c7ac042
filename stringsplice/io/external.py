"""Reading someone's motion of the string (docs/compare.md) as a ``compare.Motion``.

* HDF5 (any file h5py opens): datasets ``t`` (nt), ``s`` (ns), ``x``, ``y`` (nt, ns) and
  optionally ``sigma`` (nt, ns), at the root or in ``group``. A stringsplice simulate file
  (``kind = "simulate"``, or ``"tow"``) is read as its chain: ``nodes/x``, ``nodes/y`` on
  ``nodes/t``, ``nodes/s``, and ``links/tension`` as sigma on ``links/s``.
* CSV (a name ending in .csv, or .csv.gz, .csv.bz2, .csv.xz): a header naming the columns
  ``t,s,x,y`` and optionally ``sigma`` (any order), one row per point (t, s) of a full
  grid, rows in any order.
* Anything else ``xarray.open_dataset`` opens (netCDF3, zarr, ...) holding those names.

Only the layout is checked here; ``compare.Motion`` checks shapes, order and NaN, and
``compare.check_domain`` the points against the model. Before anything is read: the path
must be a regular file (or a directory, for xarray's stores), not a FIFO or a device; a
dataset may declare at most MAX_VALUES values (from its shape, so a small file declaring
huge datasets is refused unread), a CSV file hold at most CSV_MAX_BYTES; complex values are
refused, not cut to their real part.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..compare import Motion
from ..errors import DataError
from ..tracked import Track
from .formats import CSV_MAX_BYTES, Source, csv_text, open_source, open_xarray, sniff
from .h5input import check_storage, open_hdf5
from .inputs import check_input
from .tracked import read_tracked

__all__ = ["CSV_MAX_BYTES", "MAX_VALUES", "NAMES", "check_header", "csv_rows", "csv_text",
           "dataset_values", "file_defaults", "open_xarray", "read_csv", "read_data",
           "read_motion"]

NAMES = ("t", "s", "x", "y")
#: The most values one dataset may declare (t x s points; 80 MB of float64): compare
#: holds several arrays of the data's size (the pseudosolution's, the deviations).
MAX_VALUES = 10_000_000


def read_motion(path: str | os.PathLike[str], group: str | None = None) -> Motion:
    """The motion held in ``path`` (module docstring), of the kind ``formats.sniff``
    says. Raises FileNotFoundError or DataError (one line, naming the file)."""
    return _motion(sniff(path, group), group)


def read_data(path: str | os.PathLike[str], group: str | None = None) -> Motion | Track:
    """``read_motion``, or a ``Track`` for a tracked CSV (t,x,y without s)."""
    src = sniff(path, group, tracked=True)
    return read_tracked(src.path) if src.kind == "tracked" else _motion(src, group)


def _motion(src: Source, group: str | None) -> Motion:
    if src.kind == "csv":
        return read_csv(src.path)
    if src.kind == "hdf5":
        return _read_hdf5(src, group)
    return _read_xarray(src.path, group)


def _array(src: Any, name: str, where: str) -> np.ndarray:
    """Dataset (or xarray variable) ``name`` of ``src`` as float64 (``dataset_values``)."""
    if name not in src:
        raise DataError(f"{where}: no dataset {name!r} (need t, s, x, y and optionally sigma)")
    return dataset_values(src[name], name, where)


def dataset_values(ds: Any, name: str, where: str) -> np.ndarray:
    """An HDF5 dataset or xarray variable as float64, its kind, type and declared size
    checked before it is read: a group, complex or non-numeric values, or more than
    MAX_VALUES values declared are a DataError naming ``where`` and ``name``."""
    if isinstance(ds, h5py.Group):
        raise DataError(f"{where}: {name!r} is a group, not a dataset")
    dtype = getattr(ds, "dtype", None)
    if dtype is not None and dtype.kind == "c":
        raise DataError(f"{where}: {name!r} holds complex values; give its real numbers")
    if dtype is None or dtype.kind not in "fiu":
        raise DataError(f"{where}: {name!r} is not numeric")
    size = int(np.prod(ds.shape, dtype=object))
    if size > MAX_VALUES:
        raise DataError(f"{where}: {name!r} declares {size:.3g} values (shape "
                        f"{tuple(ds.shape)}), more than the {MAX_VALUES:.3g} read")
    if isinstance(ds, h5py.Dataset):
        check_storage(ds, where)  # values kept in other files: not followed
    try:
        return np.array(ds[()] if isinstance(ds, h5py.Dataset) else ds.values,
                        dtype=np.float64)
    except (TypeError, ValueError):
        raise DataError(f"{where}: {name!r} is not numeric") from None


def _text_attr(attrs: Any, name: str) -> str | None:
    """A root attribute that is text (str or bytes), else None (absent, a number, an
    array: a hand-made file's odd types are not an error here)."""
    v = attrs.get(name)
    if isinstance(v, bytes):
        v = v.decode(errors="replace")
    return v if isinstance(v, str) else None


def _is_simulate(f: h5py.File) -> bool:
    # a tow file (simulate --tow without --kink) is a simulate file's chain, alone
    return _text_attr(f.attrs, "format") == "stringsplice" and \
        _text_attr(f.attrs, "kind") in ("simulate", "tow")


def _read_hdf5(src: Source, group: str | None) -> Motion:
    p = src.path
    with open_source(src) as f:
        if group is None and _is_simulate(f):
            n, lk = f.get("nodes"), f.get("links")
            if not (isinstance(n, h5py.Group) and isinstance(lk, h5py.Group)):
                raise DataError(f"{p}: a simulate file without its groups 'nodes' and "
                                "'links' (damaged or hand-made)")
            t, s, x, y = (_array(n, k, f"{p}:nodes") for k in NAMES)
            return Motion(t, s, x, y, sigma=_array(lk, "tension", f"{p}:links"),
                          s_sigma=_array(lk, "s", f"{p}:links"), source=str(p))
        if group is not None and not isinstance(f.get(group), h5py.Group):
            raise DataError(f"{p}: no group {group!r}")
        g = f if group is None else f[group]
        where = f"{p}:{group}" if group else str(p)
        sigma = _array(g, "sigma", where) if "sigma" in g else None
        t, s, x, y = (_array(g, k, where) for k in NAMES)
        return Motion(t, s, x, y, sigma=sigma, source=str(p))


def _read_xarray(p: Path, group: str | None) -> Motion:
    with open_xarray(p, group) as ds:
        where = f"{p}:{group}" if group else str(p)
        _check_declared(ds, where)
        values = {k: _array(ds, k, where) for k in (*NAMES, "sigma") if k in ds or k in NAMES}
    return Motion(values["t"], values["s"], values["x"], values["y"],
                  sigma=values.get("sigma"), source=str(p))


def _check_declared(ds: Any, where: str) -> None:
    """Refuse an xarray dataset whose variables declare more than MAX_VALUES values."""
    for k in (*NAMES, "sigma"):
        if k in ds and ds[k].size > MAX_VALUES:
            raise DataError(f"{where}: {k!r} declares {ds[k].size:.3g} values, more than "
                            f"the {MAX_VALUES:.3g} compare reads")


def csv_rows(p: Path) -> tuple[list[str], list[list[str]]]:
    """The CSV's header (stripped) and its non-empty rows, read whole but bounded."""
    text = csv_text(p)
    try:
        reader = csv.reader(io.StringIO(text, newline=""), strict=True)
        header = next(reader, None)
        if header is None:
            raise DataError(f"{p}: empty CSV file")
        rows = [r for r in reader if r]
    except csv.Error as e:  # a field over csv's limit, an unclosed quote
        raise DataError(f"{p}: not a valid CSV file (line {reader.line_num}: {e})") from None
    return [h.strip().lstrip("\ufeff") for h in header], rows


def check_header(p: Path, cols: list[str], required: tuple[str, ...], want: str) -> None:
    """A CSV header that names no column twice and every ``required`` one."""
    repeated = sorted({c for c in cols if cols.count(c) > 1})
    if repeated:
        raise DataError(f"{p}: CSV header {','.join(cols)!r} names {repeated[0]!r} more than "
                        "once")
    missing = [n for n in required if n not in cols]
    if missing:
        raise DataError(f"{p}: CSV header {','.join(cols)!r} lacks {', '.join(missing)} "
                        f"({want})")


def read_csv(p: Path) -> Motion:
    """A long CSV: header ``t,s,x,y[,sigma]``, one row per point of a full (t, s) grid."""
    cols, rows = csv_rows(p)
    check_header(p, cols, NAMES, "need t,s,x,y and optionally sigma")
    try:
        table = np.array(rows, dtype=np.float64).reshape(len(rows), -1)
    except ValueError:
        raise DataError(f"{p}: every CSV row must hold {len(cols)} numbers") from None
    if table.shape[1] != len(cols) or table.shape[0] == 0:
        raise DataError(f"{p}: every CSV row must hold {len(cols)} numbers")
    col = {n: table[:, cols.index(n)] for n in (*NAMES, "sigma") if n in cols}
    if not (np.all(np.isfinite(col["t"])) and np.all(np.isfinite(col["s"]))):
        raise DataError(f"{p}: t or s holds NaN or infinite values")
    t, ti = np.unique(col["t"], return_inverse=True)
    s, si = np.unique(col["s"], return_inverse=True)
    count = np.zeros((t.size, s.size), dtype=np.int64)
    np.add.at(count, (ti, si), 1)
    if not np.all(count == 1):
        i, j = (int(k[0]) for k in np.nonzero(count != 1))
        raise DataError(f"{p}: the rows are not a full (t, s) grid: the point t = {t[i]!r}, "
                        f"s = {s[j]!r} occurs {int(count[i, j])} times, not once")

    def grid(v: np.ndarray) -> np.ndarray:
        out = np.empty((t.size, s.size))
        out[ti, si] = v
        return out

    sigma = grid(col["sigma"]) if "sigma" in col else None
    return Motion(t, s, grid(col["x"]), grid(col["y"]), sigma=sigma, source=str(p))


def file_defaults(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The kink, scene and string of a stringsplice simulate file (its root attributes),
    for ``compare`` to use unless told otherwise; {} for any other file."""
    p = Path(path)
    check_input(p, directory_ok=True)
    if sniff(p).kind != "hdf5":
        return {}
    try:
        with open_hdf5(p) as f:
            if not _is_simulate(f):
                return {}
            a = f.attrs
            out: dict[str, Any] = {k: float(a[k]) for k in ("kink", "mu", "mu_tilde", "length")
                   if k in a and _is_number(a[k])}
            scene = _text_attr(a, "scene")
            if scene in ("sym", "pull", "none"):
                out["scene"] = scene
            return out
    except (OSError, RuntimeError, DataError):
        return {}  # read_motion reports the damage, or the links out of the file


def _is_number(v: Any) -> bool:
    """A real scalar (an int or float attribute, not text, an array or complex)."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
