"""Figures of a simulate file: the chain over the pseudosolution (``stringsplice plot``).

* :func:`overlay_figure` — (a) snapshots of the chain (solid) over the pseudosolution
  (dashed), same colour per instant; (b) the free ends' trajectories, and the towed end's.
* :func:`diagnostics_figure` — the deviation max_s |X_chain - X_pseudo| / L and the free-end
  distance against t; the free end's relative acceleration error with E marked (both are
  ratios of accelerations); the tension beside the pseudosolution's stress at a few frames;
  both energy balances.

Lines carry gids (``chain-snapshot-3``, ``pseudo-snapshot-3``, ``chain-free-end``, ...) and
plot the file's arrays unchanged. Registered in ``plot.RENDERERS`` as kind "simulate".
"""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..io.reader import Contents
from .style import CMAP, PANEL_WIDTH, label, snapshot_indices, style, units


def _title(c: Contents) -> str:
    a = c.attrs
    return (f"Chain (N = {a['n']}) and pseudosolution, scene {a['scene']}: kink "
            f"{a['kink']:.4g} rad, E = {a['E']:.3g}")


def overlay_figure(c: Contents) -> Figure:
    """Snapshots and trajectories, chain over pseudosolution, at equal aspect."""
    g = c.groups["nodes"]
    t = g["t"]
    idx = snapshot_indices(t.size)
    xs = np.concatenate([g["x"].ravel(), g["x_pseudo"].ravel()])
    ys = np.concatenate([g["y"].ravel(), g["y_pseudo"].ravel()])
    w, h = float(np.ptp(xs)), float(np.ptp(ys))
    aspect = min(max(h / w, 0.25), 2.0) if w > 0 else 1.0
    with style():
        fig = Figure(figsize=(2 * PANEL_WIDTH + 1.0, (PANEL_WIDTH - 0.55) * aspect + 1.3),
                     layout="constrained")
        ax, bx = fig.subplots(1, 2, sharex=True, sharey=True)
        norm = mpl.colors.Normalize(float(t[0]), float(t[-1]))
        cmap = mpl.colormaps[CMAP]
        for i in idx:
            col = cmap(norm(t[i]))
            ax.plot(g["x_pseudo"][i], g["y_pseudo"][i], color=col, lw=0.9, ls="--",
                    gid=f"pseudo-snapshot-{i}")
            ax.plot(g["x"][i], g["y"][i], color=col, lw=1.3, gid=f"chain-snapshot-{i}")
        ax.plot([], [], color="0.3", lw=1.3, label="chain")
        ax.plot([], [], color="0.3", lw=0.9, ls="--", label="pseudosolution")
        ax.legend(loc="best", frameon=False)
        ax.set_title(f"(a) {idx.size} snapshots, {t[0]:.3g} <= t <= {t[-1]:.3g}")
        fr = c.groups["frames"]
        bx.plot(fr["x_free_pseudo"], fr["y_free_pseudo"], color="k", lw=0.9, ls="--",
                gid="pseudo-free-end", label="free end, pseudosolution")
        bx.plot(fr["x_free"], fr["y_free"], color="C3", lw=1.2, gid="chain-free-end",
                label="free end, chain")
        bx.plot(g["x"][:, -1], g["y"][:, -1], color="0.5", lw=0.9, gid="towed-end",
                label="towed end (both)")
        bx.plot(fr["x_free"][:1], fr["y_free"][:1], "ko", ms=3)
        bx.legend(loc="best", frameon=False)
        bx.set_title("(b) trajectories (dot: start)")
        ux, uy = units(c, "nodes", "x"), units(c, "nodes", "y")
        ax.set_xlabel(label("x", ux))
        ax.set_ylabel(label("y", uy))
        bx.set_xlabel(label("x", ux))
        for a in (ax, bx):
            a.set_aspect("equal", adjustable="box")
            a.grid(True, lw=0.3, alpha=0.5)
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=[ax, bx],
                     label=label("t", units(c, "nodes", "t")), shrink=0.8)
        fig.suptitle(_title(c))
    return fig


