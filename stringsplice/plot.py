"""The paper's figures from a stringsplice file, with matplotlib's Figure API (no pyplot).

* :func:`snapshots_figure` — Figures 2 and 3: the string at each frame, with the splice
  point marked, and the splice point's trajectory, at the same scale (equal aspect).
* :func:`stress_curvature_figure` — Figure 1: sigma and kappa against s at one instant
  (t = T/5, or the frame nearest it), the end piece and the bulk drawn as separate lines
  so that the jumps at s_m show as jumps.
* :func:`sweep_figure` — E, c and d^2 against the kink, the minimum of E marked.
* :func:`animate` — a GIF of the motion, one frame per snapshot (PillowWriter: no ffmpeg).

Every line carries a ``gid`` (e.g. ``"snapshot-3"``, ``"sigma-end"``) so that tests and
users can find the data behind it; the data are the file's arrays, unchanged.
A new file kind plugs in with ``RENDERERS[kind] = function(contents) -> {name: Figure}``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .atomic import check_interrupted
from .io import Contents, atomic_path

FORMATS = ("png", "pdf", "svg")
#: Vector-friendly text (TrueType in PDF, real text in SVG) and reproducible SVG ids.
RC: Any = {
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "svg.fonttype": "none",
    "svg.hashsalt": "stringsplice",
    "font.size": 9.0,
    "axes.titlesize": 9.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
}
#: The instant of Figure 1, as a fraction of the half window T.
FIGURE1_FRACTION = 0.2
#: The most snapshots drawn in one panel (more frames are thinned evenly; the GIF uses all).
MAX_SNAPSHOTS = 21
SYMBOLS = {
    "t": "t", "s": "s", "x": "X", "y": "Y", "phi": r"\phi", "sigma": r"\sigma",
    "kappa": r"\kappa", "vx": r"\dot X", "vy": r"\dot Y", "ax": r"\ddot X", "ay": r"\ddot Y",
    "s_m": "s_m", "E": "E", "c": "c", "d2": "d^2", "phi_e": r"\phi_e",
    "kink": r"\phi_b - \phi_e",
}
CMAP = "viridis"


@contextmanager
def style() -> Iterator[None]:
    """matplotlib settings for every figure made here (and for saving it)."""
    with mpl.rc_context(RC):
        yield


def units_tex(units: str) -> str:
    """``"M L T^-2"`` -> ``"$\\mathrm{M\\,L\\,T^{-2}}$"``; ``"1"`` -> ``""``."""
    if units in ("", "1"):
        return ""
    if units == "rad":
        return "rad"
    parts = []
    for tok in units.split():
        base, _, power = tok.partition("^")
        parts.append(base + (f"^{{{power}}}" if power else ""))
    return r"$\mathrm{" + r"\,".join(parts) + "}$"


def label(name: str, units: str | None, long_name: str | None = None) -> str:
    """An axis label: symbol and units, e.g. ``stress $\\sigma$ [M L T^-2]``."""
    sym = f"${SYMBOLS.get(name, name)}$"
    u = units_tex(units or "")
    text = f"{long_name} {sym}" if long_name else sym
    return f"{text} [{u}]" if u else text


def _units(c: Contents, group: str, name: str) -> str:
    return str(c.info.get(group, {}).get(name, {}).get("units", ""))


def _params_text(c: Contents) -> str:
    a = c.attrs
    return (f"kink {a['kink']:.4g} rad, c = {a['c']:.3g}, $d^2$ = {a['d2']:.3g}, "
            f"E = {a['E']:.3g}")


# ---------------------------------------------------------------------------- Figures 2, 3


def snapshot_indices(nt: int, most: int = MAX_SNAPSHOTS) -> np.ndarray:
    """The frames drawn: all of them, or 11 evenly spaced ones if there are more than
    ``most`` (exactly evenly spaced when nt - 1 is a multiple of 10)."""
    if nt <= most:
        return np.arange(nt)
    return np.unique(np.round(np.linspace(0, nt - 1, 11)).astype(int))


def _frame_markers(c: Contents, t_frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Splice-point positions at the frame times (the trajectory contains them exactly)."""
    g = c.groups["splice"]
    hit = np.isin(g["t"], t_frames)
    return g["x"][hit], g["y"][hit]


