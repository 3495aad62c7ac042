"""``--refine`` and ``--accuracy``: the chain at N, 2N (, 4N, ...) links with the same
settings, and each true-error measure and influence extent (``stringsplice.measures``) at
the finest with the bar of that value (``stringsplice.gci``: Roache's grid-convergence
index), for ``simulate``, ``compare --chain`` and ``sweep --simulate``. ``--accuracy TOL``
doubles N from --n until the bars asked for are at most TOL (``stringsplice.accuracy``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

import click

from stringsplice import measure_table

from .config import given, where
from .output import format_value

if TYPE_CHECKING:
    from stringsplice.accuracy import Accuracy, Outcome

#: A run of one level (a Simulation).
S = TypeVar("S")

#: The finest chain --refine may ask for (simulate's bound on N).
MAX_N = 10_000
#: The suffixes refinement adds to a name.
SUFFIXES = ("_uncertainty", "_converged", "_convergence", "_order", "_richardson")
#: What --accuracy adds to the summary (and the file's attributes).
ACCURACY_KEYS = ("accuracy", "accuracy_of", "accuracy_met", "accuracy_message",
                 "accuracy_wall_time", "accuracy_nsteps")
#: The names refinement gives a bar, and what --accuracy judges by default (every converged
#: one of these: the true errors): the measures' declarations (light, no numpy).
REFINED = measure_table.REFINED
MEASURES = measure_table.JUDGED


def refine_levels(ctx: click.Context, n: int, refine: int | None,
                  accuracy: float | None = None) -> list[int]:
    """The chains' links: [N] without --refine or --accuracy (N's own bound is the
    command's), else N, 2N (, 4N; --accuracy starts with three); a usage error if the
    finest of them is beyond MAX_N, or if both are given."""
    if accuracy is not None and refine is not None:
        raise click.UsageError(f"give {where(ctx, 'refine')} or {where(ctx, 'accuracy')}, "
                               "not both: --accuracy chooses the levels itself.")
    if refine is None and accuracy is None:
        return [n]
    count = 3 if accuracy is not None else int(refine or 2)
    levels = [n * 2**k for k in range(count)]
    if levels[-1] > MAX_N:
        what = "accuracy" if accuracy is not None else "refine"
        raise click.BadParameter(
            f"--{what} runs N = {', '.join(map(str, levels))}"
            + (" at least" if accuracy is not None else "") + ": the finest is more than "
            "10^4 links (a run costs O(N^2)); lower --n", param_hint=where(ctx, what))
    return levels


def max_links(frames: int) -> int:
    """The most links --accuracy may reach with ``frames`` recorded frames: MAX_N, or fewer
    where frames x (N + 1) would pass the recorded values' bound (``chainopts``)."""
    from .chainopts import MAX_VALUES

    return max(2, min(MAX_N, MAX_VALUES // max(1, frames) - 1))


def accuracy_setting(ctx: click.Context, accuracy: float | None, names: Sequence[str],
                budget: float | None, n_max: int = MAX_N) -> Accuracy | None:
    """The ``stringsplice.accuracy.Accuracy`` of --accuracy, --accuracy-of, --budget (None
    without --accuracy; the other two refused without it). ``names`` may be repeated or
    comma-separated."""
    if accuracy is None:
        for name in ("accuracy_of", "budget"):
            if given(ctx, name):
                raise click.UsageError(f"{where(ctx, name)} applies to --accuracy only.")
        return None
    asked = tuple(x.strip() for item in names for x in str(item).split(",") if x.strip())
    bad = [x for x in asked if x not in REFINED]
    if bad:
        raise click.BadParameter(f"{bad[0]!r} is none of {', '.join(REFINED)}",
                                 param_hint=where(ctx, "accuracy_of"))
    from stringsplice.accuracy import Accuracy

    return Accuracy(float(accuracy), tuple(dict.fromkeys(asked)), n_max,
                    None if budget is None else float(budget))


def run_levels(levels: list[int], acc: Accuracy | None, run: Callable[[int], S],
               values: Callable[[S], Mapping[str, float]]) -> tuple[list[S], Outcome | None]:
    """The runs at ``levels`` (``run(n)``: one simulation), or with ``acc`` (an Accuracy)
    doubling from levels[0] as ``stringsplice.accuracy.refine_until`` decides; returns the
    runs and the Outcome (None without --accuracy). ``values(sim)``: its measures."""
    if acc is None:  # the finest first: its work is estimated (and refused) before any
        return [run(links) for links in reversed(levels)][::-1], None  # other level runs
    import time

    from stringsplice.accuracy import refine_until

    sims: list[S] = []

    def one(links: int) -> tuple[Mapping[str, float], float]:
        start = time.perf_counter()
        sims.append(run(links))
        return values(sims[-1]), time.perf_counter() - start

    return sims, refine_until(one, levels[0], acc, MEASURES)


def accuracy_values(outcome: Outcome, acc: Accuracy, sims: Sequence[Any]) -> dict[str, Any]:
    """What --accuracy reports: the tolerance, the names judged, whether it was met, the
    one-line message, and the wall time and steps of all levels' integrations."""
    return {"refine_n": list(outcome.links), "accuracy": acc.tolerance,
            "accuracy_of": list(outcome.judged),
            "accuracy_met": outcome.met, "accuracy_message": outcome.message,
            "accuracy_wall_time": float(sum(s.run.wall_time for s in sims)),
            "accuracy_nsteps": int(sum(s.run.nsteps for s in sims))}


def measured(levels: Sequence[Mapping[str, float]], links: Sequence[int],
             names: Sequence[str] | None = None) -> dict[str, Any]:
    """The measures and extents at the finest level; with more than one level also their
    bars, convergence (and order, Richardson estimate) and ``refine_n``, the links of
    every level."""
    from stringsplice.measures import refined

    names = REFINED if names is None else names
    if len(levels) == 1:
        return {n: levels[0][n] for n in names}
    return {**refined(levels, names), "refine_n": list(links)}


def with_uncertainty(values: Mapping[str, Any], name: str) -> str:
    """``values[name]`` for a table: "v ± u (order p)" when refined and converged,
    "v not converged (order p)" when not, the Richardson estimate beside a converged
    monotone one."""
    text = format_value(values[name])
    if f"{name}_converged" not in values:
        return text
    if not values[f"{name}_converged"]:
        return f"{text} {_not_converged(values[f'{name}_convergence'])}"
    u, p = values[f"{name}_uncertainty"], values.get(f"{name}_order")
    text += f" ± {u:.2g}"
    if p is not None and p == p and "monotone" in values[f"{name}_convergence"]:
        text += f" (order {p:.2f}, Richardson {values[f'{name}_richardson']:.6g})"
    elif p is not None and p == p:
        text += f" (order {p:.2f})"
    return text


def _not_converged(reason: str) -> str:
    return "not converged (" + reason.removeprefix("not converged (")


def file_attrs(values: Mapping[str, Any]) -> dict[str, Any]:
    """The refinement's numbers for a file's root attributes (NaN kept: HDF5 holds it;
    the levels' links as text, "100,200"; ``_converged`` as 1 or 0)."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        if k.endswith("refine_n") or k.endswith("accuracy_of"):
            out[k] = ",".join(map(str, v))
        elif any(k.endswith(s) for s in SUFFIXES) or any(k.endswith(a) for a in
                                                          ACCURACY_KEYS[2:]):
            out[k] = int(v) if isinstance(v, bool) else v
        elif k.endswith("accuracy"):
            out[k] = v
    return out
