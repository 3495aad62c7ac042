"""Figures of a tow file (``kind = "tow"``): a chain towed along any path, no
pseudosolution beside it (``stringsplice plot``).

* :func:`towed_figure` — (a) the towed end's path and the free end's, coloured by time;
  (b) the energy balance: KE + PE - (KE + PE)(t0) beside the tow's work, and (c) their
  difference on its own axis (it is a small fraction of either); (d) a row of snapshots,
  each in its own panel on one scale (a whip's overlaid snapshots tangle into a knot).

Between frames the free end moves fast (a whip's crack), so its path is drawn as the cubic
through each frame's position and velocity (:func:`.style.hermite_path`), not as a polygon
through the positions. Lines carry gids (``chain-snapshot-3``, ``free-end``,
``free-end-frames``, ``towed-end``, ``energy``, ``work``, ``residual``). Registered in
``plot.RENDERERS`` as kind "tow".
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from ..io.reader import Contents
from .simulate import handle_panel
from .style import CMAP, aspect, hermite_path, label, padded, style, units, units_tex

#: Snapshots in (d)'s rows, evenly spaced over the frames, and panels per row.
FILM_FRAMES, FILM_COLUMNS = 8, 4


def free_end_path(c: Contents) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, x, y) of the free end (s = 0), dense between the frames: the cubic through the
    frames' positions and velocities where the file has them, else the frames."""
    g, fr = c.groups["nodes"], c.groups["frames"]
    x, y = fr.get("x_free", g["x"][:, 0]), fr.get("y_free", g["y"][:, 0])
    if "vx" in g and "vy" in g:
        return hermite_path(g["t"], x, y, g["vx"][:, 0], g["vy"][:, 0])
    return g["t"], x, y


def time_text(c: Contents) -> str:
    """The time axis's and colour bar's label, with the file's unit: ``time t [τ]``."""
    return label("t", units(c, "frames", "t"), "time")


def _paths(ax: Axes, c: Contents, norm: Any) -> Any:
    """(a): both ends' paths; the free end's coloured by time, its frames dotted."""
    fr = c.groups["frames"]
    ax.plot(fr["x_tow"], fr["y_tow"], color="k", lw=1.0, gid="towed-end", label="towed end")
    t, x, y = free_end_path(c)
    pts = np.c_[x, y]
    lc = LineCollection(list(np.stack([pts[:-1], pts[1:]], axis=1)), cmap=mpl.colormaps[CMAP],
                        norm=norm, lw=1.1, gid="free-end-t", zorder=3)
    lc.set_array(0.5 * (t[:-1] + t[1:]))
    ax.add_collection(lc)
    ax.plot(x, y, lw=0, gid="free-end")  # the drawn path's points, for tests and users
    ax.plot(fr.get("x_free", []), fr.get("y_free", []), ls="none", marker=".", ms=2.0,
            color="0.35", gid="free-end-frames", label="free end at the frames", zorder=4)
    ax.plot([], [], color=mpl.colormaps[CMAP](0.6), lw=1.1,
            label="free end (cubic between the frames)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel(label("x", units(c, "nodes", "x")))
    ax.set_ylabel(label("y", units(c, "nodes", "y")))
    # under the axes: the paths fill them (a figure-eight left no corner free)
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=1, frameon=False)


def _energies(bx: Axes, cx: Axes, c: Contents) -> None:
    """(b) the energy and the tow's work; (c) their difference, on its own axis."""
    fr = c.groups["frames"]
    ke, pe, w = fr["kinetic"], fr["potential"], fr["work"]
    eu = units(c, "frames", "kinetic")
    # the title says which is which: a legend lay on the curves wherever it went
    bx.plot(fr["t"], ke - ke[0] + pe - pe[0], color="C0", lw=2.6, alpha=0.45,
            solid_capstyle="butt", gid="energy")
    bx.plot(fr["t"], w, color="k", ls="--", lw=1.0, gid="work", zorder=3)
    bx.set_ylabel(label("E", eu, "energy"))
    bx.set_title("(b) KE + PE $-$ (KE + PE)($t_0$), pale;\nthe tow's work, dashed",
                 loc="left")
    bx.tick_params(labelbottom=False)
    cx.plot(fr["t"], fr["energy_residual"], color="C3", lw=1.0, gid="residual")
    cx.axhline(0.0, color="0.6", lw=0.6)
    cx.set_ylabel(label("E", eu, "difference"))
    cx.set_title("(c) their difference (the balance's error)", loc="left")
    cx.set_xlabel(time_text(c))
    cx.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))


