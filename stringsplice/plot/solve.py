"""Figures of a solve file: the paper's Figures 1, 2 and 3.

* :func:`snapshots_figure` — Figures 2 and 3: the string at each frame, with the splice
  point marked, and the splice point's trajectory, at the same scale (equal aspect).
* :func:`stress_curvature_figure` — Figure 1: sigma and kappa against s at one instant
  (t = T_half/5, or the frame nearest it), the end piece and the bulk drawn as separate lines
  so that the jumps at s_m show as jumps.

Every line carries a ``gid`` (e.g. ``"snapshot-3"``, ``"sigma-end"``) so that tests and
users can find the data behind it; the data are the file's arrays, unchanged.
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from ..errors import StringspliceError
from ..io.reader import Contents
from .style import (
    BULK_COLOR,
    CMAP,
    END_COLOR,
    HALF,
    PANEL_WIDTH,
    aspect,
    fit_to_aspect,
    half_text,
    is_straight,
    label,
    model_text,
    padded,
    params_text,
    snapshot_indices,
    style,
    time_label,
    units,
    units_tex,
)

#: The instant of Figure 1, as a fraction of the half window T_half.
FIGURE1_FRACTION = 0.2
#: How close (relative to T_half) a frame must be to T_half/5 to count as Figure 1's instant.
INSTANT_RTOL = 1e-9


class MissingInstant(StringspliceError, ValueError):
    """A figure needs an instant the file has no snapshot at."""


def _frame_markers(c: Contents, t_frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Splice-point positions at the frame times (the trajectory contains them exactly)."""
    g = c.groups["splice"]
    hit = np.isin(g["t"], t_frames)
    return g["x"][hit], g["y"][hit]


#: Height of one shape panel at most, inches: tall data get narrower panels instead.
PANEL_HEIGHT = 4.6
#: ... and at least (flat data get wider panels).
PANEL_MIN_HEIGHT = 1.4
#: A turn sharper than this (cosine between successive steps) is a reversal of course.
REVERSAL_COS = -0.9


def _panel_size(aspect: float) -> tuple[float, float]:
    """(width, height) of the plotting box of one equal-aspect panel, inches: tall data
    get a narrower panel, flat data a wider one (up to twice the width)."""
    w = PANEL_WIDTH - 0.55
    h = w * aspect
    if h > PANEL_HEIGHT:
        h, w = PANEL_HEIGHT, PANEL_HEIGHT / aspect
    elif h < PANEL_MIN_HEIGHT:
        w = min(PANEL_MIN_HEIGHT / aspect, 2 * w)
        h = w * aspect
    return w, h


def snapshot_widths(n: int) -> np.ndarray:
    """Line widths of n snapshots, earliest widest: where later snapshots lie on earlier
    ones (the pulled string's end sliding along itself, Figure 3) each earlier one still
    shows as a border around the later."""
    return 1.0 + 1.6 * (1.0 - np.arange(n) / max(n - 1, 1))


#: The end piece's dashes (the bulk is solid): the colour is the snapshot's time.
END_DASHES = (0, (2.2, 1.3))


def end_count(snap: dict[str, np.ndarray], i: int) -> int:
    """How many of frame i's points lie on the end piece, s < s_m (0 without s_m)."""
    if "s_m" not in snap:
        return 0
    return int(np.count_nonzero(snap["s"] < snap["s_m"][i]))


def snapshot_lines(ax: Axes, c: Contents, i: int, color: Any, lw: float, z: float,
                   dashed: bool = True) -> None:
    """Frame i: the bulk (s >= s_m) solid, gid ``snapshot-i``, and the end piece (s < s_m)
    dashed (solid if not ``dashed``: snapshots that lie on each other mottle their
    dashes), gid ``snapshot-i-end``, up to and including the bulk's first point so the
    two meet; the same colour, the frame's time."""
    snap = c.groups["snapshots"]
    x, y = snap["x"][i], snap["y"][i]
    k = end_count(snap, i)
    if k < x.size:
        ax.plot(x[k:], y[k:], color=color, lw=lw, gid=f"snapshot-{i}", zorder=z)
    if k:
        ax.plot(x[:k + 1], y[:k + 1], color=color, lw=lw, ls=END_DASHES if dashed else "-",
                gid=f"snapshot-{i}-end", zorder=z)


