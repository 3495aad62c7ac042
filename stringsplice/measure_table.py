"""The true-error measures and the influence extents, each declared once.

A :class:`Measure` says a measure's name, unit, meanings (simulate's summary, a sweep's
column, anyone's data in ``compare``), what kind it is, and where it appears; the function
that computes it is ``stringsplice.measures``' function registered under its name
(``@computes("name")``). From this table alone come: the results (``measures.Measures``,
``kinksweep.KinkResult``), the summaries, tables, JSON and file attributes
(``io.names``), the sweep's columns, refinement's bars (``measures.refined``, the command
line's ``--accuracy-of``), ``--accuracy``'s default, the sweep's least and best kinks, the
progress line, ``plot.kinks``' panels and ``studies/kinks.py``. Adding a measure is its
declaration here, its function there, and its test. Light: no numpy (``--accuracy-of`` is
checked while the command line parses).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class Measure:
    """One measure's declaration.

    name, unit : as every output names it. meaning : simulate's summary row (the chain
    against the pseudosolution). sweep : ``sweep --simulate``'s column (default: meaning).
    data : ``compare``'s row for anyone's data (empty: not in compare's table).
    kind : "measure" (a true error) or "extent" (where the error lives).
    judged : in --accuracy's default and located by ``sweep --simulate``'s best kink.
    headline : in the sweep's least grid kinks, its progress line, ``plot.kinks`` and
        ``studies/kinks.py``. label : how those say it ("deviation at t = 0").
    panel, color, legend : ``plot.kinks``' panel ("a" or "b"), colour and legend; ``short``
        the legend beside a start model's name (default: legend).
    progress : the progress line's words (default: label).
    non_negative : never negative (a sidecar's row is checked for it).
    """

    name: str
    unit: str
    meaning: str
    sweep: str = ""
    data: str = ""
    kind: Literal["measure", "extent"] = "measure"
    judged: bool = False
    headline: bool = False
    label: str = ""
    panel: str = ""
    color: str = ""
    legend: str = ""
    short: str = ""
    progress: str = ""
    non_negative: bool = True


def _extent(fraction: str, key: str, when: str) -> Measure:
    return Measure(f"extent_{key}", "L", f"largest s where |X_chain - X_pseudo| > {fraction} "
                   f"of its max over s, {when}", kind="extent")


#: Every measure, in order: the order of tables, columns and refinement's names.
TABLE: tuple[Measure, ...] = (
    Measure("deviation_at_zero", "1",
            "max over s of |X_chain - X_pseudo| / L at t = 0 (NaN: no such frame)",
            sweep="chain against pseudosolution at t = 0, max over s of |dX| / L",
            data="max over s of |X - X_pseudo| / L at t = 0 (NaN: no such frame)",
            judged=True, headline=True, label="deviation at t = 0", panel="a", color="C0",
            legend="at t = 0"),
    Measure("max_deviation", "1", "max over frames and s of |X_chain - X_pseudo| / L",
            data="max over frames and s of |X - X_pseudo| / L", judged=True, headline=True,
            label="deviation, max over the window", panel="a", color="C1",
            legend="max over the window", progress="max"),
    Measure("final_deviation", "1", "the same at t1",
            sweep="chain against pseudosolution at t1, max over s of |dX| / L",
            data="the same at the last frame", judged=True),
    Measure("free_end_acceleration_error", "1",
            "median of |a_chain - a_pseudo| / |a_pseudo| at s = 0 over the frames "
            "free_end_acceleration_from <= t < 0, a from second differences in t over the "
            "frames: the analogue of E",
            sweep="median over the frames t_c <= t < 0 (t_c: the start's wave has crossed "
                  "the bulk) of |a_chain - a_pseudo| / |a_pseudo| at s = 0 (second "
                  "differences in t), compare E",
            data="median |a - a_pseudo| / |a_pseudo| at s = 0 over the frames t_c <= t < 0, "
                 "t_c when the start's wave has crossed the bulk (the analogue of E; "
                 "docs/simulation.md)",
            judged=True, headline=True, label="free-end acceleration error", panel="b",
            color="C2",
            legend=r"$|a_\mathrm{chain} - a_\mathrm{pseudo}| / |a_\mathrm{pseudo}|$"
                   " at $s = 0$", short="acceleration error"),
    _extent("10%", "10_at_zero", "at t = 0"),
    _extent("1%", "1_at_zero", "at t = 0"),
    _extent("10%", "10_median", "median over the frames t0 < t < 0"),
    _extent("1%", "1_median", "median over the frames t0 < t < 0"),
)
BY_NAME = {m.name: m for m in TABLE}
#: The true errors, then the extents, by name (``measures.MEASURES``, ``EXTENTS``).
MEASURES = tuple(m.name for m in TABLE if m.kind == "measure")
EXTENTS = tuple(m.name for m in TABLE if m.kind == "extent")
#: Everything refinement gives a bar: the measures, then the extents.
REFINED = tuple(m.name for m in TABLE)
#: What --accuracy judges by default and the sweep's best kink locates.
JUDGED = tuple(m.name for m in TABLE if m.judged)
#: The sweep's least grid kinks, progress line, plot and study.
HEADLINE = tuple(m.name for m in TABLE if m.headline)

__all__ = ["BY_NAME", "EXTENTS", "HEADLINE", "JUDGED", "MEASURES", "REFINED", "TABLE",
           "Measure"]
