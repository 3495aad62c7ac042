"""Field values of a model on a (t, s) grid, and the names a caller can ask for."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .reprs import summary_repr

FloatArray = NDArray[np.float64]

#: Every field a model can compute: position, tangent angle, stress, curvature, velocity
#: and acceleration (the last two at fixed material point s, scene velocity included).
FIELD_NAMES = ("x", "y", "phi", "sigma", "kappa", "vx", "vy", "ax", "ay")



def check_names(names: Any) -> tuple[str, ...]:
    """Validate a collection of field names; return them in canonical order."""
    names = tuple(names)
    unknown = [n for n in names if n not in FIELD_NAMES]
    if unknown:
        raise ParameterError(
            f"unknown field(s) {', '.join(map(repr, unknown))}; "
            f"choose from {', '.join(FIELD_NAMES)}"
        )
    return tuple(n for n in FIELD_NAMES if n in names)


@dataclass(frozen=True)
class Fields:
    """Fields on the grid t (nt,) x s (ns,): each requested one an array of shape (nt, ns).

    ``s_m`` (nt,) is the splice point at each t. Fields that were not asked for are absent
    from ``values`` (and not computed).
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    t: FloatArray
    s: FloatArray
    s_m: FloatArray
    values: dict[str, FloatArray] = field(default_factory=dict)

    def __getattr__(self, name: str) -> FloatArray:
        values = object.__getattribute__(self, "values")
        if name in values:
            return values[name]
        if name in FIELD_NAMES:
            raise AttributeError(f"field {name!r} was not computed; ask for it in `names`")
        raise AttributeError(name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.values)


def grid_axis(name: str, values: ArrayLike) -> FloatArray:
    """A 1-D float64 copy of a grid axis, checked finite."""
    a = np.array(values, dtype=np.float64).reshape(-1)
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be a non-empty array of finite numbers")
    return a