def pieces_legend(ax: Axes | Figure, **kwargs: Any) -> Any:
    """The legend of snapshot panels (in an axes, or the figure's): the bulk solid, the end
    piece dashed, the splice point's dot."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.3", lw=1.2, label="bulk"),
               Line2D([], [], color="0.3", lw=1.2, ls=END_DASHES, label="end piece"),
               Line2D([], [], ls="none", marker="o", ms=2.5, color="k",
                      label="splice point $s_m$")]
    return ax.legend(handles=handles, **{"frameon": False, **kwargs})


def snapshots_panel(ax: Axes, c: Contents, norm: Any, overlap: bool = False,
                    frames: np.ndarray | None = None) -> np.ndarray:
    """The snapshots (coloured by t/T_half; the bulk solid, the end piece dashed) with the
    splice point marked; returns the indices of the frames drawn (``frames``, or the
    evenly thinned :func:`snapshot_indices`). ``overlap``: snapshots lie on each other (the
    splice point turns back along its path), so earlier ones are drawn wider
    (:func:`snapshot_widths`)."""
    snap = c.groups["snapshots"]
    t = snap["t"]
    idx = snapshot_indices(t.size) if frames is None else frames
    cmap = mpl.colormaps[CMAP]
    widths = snapshot_widths(idx.size) if overlap else np.full(idx.size, 1.2)
    for k, (i, lw) in enumerate(zip(idx, widths, strict=True)):
        snapshot_lines(ax, c, int(i), cmap(norm(t[i])), float(lw), 2 + k / max(idx.size, 1),
                       dashed=not overlap)
    if "splice" in c:
        mx, my = _frame_markers(c, t[idx])
        ax.plot(mx, my, ls="none", marker="o", ms=2.5, color="k", gid="splice-points",
                label="splice point $s_m$", zorder=4)
    return idx


def snapshots_figure(c: Contents) -> Figure:
    """Figure 2 (the symmetric scene) / Figure 3 (the pulled one): (a) snapshots, (b) the
    splice point's trajectory, on equal, shared axes, both coloured by t/T_half (one colour
    bar under both); Figure 3's splice point turns back along its own path, and its layout
    is :func:`_stacked_figure`'s."""
    snap = c.groups["snapshots"]
    has_traj = "splice" in c
    t = snap["t"]
    T = float(c.attrs["half_window"])
    if is_straight(c):
        return straight_figure(c)
    turns = (reversals(c.groups["splice"]["x"], c.groups["splice"]["y"]) if has_traj
             else np.array([], dtype=int))
    if len(turns):
        return _stacked_figure(c, reversal_box(c, int(turns[0]))[0])
    w, h = _panel_size(aspect(snap["x"], snap["y"]))
    widths = [w] * (2 if has_traj else 1)
    with style():
        fig = Figure(figsize=(sum(widths) + 0.6 * len(widths) + 0.9, h + 1.9),
                     layout="constrained")
        axes = fig.subplots(1, len(widths), squeeze=False, width_ratios=widths)[0]
        ax = axes[0]
        norm = time_norm(c)
        idx = snapshots_panel(ax, c, norm)
        pieces_legend(ax, loc="best")
        gap = "\n" if w < 2.3 else " "  # narrow panels (tall data): titles on two lines
        ax.set_title(f"(a) {idx.size} snapshots,{gap}$|t| \\leq {HALF}$ = {T:.4g} $\\tau$",
                     loc="left")
        ux = units(c, "snapshots", "x")
        ax.set_xlabel(label("x", ux))
        ax.set_ylabel(label("y", units(c, "snapshots", "y")))
        if has_traj:
            axes[1].sharex(ax)
            axes[1].sharey(ax)
            axes[1].tick_params(labelleft=False)
            trajectory_panel(axes[1], c, norm, t[idx], "trajectory")
            axes[1].set_title(f"(b) splice-point{gap}trajectory", loc="left")
            axes[1].set_xlabel(label("x", ux))
        _finish_shapes(fig, axes, f"{model_text(c)}:{gap}{params_text(c)}")
    return fig


#: The most t < 0 snapshots of Figure 3's row of small panels.
EARLY_PANELS = 5


