"""Animation of a solve or simulate file: a GIF (Pillow, always available) or an MP4
(matplotlib's FFMpegWriter, where ffmpeg is installed).

* solve files: each frame one snapshot, the end piece and the bulk in their own colours
  (END_COLOR, BULK_COLOR), the GHOSTS snapshots before it fading, and the splice point's
  trajectory so far;
* simulate files: the chain (solid) over the pseudosolution (dashed) at each recorded
  instant, and the free end's (the tip's) trajectory so far, of both.

A file has the frames it has: one animation frame per snapshot. A smooth animation needs a
file with many frames (``solve --frames 61``: the GIF then takes about 2 s to render; a
simulate file has 101 by default).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from ..io.atomic import atomic_path, check_interrupted
from ..io.reader import Contents
from .style import (
    BULK_COLOR,
    END_COLOR,
    HALF,
    MARK,
    aspect,
    fit_to_aspect,
    hermite_path,
    label,
    model_text,
    style,
    units,
    units_tex,
)

#: Earlier snapshots kept (faded) in each frame of a solve file's animation.
GHOSTS = 10
#: Formats of an animation.
MOVIE_FORMATS = ("gif", "mp4")
#: The default duration of an animation, seconds: fps = frames / this, within FPS_RANGE.
DEFAULT_SECONDS = 4.0
FPS_RANGE = (2, 25)


def can_animate(c: Contents) -> bool:
    """Whether the file holds frames to animate (solve: snapshots x, y; simulate: nodes)."""
    if c.kind == "solve":
        snap = c.groups.get("snapshots", {})
        return "x" in snap and "y" in snap
    if c.kind == "simulate":
        nodes = c.groups.get("nodes", {})
        return all(n in nodes for n in ("x", "y", "x_pseudo", "y_pseudo"))
    if c.kind == "tow":
        return all(n in c.groups.get("nodes", {}) for n in ("x", "y"))
    return False


def frame_count(c: Contents) -> int:
    """Frames of the animation of ``c`` (one per snapshot or recorded instant)."""
    group = "snapshots" if c.kind == "solve" else "nodes"
    return int(c.groups[group]["t"].size)


def default_fps(frames: int) -> int:
    """An fps that plays ``frames`` in about DEFAULT_SECONDS (11 frames: 3 fps)."""
    lo, hi = FPS_RANGE
    return int(min(max(round(frames / DEFAULT_SECONDS), lo), hi))


def ffmpeg_available() -> bool:
    """Whether matplotlib finds ffmpeg (for MP4)."""
    from matplotlib.animation import FFMpegWriter

    return bool(FFMpegWriter.isAvailable())


@dataclass
class _Movie:
    fig: Figure
    moving: tuple[Artist, ...]
    update: Callable[[int], None]
    frames: int


#: The text of an animation, points: a GIF is watched on a screen at its own pixel size,
#: so at 100 dpi its legend reads at 12.5 px (at 7 pt it was 9.7 px, its capitals 7 px).
MOVIE_RC: Any = {"font.size": 10.0, "axes.titlesize": 10.0, "axes.labelsize": 10.0,
            "legend.fontsize": 9.0, "xtick.labelsize": 9.0, "ytick.labelsize": 9.0}
#: The longer side of an animation's axes, inches (6.4 in: 640 px at 100 dpi).
MOVIE_BOX = 6.4


def _movie_figure(c: Contents, group: str, x: np.ndarray, y: np.ndarray,
                  dpi: int) -> tuple[Figure, Any]:
    """The figure and axes of an animation: the data's box MOVIE_BOX inches on its longer
    side at equal aspect, and the figure cut to what it draws (:func:`fit_to_aspect`, at
    the first draw), so no blank band stands above or beside the axes."""
    a = aspect(x, y)
    w, h = (MOVIE_BOX / a, MOVIE_BOX) if a >= 1 else (MOVIE_BOX, MOVIE_BOX * a)
    fig = Figure(figsize=(max(w, 4.6) + 1.0, h + 1.6), dpi=dpi, layout="compressed")
    ax = fig.add_subplot()
    fx, fy = x[np.isfinite(x)], y[np.isfinite(y)]
    pad = 0.04 * max(float(np.ptp(fx)), float(np.ptp(fy)), 1e-12)
    ax.set_xlim(fx.min() - pad, fx.max() + pad)
    ax.set_ylim(fy.min() - pad, fy.max() + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(label("x", units(c, group, "x")))
    ax.set_ylabel(label("y", units(c, group, "y")))
    ax.grid(True, lw=0.3, alpha=0.5)
    return fig, ax


def _legend(ax: Any, handles: list[Any]) -> None:
    """The legend under the axes: inside them the moving string passes over it."""
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1),
              ncols=2 if len(handles) == 4 else min(len(handles), 3), frameon=False)


def _caption(c: Contents, t: float) -> str:
    T = float(c.attrs["half_window"])
    return (f"t = {t / T:+.3f} ${HALF}$  ({model_text(c)}, kink "
            f"{float(c.attrs['kink']):.3g})")


def _tow_caption(c: Contents, t: float) -> str:
    tu = units_tex(str(c.info.get("nodes", {}).get("t", {}).get("units", "")))
    return f"t = {t:.3f} {tu}  (N = {c.attrs['n']}, g = {float(c.attrs['gravity']):.3g})"


def _tip_path(c: Contents, x: str, y: str, vx: str, vy: str
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The free end's (s = 0) path from nodes ``x``, ``y``, dense between the frames when the
    file has the velocities ``vx``, ``vy`` (:func:`.style.hermite_path`)."""
    g = c.groups["nodes"]
    if vx in g and vy in g:
        return hermite_path(g["t"], g[x][:, 0], g[y][:, 0], g[vx][:, 0], g[vy][:, 0])
    return g["t"], g[x][:, 0], g[y][:, 0]


