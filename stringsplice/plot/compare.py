"""The figure of a compare file (``stringsplice plot``): someone's motion against the
pseudosolution (and our chain, if it ran).

(a) the deviation max_s |X - X_pseudo| / L and the free end's distance against t (and the
chain's, and the data against the chain); (b) the free end's acceleration error beside E
(both ratios of accelerations); (c) the tension error (or, without sigma, the length
error); (d) snapshots, the data (solid) over the pseudosolution (dashed). Lines carry gids
and plot the file's arrays unchanged. Registered in ``plot.RENDERERS`` as kind "compare".
"""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..io.reader import Contents
from .style import CMAP, label, scene_text, snapshot_indices, style, time_label, units


def _deviations(ax: Axes, c: Contents) -> None:
    fr = c.groups["frames"]
    t = fr["t"] / float(c.attrs["half_window"])
    # the data's deviation a wide pale band, the others thin on top: where the chain
    # follows the data (its purpose) the data's curve still shows around it
    ax.plot(t, fr["deviation"], color="C0", lw=3.2, alpha=0.45, solid_capstyle="butt",
            gid="deviation", label=r"$\max_s |X - X_\mathrm{pseudo}| / L$")
    per_length = 1 / float(c.attrs["length"])
    series = (("free_end_distance", "C1", "free-end distance / L", per_length),
              ("chain_deviation", "C2",
               r"chain: $\max_s |X_\mathrm{chain} - X_\mathrm{pseudo}| / L$", 1.0),
              ("data_chain_deviation", "C3", r"$\max_s |X - X_\mathrm{chain}| / L$", 1.0))
    for name, col, text, f in series:
        if name in fr:
            ax.plot(t, fr[name] * f, color=col, gid=name.replace("_", "-"), label=text,
                    lw=1.1, ls="--" if name.startswith("chain") else "-", zorder=3)
    _log_deviations(ax, [fr[n] * f for n, *_, f in series if n in fr] + [fr["deviation"]])


#: The decades a deviation axis shows at most below its largest value.
DECADES = 3


def _log_deviations(ax: Axes, curves: list[np.ndarray]) -> None:
    """A log axis when the deviations span more than a decade (the data against our chain,
    about 0.005, beside deviations from the pseudosolution near 0.5 were a flat line on a
    linear axis), from the least positive value (at most DECADES below the largest);
    zeros (the first frame, where both start alike) then lie below the axis."""
    v = np.concatenate([np.ravel(c) for c in curves])
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0 or v.max() <= 10 * v.min():
        return
    top = float(v.max())
    ax.set_yscale("log")
    ax.set_ylim(max(float(v.min()), top * 10.0 ** -DECADES) / 1.5, top * 1.5)


def compare_figure(c: Contents) -> Figure:
    """The four panels of the module docstring."""
    fr, g, acc = c.groups["frames"], c.groups["nodes"], c.groups["acceleration"]
    T = float(c.attrs["half_window"])  # times are shown as t/T_half, as in every figure
    t, E = fr["t"], float(c.attrs["E"])
    with style():
        fig = Figure(figsize=(9.0, 7.2), layout="constrained")
        (ax, bx), (cx, dx) = fig.subplots(2, 2)
        _deviations(ax, c)
        ax.set_title("(a) positions against the pseudosolution")
        if acc["t"].size:
            bx.semilogy(acc["t"] / T, np.maximum(acc["free_end_acceleration_error"], 1e-300),
                        color="C2", marker=".", gid="free-end-acceleration-error",
                        label=r"$|a - a_\mathrm{pseudo}| / |a_\mathrm{pseudo}|$ at $s = 0$")
        else:
            bx.text(0.5, 0.5, "not compared: the data need s = 0 and 3 frames", ha="center",
                    va="center", transform=bx.transAxes)
        bx.axhline(E, color="C3", ls=":", lw=1.0, gid="E", label=f"E = {E:.3g}")
        bx.set_title("(b) free-end acceleration error, and E")
        name = "tension_error" if "tension_error" in fr else "length_error"
        cx.plot(t / T, fr[name], color="C4", gid=name.replace("_", "-"))
        cx.set_ylabel(f"{name.replace('_', ' ')} [{units(c, 'frames', name)}]")
        cx.set_title("(c) " + ("tension error" if name == "tension_error" else
                               "length error (no sigma in the data)"))
        norm = mpl.colors.Normalize(float(t[0]), float(t[-1]) if t[-1] > t[0] else t[0] + 1)
        for i in snapshot_indices(t.size, 9):
            col = mpl.colormaps[CMAP](norm(t[i]))
            dx.plot(g["x_pseudo"][i], g["y_pseudo"][i], color=col, ls="--", lw=0.9,
                    gid=f"pseudo-snapshot-{i}")
            dx.plot(g["x"][i], g["y"][i], color=col, lw=1.3, gid=f"data-snapshot-{i}")
        dx.set_aspect("equal", adjustable="datalim")
        dx.set_title("(d) data (solid), pseudosolution (dashed)")
        dx.set_xlabel(label("x", units(c, "nodes", "x")))
        dx.set_ylabel(label("y", units(c, "nodes", "y")))
        dx.figure.colorbar(mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(
            float(t[0]) / T, float(t[-1]) / T if t[-1] > t[0] else (t[0] + 1) / T),
            cmap=mpl.colormaps[CMAP]), ax=dx, label=time_label(), shrink=0.8, pad=0.02)
        ax.set_ylabel("deviation / L")
        for a in (ax, bx, cx):
            a.set_xlabel(time_label())
        # (a)'s and (b)'s data fill the axes: their legends go below them
        for a in (ax, bx):
            a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=2, frameon=False)
        for a in (ax, bx, cx, dx):
            a.grid(True, lw=0.3, alpha=0.5)
        words = scene_text(c.attrs["scene"])
        fig.suptitle(f"{c.attrs['source']} against the pseudosolution"
                     f"{' (' + words + ')' if words else ''}: kink "
                     f"{float(c.attrs['kink']):.4g} rad, E = {E:.3g}")
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"compare": the figure}, if the file holds a comparison."""
    return {"compare": compare_figure(c)} if "frames" in c and "nodes" in c else {}