def _aspect(x: np.ndarray, y: np.ndarray) -> float:
    """Height over width of the data, for figures drawn at equal aspect."""
    fx, fy = x[np.isfinite(x)], y[np.isfinite(y)]
    w = float(np.ptp(fx)) if fx.size else 1.0
    h = float(np.ptp(fy)) if fy.size else 1.0
    return min(max(h / w, 0.25), 2.0) if w > 0 else 1.0


#: Width of one shape panel, inches (the paper's figures are 3.2 in wide).
PANEL_WIDTH = 3.2


def snapshots_figure(c: Contents) -> Figure:
    """Figure 2 (scene sym) / Figure 3 (scene pull): (a) snapshots, (b) the splice point's
    clockwise trajectory, on equal, shared axes."""
    snap = c.groups["snapshots"]
    has_traj = "splice" in c
    t = snap["t"]
    T = float(c.attrs["half_window"])
    idx = snapshot_indices(t.size)
    panels = 2 if has_traj else 1
    height = (PANEL_WIDTH - 0.55) * _aspect(snap["x"], snap["y"]) + 1.05
    with style():
        fig = Figure(figsize=(PANEL_WIDTH * panels + 1.0, height), layout="constrained")
        axes = fig.subplots(1, panels, sharex=True, sharey=True, squeeze=False)[0]
        ax = axes[0]
        norm = mpl.colors.Normalize(-T, T) if T > 0 else mpl.colors.Normalize(-1, 1)
        cmap = mpl.colormaps[CMAP]
        for i in idx:
            ax.plot(snap["x"][i], snap["y"][i], color=cmap(norm(t[i])), lw=1.2,
                    gid=f"snapshot-{i}")
        if has_traj:
            mx, my = _frame_markers(c, t[idx])
            ax.plot(mx, my, ls="none", marker="o", ms=2.5, color="k", gid="splice-points",
                    label="splice point $s_m$")
            ax.legend(loc="best", frameon=False)
        ax.set_title(f"(a) {idx.size} snapshots, $-T \\leq t \\leq T$ (T = {T:.4g})")
        ux = _units(c, "snapshots", "x")
        uy = _units(c, "snapshots", "y")
        ax.set_xlabel(label("x", ux))
        ax.set_ylabel(label("y", uy))
        if has_traj:
            g = c.groups["splice"]
            bx = axes[1]
            bx.plot(g["x"], g["y"], color="k", lw=1.0, gid="trajectory")
            mx, my = _frame_markers(c, t[idx])
            bx.plot(mx, my, ls="none", marker="o", ms=2.5, color="k", gid="trajectory-frames")
            _direction_arrows(bx, g["x"], g["y"])
            bx.set_title("(b) splice-point trajectory")
            bx.set_xlabel(label("x", ux))
        for a in axes:
            a.set_aspect("equal", adjustable="box")
            a.grid(True, lw=0.3, alpha=0.5)
        sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=list(axes), label=label("t", _units(c, "snapshots", "t")),
                     shrink=0.8)
        fig.suptitle(f"Pseudosolution, scene {c.attrs['scene']}: {_params_text(c)}")
    return fig


