"""Accuracy on demand: double the chain's links until the bars are small enough.

:func:`refine_until` runs a quantity-valued computation at N, 2N, 4N, ... (``run(n)`` gives
the values by name and the seconds it took) and stops at the first level where the bar of
every quantity asked for (module ``gci``, from the last three levels) is at most the
tolerance: ``Accuracy.names``, or by default every one of ``default`` that converged there
(at least one must). It stops short, saying so, when the next level would pass the bound on
N or the budget in seconds (estimated as the last level's time times the growth of the last
two, between 2 and 4, or 2 after one level, whose time holds the start-up: the chain's
cost grows like N^1.5 to N^2). Pure: the caller runs the chains; no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from .errors import ParameterError, plain
from .gci import Convergence, convergence

#: The growth of a level's time per doubling assumed from one level, and its bounds.
GROWTH = (2.0, 4.0)


@dataclass(frozen=True)
class Accuracy:
    """What to refine for: every bar at most ``tolerance``; ``names`` the quantities judged
    (empty: every converged one of the caller's default), links at most ``n_max``, and at
    most ``budget`` seconds in all (None: no limit)."""

    tolerance: float
    names: tuple[str, ...] = ()
    n_max: int = 10_000
    budget: float | None = None

    def __post_init__(self) -> None:
        tol = self.tolerance
        if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (
                math.isfinite(tol) and tol > 0):
            raise ParameterError(f"the accuracy must be a positive number, got {plain(tol)}")
        b = self.budget
        if b is not None and (isinstance(b, bool) or not isinstance(b, (int, float))
                              or not (math.isfinite(b) and b > 0)):
            raise ParameterError(f"the budget must be a positive number of seconds, got "
                                 f"{plain(b)}")


@dataclass(frozen=True)
class Outcome:
    """How the refinement ended: the ``links`` of every level and their ``values``, whether
    the tolerance was ``met``, the one-line ``message``, the ``judged`` quantities and their
    ``bars`` (name: Convergence) at the last level, and the ``seconds`` of all levels."""

    links: tuple[int, ...]
    values: tuple[Mapping[str, float], ...]
    met: bool
    message: str
    judged: tuple[str, ...]
    bars: Mapping[str, Convergence]
    seconds: float


def judge(values: Sequence[Mapping[str, float]], acc: Accuracy, default: Sequence[str]
          ) -> tuple[bool, tuple[str, ...], dict[str, Convergence], str]:
    """(met, the judged names, their Convergence, the worst one in words) at these levels
    (three or more)."""
    names = acc.names or tuple(default)
    bars = {n: convergence([v[n] for v in values]) for n in names}
    judged = names if acc.names else tuple(n for n in names if bars[n].converged)
    if not judged:
        return False, (), bars, "no quantity converged (" + "; ".join(
            f"{n}: {bars[n].reason}" for n in names) + ")"
    worst = max(judged, key=lambda n: math.inf if not bars[n].converged
                else bars[n].uncertainty)
    b = bars[worst]
    said = (f"{worst} {b.reason}" if not b.converged else
            f"the largest bar, {worst}'s, is {b.uncertainty:.2g}")
    met = all(bars[n].converged and bars[n].uncertainty <= acc.tolerance for n in judged)
    return met, judged, bars, said


def refine_until(run: Callable[[int], tuple[Mapping[str, float], float]], n0: int,
                 acc: Accuracy, default: Sequence[str]) -> Outcome:
    """Run N = n0, 2 n0, 4 n0, ... until :func:`judge` is met, N would pass acc.n_max, or
    the time would pass acc.budget (module docstring). ``4 n0 <= acc.n_max`` is the
    caller's to check (three levels are the least that give an order)."""
    links: list[int] = []
    values: list[Mapping[str, float]] = []
    times: list[float] = []
    n = int(n0)
    while True:
        v, dt = run(n)
        links.append(n)
        values.append(v)
        times.append(float(dt))
        if len(links) >= 3:
            met, judged, bars, said = judge(values, acc, default)
            if met:
                return Outcome(tuple(links), tuple(values), True,
                               f"accuracy {acc.tolerance:g} met at N = {n}: {said} "
                               f"({_spent(times)})", judged, bars, sum(times))
        else:
            judged, bars, said = (), {}, "fewer than three levels, no bar"
        stop = _stop(links, times, acc)
        if stop:
            return Outcome(tuple(links), tuple(values), False,
                           f"accuracy {acc.tolerance:g} not met: stopped at N = {n}, {stop}; "
                           f"{said} ({_spent(times)})", judged, bars, sum(times))
        n *= 2


def _stop(links: list[int], times: list[float], acc: Accuracy) -> str:
    """Why the next level may not run ("" if it may)."""
    nxt = 2 * links[-1]
    if nxt > acc.n_max:
        return f"the next level, N = {nxt}, is beyond the bound {acc.n_max}"
    if acc.budget is None:
        return ""
    growth = GROWTH[0] if len(times) < 2 or times[-2] <= 0 else min(
        max(times[-1] / times[-2], GROWTH[0]), GROWTH[1])
    need = times[-1] * growth
    if sum(times) + need > acc.budget:
        return (f"the next level, N = {nxt}, about {need:.2g} s, would pass the budget of "
                f"{acc.budget:g} s")
    return ""


def _spent(times: list[float]) -> str:
    return f"{len(times)} level{'s' if len(times) > 1 else ''}, {sum(times):.3g} s"


__all__ = ["GROWTH", "Accuracy", "Outcome", "judge", "refine_until"]
