"""Reading stringsplice files back: :func:`read` gives a file's :class:`Contents`, and a
file that is not one, or is damaged, raises :class:`NotAStringspliceFile` naming it."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import StringspliceError
from .hdf5 import FORMAT, FORMAT_VERSION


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
