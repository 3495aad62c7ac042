"""Short reprs for result dataclasses: arrays summarised as numpy does for large ones.

``repr(ss.solve(np.linspace(0, 1.5, 1000)))`` printed every value of every array (about
150 000 characters); with :func:`summary_repr` each array shows its first and last few
values, its shape and dtype, as ``numpy`` itself prints an array of more than
``threshold`` values. Scalars, strings and small arrays are shown whole.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

#: Arrays of more than this many values are summarised (numpy's own default is 1000).
THRESHOLD = 10
#: Values shown at each end of a summarised axis.
EDGEITEMS = 3


def short(value: Any) -> str:
    """``repr(value)``, with arrays (also inside dicts, lists and tuples) summarised."""
    if isinstance(value, np.ndarray):
        with np.printoptions(threshold=THRESHOLD, edgeitems=EDGEITEMS):
            text = repr(value)
        if value.size > THRESHOLD:
            text = f"{text[:-1]}, shape={value.shape})" if "shape=" not in text else text
        return text
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {short(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)) and any(isinstance(v, np.ndarray) for v in value):
        inner = ", ".join(short(v) for v in value)
        return f"[{inner}]" if isinstance(value, list) else f"({inner})"
    return repr(value)


def summary_repr(self: Any) -> str:
    """A dataclass's repr, ``Name(field=value, ...)``, with :func:`short` values: assign
    it as ``__repr__ = summary_repr`` in the class body (dataclass keeps a defined repr)."""
    fields = (f"{f.name}={short(getattr(self, f.name))}"
              for f in dataclasses.fields(self) if f.repr)
    return f"{type(self).__name__}({', '.join(fields)})"
