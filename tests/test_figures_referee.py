"""Figures a referee passes (issue 28, item 8): each defect the researcher saw, as a number
the figure as laid out either has or has not (tests/figure_checks.py measures). Each test
failed on the figures before the fix; the bound beside each says where it comes from."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_support import invoke
from figure_checks import (
    colorbar_label,
    colorbars,
    has_unit,
    italic_words,
    laid_out,
    legend_hits,
    overlapping_texts,
    pixel_size,
    texts,
)
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import ConnectionPatch
from PIL import Image

from stringsplice import io as ssio
from stringsplice import plot as ssplot
from stringsplice.plot import compare as compare_plot
from stringsplice.plot import simulate as simulate_plot
from stringsplice.plot import tow as tow_plot
from stringsplice.plot.style import hermite_path

#: 1 display unit is 1/100 in (matplotlib's Figure default dpi, at which they are laid out).
PER_INCH = 100.0


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("referee")
    out = {n: d / f"{n}.h5" for n in ("cont", "kink", "pull", "sim", "cmp", "eight", "sweep")}
    invoke("solve", "--kink", "0", "--points", "81", "-o", out["cont"])
    invoke("solve", "--kink", "4/9", "--points", "81", "-o", out["kink"])
    invoke("solve", "--kink", "0", "--scene", "pull", "--points", "101", "-o", out["pull"])
    invoke("simulate", "--kink", "4/9", "--n", "24", "--frames", "31", "-o", out["sim"])
    invoke("compare", out["sim"], "--kink", "4/9", "--chain", "--n", "32", "-o", out["cmp"])
    t = np.linspace(0.0, 6.0, 301)  # the handle traces a figure-eight, the chain hangs
    path = d / "eight.csv"
    np.savetxt(path, np.c_[t, 0.3 * np.sin(1.5 * t), 0.15 * np.sin(3 * t)], delimiter=",",
               header="t,x,y", comments="")
    invoke("simulate", "--tow", path, "--shape", "hanging", "--gravity", "1", "--n", "24",
           "--frames", "61", "-o", out["eight"])
    invoke("sweep", "--num", "301", "-o", out["sweep"])
    return out


def _read(files: dict[str, Path], name: str) -> ssio.Contents:
    return ssio.read(files[name])


def _panel(fig: Figure, prefix: str) -> object:
    return next(ax for ax in fig.axes if ax.get_title(loc="left").startswith(prefix)
                or ax.get_title().startswith(prefix))


def _lines(ax: object, prefix: str) -> list[Line2D]:
    return [ln for ln in ax.lines if str(ln.get_gid() or "").startswith(prefix)]  # type: ignore[attr-defined]


def _box(artist: object) -> object:
    return artist.get_window_extent()  # type: ignore[attr-defined]


# ------------------------------------------------------------------------------ figure 2


@pytest.mark.slow
def test_figure2_rows_sit_together_with_the_same_titles_and_ticks(files: dict[str, Path]
                                                                  ) -> None:
    fig = laid_out(ssplot.figure2([_read(files, "cont"), _read(files, "kink")]))
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    lines = {ax.get_title(loc="left").count("\n") for ax in panels}
    assert len(lines) == 1, lines  # (a), (c) had two lines, (b), (d) one
    for ax in panels[:2]:  # the top row's x ticks: sharex had hidden them
        assert [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
    # the band between the rows: from the top row's tick labels down to the bottom row's
    # titles, at most 0.3 in (a line of text and the layout's pads; it was 0.7 in)
    top = min(ax.get_tightbbox().y0 for ax in panels[:2])
    bottom_titles = max(_box(ax._left_title).y1 for ax in panels[2:])  # type: ignore[attr-defined]
    assert (top - bottom_titles) / PER_INCH < 0.3
    assert overlapping_texts(fig) == []
    assert all(legend_hits(ax) == 0 for ax in panels)


# ------------------------------------------------------------------------------ figure 3


def _near(a: np.ndarray, b: np.ndarray, px: float) -> float:
    """The fraction of a's points within ``px`` display units of some point of b."""
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    return float(np.mean(d.min(axis=1) <= px))


def _frame_points(ax: object, i: int) -> np.ndarray:
    pts = [ln.get_transform().transform(ln.get_xydata()) for ln in _lines(ax, f"snapshot-{i}")
           if ln.get_gid() in (f"snapshot-{i}", f"snapshot-{i}-end")]
    return np.vstack(pts)


