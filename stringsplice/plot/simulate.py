"""Figures of a simulate file: the chain over the pseudosolution (``stringsplice plot``).

* :func:`overlay_figure` — (a) snapshots of the chain (solid) over the pseudosolution
  (dashed), same colour per instant; (b) the free ends' trajectories, and the towed end's.
* :func:`diagnostics_figure` — the deviation max_s |X_chain - X_pseudo| / L and the free-end
  distance against t; the free end's relative acceleration error with E marked (both are
  ratios of accelerations); the tension beside the pseudosolution's stress at a few frames;
  both energy balances.
* :func:`error_map_figure` — |X_chain - X_pseudo|(s, t) with s_m(t), the influence extents
  and the chain's corner s_c(t) on it.

Lines carry gids (``chain-snapshot-3``, ``pseudo-snapshot-3``, ``chain-free-end``, ...) and
plot the file's arrays unchanged. Registered in ``plot.RENDERERS`` as kind "simulate".
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..io.reader import Contents
from .style import (
    CMAP,
    HALF,
    PANEL_WIDTH,
    label,
    params_text,
    scene_text,
    snapshot_indices,
    style,
    time_label,
    units,
    units_tex,
)


def _title(c: Contents) -> str:
    a = c.attrs
    words = scene_text(a["scene"])
    return (f"Chain (N = {a['n']}) and pseudosolution{', ' + words if words else ''}: "
            f"{params_text(c)}")


def _tau(c: Contents) -> float:
    """T_half of the file: times are shown as t/T_half."""
    return float(c.attrs["half_window"])


def overlay_figure(c: Contents) -> Figure:
    """Snapshots and trajectories, chain over pseudosolution, at equal aspect."""
    g = c.groups["nodes"]
    t = g["t"]
    idx = snapshot_indices(t.size)
    T = _tau(c)
    xs = np.concatenate([g["x"].ravel(), g["x_pseudo"].ravel()])
    ys = np.concatenate([g["y"].ravel(), g["y_pseudo"].ravel()])
    w, h = float(np.ptp(xs)), float(np.ptp(ys))
    aspect = min(max(h / w, 0.25), 2.0) if w > 0 else 1.0
    with style():
        fig = Figure(figsize=(2 * PANEL_WIDTH + 1.6, (PANEL_WIDTH - 0.55) * aspect + 1.3),
                     layout="constrained")
        ax, bx = fig.subplots(1, 2, sharex=True, sharey=True)
        norm = mpl.colors.Normalize(float(t[0]) / T, float(t[-1]) / T)
        cmap = mpl.colormaps[CMAP]
        for i in idx:
            col = cmap(norm(t[i] / T))
            ax.plot(g["x_pseudo"][i], g["y_pseudo"][i], color=col, lw=0.9, ls="--",
                    gid=f"pseudo-snapshot-{i}")
            ax.plot(g["x"][i], g["y"][i], color=col, lw=1.3, gid=f"chain-snapshot-{i}")
        ax.plot([], [], color="0.3", lw=1.3, label="chain")
        ax.plot([], [], color="0.3", lw=0.9, ls="--", label="pseudosolution")
        ax.legend(loc="best", frameon=False)
        ax.set_title(f"(a) {idx.size} snapshots, ${t[0] / T:.3g}\\,{HALF} \\leq t \\leq "
                     f"{t[-1] / T:.3g}\\,{HALF}$")
        fr = c.groups["frames"]
        bx.plot(fr["x_free_pseudo"], fr["y_free_pseudo"], color="k", lw=0.9, ls="--",
                gid="pseudo-free-end", label="free end, pseudosolution")
        bx.plot(fr["x_free"], fr["y_free"], color="C3", lw=1.2, gid="chain-free-end",
                label="free end, chain")
        bx.plot(g["x"][:, -1], g["y"][:, -1], color="0.5", lw=0.9, gid="towed-end",
                label="towed end (both)")
        bx.plot(fr["x_free"][:1], fr["y_free"][:1], "ko", ms=3)
        # under the axes: the free ends' paths cross the corners
        bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=2, frameon=False)
        bx.set_title("(b) trajectories (dot: start)")
        ux, uy = units(c, "nodes", "x"), units(c, "nodes", "y")
        ax.set_xlabel(label("x", ux))
        ax.set_ylabel(label("y", uy))
        bx.set_xlabel(label("x", ux))
        for a in (ax, bx):
            a.set_aspect("equal", adjustable="box")
            a.grid(True, lw=0.3, alpha=0.5)
        # the colours are (a)'s alone: its bar stands beside it, not beside (b)
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax,
                     label=time_label(), shrink=0.8, pad=0.02)
        fig.suptitle(_title(c))
    return fig


def diagnostics_figure(c: Contents) -> Figure:
    """Deviation and free-end distance; the free end's acceleration error against E;
    tensions side by side; energy balances.

    E (eq. properr) is a relative error of accelerations in the end piece, so it is drawn
    beside the free end's relative acceleration error, not beside the position deviation
    (a distance that starts at 0 and accumulates).
    """
    fr = c.groups["frames"]
    T = _tau(c)
    t = fr["t"] / T  # the figure's time axis: t/T_half
    E = float(c.attrs["E"])
    with style():
        fig, (ax, dx, bx, cx) = _diagnostics_grid(c, t)
        ax.plot(t, fr["deviation"], color="C0", gid="deviation",
                label=r"$\max_s |X_\mathrm{chain} - X_\mathrm{pseudo}| / L$")
        ax.plot(t, fr["free_end_distance"] / float(c.attrs["length"]), color="C1",
                gid="free-end-distance", label="free-end distance / L")
        ax.set_xlabel(time_label())
        ax.set_title("(a) positions: chain against pseudosolution")
        ax.legend(loc="best", frameon=False)
        if "free_end_acceleration_error" in fr:
            dx.semilogy(t, fr["free_end_acceleration_error"], color="C2",
                        gid="free-end-acceleration-error",
                        label=r"$|a_\mathrm{chain} - a_\mathrm{pseudo}| / |a_\mathrm{pseudo}|$"
                              " at $s = 0$")
            dx.axhline(E, color="C3", ls=":", lw=1.0, gid="E", label=f"E = {E:.3g}")
            # the axis spans the data (a factor 2 each side) and no more: the legend goes
            # below the axes, so it needs no room above the data
            err = fr["free_end_acceleration_error"]
            err = err[np.isfinite(err) & (err > 0)]
            if err.size:
                lo, hi = min(float(err.min()), E), max(float(err.max()), E)
                dx.set_ylim(lo / 2, hi * 2)
            dx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=2,
                      frameon=False)
        else:  # a file written before the accelerations were stored
            dx.text(0.5, 0.5, "no free-end accelerations in this file", ha="center",
                    va="center", transform=dx.transAxes)
        dx.set_xlabel(time_label())
        dx.set_title("(b) free-end acceleration error, and E")
        _tensions(bx, c, t)
        bx.axhline(0.0, color="0.6", lw=0.6)
        bx.set_xlabel(label("s", units(c, "links", "s")))
        bx.set_ylabel(label("sigma", units(c, "links", "tension"), "tension"))
        bx.set_title("(c) tension: chain and pseudosolution")
        _tension_legend(bx)
        _energies(cx, c, t)
        cx.set_title("(d) energy balance")
        # under the axes, as (b)'s and (c)'s: the curves span the axes' corners
        cx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=2, frameon=False)
        fig.suptitle(_title(c))
    return fig


def handle_panel(ex: Axes, c: Contents, t: np.ndarray, xlabel: str) -> None:
    """(e) the towed end's force on the handle, |F| = |T e| at s = L, and on a second axis
    its power into the chain (and the drag's, when the run has drag)."""
    fr = c.groups["frames"]
    force = np.hypot(fr["fx_handle"], fr["fy_handle"])
    ex.plot(t, force, color="C0", gid="handle-force", label="|force on the handle|")
    top = float(np.percentile(force, 99)) if force.size else 0.0
    if top > 0 and float(np.max(force)) > 5 * top:  # a start's jerk would flatten the rest
        i = int(np.argmax(force))
        ex.set_ylim(0.0, 1.5 * top)
        ex.text(0.01, 0.95, f"peak {force[i]:.3g} at t = {t[i]:.3g}, off the axis",
                transform=ex.transAxes, va="top", fontsize="small", color="C0")
    ex.set_ylabel(label("F", units(c, "frames", "fx_handle"), "force"))
    ex.set_xlabel(xlabel)
    px = ex.twinx()
    px.plot(t, fr["handle_power"], color="C1", lw=1.0, gid="handle-power",
            label="power through the handle")
    if "drag_power" in fr:
        px.plot(t, fr["drag_power"], color="C2", lw=1.0, ls="--", gid="drag-power",
                label="the drag's power")
    px.set_ylabel(label("P", units(c, "frames", "handle_power"), "power"))
    ex.set_title("(e) the towed end's force on the handle, and power", loc="left")
    lines = ex.get_lines() + px.get_lines()
    ex.legend(lines, [str(ln.get_label()) for ln in lines], loc="upper center",
              bbox_to_anchor=(0.5, -0.22), ncols=3, frameon=False)


def _energies(cx: Axes, c: Contents, t: np.ndarray) -> None:
    """Both energy balances against t/T_half. A chain that keeps its balance has tow work
    = KE - KE(t0): the kinetic energy is a wide pale band and the work a thin dashed line
    on top of it, so where they agree both still show (a dotted line under a solid one
    was hidden)."""
    fr = c.groups["frames"]
    ke, w = fr["kinetic"], fr["work"]
    cx.plot(t, ke - ke[0], color="C3", lw=3.2, alpha=0.4, solid_capstyle="butt",
            gid="chain-kinetic", label="chain KE - KE(t0)")
    cx.plot(t, w, color="C3", lw=1.0, ls="--", gid="chain-work", zorder=3,
            label="chain: tow work")
    kp, wpd = fr["kinetic_pseudo"], fr["work_pseudo"]
    cx.plot(t, kp - kp[0], color="k", lw=3.2, alpha=0.3, solid_capstyle="butt",
            gid="pseudo-kinetic", label="pseudosolution KE - KE(t0)")
    cx.plot(t, wpd, color="k", lw=1.0, ls="--", gid="pseudo-work", zorder=3,
            label="pseudosolution: tow work")
    cx.set_xlabel(time_label())
    cx.set_ylabel(f"energy [{units_tex(units(c, 'frames', 'kinetic'))}]")


def _diagnostics_grid(c: Contents, t: np.ndarray) -> tuple[Figure, tuple[Axes, ...]]:
    """The figure and its panels (a)-(d), with the rows a file's contents add below them,
    drawn here: (e) the force on the handle (files since issue 30), and (f) the rod's
    bending moment (a run with --bending, issue 29)."""
    handle = "handle_power" in c.groups["frames"]
    bent = "bending_moment" in c.groups["nodes"]
    rows = [1.0, 1.0] + [0.75] * handle + [0.75] * bent
    fig = Figure(figsize=(9.0, 7.6 + 2.6 * (len(rows) - 2)), layout="constrained")
    grid = fig.add_gridspec(len(rows), 2, height_ratios=rows)
    panels = tuple(fig.add_subplot(grid[i, j]) for i in (0, 1) for j in (0, 1))
    if handle:
        handle_panel(fig.add_subplot(grid[2, :]), c, t, time_label())
    if bent:
        moment_panel(fig.add_subplot(grid[-1, :]), c, t, "(f)" if handle else "(e)")
    return fig, (panels[0], panels[1], panels[2], panels[3])


def moment_panel(ex: Axes, c: Contents, t: np.ndarray, tag: str) -> None:
    """The rod's bending moment EI sin(psi_j) / lbar_j along s at the frames of (c)'s
    tensions, in their colours (zero at a hinge and at the free end)."""
    nd = c.groups["nodes"]
    for j, i in enumerate(np.unique(np.round(np.linspace(0, t.size - 1, 4)).astype(int))):
        ex.plot(nd["s"], nd["bending_moment"][i], lw=1.0, color=f"C{j}",
                gid=f"bending-moment-{i}", label=f"$t = {t[i]:.3g}\\,{HALF}$")
    ex.axhline(0.0, color="0.6", lw=0.6)
    ex.set_xlabel(label("s", units(c, "nodes", "s")))
    ex.set_ylabel(label("M", units(c, "nodes", "bending_moment"), "bending moment"))
    ex.set_title(f"{tag} the chain's bending moment (EI = {float(c.attrs['bending']):.3g})",
                 loc="left")
    ex.legend(loc="best", frameon=False, ncols=4)


def _tensions(bx: Axes, c: Contents, t: np.ndarray) -> None:
    """Chain tension at four frames, and the pseudosolution's stress beside it. That stress
    is even in t (sigma^b depends on s alone, sigma^e = A(|t|) s), so at frames t and -t the
    dashed lines would coincide and hide each other: a repeat is drawn once, in the colour
    of the first, and the legend says the dashed lines are even in t."""
    lk = c.groups["links"]
    n = t.size
    drawn: list[tuple[np.ndarray, Any]] = []
    for j, i in enumerate(np.unique(np.round(np.linspace(0, n - 1, 4)).astype(int))):
        ln, = bx.plot(lk["s"], lk["tension"][i], lw=1.0, color=f"C{j}",
                      gid=f"tension-{i}", label=f"$t = {t[i]:.3g}\\,{HALF}$")
        sig = lk["sigma_pseudo"][i]
        twin = next((d for d in drawn if np.allclose(d[0], sig, rtol=1e-9, atol=0)), None)
        if twin is None:
            dash, = bx.plot(lk["s"], sig, lw=0.9, ls="--", color=ln.get_color(),
                            gid=f"sigma-pseudo-{i}")
            drawn.append((sig, dash))
        else:
            twin[1].set_gid(f"{twin[1].get_gid()},{i}")


def _tension_legend(bx: Axes) -> None:
    """(c)'s legend: the frames' colours, then what solid and dashed mean."""
    from matplotlib.lines import Line2D

    handles, _ = bx.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", lw=1.0, label="chain (solid)"),
                Line2D([], [], color="0.3", lw=0.9, ls="--",
                       label="pseudosolution (dashed; even in $t$)")]
    bx.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=2,
              frameon=False)


