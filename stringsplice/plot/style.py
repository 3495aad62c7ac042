"""The look shared by every figure: matplotlib settings, symbols, units in labels, the
colour map, and saving (atomic, with reproducible bytes)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..io.atomic import atomic_path
from ..io.reader import Contents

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
#: The most snapshots drawn in one panel (more frames are thinned evenly; the GIF uses all).
MAX_SNAPSHOTS = 21
SYMBOLS = {
    "t": "t", "s": "s", "x": "X", "y": "Y", "phi": r"\phi", "sigma": r"\sigma",
    "kappa": r"\kappa", "vx": r"\dot X", "vy": r"\dot Y", "ax": r"\ddot X", "ay": r"\ddot Y",
    "s_m": "s_m", "E": "E", "c": "c", "d2": "d^2", "phi_e": r"\phi_e",
    "kink": r"\phi_b - \phi_e",
}
CMAP = "viridis"


#: Width of one shape panel, inches (the paper's figures are 3.2 in wide).
PANEL_WIDTH = 3.2

@contextmanager
def style() -> Iterator[None]:
    """matplotlib settings for every figure made here (and for saving it)."""
    with mpl.rc_context(RC):
        yield


#: The half window as figures write it: never a bare "T", which read as a time unit.
HALF = r"T_{1/2}"
#: The colours of the two pieces, in every figure and animation.
END_COLOR, BULK_COLOR = "C1", "C0"


def units_tex(units: str) -> str:
    """``"M L tau^-2"`` -> ``"$\\mathrm{M}\\,\\mathrm{L}\\,\\tau^{-2}$"``; ``"1"`` ->
    ``""``; the time unit ``tau`` is the Greek letter, never T (the half window)."""
    if units in ("", "1"):
        return ""
    if units == "rad":
        return "rad"
    parts = []
    for tok in units.split():
        base, _, power = tok.partition("^")
        sym = r"\tau" if base == "tau" else rf"\mathrm{{{base}}}"
        power = power.strip("()")
        parts.append(sym + (f"^{{{power}}}" if power else ""))
    return "$" + r"\,".join(parts) + "$"


def time_label() -> str:
    """The label of every time axis and colour bar: t in units of the half window."""
    return rf"time $t\,/\,{HALF}$"


def half_text(T: float) -> str:
    """``T½ = 1.333 τ`` (mathtext): the half window, with the time unit spelled tau."""
    return rf"${HALF}$ = {T:.4g} $\tau$"


def label(name: str, units: str | None, long_name: str | None = None) -> str:
    """An axis label: symbol and units, e.g. ``stress $\\sigma$ [M L T^-2]``."""
    sym = f"${SYMBOLS.get(name, name)}$"
    u = units_tex(units or "")
    text = f"{long_name} {sym}" if long_name else sym
    return f"{text} [{u}]" if u else text


def units(c: Contents, group: str, name: str) -> str:
    """The ``units`` attribute of dataset ``group/name``, or "" if the file has none."""
    return str(c.info.get(group, {}).get(name, {}).get("units", ""))


#: The string parameters' defaults (the paper's); a title names any other value.
PARAM_DEFAULTS = (("mu", r"$\mu$", 1.0), ("mu_tilde", r"$\tilde\mu$", 16.0 / 9.0),
                  ("length", "L", 1.0))


def is_straight(c: Contents) -> bool:
    """Whether the file holds Appendix B's straight splice (not the pseudosolution)."""
    return c.attrs.get("model") == "straight"


#: The scenes in words, for titles (the code's names, sym and pull, are not the reader's).
SCENE_WORDS = {"sym": "", "pull": "end pulled along itself",
               "none": "no uniform velocity added", "custom": "a uniform velocity added"}


def scene_text(scene: object) -> str:
    """How a title says the scene: nothing for the paper's symmetric one (Figure 2's),
    ``end pulled along itself`` for Figure 3's, ...; an unknown name as it is."""
    return SCENE_WORDS.get(str(scene), f"scene {scene}")


def model_text(c: Contents) -> str:
    """What the file holds, for a title."""
    if is_straight(c):
        return "Straight splice (Appendix B)"
    words = scene_text(c.attrs["scene"])
    return f"Pseudosolution, {words}" if words else "Pseudosolution"


def params_text(c: Contents) -> str:
    """The splice constants, for a title, and mu, mu_tilde and L where not the paper's."""
    a = c.attrs
    if is_straight(c):
        text = (f"$c^2$ = {a['c2']:.4g}, kink {a['kink']:.4g} rad, "
                f"$\\phi_b$ = {a['phi_b']:.4g} rad")
    else:
        text = (f"kink {a['kink']:.4g} rad, c = {a['c']:.3g}, $d^2$ = {a['d2']:.3g}, "
                f"E = {a['E']:.3g}")
    for name, sym, default in PARAM_DEFAULTS:
        v = a.get(name)
        if is_straight(c) and name == "mu_tilde" or v is None:
            continue  # mu_tilde plays no role in the straight splice
        if abs(float(v) - default) > 1e-12 * default:
            text += f", {sym} = {float(v):.4g}"
    return text


#: Points drawn per frame interval of a path that has velocities (:func:`hermite_path`).
PATH_POINTS = 12