def _connectors(fig: Figure) -> list[ConnectionPatch]:
    """The visible zoom connectors of ``fig`` (indicate_inset_zoom's, and any other)."""
    out = list(fig.findobj(ConnectionPatch))
    for ind in fig.findobj(lambda a: hasattr(a, "connectors")):
        out += [p for p in (ind.connectors or ()) if p.get_visible()]  # type: ignore[attr-defined]
    return out


def _display_vertices(patch: ConnectionPatch) -> np.ndarray:
    """Points along a connector as drawn, in display units (matplotlib's private helper:
    a path, or lately ([paths], fillable))."""
    drawn = patch._get_path_in_displaycoord()
    drawn = drawn[0] if isinstance(drawn, tuple) else drawn
    paths = drawn if isinstance(drawn, list) else [drawn]
    return np.vstack([p.interpolated(50).vertices for p in paths])


@pytest.mark.slow
def test_figure3_keeps_every_snapshot_and_both_legs_apart(files: dict[str, Path]) -> None:
    c = _read(files, "pull")
    fig = laid_out(ssplot.snapshots_figure(c))
    # snapshots drawn in one panel lie apart: at most a third of one frame's points within
    # 2 px (a line's width) of another's (the t < 0 ones lay on each other: all of them)
    for ax in fig.axes:
        drawn = sorted({int(str(ln.get_gid()).split("-")[1]) for ln in _lines(ax, "snapshot-")})
        for k, i in enumerate(drawn):
            for j in drawn[k + 1:]:
                assert _near(_frame_points(ax, i), _frame_points(ax, j), 2.0) < 1 / 3, (i, j)
    # the turn: the returning leg lies apart from the outgoing one, but where they meet
    (turn,) = (ln for ax in fig.axes for ln in ax.lines if ln.get_gid() in ("turn", "enlarged"))
    xy = turn.get_transform().transform(turn.get_xydata())
    data = turn.get_xydata()
    turns = ssplot.reversals(*data.T)  # in the plane; against t, the distance's zero
    i = int(turns[0]) if turns.size else int(np.argmin(data[:, 1]))
    assert _near(xy[i + 10:], xy[:i - 10], 2.0) < 0.2  # in the plane: 1.0
    # no zoom connector crosses a panel it does not connect (they ran across (a))
    for patch in _connectors(fig):
        path = _display_vertices(patch)
        for ax in fig.axes:
            if ax not in (patch.axesA, patch.axesB, patch.axes):
                box = ax.get_window_extent()
                assert not np.any((path[:, 0] > box.x0) & (path[:, 0] < box.x1)
                                  & (path[:, 1] > box.y0) & (path[:, 1] < box.y1)), ax
    # the trajectory panel is no strip: at least 0.8 in tall (it was 0.6 in)
    traj = next(ax for ax in fig.axes if any(ln.get_gid() == "trajectory" for ln in ax.lines))
    assert traj.get_window_extent().height / PER_INCH >= 0.8
    assert overlapping_texts(fig) == []
    assert all(legend_hits(ax) == 0 for ax in fig.axes)


# ---------------------------------------------------------------------- kinked snapshots


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_kinked_snapshots_bar_under_both_pieces_apart_title_in_words(files: dict[str, Path]
                                                                     ) -> None:
    c = _read(files, "kink")
    fig = laid_out(ssplot.snapshots_figure(c))
    a, b = (_panel(fig, p) for p in ("(a)", "(b)"))
    (bar,) = colorbars(fig)
    # one bar for both panels, under both: it spans the gap between them (beside (b) it
    # read as (b)'s alone)
    bb, ab, bbx = _box(bar), _box(a), _box(b)
    assert bb.x0 < ab.x1 < bbx.x0 < bb.x1 and bb.y1 < min(ab.y0, bbx.y0)  # type: ignore[attr-defined]
    # the end piece and the bulk apart: two line styles, both in the legend
    snap = c.groups["snapshots"]
    got = {ln.get_gid(): ln for ln in a.lines}  # type: ignore[attr-defined]
    for i in range(snap["t"].size):
        if not 0 < np.count_nonzero(snap["s"] < snap["s_m"][i]) < snap["s"].size:
            continue  # all end piece (t = +-T_half) or all bulk (t = 0)
        end, bulk = got[f"snapshot-{i}-end"], got[f"snapshot-{i}"]
        assert end.get_linestyle() != bulk.get_linestyle()
        joined = np.r_[end.get_xydata()[:-1], bulk.get_xydata()]
        np.testing.assert_array_equal(joined, np.c_[snap["x"][i], snap["y"][i]])
    words = [t.get_text() for t in a.get_legend().get_texts()]  # type: ignore[attr-defined]
    assert "end piece" in words and "bulk" in words
    assert "scene" not in fig.get_suptitle() and "sym" not in fig.get_suptitle()