def error_map_figure(c: Contents) -> Figure:
    """|X_chain - X_pseudo|(s, t) / L on a log colour scale over (t/T_half, s), with the
    pseudosolution's splice point s_m(t), the influence extents (the largest s where the
    distance exceeds 10% and 1% of its maximum at that instant) and the chain's corner
    s_c(t) (``stringsplice.localization``): where the pseudosolution's error lives."""
    from matplotlib import patheffects
    from matplotlib.colors import LogNorm

    from ..localization import influence_extent, splice_front

    g, fr = c.groups["nodes"], c.groups["frames"]
    t, s = g["t"] / _tau(c), g["s"]
    d = np.hypot(g["x"] - g["x_pseudo"], g["y"] - g["y_pseudo"]) / float(c.attrs["length"])
    top = float(np.max(d))
    with style():
        fig = Figure(figsize=(8.8, 4.8), layout="constrained")
        ax = fig.subplots()
        if top > 0:
            mesh = ax.pcolormesh(t, s, np.maximum(d, top * 1e-4).T, shading="nearest",
                                 norm=LogNorm(top * 1e-4, top), cmap=CMAP, gid="error-map")
            fig.colorbar(mesh, ax=ax, label=r"$|X_\mathrm{chain} - X_\mathrm{pseudo}| / L$")
        # white on the map, with a dark edge so that it also shows in the legend (white)
        edge = [patheffects.Stroke(linewidth=3.0, foreground="0.15"), patheffects.Normal()]
        ax.plot(t, fr["s_m"], color="w", lw=1.6, gid="s_m", path_effects=edge,
                label="$s_m(t)$ (pseudosolution)")
        for f, ls in ((0.1, "--"), (0.01, ":")):
            ax.plot(t, influence_extent(d, s, f), color="k", ls=ls, lw=1.0,
                    gid=f"extent-{f:g}",
                    label=f"largest $s$ where > {100 * f:g}% of that instant's max")
        if "links" in c and "theta" in c.groups["links"]:
            lk = c.groups["links"]
            sc = splice_front(lk["theta"], lk["s"])
            gone = np.nonzero(sc <= lk["s"][1])[0]  # at the tip: the whip's, not a corner
            if gone.size:
                sc[gone[0] + 1:] = np.nan
            ax.plot(t, sc, color="C1", lw=1.2, gid="s_c",
                    label="$s_c(t)$ (the chain's corner, until it reaches the tip)")
        ax.set_xlabel(time_label())
        ax.set_ylabel(label("s", units(c, "nodes", "s")))
        ax.set_ylim(float(s[0]), float(s[-1]))
        # the map fills the axes: the legend under them, never on the data
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2, frameon=False)
        ax.set_title("Where the pseudosolution's error lives")
        fig.suptitle(_title(c))
    return fig


def figures(c: Contents) -> dict[str, Figure]:
    """{"simulation": overlay, "diagnostics": ..., "error-map": ...} for whatever the file
    holds."""
    out: dict[str, Figure] = {}
    if "nodes" in c and "frames" in c:
        out["simulation"] = overlay_figure(c)
    if "frames" in c and "links" in c:
        out["diagnostics"] = diagnostics_figure(c)
    if "nodes" in c and "frames" in c and "s_m" in c.groups["frames"]:
        out["error-map"] = error_map_figure(c)
    return out
