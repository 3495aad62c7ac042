"""The figure of a sweep file: E, c and d^2 against the kink, E's minimum marked."""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..io.reader import Contents
from .style import label, style

SWEEP_TITLES = {
    "E": r"(a) relative error $E$ of the end segment (eq. properr)",
    "E-closeup": r"(b) $E$ where it 'hovers', linear scale",
    "c": r"(c) $c$: $s_m^{3/2} = (c^2 + 1)\,t^2/\tilde\mu$ (eq. sm)",
    "d2": r"(d) $d^2$: $A = \frac{4}{9}\,\mu\, d^2 s_m / t^2$ (eq. slope)",
}
#: The paper's "jumps in tangential angle of magnitudes less than about pi/2 - 1".
FLAT_KINK = np.pi / 2 - 1


def closeup_mask(k: np.ndarray, kmin: float) -> np.ndarray:
    """The kinks of panel (b): those up to pi/2 - 1 (or 1.5 x the minimum, if larger)."""
    near = k <= max(FLAT_KINK, 1.5 * kmin)
    return near if near.sum() >= 2 else np.ones(k.shape, dtype=bool)


def sweep_figure(c: Contents) -> Figure:
    """(a) E against kink (log scale if it spans decades), (b) a linear close-up of E's
    shallow minimum, (c) c and (d) d^2 against kink; the minimum of E marked."""
    g = c.groups["sweep"]
    k, E = g["kink"], g["E"]
    a = c.attrs
    kmin, emin = float(a["minimum_kink"]), float(a["minimum_E"])
    inside = bool(a["minimum_in_range"])
    marker = "." if k.size < 40 else None
    near = closeup_mask(k, kmin)
    # a close-up of the whole grid (a narrow sweep) would repeat (a): then (b) is the
    # slope dE/dkink instead, whose zero is the minimum the root finder locates
    whole = bool(near.all()) and k.size >= 3 and bool(np.all(np.diff(k) > 0))
    closeup = ("dE", (k, np.gradient(E, k))) if whole else ("E-closeup", (k[near], E[near]))
    series = {"E": (k, E), closeup[0]: closeup[1], "c": (k, g["c"]), "d2": (k, g["d2"])}
    with style():
        fig = Figure(figsize=(7.6, 5.4), layout="constrained")
        axes = fig.subplots(2, 2).ravel()
        for ax, (gid, (x, y)) in zip(axes, series.items(), strict=True):
            name = gid.split("-")[0]
            ax.plot(x, y, color="k", lw=1.2, marker=marker, gid=gid)
            if gid == "dE":
                ax.axhline(0.0, color="0.6", lw=0.6)
                ax.set_ylabel(r"$dE / d(\phi_b - \phi_e)$ [1/rad]")
            else:
                ax.set_ylabel(label(name, c.info["sweep"][name].get("units")))
            title = SWEEP_TITLES.get(gid, "(b) the slope of $E$ (central differences)")
            if gid == "E-closeup" and near.all():
                title = "(b) $E$, linear scale"
            ax.set_title(title, loc="left")
            ax.set_xlabel(label("kink", "rad", "kink"))
            ax.grid(True, lw=0.3, alpha=0.5)
            if x[-1] > x[0]:
                ax.set_xlim(x[0], x[-1])
            if inside and x[0] <= kmin <= x[-1]:
                ax.axvline(kmin, color="C3", lw=0.8, ls="--", gid=f"{gid}-minimum",
                           label=f"least $E$, kink {kmin:.4g} rad")
            if x[0] < FLAT_KINK < x[-1] and gid not in ("E-closeup", "dE"):
                ax.axvline(FLAT_KINK, color="0.5", lw=0.8, ls=":", gid=f"{gid}-flat",
                           label=r"$\pi/2 - 1$ (the paper's flat range ends)")

        if np.all(E > 0) and E.max() > 10 * E.min():
            _log_axis(axes[0], E)
        cs = g["c"]
        if np.nanmax(cs) > 1e3:
            # c = 1.5 tan(kink) grows without bound near pi/2: linear up to 1, logarithmic
            # beyond (c = 0 at kink 0 rules out a plain log axis)
            axes[2].set_yscale("symlog", linthresh=1.0, linscale=0.5)
            axes[2].set_ylim(0.0, 2.0 * float(np.nanmax(cs)))  # c >= 0
            axes[2].set_title(SWEEP_TITLES["c"] + ", symlog axis", loc="left")
        _mark_minimum(axes, series, kmin, emin, inside)
        _line_key(fig, axes)
        kinks = "1 kink" if k.size == 1 else f"{k.size} kinks"
        fig.suptitle(f"The splice against the kink: {kinks} from {k[0]:.4g} to "
                     f"{k[-1]:.4g} rad")
    return fig