@pytest.mark.slow
def test_no_figure_says_scene_sym_or_sets_words_in_italic(files: dict[str, Path]) -> None:
    figs = {**ssplot.figures(_read(files, "kink")), **ssplot.figures(_read(files, "pull")),
            **ssplot.figures(_read(files, "sim")), **ssplot.figures(_read(files, "cmp"))}
    for name, fig in figs.items():  # the texts as set: no layout needed
        assert italic_words(fig) == [], name  # X_{chain}: chain set as c h a i n
        assert not [t.get_text() for t in texts(fig) if "scene " in t.get_text()], name


# ------------------------------------------------------------------ simulate and compare


@pytest.mark.slow  # the default suite under a minute (docs/testing.md)
def test_error_map_legend_off_the_map(files: dict[str, Path]) -> None:
    fig = laid_out(simulate_plot.error_map_figure(_read(files, "sim")))
    ax = fig.axes[0]
    assert legend_hits(ax) == 0  # the map fills the axes: any overlap covers data
    assert ax.get_legend() is not None and all(has_unit(colorbar_label(b)) for b in colorbars(fig))


@pytest.mark.slow
def test_diagnostics_dashed_tension_is_in_the_legend(files: dict[str, Path]) -> None:
    fig = laid_out(simulate_plot.diagnostics_figure(_read(files, "sim")))
    cx = _panel(fig, "(c)")
    dashed = [ln for ln in cx.lines if ln.get_linestyle() == "--"]  # type: ignore[attr-defined]
    assert dashed  # the pseudosolution's stress
    handles = cx.get_legend().legend_handles  # type: ignore[attr-defined]
    assert any(h.get_linestyle() == "--" for h in handles)
    for ax in fig.axes:
        assert legend_hits(ax) == 0, ax.get_title()
    assert overlapping_texts(fig) == []


@pytest.mark.slow
def test_compare_small_deviation_is_readable(files: dict[str, Path]) -> None:
    c = _read(files, "cmp")
    fig = laid_out(compare_plot.compare_figure(c))
    ax = fig.axes[0]
    (line,) = _lines(ax, "data-chain-deviation")
    y = line.get_transform().transform(line.get_xydata())[:, 1]
    box = ax.get_window_extent()
    y = y[np.isfinite(y) & (y >= box.y0) & (y <= box.y1)]
    # the data against our chain spans at least a quarter of the axes' height (on the
    # linear axis of deviations up to 0.5 it spanned 5%: a flat line on the floor)
    assert np.ptp(y) >= 0.25 * box.height
    assert all(legend_hits(a) == 0 for a in fig.axes)


# ------------------------------------------------------------------------- towed figure


@pytest.mark.slow
def test_towed_figure_paths_bar_difference_and_snapshots(files: dict[str, Path]) -> None:
    c = _read(files, "eight")
    fig = laid_out(tow_plot.towed_figure(c))
    g, fr = c.groups["nodes"], c.groups["frames"]
    # the free end's path is the cubic through the frames' positions and velocities, not
    # the polygon through the frames
    (path,) = (ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "free-end")
    want = hermite_path(g["t"], fr["x_free"], fr["y_free"], g["vx"][:, 0], g["vy"][:, 0])
    np.testing.assert_array_equal(path.get_xydata(), np.c_[want[1], want[2]])
    assert len(path.get_xydata()) > 5 * g["t"].size
    # the colour bar says its unit
    assert all(has_unit(colorbar_label(b)) for b in colorbars(fig))
    # the balance's error on its own axis, spanning at least half its height (on the
    # energies' axis it was a flat line)
    (res,) = (ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "residual")
    (energy,) = (ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "energy")
    assert res.axes is not energy.axes
    lo, hi = res.axes.get_ylim()
    assert np.ptp(fr["energy_residual"]) >= 0.5 * (hi - lo)
    # no legend on the data, no text on text
    assert all(legend_hits(ax) == 0 for ax in fig.axes)
    assert overlapping_texts(fig) == []
    # one snapshot per panel: overlaid, a whip's snapshots tangle
    for ax in fig.axes:
        assert len([ln for ln in ax.lines if str(ln.get_gid()).startswith("chain-snapshot")]) <= 1