def _early_late(t: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Figure 3's frames: those before t = 0 (at most EARLY_PANELS, evenly), each in its
    own small panel, and those from t = 0 on, together in one."""
    early, late = idx[t[idx] < 0], idx[t[idx] >= 0]
    if early.size > EARLY_PANELS:
        early = early[np.unique(np.round(np.linspace(0, early.size - 1, EARLY_PANELS))
                                .astype(int))]
    return early, late


def _stacked_figure(c: Contents, keep: slice) -> Figure:
    """Figure 3's layout. Before t = 0 the end piece slides along itself, so those snapshots
    lie on one another: (a) gives each its own small panel (one scale). (b) the snapshots
    from t = 0 on over (c) the whole trajectory, both the figure's width on one scale (at
    equal aspect the trajectory is flat: narrower, it was a strip), and (d) the stretch
    ``keep`` where the splice point turns back, as its distance from the turning point
    against t (drawn in the plane, the two legs lie on one line), beside the key and the
    colour bar of every panel."""
    snap, g = c.groups["snapshots"], c.groups["splice"]
    t = snap["t"]
    idx = snapshot_indices(t.size)
    early, late = _early_late(t, idx)
    xl = padded(np.r_[np.ravel(snap["x"][late]), g["x"]])
    yb, yc = padded(np.ravel(snap["y"][late])), padded(g["y"])
    # each row as tall as its data at the figure's width, within [0.8, 9] inches: a flat
    # trajectory (a kink near pi/2) would otherwise get a row of zero height
    hb, hc = (min(max(6.4 * float(np.ptp(v) / np.ptp(xl)), 0.8), 9.0) for v in (yb, yc))
    mosaic = [["b"] * 10, ["c"] * 10, ["d"] * 5 + ["k"] * 5]
    heights = [hb, hc, 1.9]
    if early.size:
        mosaic.insert(0, [f"a{k}" for k in range(early.size) for _ in range(10 // early.size)]
                      + ["."] * (10 % early.size))
        heights.insert(0, 1.0)
    with style():
        fig = Figure(figsize=(7.2, sum(heights) + 0.8 * len(heights) + 0.6),
                     layout="constrained")
        axes = fig.subplot_mosaic(mosaic, height_ratios=heights)  # type: ignore[arg-type]
        norm = time_norm(c)
        if early.size:
            _early_panels([axes[f"a{k}"] for k in range(early.size)], c, norm, early)
        _late_panels(axes["b"], axes["c"], c, norm, late, (xl, yb, yc))
        turn_panel(axes["d"], c, norm, t[idx], keep, "(d)")
        key = axes.pop("k")
        key.axis("off")
        pieces_legend(key, loc="upper center", ncols=1)
        bar = key.inset_axes((0.1, 0.12, 0.8, 0.09))
        time_colorbar(fig, [], cax=bar, orientation="horizontal")
        _finish_shapes(fig, [a for k, a in axes.items() if k != "d"],
                       f"{model_text(c)}: {params_text(c)}", extra=[axes["d"]], bar=False)
    return fig


def _early_panels(axes: list[Axes], c: Contents, norm: Any, early: np.ndarray) -> None:
    """(a): one small panel per snapshot before t = 0, all on one scale."""
    snap = c.groups["snapshots"]
    t, T = snap["t"], float(c.attrs["half_window"])
    x = padded(np.ravel(snap["x"][early]))
    y = padded(np.ravel(snap["y"][early]))
    for k, (ax, i) in enumerate(zip(axes, early, strict=True)):
        snapshots_panel(ax, c, norm, frames=np.array([i]))
        ax.set_xlim(*x)
        ax.set_ylim(*y)
        ax.set_title(("(a) " if k == 0 else "") + f"$t = {t[i] / T:.2g}\\,{HALF}$",
                     loc="left")
        if k:
            ax.sharey(axes[0])
            ax.tick_params(labelleft=False)
    axes[0].set_ylabel(label("y", units(c, "snapshots", "y")))
    axes[len(axes) // 2].set_xlabel(label("x", units(c, "snapshots", "x")))


def _late_panels(bx: Axes, cx: Axes, c: Contents, norm: Any, late: np.ndarray,
                 limits: tuple[np.ndarray, ...]) -> None:
    """(b) the snapshots from t = 0 on over (c) the whole trajectory, one scale."""
    snap = c.groups["snapshots"]
    t, T = snap["t"], float(c.attrs["half_window"])
    xl, yb, yc = limits
    snapshots_panel(bx, c, norm, frames=late)
    bx.set_title(f"(b) {late.size} snapshots, $0 \\leq t \\leq {HALF}$ "
                 f"({half_text(T)})", loc="left")
    trajectory_panel(cx, c, norm, t[snapshot_indices(t.size)], "trajectory")
    cx.set_title(f"(c) splice-point trajectory, $-{HALF} \\leq t \\leq {HALF}$",
                 loc="left")
    for a, y in ((bx, yb), (cx, yc)):
        a.set_xlim(*xl)
        a.set_ylim(*y)
        a.set_ylabel(label("y", units(c, "snapshots", "y")))
    cx.set_xlabel(label("x", units(c, "snapshots", "x")))


def straight_figure(c: Contents) -> Figure:
    """Appendix B's straight splice: both pieces are straight and the splice point stays
    at the origin, so every snapshot lies on the same two rays and differs only in how far
    along them it reaches. (a) the snapshots, earliest widest (each later one inside the
    earlier), each free end marked in its colour; (b) where the splice point is along the
    string, s_m(t) = c^2 |t|^(1/2) / mu, against t/T_half (its position is a single dot)."""
    snap = c.groups["snapshots"]
    t = snap["t"]
    T = float(c.attrs["half_window"])
    w, h = _panel_size(aspect(snap["x"], snap["y"]))
    cmap = mpl.colormaps[CMAP]
    with style():
        fig = Figure(figsize=(2 * w + 2.1, h + 1.3), layout="constrained")
        ax, bx = fig.subplots(1, 2, width_ratios=[w, w])
        norm = time_norm(c)
        idx = snapshots_panel(ax, c, norm, overlap=True)
        ax.scatter(snap["x"][idx, 0], snap["y"][idx, 0], c=[cmap(norm(v)) for v in t[idx]],
                   s=14, edgecolors="k", linewidths=0.4, zorder=5, gid="free-ends",
                   label="free end")
        ax.legend(loc="best", frameon=False)
        ax.set_title(f"(a) {idx.size} snapshots, $-{HALF} \\leq t \\leq {HALF}$ "
                     f"({half_text(T)})", loc="left")
        ax.set_xlabel(label("x", units(c, "snapshots", "x")))
        ax.set_ylabel(label("y", units(c, "snapshots", "y")))
        ax.set_aspect("equal", adjustable="box")
        src = c.groups["splice"] if "splice" in c and "s_m" in c.groups["splice"] else snap
        bx.plot(src["t"] / T, src["s_m"], color="k", lw=1.2, gid="s_m")
        bx.scatter(t[idx] / T, snap["s_m"][idx], c=[cmap(norm(v)) for v in t[idx]], s=14,
                   edgecolors="k", linewidths=0.4, zorder=5, gid="s_m-frames")
        bx.set_title("(b) where the splice point (fixed at the\norigin) is along the "
                     "string", loc="left")
        bx.set_xlabel(time_label())
        bx.set_ylabel(label("s_m", units(c, "snapshots", "s_m")))
        for a in (ax, bx):
            a.grid(True, lw=0.3, alpha=0.5)
        time_colorbar(fig, [ax])
        fig.suptitle(f"{model_text(c)}: {params_text(c)}")
    return fig


def trajectory_figure(c: Contents) -> Figure:
    """The splice point's trajectory alone (a file written with ``--fields splice``), and,
    if it turns back along its own path, (b) under it that stretch as the distance from
    the turning point against t (:func:`turn_panel`)."""
    g = c.groups["splice"]
    T = float(c.attrs["half_window"])
    w, h = _panel_size(aspect(g["x"], g["y"]))
    turns = reversals(g["x"], g["y"])
    keep = reversal_box(c, int(turns[0]))[0] if turns.size else None
    heights = [h] + ([2.0] if keep else [])
    with style():
        fig = Figure(figsize=(w + 1.6, sum(heights) + 1.0 * len(heights) + 1.4),
                     layout="constrained")
        axes = fig.subplots(len(heights), 1, squeeze=False, height_ratios=heights)[:, 0]
        ax = axes[0]
        norm = time_norm(c)
        trajectory_panel(ax, c, norm, np.array([]), "trajectory")
        ax.set_title(f"{'(a) ' if keep else ''}splice-point trajectory, "
                     f"$-{HALF} \\leq t \\leq {HALF}$ ({half_text(T)})", loc="left")
        ax.set_xlabel(label("x", units(c, "splice", "x")))
        ax.set_ylabel(label("y", units(c, "splice", "y")))
        if keep:
            turn_panel(axes[1], c, norm, np.array([]), keep, "(b)")
        gap = "\n" if w < 5.5 else " "  # a narrow figure: the title on two lines
        _finish_shapes(fig, axes[:1], f"{model_text(c)}:{gap}{params_text(c)}",
                       extra=list(axes[1:]))
    return fig


def _finish_shapes(fig: Figure, axes: Any, title: str, extra: Any = (),
                   bar: bool = True) -> None:
    """Equal aspect and a light grid on every shape panel (and a grid on the ``extra``
    ones), one colour bar of t/T_half for them all (under them, where there are several,
    so that it reads as theirs, not the nearest's; none if not ``bar``), the title, and no
    empty bands (:func:`fit_to_aspect`)."""
    for a in axes:
        a.set_aspect("equal", adjustable="box")
        a.grid(True, lw=0.3, alpha=0.5)
    for a in extra:
        a.grid(True, lw=0.3, alpha=0.5)
    every = [*axes, *extra]
    if not bar:
        pass
    elif len(every) > 1:
        time_colorbar(fig, every, location="bottom", shrink=0.5, aspect=40, pad=0.02)
    else:
        time_colorbar(fig, every)
    fig.suptitle(title)
    fit_to_aspect(fig)


def time_norm(c: Contents) -> Any:
    """Colours of time: t over [-T_half, T_half], so the same colour is the same t/T_half in
    every file (the colour bar is labelled in t/T_half)."""
    T = float(c.attrs["half_window"])
    return mpl.colors.Normalize(-T, T) if T > 0 else mpl.colors.Normalize(-1, 1)


def time_colorbar(fig: Figure, axes: list[Axes], **kwargs: Any) -> Any:
    """One t/T_half colour bar for ``axes``, close to them (or in ``cax=``)."""
    sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(-1, 1), cmap=mpl.colormaps[CMAP])
    if "cax" in kwargs:
        return fig.colorbar(sm, label=time_label(), **kwargs)
    opts = {"shrink": 0.8, "pad": 0.01, "aspect": 25, **kwargs}
    return fig.colorbar(sm, ax=axes, label=time_label(), **opts)


def reversals(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices where the path turns back on itself: successive steps at an angle whose
    cosine is below REVERSAL_COS (the pulled string's splice point, Figure 3)."""
    d = np.diff(np.c_[x, y], axis=0)
    n = np.hypot(d[:, 0], d[:, 1])
    ok = (n[:-1] > 0) & (n[1:] > 0)
    cos = np.full(n.size - 1, 1.0) if n.size > 1 else np.array([])
    cos[ok] = (d[:-1][ok] * d[1:][ok]).sum(axis=1) / (n[:-1][ok] * n[1:][ok])
    return np.flatnonzero(cos < REVERSAL_COS) + 1


def trajectory_panel(ax: Axes, c: Contents, norm: Any, frame_t: np.ndarray,
                      gid: str, keep: slice = slice(None)) -> None:
    """The trajectory (the stretch ``keep`` of it) coloured by t, the snapshots' colours,
    with arrows along it and each reversal of course marked."""
    g = c.groups["splice"]
    x, y, t = g["x"][keep], g["y"][keep], g["t"][keep]
    turns = reversals(x, y)
    # the file's arrays as one line: a white outline under the coloured path
    ax.plot(x, y, color="white", lw=5.0, solid_capstyle="round", gid=gid, zorder=2)
    mx, my = _frame_markers(c, frame_t[(frame_t >= t[0]) & (frame_t <= t[-1])])
    _draw_path(ax, x, y, t, norm, turns, mx, my, gid=gid)
    for i in turns:
        ax.plot([x[i]], [y[i]], ls="none", marker="o", ms=6, mfc="none", mec="C3", mew=1.0,
                gid=f"{gid}-reversal", zorder=5)


def _draw_path(ax: Axes, x: np.ndarray, y: np.ndarray, t: np.ndarray, norm: Any,
               turns: np.ndarray, mx: np.ndarray, my: np.ndarray, gid: str) -> None:
    """A path coloured by t, with arrows, frame markers and reversals. A leg drawn after a
    reversal is thinner than the one before, so where the path comes back along itself
    both legs stay visible (the earlier one as a border around the later)."""
    pts = np.c_[x, y]
    leg = np.searchsorted(turns, np.arange(x.size - 1), side="right")  # leg of each step
    widths = 1.3 + 2.4 * (turns.size - leg) / max(turns.size, 1) if turns.size else 1.6
    lc = LineCollection(list(np.stack([pts[:-1], pts[1:]], axis=1)), cmap=mpl.colormaps[CMAP],
                        norm=norm, linewidths=widths, capstyle="round", gid=f"{gid}-t",
                        zorder=3)
    lc.set_array(0.5 * (t[:-1] + t[1:]))
    ax.add_collection(lc)
    if mx.size:
        ax.plot(mx, my, ls="none", marker="o", ms=2.5, color="k", gid=f"{gid}-frames",
                zorder=4)
    _direction_arrows(ax, x, y, t, norm, turns)


def reversal_box(c: Contents, turn: int) -> tuple[slice, tuple[float, ...]]:
    """The stretch of the trajectory through reversal ``turn`` that stays near it (within
    1.3 times the leg before it), and the box (x0, x1, y0, y1) that shows it."""
    g = c.groups["splice"]
    x, y = g["x"], g["y"]
    r = 1.3 * float(np.max(np.hypot(x[:turn + 1] - x[turn], y[:turn + 1] - y[turn])))
    near = np.hypot(x - x[turn], y - y[turn]) <= r
    lo = hi = turn
    while lo > 0 and near[lo - 1]:
        lo -= 1
    while hi < x.size - 1 and near[hi + 1]:
        hi += 1
    sx, sy = x[lo:hi + 1], y[lo:hi + 1]
    pad = 0.12 * max(float(np.ptp(sx)), float(np.ptp(sy)), 1e-12)
    return slice(lo, hi + 1), (float(sx.min()) - pad, float(sx.max()) + pad,
                               float(sy.min()) - pad, float(sy.max()) + pad)


def turn_panel(ax: Axes, c: Contents, norm: Any, frame_t: np.ndarray, keep: slice,
               letter: str) -> None:
    """Where the splice point comes back along its own path, the two legs lie on one line
    in the plane: the stretch ``keep`` drawn instead as the distance from the turning
    point against t/T_half, coloured by t as the trajectory is (gid ``turn``), the frames
    dotted and the turn ringed."""
    g = c.groups["splice"]
    T = float(c.attrs["half_window"])
    x, y, t = g["x"][keep], g["y"][keep], g["t"][keep]
    turn = int(reversals(x, y)[0])
    d = np.hypot(x - x[turn], y - y[turn])
    ax.plot(t / T, d, color="white", lw=4.0, gid="turn", zorder=2)
    pts = np.c_[t / T, d]
    lc = LineCollection(list(np.stack([pts[:-1], pts[1:]], axis=1)), cmap=mpl.colormaps[CMAP],
                        norm=mpl.colors.Normalize(norm.vmin / T, norm.vmax / T), lw=1.8,
                        gid="turn-t", zorder=3)
    lc.set_array(0.5 * (t[:-1] + t[1:]) / T)
    ax.add_collection(lc)
    on = np.isin(t, frame_t)
    ax.plot(t[on] / T, d[on], ls="none", marker="o", ms=2.5, color="k", gid="turn-frames",
            zorder=4)
    ax.plot([t[turn] / T], [0.0], ls="none", marker="o", ms=6, mfc="none", mec="C3",
            mew=1.0, gid="turn-reversal", zorder=5)
    ax.annotate(f"turns back at\n$t = {t[turn] / T:.2f}\\,{HALF}$", xy=(t[turn] / T, 0.0),
                xytext=(0.5, 0.97), textcoords="axes fraction", ha="center", va="top",
                color="C3", arrowprops={"arrowstyle": "-", "color": "C3", "lw": 0.6})
    ax.set_xlim(float(t[0] / T), float(t[-1] / T))
    ax.set_ylim(-0.04 * float(d.max()), 1.35 * float(d.max()))
    ax.set_title(f"{letter} the turn: out and back", loc="left")
    ax.set_xlabel(time_label())
    ax.set_ylabel(f"distance from the turn [{units_tex(units(c, 'splice', 'x'))}]")


def arrow_positions(x: np.ndarray, y: np.ndarray, turns: np.ndarray,
                    per_path: int = 4) -> list[int]:
    """Indices of the direction arrows: evenly spaced by arc length (about ``per_path``
    over the whole path), at least one on every leg between reversals, none at a corner
    and none closer than 1/12 of the path's extent to another (a path that comes back
    along itself would otherwise get arrows on top of each other)."""
    pts = np.c_[x, y]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    total = float(arc[-1])
    if not total > 0:
        return []
    extent = max(float(np.ptp(x)), float(np.ptp(y)))
    bounds = [0, *turns.tolist(), x.size - 1]
    # with reversals each leg's middle first; then the evenly spaced ones
    wanted = [0.5 * (arc[a] + arc[b]) for a, b in zip(bounds[:-1], bounds[1:], strict=True)
              ] if turns.size else []
    wanted += [(k + 0.5) * total / per_path for k in range(per_path)]
    step = max(1, x.size // 200)
    chosen: list[int] = []
    for s_ in wanted:
        i = int(np.clip(np.searchsorted(arc, s_), step, x.size - 1 - step))
        a, b = pts[i] - pts[i - step], pts[i + step] - pts[i]
        if np.dot(a, b) < 0.7 * np.hypot(*a) * np.hypot(*b):
            continue  # a corner: the arrow's direction would be neither leg's
        if all(np.hypot(x[i] - x[j], y[i] - y[j]) >= extent / 12 for j in chosen):
            chosen.append(i)
    return sorted(chosen)


def _direction_arrows(ax: Axes, x: np.ndarray, y: np.ndarray, t: np.ndarray, norm: Any,
                      turns: np.ndarray) -> None:
    """Arrow heads along the trajectory, in its colour, showing which way it runs."""
    cmap = mpl.colormaps[CMAP]
    step = max(1, x.size // 200)
    for i in arrow_positions(x, y, turns):
        j = min(i + step, x.size - 1)
        if x[i] == x[j] and y[i] == y[j]:
            continue
        ax.annotate("", xy=(x[j], y[j]), xytext=(x[i], y[i]), zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": cmap(norm(t[i])), "lw": 0.8,
                                "mutation_scale": 11, "shrinkA": 0, "shrinkB": 0})



def figure1_frame(c: Contents) -> int:
    """The frame of Figure 1: the one nearest t = T_half/5."""
    t = c.groups["snapshots"]["t"]
    T = float(c.attrs["half_window"])
    return int(np.argmin(np.abs(t - FIGURE1_FRACTION * T)))


def has_figure1_instant(c: Contents) -> bool:
    """Whether the file has a snapshot at t = T_half/5 (to INSTANT_RTOL of T_half)."""
    t = float(c.groups["snapshots"]["t"][figure1_frame(c)])
    T = float(c.attrs["half_window"])
    return abs(t - FIGURE1_FRACTION * T) <= INSTANT_RTOL * T


def missing_instant_message(c: Contents) -> str:
    """What to say when a file lacks Figure 1's instant, naming the options that add it."""
    t = float(c.groups["snapshots"]["t"][figure1_frame(c)])
    T = float(c.attrs["half_window"])
    return (f"{c.path.name} has no snapshot at Figure 1's instant t = T_half/5 (its nearest "
            f"is t = {t / T:.4g} T_half): write the file with `stringsplice solve ... "
            f"--frames 11` (or 21, 31, ...), or name the instant in --times (e.g. "
            f"--times -1,-0.2,0.2,1)")


def require_figure1_instant(c: Contents) -> None:
    """Raise MissingInstant unless the file has Figure 1's instant."""
    if not has_figure1_instant(c):
        raise MissingInstant(missing_instant_message(c))


def profile_panel(ax: Axes, c: Contents, name: str, i: int, title: str) -> None:
    """sigma or kappa against s at frame i: end piece and bulk as separate lines (so the
    jump at s_m shows as a jump), the splice point dotted."""
    snap = c.groups["snapshots"]
    s, v = snap["s"], snap[name][i]
    sm = float(snap["s_m"][i])
    end = s < sm
    info = c.info["snapshots"][name]
    ax.plot(s[end], v[end], color=END_COLOR, lw=1.4, gid=f"{name}-end", label="end piece")
    ax.plot(s[~end], v[~end], color=BULK_COLOR, lw=1.4, gid=f"{name}-bulk", label="bulk")
    ax.axvline(sm, color="0.4", lw=0.8, ls=":", gid=f"{name}-splice")
    ax.annotate("$s_m$", xy=(sm, 1.0), xycoords=("data", "axes fraction"),
                xytext=(3, -10), textcoords="offset points", color="0.3")
    ax.set_ylabel(label(name, info.get("units"), info.get("long_name", "").split(" (")[0]))
    ax.set_title(title, loc="left")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlim(s[0], s[-1])
    if name == "kappa":
        # w = c|t| at the splice: with c = 0 the bulk curvature there is infinite
        _curvature_limits(ax, v, diverges=c.attrs.get("c", 1.0) == 0.0)
    else:
        top = float(np.max(v[np.isfinite(v)], initial=0.0))
        ax.set_ylim(-0.03 * top, 1.05 * top if top > 0 else 1.0)


def instant_text(c: Contents, i: int) -> str:
    """``t = T½/5 = 0.2667 τ`` for frame i (or ``t = 0.1111 T½ = ...`` off T½/5): four
    significant digits, trailing zeros kept (0.2170, not 0.217 beside 0.2667)."""
    t = float(c.groups["snapshots"]["t"][i])
    T = float(c.attrs["half_window"])
    frac = f"{HALF}/5" if has_figure1_instant(c) and i == figure1_frame(c) else \
        f"{t / T:.4g}\\,{HALF}"
    return f"$t = {frac}$ = {t:#.4g} $\\tau$"


def stress_curvature_figure(c: Contents) -> Figure:
    """Figure 1 for one file: sigma and kappa against s at the frame nearest t = T_half/5
    (the title gives the instant drawn; `plot` warns if it is not T_half/5)."""
    snap = c.groups["snapshots"]
    names = [n for n in ("sigma", "kappa") if n in snap]
    i = figure1_frame(c)
    with style():
        fig = Figure(figsize=(4.8, 2.3 * len(names) + 0.7), layout="constrained")
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
        for ax, name, letter in zip(axes, names, "ab"[:len(names)], strict=True):
            long_name = c.info["snapshots"][name].get("long_name", name)
            profile_panel(ax, c, name, i, f"({letter}) {long_name}")
        for ax in axes[:-1]:
            ax.set_xlabel("")
        axes[0].legend(loc="best", frameon=False)
        axes[-1].set_xlabel(label("s", units(c, "snapshots", "s")))
        fig.suptitle(f"Stress and curvature at {instant_text(c, i)}\n{params_text(c)}")
    return fig


def _curvature_limits(ax: Axes, v: np.ndarray, diverges: bool) -> None:
    """kappa diverges at the splice for continuous tangents: show the profile, clip it,
    and say where it leaves the axes."""
    finite = v[np.isfinite(v)]
    if finite.size == 0:
        return
    lo, hi = float(finite.min()), float(finite.max())
    top = max(hi, 0.0)
    if diverges or not np.all(np.isfinite(v)):
        top = 8 * float(np.percentile(np.abs(finite), 90))
        ax.annotate(r"$\kappa \to \infty$ at $s_m$", xy=(0.99, 0.95), xycoords="axes fraction",
                    ha="right", va="top", color="C3")
    top = top * 1.05 if top > 0 else 1.0
    bottom = min(lo, 0.0)
    ax.set_ylim(bottom - 0.03 * (top - bottom), top)


def figures(c: Contents) -> dict[str, Figure]:
    """{"snapshots" or "trajectory", "stress-curvature"}: whatever the file holds."""
    out: dict[str, Figure] = {}
    snap = c.groups.get("snapshots", {})
    if "x" in snap and "y" in snap:
        out["snapshots"] = snapshots_figure(c)
    elif "splice" in c:  # --fields splice: the trajectory alone
        out["trajectory"] = trajectory_figure(c)
    if "sigma" in snap or "kappa" in snap:
        out["stress-curvature"] = stress_curvature_figure(c)
    return out