def hermite_path(t: np.ndarray, x: np.ndarray, y: np.ndarray, vx: np.ndarray,
                 vy: np.ndarray, per_step: int = PATH_POINTS
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, x, y) of a point's path, ``per_step`` points per frame interval: the cubic through
    each frame's position and velocity (scipy's CubicHermiteSpline), through the frames
    exactly. A polygon through the positions alone cut the corners of the wand's whipping
    free end by up to 0.08 L at 121 frames; the cubic's median error is 280 times smaller
    (docs/towing.md, ``python -m studies.towing``).
    """
    from scipy.interpolate import CubicHermiteSpline

    t = np.asarray(t, dtype=float)
    if t.size < 2 or not np.all(np.diff(t) > 0):
        return t, np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    u = np.linspace(0.0, 1.0, per_step + 1)[:-1]
    tt = np.r_[(t[:-1, None] + np.diff(t)[:, None] * u).ravel(), t[-1]]
    fx, fy = CubicHermiteSpline(t, x, vx), CubicHermiteSpline(t, y, vy)
    xx, yy = fx(tt), fy(tt)
    at = np.arange(0, tt.size, per_step)  # the frames themselves, exactly as stored
    xx[at], yy[at] = x, y
    return tt, xx, yy


# ---------------------------------------------------------------------------- Figures 2, 3


def padded(v: np.ndarray, pad: float = 0.05) -> np.ndarray:
    """[lo, hi] of the finite values of v, widened by ``pad`` of their range each side."""
    f = np.asarray(v, dtype=float)
    f = f[np.isfinite(f)]
    lo, hi = (float(f.min()), float(f.max())) if f.size else (0.0, 1.0)
    d = pad * max(hi - lo, 1e-12)
    return np.array([lo - d, hi + d])


def snapshot_indices(nt: int, most: int = MAX_SNAPSHOTS) -> np.ndarray:
    """The frames drawn: all of them, or 11 evenly spaced ones if there are more than
    ``most`` (exactly evenly spaced when nt - 1 is a multiple of 10)."""
    if nt <= most:
        return np.arange(nt)
    return np.unique(np.round(np.linspace(0, nt - 1, 11)).astype(int))


def aspect(x: np.ndarray, y: np.ndarray) -> float:
    """Height over width of the data, for figures drawn at equal aspect."""
    fx, fy = x[np.isfinite(x)], y[np.isfinite(y)]
    w = float(np.ptp(fx)) if fx.size else 1.0
    h = float(np.ptp(fy)) if fy.size else 1.0
    return min(max(h / w, 0.25), 6.0) if w > 0 else 1.0


#: The margin a figure keeps around what it draws, inches (matplotlib's layout pad).
FIT_PAD = 0.1


def fit_to_aspect(fig: Figure, tol: float = 0.03, rounds: int = 3) -> None:
    """Panels at equal aspect sit together, and the figure is as tall (or as wide) as they
    need: a constrained layout keeps each axes' slot and centres a smaller box in it, so
    rows of such panels stood apart with an empty band between them. matplotlib's
    "compressed" layout closes the gaps and leaves the spare room at the figure's edges,
    which then comes off the figure's height or width, in up to ``rounds`` layouts.
    """
    fig.set_layout_engine("compressed")
    for _ in range(rounds):  # a mosaic's rows of other aspects may free more room again
        fig.draw_without_rendering()
        w, h = fig.get_size_inches()
        box = fig.get_tightbbox()
        spare_h, spare_w = h - box.height - 2 * FIT_PAD, w - box.width - 2 * FIT_PAD
        if spare_h > max(tol, spare_w):
            fig.set_size_inches(w, h - spare_h)
        elif spare_w > tol:
            fig.set_size_inches(w - spare_w, h)
        else:
            return


#: What every image and animation ``plot`` writes says in its metadata (PNG Software, PDF
#: and SVG Creator, a GIF's comment, an MP4's comment): how a later ``plot`` tells a figure
#: it drew, which it redraws in place, from any other file, which it never replaces
#: without --force.
MARK = "stringsplice plot"
#: How far into a file's start and end :func:`drawn_by_plot` looks for the mark (PNG, SVG
#: and GIF write it first, PDF and MP4 last).
MARK_WINDOW = 1 << 16


def drawn_by_plot(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a regular file (not a link) that ``plot`` wrote: :data:`MARK` in
    its first or last MARK_WINDOW bytes."""
    p = Path(path)
    try:
        if p.is_symlink() or not p.is_file():
            return False
        with open(p, "rb") as f:
            head = f.read(MARK_WINDOW)
            size = f.seek(0, os.SEEK_END)
            f.seek(max(size - MARK_WINDOW, 0))
            tail = f.read(MARK_WINDOW)
    except OSError:
        return False
    mark = MARK.encode()
    return mark in head or mark in tail


def save(fig: Figure, path: str | os.PathLike[str], fmt: str, *, dpi: int = 150,
         force: bool = False) -> Path:
    """Write ``fig`` atomically, with metadata that keeps the bytes reproducible and says
    that ``plot`` drew it (:data:`MARK`)."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    by_format: dict[str, dict[str, Any]] = {
        "pdf": {"CreationDate": None, "ModDate": None, "Creator": MARK},
        "svg": {"Date": None, "Creator": MARK}, "png": {"Software": MARK}}
    metadata = by_format[fmt]
    with style(), atomic_path(path, force) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
    return Path(path)