def test_hermite_path_follows_the_free_end_between_frames(tmp_path: Path) -> None:
    """Drawn from every 10th frame, the cubic through positions and velocities follows the
    free end of a run with all the frames far better than the polygon through them."""
    t = np.linspace(0.0, 3.0, 151)
    src = tmp_path / "loop.csv"
    np.savetxt(src, np.c_[t, 0.2 * np.sin(4 * t), 0.2 * (1 - np.cos(4 * t))], delimiter=",",
               header="t,x,y", comments="")
    out = tmp_path / "loop.h5"
    invoke("simulate", "--tow", src, "--shape", "hanging", "--gravity", "1", "--n", "24",
           "--frames", "301", "-o", out)
    g = ssio.read(out).groups["nodes"]
    tt, x, y, vx, vy = g["t"], g["x"][:, 0], g["y"][:, 0], g["vx"][:, 0], g["vy"][:, 0]
    k = np.arange(0, tt.size, 10)
    ht, hx, hy = hermite_path(tt[k], x[k], y[k], vx[k], vy[k], per_step=10)
    np.testing.assert_allclose(ht, tt, rtol=0, atol=1e-12)  # 10 points a step: the frames
    cubic = np.hypot(hx - x, hy - y)
    line = np.hypot(np.interp(tt, tt[k], x[k]) - x, np.interp(tt, tt[k], y[k]) - y)
    # the cubic's error is O(h^4) against the polygon's O(h^2): the median of the cubic's
    # is 1/114 of the polygon's here (measured; 1/280 on docs/towing.md's wand), bound 1/8
    assert np.median(cubic) < np.median(line) / 8


# -------------------------------------------------------------------------------- GIFs


@pytest.mark.slow
def test_gif_is_large_legible_and_fills_its_frame(files: dict[str, Path], tmp_path: Path
                                                  ) -> None:
    from stringsplice.plot.animate import MOVIE_BOX, MOVIE_RC, _solve_movie

    c = _read(files, "kink")
    gif = tmp_path / "k.gif"
    ssplot.animate(c, gif)  # 100 dpi
    with Image.open(gif) as im:
        # the axes' longer side is MOVIE_BOX in: the image at least that many pixels
        assert max(im.size) >= MOVIE_BOX * 100, im.size  # was 440 x 526
    import matplotlib as mpl

    from stringsplice.plot.style import fit_to_aspect

    with mpl.rc_context(MOVIE_RC):  # as animate() lays it out
        movie = _solve_movie(c, 100)
        fit_to_aspect(movie.fig)
        fig = laid_out(movie.fig)
    ax = fig.axes[0]
    leg = ax.get_legend()
    # legend text at least 12 px (9 pt on a 96 dpi screen); it was 7 pt = 9.7 px
    assert min(pixel_size(t, 100) for t in leg.get_texts()) >= 12
    # the legend never under the moving string: outside the axes
    assert _box(leg).y1 <= _box(ax).y0  # type: ignore[attr-defined]
    # no blank band: the drawing fills the figure to its margin (0.1 in a side) and 0.1 in
    h = fig.get_size_inches()[1] * PER_INCH
    assert h - fig.get_tightbbox().height * PER_INCH <= 0.3 * PER_INCH
    # the title clear of the top by at least 5 px (it touched it)
    assert h - _box(ax.title).y1 >= 5  # type: ignore[attr-defined]


# -------------------------------------------------------------------------------- sweep


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_sweep_annotation_short_and_every_line_named(files: dict[str, Path]) -> None:
    import re

    fig = laid_out(ssplot.sweep_figure(_read(files, "sweep")))
    bx = fig.axes[1]
    note = next(t.get_text() for t in bx.texts if t.get_text().startswith("least E"))
    digits = [len(d.replace(".", "").lstrip("0")) for d in re.findall(r"\d+\.\d+", note)]
    assert digits and max(digits) <= 5, note  # had 10 digits
    keys = {t.get_text() for leg in fig.legends for t in leg.get_texts()}
    for ax in fig.axes[2:4]:  # (c), (d): every vertical line has its name in the key
        for ln in ax.lines:
            x = np.asarray(ln.get_xdata(), dtype=float)
            if x.size == 2 and x[0] == x[1]:
                assert ln.get_label() in keys, ln.get_label()
    assert overlapping_texts(fig) == []