def _mark_minimum(axes: Any, series: dict[str, Any], kmin: float, emin: float,
                  inside: bool) -> None:
    """E's minimum as a dot on (a) and (b), and its values written in (b) beside the
    minimum's dashed line, on the side with more room, never across it."""
    # four digits: the figure shows where the minimum is; the table and --json give all
    text = f"least E = {emin:.4g}\nat kink {kmin:.4g} rad"
    for ax, (gid, (x, _)) in zip(axes[:2], list(series.items())[:2], strict=True):
        if inside and x[0] <= kmin <= x[-1]:  # on the slope panel, its zero
            ax.plot([kmin], [0.0 if gid == "dE" else emin], ls="none", marker="o",
                    color="C3", ms=5, gid=f"{gid}-least")
    if not inside:
        text += "\n(outside this range)"
    x0, x1 = axes[1].get_xlim()
    left = (kmin - x0) / (x1 - x0) > 0.5 if inside and x1 > x0 else False
    # and at the top or the bottom of that side, whichever the curve leaves free there
    (x, y), (y0, y1) = list(series.values())[1], axes[1].get_ylim()
    side = (x <= 0.5 * (x0 + x1)) if left else (x >= 0.5 * (x0 + x1))
    high = bool(side.any() and y1 > y0 and np.nanmax(y[side]) > y0 + 0.6 * (y1 - y0))
    axes[1].text(0.02 if left else 0.98, 0.05 if high else 0.95, text,
                 transform=axes[1].transAxes, ha="left" if left else "right",
                 va="bottom" if high else "top", color="C3", fontsize=7.5,
                 bbox={"fc": "white", "ec": "none", "alpha": 0.85}, zorder=5)


def _line_key(fig: Figure, axes: Any) -> None:
    """What the vertical lines are, once for all four panels, under them (in a panel the
    key lay across the lines it names)."""
    seen: dict[str, Any] = {}
    for ax in axes:
        for h, text in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(text, h)
    if seen:
        fig.legend(list(seen.values()), list(seen), loc="outside lower center",
                   ncols=len(seen), frameon=False)


def figures(c: Contents) -> dict[str, Figure]:
    """{"sweep": the figure}, if the file holds a sweep (and "true-error", plot.kinks,
    if it holds sweep --simulate's columns)."""
    from . import kinks

    return {"sweep": sweep_figure(c), **kinks.figures(c)} if "sweep" in c else {}


def _log_axis(ax: Any, E: Any) -> None:
    """Panel (a) on a log scale, for E spanning more than a decade."""
    ax.set_yscale("log")
    if E.max() <= 1e3 * E.min():
        # a few decades (the default range): 1-2-5 ticks, as plain numbers
        ax.yaxis.set_major_locator(mpl.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(mpl.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    # more (near pi/2, E grows without bound): matplotlib's own decade ticks, since
    # subs over many decades leave LogLocator no ticks at all
    lo, hi = ax.get_xlim()
    if lo < FLAT_KINK < hi:
        # only where its line is drawn: placed in data coordinates outside a narrow range
        # (a sweep near pi/2) it lay 10^9 pixels away and broke the layout and FreeType's
        # rasterizer ("raster overflow")
        ax.annotate(r"$\pi/2 - 1$", xy=(FLAT_KINK, 1.0), xycoords=("data", "axes fraction"),
                    xytext=(3, -11), textcoords="offset points", color="0.4")