def _solve_movie(c: Contents, dpi: int) -> _Movie:
    snap = c.groups["snapshots"]
    t, x, y, s = snap["t"], snap["x"], snap["y"], snap["s"]
    sm = snap["s_m"] if "s_m" in snap else np.zeros(t.size)
    traj = c.groups.get("splice")
    fig, ax = _movie_figure(c, "snapshots", x, y, dpi)
    ghosts = LineCollection([], lw=0.8)
    ax.add_collection(ghosts)
    (path_line,) = ax.plot([], [], color="k", lw=0.8)
    (end_line,) = ax.plot([], [], color=END_COLOR, lw=2.0, label="end piece")
    (bulk_line,) = ax.plot([], [], color=BULK_COLOR, lw=1.8, label="bulk")
    (dot,) = ax.plot([], [], ls="none", marker="o", ms=4, color="k", label="splice point")
    _legend(ax, [end_line, bulk_line, dot])
    title = ax.set_title(_caption(c, float(t[0])))

    def update(i: int) -> None:
        first = max(0, i - GHOSTS)  # the last GHOSTS snapshots, fading with age
        ghosts.set_segments([np.c_[x[j], y[j]] for j in range(first, i)])
        age = (i - np.arange(first, i)) / (GHOSTS + 1)
        ghosts.set_color([(0.45, 0.45, 0.45, 0.55 * (1 - a)) for a in age])
        end = s < sm[i]
        # the end piece up to and including the splice point, so the two lines meet
        k = int(np.count_nonzero(end))
        end_line.set_data(x[i][:k + 1], y[i][:k + 1])
        bulk_line.set_data(x[i][k:], y[i][k:])
        if traj is not None:
            upto = traj["t"] <= t[i]
            path_line.set_data(traj["x"][upto], traj["y"][upto])
            dot.set_data(traj["x"][upto][-1:], traj["y"][upto][-1:])
        title.set_text(_caption(c, float(t[i])))

    return _Movie(fig, (ghosts, path_line, end_line, bulk_line, dot, title), update, t.size)


def _simulate_movie(c: Contents, dpi: int) -> _Movie:
    g = c.groups["nodes"]
    t = g["t"]
    xs = np.concatenate([g["x"].ravel(), g["x_pseudo"].ravel()])
    ys = np.concatenate([g["y"].ravel(), g["y_pseudo"].ravel()])
    fig, ax = _movie_figure(c, "nodes", xs, ys, dpi)
    (pseudo,) = ax.plot([], [], color="k", lw=1.0, ls="--", label="pseudosolution")
    (chain,) = ax.plot([], [], color="C3", lw=1.6, label=f"chain, N = {c.attrs['n']}")
    (tip_p,) = ax.plot([], [], color="k", lw=0.7, ls=":", label="free end, pseudosolution")
    (tip_c,) = ax.plot([], [], color="C3", lw=0.8, alpha=0.7, label="free end, chain")
    (dot,) = ax.plot([], [], ls="none", marker="o", ms=4, color="C3")
    _legend(ax, [pseudo, chain, tip_p, tip_c])
    title = ax.set_title(_caption(c, float(t[0])))
    tc, xf, yf = _tip_path(c, "x", "y", "vx", "vy")
    tp, xfp, yfp = _tip_path(c, "x_pseudo", "y_pseudo", "vx_pseudo", "vy_pseudo")

    def update(i: int) -> None:
        pseudo.set_data(g["x_pseudo"][i], g["y_pseudo"][i])
        chain.set_data(g["x"][i], g["y"][i])
        upto, upto_p = tc <= t[i], tp <= t[i]
        tip_p.set_data(xfp[upto_p], yfp[upto_p])
        tip_c.set_data(xf[upto], yf[upto])
        dot.set_data(g["x"][i, :1], g["y"][i, :1])
        title.set_text(_caption(c, float(t[i])))

    return _Movie(fig, (pseudo, chain, tip_p, tip_c, dot, title), update, t.size)


