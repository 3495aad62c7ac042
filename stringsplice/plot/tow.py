"""Figures of a tow file (``kind = "tow"``): a chain towed along any path, no
pseudosolution beside it (``stringsplice plot``).

* :func:`towed_figure` — (a) snapshots of the chain, coloured by time, with the towed end's
  path and the free end's; (b) the energy balance: KE + PE - (KE + PE)(t0) beside the tow's
  work, and their difference.

Lines carry gids (``chain-snapshot-3``, ``free-end``, ``towed-end``, ``energy``, ``work``).
Registered in ``plot.RENDERERS`` as kind "tow".
"""

from __future__ import annotations

import matplotlib as mpl
from matplotlib.figure import Figure

from ..io.reader import Contents
from .style import CMAP, PANEL_WIDTH, label, snapshot_indices, style, units


def towed_figure(c: Contents) -> Figure:
    """Snapshots and trajectories at equal aspect, and the energy balance."""
    g, fr = c.groups["nodes"], c.groups["frames"]
    t = g["t"]
    idx = snapshot_indices(t.size)
    with style():
        fig = Figure(figsize=(2 * PANEL_WIDTH + 1.0, PANEL_WIDTH + 0.6), layout="constrained")
        ax, bx = fig.subplots(1, 2)
        norm = mpl.colors.Normalize(float(t[0]), float(t[-1]))
        cmap = mpl.colormaps[CMAP]
        for i in idx:
            ax.plot(g["x"][i], g["y"][i], color=cmap(norm(t[i])), lw=1.2,
                    gid=f"chain-snapshot-{i}")
        ax.plot(fr["x_tow"], fr["y_tow"], color="k", lw=1.0, gid="towed-end",
                label="towed end")
        ax.plot(fr["x_free"], fr["y_free"], color="C3", lw=0.7, alpha=0.7, gid="free-end",
                label="free end")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(label("x", units(c, "nodes", "x")))
        ax.set_ylabel(label("y", units(c, "nodes", "y")))
        ax.legend(loc="best", frameon=False)
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="t")
        a = c.attrs
        ax.set_title(f"(a) N = {a['n']}, g = {float(a['gravity']):.3g}, "
                     f"{idx.size} snapshots")
        ke, pe, w = fr["kinetic"], fr["potential"], fr["work"]
        bx.plot(fr["t"], ke - ke[0] + pe - pe[0], color="C0", gid="energy",
                label="KE + PE - (KE + PE)(t0)")
        bx.plot(fr["t"], w, color="k", ls=":", gid="work", label="tow work")
        bx.plot(fr["t"], fr["energy_residual"], color="C3", gid="residual",
                label="difference")
        bx.set_xlabel(label("t", units(c, "frames", "t")))
        bx.set_ylabel(label("E", units(c, "frames", "kinetic")))
        bx.legend(loc="best", frameon=False)
        bx.set_title("(b) energy balance")
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"towed": ...} if the file holds nodes and frames."""
    if "nodes" in c and "frames" in c:
        return {"towed": towed_figure(c)}
    return {}
