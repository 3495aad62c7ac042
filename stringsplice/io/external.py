"""Reading someone's motion of the string (docs/compare.md) as a ``compare.Motion``.

* HDF5 (any file h5py opens): datasets ``t`` (nt), ``s`` (ns), ``x``, ``y`` (nt, ns) and
  optionally ``sigma`` (nt, ns), at the root or in ``group``. A stringsplice simulate file
  (``kind = "simulate"``) is read as its chain: ``nodes/x``, ``nodes/y`` on ``nodes/t``,
  ``nodes/s``, and ``links/tension`` as sigma on ``links/s``.
* CSV (a name ending in .csv): a header naming the columns ``t,s,x,y`` and optionally
  ``sigma`` (any order), one row per point (t, s) of a full grid, rows in any order.
* Anything else ``xarray.open_dataset`` opens (netCDF3, zarr, ...) holding those names.

Only the layout is checked here; ``compare.Motion`` checks shapes, order and NaN, and
``compare.check_domain`` the points against the model.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..compare import Motion
from ..errors import DataError

NAMES = ("t", "s", "x", "y")


def read_motion(path: str | os.PathLike[str], group: str | None = None) -> Motion:
    """The motion held in ``path`` (module docstring). Raises FileNotFoundError or
    DataError (one line, naming the file)."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{str(p)!r} does not exist")
    if p.suffix.lower() == ".csv":
        if group is not None:
            raise DataError(f"{p}: --group applies to HDF5 and xarray files, not CSV")
        return read_csv(p)
    if not p.is_dir() and h5py.is_hdf5(p):
        try:
            return _read_hdf5(p, group)
        except (OSError, RuntimeError) as e:  # h5py's errors for a damaged file
            raise DataError(f"{p}: damaged HDF5 file ({str(e).splitlines()[0]})") from None
    return _read_xarray(p, group)


def _array(src: Any, name: str, where: str) -> np.ndarray:
    if name not in src:
        raise DataError(f"{where}: no dataset {name!r} (need t, s, x, y and optionally sigma)")
    try:
        return np.array(src[name][()], dtype=np.float64)
    except (TypeError, ValueError):
        raise DataError(f"{where}: {name!r} is not numeric") from None


def _read_hdf5(p: Path, group: str | None) -> Motion:
    with h5py.File(p, "r") as f:
        if group is None and f.attrs.get("format") == "stringsplice" and \
                f.attrs.get("kind") == "simulate":
            n, lk = f["nodes"], f["links"]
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
    try:
        import xarray as xr
    except ModuleNotFoundError:
        raise DataError(f"{p}: not HDF5 or CSV (install xarray to read other formats)") from None
    try:
        ds = xr.open_dataset(p, group=group)
    except Exception as e:  # xarray raises many kinds for a file no engine opens
        raise DataError(f"{p}: neither HDF5, CSV nor a dataset xarray can open "
                        f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
                        ) from None
    with ds:
        where = f"{p}:{group}" if group else str(p)
        values = {k: _array(ds, k, where) for k in (*NAMES, "sigma") if k in ds or k in NAMES}
    return Motion(values["t"], values["s"], values["x"], values["y"],
                  sigma=values.get("sigma"), source=str(p))


def read_csv(p: Path) -> Motion:
    """A long CSV: header ``t,s,x,y[,sigma]``, one row per point of a full (t, s) grid."""
    try:
        with open(p, newline="") as f:
            header = next(csv.reader(f), None)
            if header is None:
                raise DataError(f"{p}: empty CSV file")
            cols = [h.strip() for h in header]
            missing = [n for n in NAMES if n not in cols]
            if missing:
                raise DataError(f"{p}: CSV header {','.join(cols)!r} lacks "
                                f"{', '.join(missing)} (need t,s,x,y and optionally sigma)")
            rows = [r for r in csv.reader(f) if r]
    except UnicodeDecodeError:
        raise DataError(f"{p}: not a text (UTF-8) CSV file") from None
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
    if p.suffix.lower() == ".csv" or p.is_dir() or not h5py.is_hdf5(p):
        return {}
    try:
        with h5py.File(p, "r") as f:
            a = f.attrs
            if a.get("format") != "stringsplice" or a.get("kind") != "simulate":
                return {}
            out = {k: float(a[k]) for k in ("kink", "mu", "mu_tilde", "length") if k in a}
            scene = a.get("scene")
            if isinstance(scene, bytes):
                scene = scene.decode()
            if scene in ("sym", "pull", "none"):
                out["scene"] = scene
            return out
    except (OSError, RuntimeError):
        return {}  # read_motion reports the damage
