"""A file's contents built in memory: what ``io.read`` gives for a file, made from the
groups a writer writes (:class:`Group`), so that the plots draw a ``Simulation`` or a
``Comparison`` without writing a file first (``plot.figures(sim)``); ``sweep_contents``
does the same for a sweep's constants, E's minimum and the simulated columns."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..kinksweep import SIMULATED_COLUMNS, KinkFailure, KinkResult
from ..optimum import ErrorMinimum
from ..simulate import SimulateOptions
from ..splice import Splice
from .hdf5 import attr_value
from .names import INFO, SIMULATED_SWEEP_INFO
from .reader import Contents


@dataclass(frozen=True)
class Group:
    """One group of a file: its description, its dimension scales (in order: the
    datasets' axes) and its datasets (None: not written)."""

    description: str
    axes: Mapping[str, ArrayLike]
    data: Mapping[str, ArrayLike | None]

    def arrays(self) -> dict[str, np.ndarray]:
        """The scales and the datasets present, as float64 arrays."""
        out = {k: np.asarray(v, dtype=np.float64) for k, v in self.axes.items()}
        out.update({k: np.asarray(v, dtype=np.float64) for k, v in self.data.items()
                    if v is not None})
        return out


def _plain(name: str, value: Any) -> Any:
    """``value`` as reading it back from a file gives it (a bool as 0 or 1)."""
    v = attr_value(name, value)
    return v if isinstance(v, str) else v.item()


def in_memory(kind: str, attrs: Mapping[str, Any], groups: Mapping[str, Group],
              table: Mapping[str, tuple[str, str]]) -> Contents:
    """The Contents a file of ``kind`` with these root attributes and groups reads as;
    each dataset's ``long_name`` and ``units`` from ``table``."""
    arrays = {name: g.arrays() for name, g in groups.items()}
    info = {name: {k: {"long_name": table[k][0], "units": table[k][1]} for k in a}
            for name, a in arrays.items()}
    root = {"kind": kind, **{k: _plain(k, v) for k, v in attrs.items()}}
    return Contents(path=Path(f"<{kind} in memory>"), kind=kind, attrs=root, groups=arrays,
                    info=info)


def sweep_contents(splice: Splice, minimum: ErrorMinimum,
                   results: Sequence[KinkResult | KinkFailure] = (),
                   options: SimulateOptions | None = None, scene: str = "sym") -> Contents:
    """A sweep file's contents in memory: the constants over the grid (``splice``, e.g.
    ``splice.solve(kink_grid(0, 1.5, 151))``), E's minimum, and with ``results`` (from
    ``kinksweep.sweep_kinks``, by grid index; a failure's values NaN) the simulated columns
    and the ``options`` they ran with."""
    flt = splice.as_float()
    kinks = np.asarray(flt.kink, dtype=np.float64).reshape(-1)
    data: dict[str, ArrayLike | None] = {
        n: np.asarray(getattr(flt, n), dtype=np.float64).reshape(-1)
        for n in ("c", "d2", "phi_e", "E")}
    attrs: dict[str, Any] = {
        "precision": "double", "kink_from": float(kinks[0]), "kink_to": float(kinks[-1]),
        "num": int(kinks.size), "scene": scene,
        **{f"minimum_{k}": float(getattr(minimum, k)) for k in ("kink", "E", "rtol")},
        **{f"minimum_{k}": float(getattr(minimum.splice.as_float(), k))
           for k in ("c", "d2", "phi_e")},
        "minimum_in_range": bool(kinks[0] <= float(minimum.kink) <= kinks[-1])}
    if results:
        columns = {n: np.full(kinks.size, np.nan) for n in SIMULATED_COLUMNS}
        for r in results:
            if isinstance(r, KinkResult):
                for n, v in r.row().items():
                    columns[n][r.index] = v
        data.update(columns)
    if options is not None:
        attrs.update({f"simulate_{k}": v for k, v in options.described().items()})
    group = Group("the solved constants against kink", {"kink": kinks}, data)
    return in_memory("sweep", attrs, {"sweep": group}, {**INFO, **SIMULATED_SWEEP_INFO})
