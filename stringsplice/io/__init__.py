"""Files: every stringsplice file is written and read here, and nowhere else.

* :mod:`.atomic` — output paths checked before any work, atomic replacement, interrupts
  (light: no numpy, no h5py, so the command line can refuse a bad ``-o`` at once);
* :mod:`.names` — the one table of names, meanings and units;
* :mod:`.hdf5` — the writer core every file kind uses (:func:`~.hdf5.new_file`);
* :mod:`.solve`, :mod:`.sweep`, :mod:`.simulate`, :mod:`.compare` — one module per kind
  of file; :mod:`.external` reads other people's motions (HDF5, CSV, xarray), told
  apart by :mod:`.formats` (the one dispatcher every data reader goes through);
* :mod:`.reader` — :func:`read` gives any of them back as :class:`Contents`.

The layout is in docs/hdf5-format.md. The names below load on first use (PEP 562), so that
importing :mod:`stringsplice.io.atomic` stays light.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_LAZY = {
    "OutputPathError": "atomic", "OutputWriteError": "atomic", "atomic_path": "atomic",
    "check_output_dir": "atomic", "check_output_path": "atomic",
    "FORMAT": "hdf5", "FORMAT_VERSION": "hdf5",
    "write_solve": "solve", "splice_attrs": "solve", "trajectory_times": "solve",
    "SweepWriter": "sweep", "SWEEP_COLUMNS": "sweep",
    "write_simulation": "simulate",
    "write_compare": "compare", "read_motion": "external",
    "Contents": "reader", "MalformedFile": "reader", "NotAStringspliceFile": "reader",
    "shapes": "reader",
    "read": "reader",
}

if TYPE_CHECKING:
    from .atomic import (
        OutputPathError,
        OutputWriteError,
        atomic_path,
        check_output_dir,
        check_output_path,
    )
    from .compare import write_compare
    from .external import read_motion
    from .hdf5 import FORMAT, FORMAT_VERSION
    from .reader import Contents, MalformedFile, NotAStringspliceFile, read, shapes
    from .simulate import write_simulation
    from .solve import splice_attrs, trajectory_times, write_solve
    from .sweep import SWEEP_COLUMNS, SweepWriter


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "FORMAT", "FORMAT_VERSION", "SWEEP_COLUMNS", "Contents", "MalformedFile",
    "NotAStringspliceFile", "OutputPathError", "OutputWriteError", "SweepWriter",
    "atomic_path", "check_output_dir", "check_output_path", "read", "read_motion", "shapes",
    "splice_attrs", "trajectory_times", "write_compare", "write_simulation", "write_solve",
]