def _film(axes: list[Axes], c: Contents) -> None:
    """(d): FILM_FRAMES snapshots, one per panel, on one scale; the towed end's whole path
    faint behind each, the free end's path up to that instant (grey) and the free end
    (a dot)."""
    g, fr = c.groups["nodes"], c.groups["frames"]
    t = g["t"]
    pick = np.unique(np.round(np.linspace(0, t.size - 1, len(axes))).astype(int))
    box = [padded(np.r_[np.ravel(g[n]), fr[f"{n}_tow"]]) for n in ("x", "y")]
    tu = units_tex(units(c, "frames", "t"))
    tf, xf, yf = free_end_path(c)
    for k, (ax, i) in enumerate(zip(axes, pick, strict=False)):
        ax.plot(fr["x_tow"], fr["y_tow"], color="0.75", lw=0.7)
        upto = tf <= t[i]
        ax.plot(xf[upto], yf[upto], color="0.55", lw=0.6)
        # one colour: the title gives the instant, and (a)'s colour bar is (a)'s alone
        ax.plot(g["x"][i], g["y"][i], color="C3", lw=1.5, gid=f"chain-snapshot-{i}")
        ax.plot(g["x"][i, :1], g["y"][i, :1], "o", ms=2.5, color="k")
        ax.set_title(("(d) " if k == 0 else "") + f"t = {float(t[i]):.3g} {tu}", loc="left")
        ax.set_xlim(*box[0])
        ax.set_ylim(*box[1])
        ax.set_aspect("equal", adjustable="box")
        if k % FILM_COLUMNS:
            ax.tick_params(labelleft=False)
        else:
            ax.set_ylabel(label("y", units(c, "nodes", "y")))
        if k >= len(axes) - FILM_COLUMNS:
            ax.set_xlabel(label("x", units(c, "nodes", "x")))
    for ax in axes[len(pick):]:
        ax.set_visible(False)


def towed_figure(c: Contents) -> Figure:
    """The four panels of the module docstring."""
    g = c.groups["nodes"]
    t = g["t"]
    norm = mpl.colors.Normalize(float(t[0]), float(t[-1]) if t[-1] > t[0] else t[0] + 1)
    xs = np.r_[np.ravel(g["x"]), c.groups["frames"]["x_tow"]]
    ys = np.r_[np.ravel(g["y"]), c.groups["frames"]["y_tow"]]
    rows = -(-FILM_FRAMES // FILM_COLUMNS)
    film = rows * (1.6 * aspect(xs, ys) + 0.45) + 0.3
    with style():
        heights = [4.3, 2.4, film] if "handle_power" in c.groups["frames"] else [4.3, film]
        fig = Figure(figsize=(7.6, sum(heights)), layout="constrained")
        halves: Any = fig.subfigures(len(heights), 1, height_ratios=heights)
        top, bottom = halves[0], halves[-1]
        handle = halves[1] if len(heights) == 3 else None
        panels = top.subplot_mosaic([["a", "b"], ["a", "c"]], height_ratios=[1.7, 1.0])
        ax, bx, cx = panels["a"], panels["b"], panels["c"]
        cx.sharex(bx)
        _paths(ax, c, norm)
        a = c.attrs
        ax.set_title(f"(a) the ends' paths: N = {a['n']}, g = {float(a['gravity']):.3g}",
                     loc="left")
        top.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=mpl.colormaps[CMAP]), ax=ax,
                     label=time_text(c), shrink=0.8, pad=0.02)
        _energies(bx, cx, c)
        if handle is not None:  # (e) the whole width, under (a)-(c)
            handle_panel(handle.subplots(), c, c.groups["frames"]["t"], time_text(c))
        film_axes = list(bottom.subplots(rows, FILM_COLUMNS).ravel())
        _film(film_axes, c)
        for a_ in (ax, bx, cx, *film_axes):
            a_.grid(True, lw=0.3, alpha=0.5)
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"towed": ...} if the file holds nodes and frames."""
    if "nodes" in c and "frames" in c:
        return {"towed": towed_figure(c)}
    return {}