def diagnostics_figure(c: Contents) -> Figure:
    """Deviation and free-end distance; the free end's acceleration error against E;
    tensions side by side; energy balances.

    E (eq. properr) is a relative error of accelerations in the end piece, so it is drawn
    beside the free end's relative acceleration error, not beside the position deviation
    (a distance that starts at 0 and accumulates).
    """
    fr, lk = c.groups["frames"], c.groups["links"]
    t = fr["t"]
    E = float(c.attrs["E"])
    with style():
        fig = Figure(figsize=(9.0, 6.6), layout="constrained")
        (ax, dx), (bx, cx) = fig.subplots(2, 2)
        ax.plot(t, fr["deviation"], color="C0", gid="deviation",
                label=r"$\max_s |X_{chain} - X_{pseudo}| / L$")
        ax.plot(t, fr["free_end_distance"] / float(c.attrs["length"]), color="C1",
                gid="free-end-distance", label="free-end distance / L")
        ax.set_xlabel(label("t", units(c, "frames", "t")))
        ax.set_title("(a) positions: chain against pseudosolution")
        ax.legend(loc="best", frameon=False)
        if "free_end_acceleration_error" in fr:
            dx.semilogy(t, fr["free_end_acceleration_error"], color="C2",
                        gid="free-end-acceleration-error",
                        label=r"$|a_{chain} - a_{pseudo}| / |a_{pseudo}|$ at s = 0")
            dx.axhline(E, color="C3", ls=":", lw=1.0, gid="E", label=f"E = {E:.3g}")
            dx.legend(loc="best", frameon=False)
        else:  # a file written before the accelerations were stored
            dx.text(0.5, 0.5, "no free-end accelerations in this file", ha="center",
                    va="center", transform=dx.transAxes)
        dx.set_xlabel(label("t", units(c, "frames", "t")))
        dx.set_title("(b) free-end acceleration error, and E")
        n = t.size
        for j, i in enumerate(np.unique(np.round(np.linspace(0, n - 1, 4)).astype(int))):
            ln, = bx.plot(lk["s"], lk["tension"][i], lw=1.0, color=f"C{j}",
                          gid=f"tension-{i}", label=f"t = {t[i]:.3g}")
            bx.plot(lk["s"], lk["sigma_pseudo"][i], lw=0.8, ls="--", color=ln.get_color(),
                    gid=f"sigma-pseudo-{i}")
        bx.axhline(0.0, color="0.6", lw=0.6)
        bx.set_xlabel(label("s", units(c, "links", "s")))
        bx.set_ylabel(label("sigma", units(c, "links", "tension"), "tension"))
        bx.set_title("(c) tension: chain (solid), pseudosolution (dashed)")
        bx.legend(loc="best", frameon=False)
        ke, w = fr["kinetic"], fr["work"]
        cx.plot(t, ke - ke[0], color="C3", gid="chain-kinetic", label="chain KE - KE(t0)")
        cx.plot(t, w, color="C3", ls=":", gid="chain-work", label="chain: tow work")
        kp, wpd = fr["kinetic_pseudo"], fr["work_pseudo"]
        cx.plot(t, kp - kp[0], color="k", gid="pseudo-kinetic",
                label="pseudosolution KE - KE(t0)")
        cx.plot(t, wpd, color="k", ls=":", gid="pseudo-work", label="pseudosolution: tow work")
        cx.set_xlabel(label("t", units(c, "frames", "t")))
        cx.set_title("(d) energy balance")
        cx.legend(loc="best", frameon=False)
        fig.suptitle(_title(c))
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"simulation": overlay, "diagnostics": ...} for whatever the file holds."""
    out: dict[str, Figure] = {}
    if "nodes" in c and "frames" in c:
        out["simulation"] = overlay_figure(c)
    if "frames" in c and "links" in c:
        out["diagnostics"] = diagnostics_figure(c)
    return out
