"""Sweep files (``kind = "sweep"``): the solved constants against the kink, written a chunk
at a time (docs/hdf5-format.md)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..splice import Splice
from .atomic import check_interrupted
from .hdf5 import Output, describe, new_file, variable
from .names import INFO, SIMULATED_SWEEP_INFO

#: The columns of a sweep, besides ``kink``.
SWEEP_COLUMNS = ("c", "d2", "phi_e", "E")
#: HDF5 chunk length of the sweep's columns.
SWEEP_CHUNK = 1 << 16


class SweepWriter:
    """Write a sweep of ``num`` kinks a chunk at a time::

        with SweepWriter(path, num, attrs) as w:
            w.write(start, splice_chunk)   # kinks start, start+1, ...

    Group ``sweep``: ``kink`` (the dimension scale) and one dataset per column of
    SWEEP_COLUMNS, and one per name of ``extra`` (``sweep --simulate``'s columns, in
    names.SIMULATED_SWEEP_INFO), written with :meth:`write_columns`. The file appears at
    ``path`` only when the block ends without error.
    """

    def __init__(self, path: str | os.PathLike[str], num: int,
                 attrs: Mapping[str, Any], force: bool = False,
                 extra: tuple[str, ...] = ()) -> None:
        self._cm = new_file(path, force, "sweep", attrs)
        self._num = int(num)
        self._extra = tuple(extra)
        self.path = Path(path)
        self._cols: dict[str, h5py.Dataset] = {}
        self._out: Output | None = None

    def __enter__(self) -> SweepWriter:
        self._out = self._cm.__enter__()
        f = self._out.file
        try:
            g = f.create_group("sweep")
            g.attrs["description"] = "the solved constants against kink"
            # chunked: the file grows as chunks are written, nothing is reserved up front
            opts: dict[str, Any] = {"chunks": (min(self._num, SWEEP_CHUNK),)}
            ks = g.create_dataset("kink", shape=(self._num,), dtype=np.float64, **opts)
            describe(ks, "kink")
            ks.make_scale("kink")
            self._cols = {"kink": ks,
                          **{n: variable(g, n, [ks], **opts) for n in SWEEP_COLUMNS}}
            table = {**INFO, **SIMULATED_SWEEP_INFO}
            self._cols.update({n: variable(g, n, [ks], table=table, **opts)
                               for n in self._extra})
        except BaseException as e:
            self._cm.__exit__(type(e), e, e.__traceback__)
            raise
        return self

    def write(self, start: int, splice: Splice) -> None:
        check_interrupted()  # one lost in h5py's callbacks stops here
        if self._out is not None:
            self._out.check()  # a full disk stops the sweep at the next chunk
        flt = splice.as_float()
        stop = start + int(np.size(flt.kink))
        for n in ("kink", *SWEEP_COLUMNS):
            self._cols[n][start:stop] = getattr(flt, n)

    def write_columns(self, start: int, columns: Mapping[str, np.ndarray]) -> None:
        """Write rows start, start+1, ... of the ``extra`` columns named in ``columns``."""
        check_interrupted()
        if self._out is not None:
            self._out.check()
        for n, v in columns.items():
            v = np.asarray(v, dtype=np.float64)
            self._cols[n][start:start + v.size] = v

    def __exit__(self, *exc: Any) -> bool | None:
        return self._cm.__exit__(*exc)
