"""The kink of least true error, located between the grid's points as E's minimum is
(``optimum``), but by running the chain at new kinks: ``sweep --simulate``'s ``best``.

For a measure m and the grid's values, :func:`locate` starts at the least grid kink k* and
for ``rounds`` rounds runs the chain at kinks k* + j h / 4^r (j = -3..3, inside the grid
and the bracket [k*_grid - h, k*_grid + h], h the grid spacing), moving k* to the least
value seen. The answer (:class:`Best`) is the least point found, its value and uncertainty
(its bar with refinement, ``gci``; else, or not converged, NaN), the parabola's vertex
through k* and its two neighbours where that is a minimum inside them (``kink_fit``), the
kink interval (every point whose value is within the two uncertainties of the least,
widened by the last spacing; a refined point without a bar, not converged, is within), and
the grid kinks tied with it (v_k - u_k <= v* + u*). Pure: ``evaluate`` (kinks -> {kink:
row}) runs the chains, on whatever executor the caller has.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

#: New kinks per side in a round, and the spacing's division per round.
SIDE = 3
SHRINK = 4.0

Rows = dict[float, Mapping[str, float]]
Evaluate = Callable[[list[float]], Rows]


@dataclass(frozen=True)
class Best:
    """The least of one measure (module docstring)."""

    kink: float
    value: float
    uncertainty: float
    kink_fit: float
    interval: tuple[float, float]
    tied: tuple[float, ...]
    evaluated: int

    def as_dict(self) -> dict[str, object]:
        return {"kink": self.kink, "value": self.value, "uncertainty": self.uncertainty,
                "kink_fit": self.kink_fit, "interval": list(self.interval),
                "tied": list(self.tied), "evaluated": self.evaluated}


def _value(row: Mapping[str, float], m: str) -> float:
    v = float(row.get(m, math.nan))
    return v if math.isfinite(v) else math.inf


def _unc(row: Mapping[str, float], m: str) -> float:
    """The bar for the ties: 0 without refinement, infinite where refined but not converged
    (no bar: such a kink cannot be told from the least)."""
    if f"{m}_uncertainty" not in row:
        return 0.0
    u = float(row[f"{m}_uncertainty"])
    return u if math.isfinite(u) else math.inf


def _vertex(seen: Rows, m: str, k: float) -> float:
    """The parabola's vertex through k and its nearest seen neighbours on each side, if
    it is a minimum between them; else NaN."""
    left = [x for x in seen if x < k and math.isfinite(_value(seen[x], m))]
    right = [x for x in seen if x > k and math.isfinite(_value(seen[x], m))]
    if not left or not right:
        return math.nan
    a, b = max(left), min(right)
    fa, fk, fb = _value(seen[a], m), _value(seen[k], m), _value(seen[b], m)
    den = (k - a) * (fk - fb) - (k - b) * (fk - fa)
    if den == 0:
        return math.nan
    x = k - 0.5 * ((k - a) ** 2 * (fk - fb) - (k - b) ** 2 * (fk - fa)) / den
    convex = (fa - fk) / (a - k) < (fb - fk) / (b - k)
    return x if convex and a < x < b else math.nan


def locate(grid: Sequence[float], rows: Rows, m: str, evaluate: Evaluate,
           rounds: int = 2) -> Best | None:
    """The least of measure ``m`` (module docstring); ``rows`` holds the grid's rows by
    kink and gains every row ``evaluate`` returns. None if no grid value is finite."""
    finite = [k for k in grid if k in rows and math.isfinite(_value(rows[k], m))]
    if not finite:
        return None
    k0 = min(finite, key=lambda k: _value(rows[k], m))
    h = (grid[-1] - grid[0]) / (len(grid) - 1) if len(grid) > 1 else 0.0
    lo, hi = max(grid[0], k0 - h), min(grid[-1], k0 + h)
    best, step = k0, h
    for _ in range(rounds if h > 0 else 0):
        step /= SHRINK
        new = [best + j * step for j in range(-SIDE, SIDE + 1) if j != 0]
        new = [k for k in new if lo <= k <= hi and k not in rows]
        if new:
            rows.update(evaluate(new))
        near = [k for k in rows if lo <= k <= hi and math.isfinite(_value(rows[k], m))]
        best = min(near, key=lambda k: _value(rows[k], m))
    v, u = _value(rows[best], m), _unc(rows[best], m)
    close = sorted(k for k in rows if _value(rows[k], m) - _unc(rows[k], m) <= v + u)
    tied = tuple(k for k in grid if k in close)
    return Best(kink=best, value=v,
                uncertainty=float(rows[best].get(f"{m}_uncertainty", math.nan)),
                kink_fit=_vertex(rows, m, best),
                interval=(max(grid[0], close[0] - step), min(grid[-1], close[-1] + step)),
                tied=tied, evaluated=sum(1 for k in rows if k not in set(grid)))
