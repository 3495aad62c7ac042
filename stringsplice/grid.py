"""The kink grid, the same for ``sweep``, ``sweep --simulate``, the library and the studies.

``kink_grid(a, b, num)`` is the float64 nearest each exact a + k (b - a)/(num - 1), with a
and b as written: an endpoint given as text ("4/9", "0.33") is taken exactly, a float as its
shortest repr (0.33 is 0.33). So 0.33 is a grid point where ``numpy.linspace(0, 1.5, 151)``
gives 0.32999999999999996 and start + k * step gives 0.35000000000000003. An endpoint with
pi (not rational as written) falls back to start + k * step, the last point b.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .numerals import evaluate, fraction

FloatArray = NDArray[np.float64]


def _text(v: float | str) -> str:
    """The endpoint as written: a str as it is, a float as its repr (or its ``text``, as
    the command line's numbers carry it)."""
    return v if isinstance(v, str) else str(getattr(v, "text", repr(float(v))))


def kink_grid(a: float | str, b: float | str, num: int, i: int = 0,
              j: int | None = None) -> FloatArray:
    """Elements i..j-1 (default: all ``num``) of the grid of ``num`` kinks from a to b,
    both included, each correctly rounded (module docstring)."""
    j = num if j is None else j
    ta, tb = _text(a), _text(b)
    fa, fb = (evaluate(v) if isinstance(v, str) else float(v) for v in (a, b))
    if num == 1:
        return np.full(j - i, fa)
    exact = _exact_grid(ta, tb, num, i, j)
    if exact is not None:
        return exact
    step = (fb - fa) / (num - 1)
    out = np.arange(i, j, dtype=np.float64) * step + fa
    if j == num and j > i:
        out[-1] = fb
    return out


def _exact_grid(a: str, b: str, n: int, i: int, j: int) -> FloatArray | None:
    """N_k / D with N_k = p_a (n-1) + k (p_b - p_a), D = q (n-1) over a common denominator
    q: exact integers below 2^53, so numpy's float division rounds each value once. None if
    an endpoint is not rational as written."""
    fa, fb = fraction(a), fraction(b)
    if fa is None or fb is None:
        return None
    q = math.lcm(fa.denominator, fb.denominator)
    pa, pb = fa.numerator * (q // fa.denominator), fb.numerator * (q // fb.denominator)
    den = q * (n - 1)
    top = max(abs(pa) * (n - 1), abs(pb) * (n - 1)) + abs(pb - pa) * n
    if max(top, den) < 2**53:
        k = np.arange(i, j, dtype=np.int64)
        return np.asarray((pa * (n - 1) + k * (pb - pa)).astype(np.float64) / float(den),
                          dtype=np.float64)
    # larger integers: Python's int / int, also correctly rounded (slower, ~0.3 us each)
    return np.array([(pa * (n - 1) + k * (pb - pa)) / den for k in range(i, j)],
                    dtype=np.float64)
