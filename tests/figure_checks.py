"""What a referee judges of a figure, as numbers (not a test module): a legend on the data,
text too small to read, colour bars without units, empty bands, italic words in math.

Everything is measured in display units of the figure as laid out (points at the figure's
dpi: matplotlib's ``Figure`` defaults to 100 dpi, so 1 display unit = 1 px at 100 dpi).
"""

from __future__ import annotations

import re
from collections.abc import Iterator

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PathCollection, QuadMesh
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.text import Text

from stringsplice.plot import style


def snapshot_xy(got: dict[str, np.ndarray], i: int) -> np.ndarray:
    """Frame i as a snapshot figure draws it, from its lines by gid: the end piece
    (``snapshot-i-end``, dashed; it ends on the bulk's first point, so the two meet) and
    then the bulk (``snapshot-i``), joined."""
    end, bulk = got.get(f"snapshot-{i}-end"), got.get(f"snapshot-{i}")
    if end is None or bulk is None:
        only = bulk if end is None else end
        assert only is not None, f"frame {i} is not drawn"
        return only
    return np.concatenate([end[:-1], bulk])


def laid_out(fig: Figure) -> Figure:
    """``fig`` after its layout (and the project's rc settings), ready to be measured."""
    with style():
        fig.draw_without_rendering()
    return fig


def _dense(xy: np.ndarray, step: float = 1.0) -> np.ndarray:
    """A polyline in display units with points at most ``step`` apart along it, so that a
    long straight segment crossing a box has points inside it."""
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) < 2:
        return xy
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(xy, axis=0).T))]
    at = np.linspace(0.0, arc[-1], max(int(arc[-1] / step) + 2, len(xy)))
    return np.c_[np.interp(at, arc, xy[:, 0]), np.interp(at, arc, xy[:, 1])]


def data_points(ax: Axes) -> np.ndarray:
    """Every drawn data point of ``ax`` (lines and line collections densified, markers and
    scatter points as they are), in display units, inside the axes' box."""
    parts = [np.empty((0, 2))]
    for ln in ax.lines:
        if ln.get_visible() and len(ln.get_xydata()):
            xy = ln.get_transform().transform(np.asarray(ln.get_xydata(), dtype=float))
            parts.append(_dense(xy) if ln.get_linestyle() not in ("None", "none", "")
                         else xy)
    for col in ax.collections:
        if isinstance(col, LineCollection):
            for seg in col.get_segments():
                parts.append(_dense(col.get_transform().transform(seg)))
        elif isinstance(col, PathCollection):
            parts.append(col.get_offset_transform().transform(col.get_offsets()))
    pts = np.vstack(parts)
    box = ax.get_window_extent()
    inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0)
              & (pts[:, 1] <= box.y1))
    return pts[inside]


def fills_axes(ax: Axes) -> bool:
    """Whether ``ax`` shows a colour map over its whole box (an image or a mesh): then any
    legend inside the box lies on data."""
    return any(isinstance(a, (QuadMesh, AxesImage)) for a in [*ax.collections, *ax.images])


def legend_hits(ax: Axes) -> int:
    """How many of ``ax``'s data points its legend covers (0 without a legend); for an axes
    filled by a colour map, the legend's area inside the axes, in square display units."""
    leg = ax.get_legend()
    if leg is None:
        return 0
    box = leg.get_window_extent()
    if fills_axes(ax):
        inter = box.intersection(box, ax.get_window_extent())
        return 0 if inter is None else int(inter.width * inter.height)
    pts = data_points(ax)
    return int(np.count_nonzero((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1)
                                & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)))


def _tick_labels(ax: Axes) -> Iterator[Text]:
    """The tick labels ``ax`` draws: those of ticks inside its view (matplotlib lays out
    labels for ticks just outside it too, and draws none of them)."""
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        lo, hi = min(lo, hi), max(lo, hi)
        for tick in axis.get_major_ticks():
            loc = tick.get_loc()
            span = 1e-9 * max(abs(hi - lo), 1e-300)
            if lo - span <= loc <= hi + span:
                yield from (lab for lab in (tick.label1, tick.label2) if lab.get_visible())


def texts(fig: Figure) -> Iterator[Text]:
    """Every text ``fig`` draws: the titles, axis labels and drawn tick labels of every
    axes, legends' texts, annotations, the figure's own texts (its title)."""
    out: list[Text] = [*fig.texts, fig._suptitle] if fig._suptitle else list(fig.texts)
    for leg in fig.legends:
        out += leg.get_texts()
    for ax in fig.axes:
        out += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label,
                *ax.texts, *_tick_labels(ax)]
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
    seen: set[int] = set()
    for t in out:
        if id(t) not in seen and t.get_visible() and t.get_text().strip():
            seen.add(id(t))
            yield t


def pixel_size(t: Text, dpi: float) -> float:
    """A text's font size in pixels at ``dpi`` (the em: a capital is about 0.7 of it)."""
    return float(t.get_fontsize()) * dpi / 72.0


#: A word subscript in math set in italic: ``X_{chain}``; upright is ``X_\mathrm{chain}``.
ITALIC_WORD = re.compile(r"_\{?(chain|pseudo|ps|data)\b")


def italic_words(fig: Figure) -> list[str]:
    """The texts of ``fig`` whose math has a word as an italic subscript."""
    return [t.get_text() for t in texts(fig) if ITALIC_WORD.search(t.get_text())]


def colorbars(fig: Figure) -> list[Axes]:
    """The colour bars' axes of ``fig``."""
    return [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]


def colorbar_label(bar: Axes) -> str:
    """A colour bar's label, on whichever axis it stands."""
    return bar.get_ylabel() or bar.get_xlabel()


def has_unit(text: str) -> bool:
    """Whether an axis label says its unit: ``[...]``, or a ratio that has none (``/ L``,
    ``/ T_{1/2}``, ``/|a...|``)."""
    return bool(re.search(r"\[.+\]", text) or re.search(r"/\s*(L|\\,?T_\{1/2\}|\|)", text)
                or "/\\,T_{1/2}" in text)


def overlapping_texts(fig: Figure, slack: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of texts of ``fig`` whose boxes overlap by more than ``slack`` display units
    each way (a legend's own texts, which sit side by side, count too)."""
    boxes = [(t.get_text(), t.get_window_extent()) for t in texts(fig)]
    out = []
    for i, (a, p) in enumerate(boxes):
        for b, q in boxes[i + 1:]:
            w = min(p.x1, q.x1) - max(p.x0, q.x0)
            h = min(p.y1, q.y1) - max(p.y0, q.y0)
            if w > slack and h > slack:
                out.append((a, b))
    return out