def _tow_movie(c: Contents, dpi: int) -> _Movie:
    """A tow file's chain at each recorded instant, with the free end's path so far and the
    towed end's whole path."""
    g = c.groups["nodes"]
    t, xs, ys = g["t"], g["x"], g["y"]
    fig, ax = _movie_figure(c, "nodes", xs, ys, dpi)
    (towed,) = ax.plot(g["x"][:, -1], g["y"][:, -1], color="0.6", lw=0.8, label="towed end")
    (chain,) = ax.plot([], [], color="C3", lw=1.6, label=f"chain, N = {c.attrs['n']}")
    (tip,) = ax.plot([], [], color="C0", lw=0.8, alpha=0.7, label="free end")
    (dot,) = ax.plot([], [], ls="none", marker="o", ms=4, color="k")
    _legend(ax, [towed, chain, tip])
    title = ax.set_title(_tow_caption(c, float(t[0])))
    tf, xf, yf = _tip_path(c, "x", "y", "vx", "vy")

    def update(i: int) -> None:
        chain.set_data(xs[i], ys[i])
        upto = tf <= t[i]
        tip.set_data(xf[upto], yf[upto])
        dot.set_data(xs[i, -1:], ys[i, -1:])
        title.set_text(_tow_caption(c, float(t[i])))

    return _Movie(fig, (chain, tip, dot, title), update, t.size)


#: progress(frames drawn, frames): called after each frame (the command line's line on a
#: terminal); None: nothing.
Progress = Callable[[int, int], None] | None


def _gif(movie: _Movie, tmp: Path, fps: int, progress: Progress = None) -> None:
    """Pillow writes the GIF. The axes, labels and ticks are drawn once; each frame restores
    that background and draws only what moves (blitting), so a frame costs the same
    whatever its number."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    fig = movie.fig
    canvas = FigureCanvasAgg(fig)
    for artist in movie.moving:
        artist.set_animated(True)  # left out of the background
    canvas.draw()  # lays the figure out (once) and draws the background
    fig.set_layout_engine("none")
    background = canvas.copy_from_bbox(fig.bbox)
    frames = []
    for i in range(movie.frames):
        check_interrupted()
        movie.update(i)
        canvas.restore_region(background)
        for artist in movie.moving:
            fig.draw_artist(artist)
        frames.append(Image.frombuffer("RGBA", canvas.get_width_height(),
                                       canvas.buffer_rgba()).convert("RGB"))
        if progress is not None:
            progress(i + 1, movie.frames)
    frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                   duration=int(round(1000 / fps)), loop=0, comment=MARK.encode())


def _mp4(movie: _Movie, tmp: Path, fps: int, dpi: int, progress: Progress = None) -> None:
    """matplotlib's FFMpegWriter (H.264) writes the MP4, one full draw per frame."""
    from matplotlib.animation import FFMpegWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(movie.fig)
    movie.update(0)
    movie.fig.canvas.draw()
    movie.fig.set_layout_engine("none")  # the same layout in every frame
    writer = FFMpegWriter(fps=fps, codec="h264", extra_args=["-pix_fmt", "yuv420p"],
                          metadata={"comment": MARK})
    with writer.saving(movie.fig, str(tmp), dpi):
        for i in range(movie.frames):
            check_interrupted()
            movie.update(i)
            writer.grab_frame()
            if progress is not None:
                progress(i + 1, movie.frames)


def animate(c: Contents, path: str | os.PathLike[str], *, fps: int | None = None,
            dpi: int = 100, force: bool = False, fmt: str = "gif",
            progress: Progress = None) -> Path:
    """Write the animation of ``c`` (a solve or simulate file) to ``path`` atomically, one
    frame per snapshot; ``fps`` defaults to :func:`default_fps`. ``fmt`` "mp4" needs
    ffmpeg (:func:`ffmpeg_available`). ``progress(done, frames)`` is called after each
    frame."""
    if fmt not in MOVIE_FORMATS:
        raise ValueError(f"format must be one of {MOVIE_FORMATS}, got {fmt!r}")
    if not can_animate(c):
        raise ValueError(f"{c.path.name} holds no frames to animate")
    fps = default_fps(frame_count(c)) if fps is None else int(fps)
    with style(), mpl.rc_context(MOVIE_RC):
        movie = {"solve": _solve_movie, "tow": _tow_movie}.get(c.kind, _simulate_movie)(c, dpi)
        fit_to_aspect(movie.fig)  # no blank band above the axes, the title clear of the top
        with atomic_path(path, force, suffix=f".tmp.{fmt}") as tmp:
            if fmt == "gif":
                _gif(movie, Path(tmp), fps, progress)
            else:
                _mp4(movie, Path(tmp), fps, dpi, progress)
    return Path(path)
