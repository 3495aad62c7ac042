"""Animation: a GIF of a solve file's motion (Pillow: no ffmpeg)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from ..io.atomic import atomic_path, check_interrupted
from ..io.reader import Contents
from .style import aspect, label, style, units


def can_animate(c: Contents) -> bool:
    """Whether the file holds snapshots to animate."""
    snap = c.groups.get("snapshots", {})
    return c.kind == "solve" and "x" in snap and "y" in snap


#: Earlier snapshots kept (faded) in each GIF frame.
GHOSTS = 10


def animate(c: Contents, path: str | os.PathLike[str], *, fps: int = 5, dpi: int = 100,
            force: bool = False) -> Path:
    """A GIF of the motion: each frame shows one snapshot, the GHOSTS before it fading,
    and the splice point's trajectory so far. One GIF frame per snapshot in the file.

    The axes, labels and ticks are drawn once; each frame restores that background and
    draws only what moves (matplotlib's blitting), so a frame costs the same whatever its
    number and far less than a full redraw. Pillow writes the GIF (no ffmpeg).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    snap = c.groups["snapshots"]
    t, x, y = snap["t"], snap["x"], snap["y"]
    traj = c.groups.get("splice")
    with style():
        fig = Figure(figsize=(4.0, min(4.0 * aspect(x, y) + 0.8, 5.0)), dpi=dpi,
                     layout="constrained")
        canvas = FigureCanvasAgg(fig)
        ax = _axes(fig, c, x, y)
        ghosts = LineCollection([], lw=0.8)
        ax.add_collection(ghosts)
        (path_line,) = ax.plot([], [], color="k", lw=0.8)
        (line,) = ax.plot([], [], color="C0", lw=1.8)
        (dot,) = ax.plot([], [], ls="none", marker="o", ms=4, color="k")

        def caption(i: int) -> str:
            return f"t = {t[i]:+.3f}  (kink {c.attrs['kink']:.3g}, scene {c.attrs['scene']})"

        title = ax.set_title(caption(0))
        moving = (ghosts, path_line, line, dot, title)
        for artist in moving:
            artist.set_animated(True)  # left out of the background
        canvas.draw()  # lays the figure out (once) and draws the background
        fig.set_layout_engine("none")
        background = canvas.copy_from_bbox(fig.bbox)
        frames = []
        for i in range(t.size):
            check_interrupted()
            _set_ghosts(ghosts, x, y, i)
            line.set_data(x[i], y[i])
            if traj is not None:
                upto = traj["t"] <= t[i]
                path_line.set_data(traj["x"][upto], traj["y"][upto])
                dot.set_data(traj["x"][upto][-1:], traj["y"][upto][-1:])
            title.set_text(caption(i))
            canvas.restore_region(background)
            for artist in moving:
                fig.draw_artist(artist)
            frames.append(Image.frombuffer("RGBA", canvas.get_width_height(),
                                           canvas.buffer_rgba()).convert("RGB"))
        with atomic_path(path, force, suffix=".tmp.gif") as tmp:
            frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                           duration=int(1000 / fps), loop=0)
    return Path(path)


def _axes(fig: Figure, c: Contents, x: Any, y: Any) -> Any:
    """The animation's axes, fixed to the whole motion's extent, equal aspect."""
    ax = fig.add_subplot()
    pad = 0.04 * max(np.ptp(x), np.ptp(y), 1e-12)
    ax.set_xlim(x.min() - pad, x.max() + pad)
    ax.set_ylim(y.min() - pad, y.max() + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(label("x", units(c, "snapshots", "x")))
    ax.set_ylabel(label("y", units(c, "snapshots", "y")))
    return ax


def _set_ghosts(ghosts: LineCollection, x: Any, y: Any, i: int) -> None:
    """The last GHOSTS snapshots before frame i, fading with age (all earlier ones, as
    before, made the frames' cost grow with their number)."""
    first = max(0, i - GHOSTS)
    ghosts.set_segments([np.c_[x[j], y[j]] for j in range(first, i)])
    age = (i - np.arange(first, i)) / (GHOSTS + 1)
    ghosts.set_color([(0.45, 0.45, 0.45, 0.55 * (1 - a)) for a in age])
