"""The true error against the kink (``sweep --simulate`` files, and docs/kinks.md).

(a) the chain's deviation from the pseudosolution, max_s |X_chain - X_ps| / L, at t = 0
and over the window; (b) the free end's acceleration error |a_chain - a_ps| / |a_ps| (the
median over the frames t_c <= t < 0, ``stringsplice.measures``) beside E (eq. properr):
both are relative errors of the end's acceleration. E's minimum and each curve's least
grid kink are marked. Error bars, if given, are the difference from a coarser chain
(docs/kinks.md; a sweep file's ``<measure>_uncertainty`` columns, from ``sweep --simulate
--refine``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from ..io.reader import Contents
from ..measure_table import HEADLINE, TABLE
from .style import label, style

#: Panel (a)'s curves and panel (b)'s, from the measures' declarations (``measure_table``):
#: (name, colour, legend, legend beside a start model).
PANELS = tuple((m.name, m.color, m.legend, m.short or m.legend) for m in TABLE
               if m.panel == "a")
PANEL_B = tuple((m.name, m.color, m.legend, m.short or m.legend) for m in TABLE
                if m.panel == "b")


def true_error_figure(kink: np.ndarray, E: np.ndarray, cols: Mapping[str, np.ndarray],
                      e_min: float | None = None,
                      bars: Mapping[str, np.ndarray] | None = None,
                      title: str = "") -> Figure:
    """The two panels of the module docstring; ``bars`` by column name (or None)."""
    bars = bars or {}
    with style():
        fig = Figure(figsize=(9.0, 3.8), layout="constrained")
        ax, bx = fig.subplots(1, 2)
        for a, panel in ((ax, PANELS), (bx, PANEL_B)):
            for name, col, text, _ in panel:
                a.errorbar(kink, cols[name], yerr=bars.get(name), color=col, marker=".",
                           capsize=2, lw=1.0, gid=name, label=text)
        ax.set_ylabel(r"$\max_s |X_\mathrm{chain} - X_\mathrm{pseudo}| / L$")
        ax.set_title("(a) the chain against the pseudosolution", loc="left")
        bx.plot(kink, E, color="k", lw=1.2, gid="E", label="E (eq. properr)")
        bx.set_yscale("log")
        bx.set_title("(b) the free end's acceleration error, and E", loc="left")
        for a, names in ((ax, [p[0] for p in PANELS]), (bx, [p[0] for p in PANEL_B])):
            for n in names:
                v = np.asarray(cols[n])
                if np.isfinite(v).any():
                    i = int(np.nanargmin(v))
                    a.plot([kink[i]], [v[i]], "o", mfc="none", color="C3", ms=8,
                           gid=f"{n}-least", label="least on the grid" if n == names[0]
                           else None)
            if e_min is not None and kink[0] <= e_min <= kink[-1]:
                a.axvline(e_min, color="C3", ls="--", lw=0.8, gid="E-minimum",
                          label=f"E's minimum, kink {e_min:.3f} rad")
            a.set_xlabel(label("kink", "rad", "kink"))
            a.grid(True, lw=0.3, alpha=0.5)
            a.legend(loc="best", frameon=False)
        if title:
            fig.suptitle(title)
    return fig


STYLES = ({"ls": "-", "marker": "."}, {"ls": "--", "marker": "x"})


def start_models_figure(kink: np.ndarray, E: np.ndarray,
                        runs: Mapping[str, tuple[Mapping[str, np.ndarray],
                                                 Mapping[str, np.ndarray]]],
                        e_min: float | None = None, title: str = "") -> Figure:
    """The two panels of the module docstring for several start models at once: ``runs``
    maps a start model to its (columns, bars); each start model has its line style."""
    with style():
        fig = Figure(figsize=(10.0, 4.2), layout="constrained")
        ax, bx = fig.subplots(1, 2)
        curves = [*((ax, n, c, t) for n, c, _, t in PANELS),
                  *((bx, n, c, t) for n, c, _, t in PANEL_B)]
        for (start, (cols, bars)), st in zip(runs.items(), STYLES, strict=False):
            for a, name, col, text in curves:
                v = np.asarray(cols[name])
                a.errorbar(kink, v, yerr=bars.get(name), color=col, capsize=2, lw=1.0,
                           ms=4, gid=f"{name}-{start}", label=f"{text}, start={start}", **st)
                if np.isfinite(v).any():
                    i = int(np.nanargmin(v))
                    a.plot([kink[i]], [v[i]], "o", mfc="none", color="C3", ms=8,
                           gid=f"{name}-{start}-least")
        for a in (ax, bx):  # one legend entry for all the circles
            a.plot([], [], "o", mfc="none", color="C3", ms=8, label="least on the grid")
        bx.plot(kink, E, color="k", lw=1.2, gid="E", label="E (eq. properr)")
        bx.set_yscale("log")
        ax.set_ylabel(r"$\max_s |X_\mathrm{chain} - X_\mathrm{pseudo}| / L$")
        ax.set_title("(a) the chain against the pseudosolution", loc="left")
        bx.set_ylabel(r"$|a_\mathrm{chain} - a_\mathrm{pseudo}| / |a_\mathrm{pseudo}|$"
                      " at $s = 0$; E")
        bx.set_title("(b) the free end's acceleration error, and E", loc="left")
        for a in (ax, bx):
            if e_min is not None and kink[0] <= e_min <= kink[-1]:
                a.axvline(e_min, color="C3", ls="--", lw=0.8, gid="E-minimum",
                          label=f"E's minimum, kink {e_min:.3f} rad")
            a.set_xlabel(label("kink", "rad", "kink"))
            a.grid(True, lw=0.3, alpha=0.5)
            a.legend(loc="best", frameon=False, fontsize="small")
        if title:
            fig.suptitle(title)
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"true-error": the figure}, if the sweep file holds simulated columns."""
    g = c.groups.get("sweep", {})
    if not all(n in g for n in HEADLINE):
        return {}
    a = c.attrs
    bars = {n: g[f"{n}_uncertainty"] for n in HEADLINE if f"{n}_uncertainty" in g}
    title = (f"True error against the kink: chains of N = {a.get('simulate_n')} links, "
             f"scene {a.get('scene')}"
             + (" (bars: |v_2N - v_N|, --refine)" if bars else ""))
    return {"true-error": true_error_figure(g["kink"], g["E"], g,
                                            float(a["minimum_kink"]), bars=bars,
                                            title=title)}