def _direction_arrows(ax: Axes, x: np.ndarray, y: np.ndarray) -> None:
    """Arrow heads along the trajectory, showing which way the splice point moves."""
    n = x.size
    for f in (0.15, 0.4, 0.65, 0.9):
        i = int(f * (n - 1))
        j = min(i + max(1, n // 200), n - 1)
        if i == j or (x[i] == x[j] and y[i] == y[j]):
            continue
        ax.annotate("", xy=(x[j], y[j]), xytext=(x[i], y[i]),
                    arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 0.8,
                                "mutation_scale": 9})


# ---------------------------------------------------------------------------- Figure 1


def figure1_frame(c: Contents) -> int:
    """The frame of Figure 1: the one nearest t = T/5."""
    t = c.groups["snapshots"]["t"]
    T = float(c.attrs["half_window"])
    return int(np.argmin(np.abs(t - FIGURE1_FRACTION * T)))


def stress_curvature_figure(c: Contents) -> Figure:
    """Figure 1: sigma and kappa against s at the frame nearest t = T/5."""
    snap = c.groups["snapshots"]
    names = [n for n in ("sigma", "kappa") if n in snap]
    i = figure1_frame(c)
    t = float(snap["t"][i])
    T = float(c.attrs["half_window"])
    s = snap["s"]
    sm = float(snap["s_m"][i])
    end = s < sm
    with style():
        fig = Figure(figsize=(4.8, 2.3 * len(names) + 0.7), layout="constrained")
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
        for ax, name, letter in zip(axes, names, "ab"[:len(names)], strict=True):
            v = snap[name][i]
            info = c.info["snapshots"][name]
            ax.plot(s[end], v[end], color="C0", lw=1.4, gid=f"{name}-end", label="end piece")
            ax.plot(s[~end], v[~end], color="C3", lw=1.4, gid=f"{name}-bulk", label="bulk")
            ax.axvline(sm, color="0.4", lw=0.8, ls=":", gid=f"{name}-splice")
            ax.set_ylabel(label(name, info.get("units"), info.get("long_name", "")
                                .split(" (")[0]))
            ax.set_title(f"({letter}) {info.get('long_name', name)}", loc="left")
            ax.grid(True, lw=0.3, alpha=0.5)
            if name == "kappa":
                # w = c|t| at the splice: with c = 0 the bulk curvature there is infinite
                _curvature_limits(ax, v, diverges=float(c.attrs["c"]) == 0.0)
            else:
                top = float(np.max(v[np.isfinite(v)], initial=0.0))
                ax.set_ylim(-0.03 * top, 1.05 * top if top > 0 else 1.0)
        axes[0].legend(loc="best", frameon=False)
        axes[0].annotate("$s_m$", xy=(sm, 1.0), xycoords=("data", "axes fraction"),
                         xytext=(3, -10), textcoords="offset points", color="0.3")
        axes[-1].set_xlabel(label("s", _units(c, "snapshots", "s")))
        axes[-1].set_xlim(s[0], s[-1])
        when = "T/5" if abs(t - FIGURE1_FRACTION * T) <= 1e-9 * max(T, 1.0) else f"{t / T:.3g} T"
        fig.suptitle(f"Stress and curvature at t = {when} = {t:.4g}\n{_params_text(c)}")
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


# ---------------------------------------------------------------------------- sweep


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
    series = {"E": (k, E), "E-closeup": (k[near], E[near]), "c": (k, g["c"]),
              "d2": (k, g["d2"])}
    with style():
        fig = Figure(figsize=(7.6, 5.4), layout="constrained")
        axes = fig.subplots(2, 2).ravel()
        for ax, (gid, (x, y)) in zip(axes, series.items(), strict=True):
            name = gid.split("-")[0]
            ax.plot(x, y, color="k", lw=1.2, marker=marker, gid=gid)
            ax.set_ylabel(label(name, c.info["sweep"][name].get("units")))
            title = SWEEP_TITLES[gid]
            if gid == "E-closeup" and near.all():
                title = "(b) $E$, linear scale"
            ax.set_title(title, loc="left")
            ax.set_xlabel(label("kink", "rad", "kink"))
            ax.grid(True, lw=0.3, alpha=0.5)
            if x[-1] > x[0]:
                ax.set_xlim(x[0], x[-1])
            if inside and x[0] <= kmin <= x[-1]:
                ax.axvline(kmin, color="C3", lw=0.8, ls="--", gid=f"{gid}-minimum")
            if x[0] < FLAT_KINK < x[-1] and gid != "E-closeup":
                ax.axvline(FLAT_KINK, color="0.5", lw=0.8, ls=":")
        if np.all(E > 0) and E.max() > 10 * E.min():
            axes[0].set_yscale("log")
            axes[0].yaxis.set_major_locator(mpl.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
            axes[0].yaxis.set_major_formatter(mpl.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            axes[0].yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
            axes[0].annotate(r"$\pi/2 - 1$", xy=(FLAT_KINK, 1.0),
                             xycoords=("data", "axes fraction"), xytext=(3, -11),
                             textcoords="offset points", color="0.4")
        text = f"least E = {emin:.10f}\nat kink {kmin:.10f} rad"
        for ax, (gid, (x, _)) in zip(axes[:2], list(series.items())[:2], strict=True):
            if inside and x[0] <= kmin <= x[-1]:
                ax.plot([kmin], [emin], ls="none", marker="o", color="C3", ms=5,
                        gid=f"{gid}-least")
        if not inside:
            text += "\n(outside this range)"
        axes[1].text(0.5, 0.95, text, transform=axes[1].transAxes, ha="center", va="top",
                     color="C3", bbox={"fc": "white", "ec": "none", "alpha": 0.85})
        fig.suptitle(f"The splice against the kink: {k.size} kinks from {k[0]:.4g} to "
                     f"{k[-1]:.4g} rad")
    return fig


# ---------------------------------------------------------------------------- dispatch


def solve_figures(c: Contents) -> dict[str, Figure]:
    out: dict[str, Figure] = {}
    snap = c.groups.get("snapshots", {})
    if "x" in snap and "y" in snap:
        out["snapshots"] = snapshots_figure(c)
    if "sigma" in snap or "kappa" in snap:
        out["stress-curvature"] = stress_curvature_figure(c)
    return out


def sweep_figures(c: Contents) -> dict[str, Figure]:
    return {"sweep": sweep_figure(c)} if "sweep" in c else {}


def simulate_figures(c: Contents) -> dict[str, Figure]:
    from .simplot import simulate_figures as figures  # the simulator's own module

    return figures(c)


#: kind -> function returning {figure name: Figure}.
RENDERERS: dict[str, Callable[[Contents], dict[str, Figure]]] = {
    "solve": solve_figures,
    "sweep": sweep_figures,
    "simulate": simulate_figures,
}


def can_animate(c: Contents) -> bool:
    snap = c.groups.get("snapshots", {})
    return c.kind == "solve" and "x" in snap and "y" in snap


def save(fig: Figure, path: str | os.PathLike[str], fmt: str, *, dpi: int = 150,
         force: bool = False) -> Path:
    """Write ``fig`` atomically, with metadata that keeps the bytes reproducible."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    metadata: dict[str, Any] = {"pdf": {"CreationDate": None, "ModDate": None},
                                "svg": {"Date": None}, "png": {}}[fmt]
    with style(), atomic_path(path, force) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
    return Path(path)


def animate(c: Contents, path: str | os.PathLike[str], *, fps: int = 5, dpi: int = 100,
            force: bool = False) -> Path:
    """A GIF of the motion: each frame shows one snapshot, the earlier ones faded, and the
    splice point's trajectory so far. One GIF frame per snapshot in the file."""
    from matplotlib.animation import PillowWriter

    snap = c.groups["snapshots"]
    t, x, y = snap["t"], snap["x"], snap["y"]
    traj = c.groups.get("splice")
    with style():
        fig = Figure(figsize=(4.0, min(4.0 * _aspect(x, y) + 0.8, 5.0)), layout="constrained")
        ax = fig.add_subplot()
        pad = 0.04 * max(np.ptp(x), np.ptp(y), 1e-12)
        ax.set_xlim(x.min() - pad, x.max() + pad)
        ax.set_ylim(y.min() - pad, y.max() + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(label("x", _units(c, "snapshots", "x")))
        ax.set_ylabel(label("y", _units(c, "snapshots", "y")))
        (ghosts,) = ax.plot([], [], color="0.75", lw=0.8)
        (path_line,) = ax.plot([], [], color="k", lw=0.8)
        (line,) = ax.plot([], [], color="C0", lw=1.8)
        (dot,) = ax.plot([], [], ls="none", marker="o", ms=4, color="k")
        title = ax.set_title("")
        writer = PillowWriter(fps=fps)
        with atomic_path(path, force, suffix=".tmp.gif") as tmp:
            with writer.saving(fig, str(tmp), dpi):
                for i in range(t.size):
                    check_interrupted()
                    # earlier snapshots as one line, broken by NaN between frames
                    gx = np.append(x[:i], np.full((i, 1), np.nan), axis=1).ravel()
                    gy = np.append(y[:i], np.full((i, 1), np.nan), axis=1).ravel()
                    ghosts.set_data(gx, gy)
                    line.set_data(x[i], y[i])
                    if traj is not None:
                        upto = traj["t"] <= t[i]
                        path_line.set_data(traj["x"][upto], traj["y"][upto])
                        dot.set_data(traj["x"][upto][-1:], traj["y"][upto][-1:])
                    title.set_text(f"t = {t[i]:+.3f}  (kink {c.attrs['kink']:.3g}, "
                                   f"scene {c.attrs['scene']})")
                    writer.grab_frame()
    return Path(path)
