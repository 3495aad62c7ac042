"""Figures a journal would take (issue 20, item 2): what a test can judge of what the trial
saw. Each test failed on the figures before the fix."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_support import invoke
from matplotlib.figure import Figure

from stringsplice import io as ssio
from stringsplice import plot as ssplot
from stringsplice.plot import compare as compare_plot
from stringsplice.plot import kinks as kinks_plot
from stringsplice.plot import simulate as simulate_plot


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("journal")
    out = {name: d / f"{name}.h5" for name in ("cont", "kink", "st", "sim", "cmp", "narrow")}
    invoke("solve", "--kink", "0", "--points", "81", "-o", out["cont"])
    invoke("solve", "--kink", "4/9", "--points", "81", "-o", out["kink"])
    invoke("solve", "--model", "straight", "--kink", "0.5", "--points", "21", "-o", out["st"])
    invoke("simulate", "--kink", "0", "--n", "20", "--frames", "21", "-o", out["sim"])
    invoke("compare", out["sim"], "--kink", "0", "-o", out["cmp"])
    invoke("sweep", "--from", "0.3", "--to", "0.36", "--num", "7", "-o", out["narrow"])
    return out


def _gid(fig: Figure, gid: str) -> object:
    return next(a for ax in fig.axes for a in [*ax.lines, *ax.collections, *ax.texts]
                if a.get_gid() == gid)


@pytest.mark.slow  # draws 3 composed figures; the in-memory layout tests stay
def test_composed_figures_are_not_numbered_unless_asked(files: dict[str, Path],
                                                        tmp_path: Path) -> None:
    pair = [ssio.read(files["cont"]), ssio.read(files["kink"])]
    for name in ("figure1", "figure2"):
        fig = ssplot.compose(name, pair)
        assert not fig.get_suptitle().startswith("Figure")
        assert ssplot.compose(name, pair, numbered=True).get_suptitle().startswith(
            f"Figure {name[-1]}:")
    # and through the command line
    r = invoke("plot", files["cont"], files["kink"], "--figure", "figure1", "--numbered",
               "-o", tmp_path)
    assert r.stdout.split() == [str(tmp_path / "figure1.png")]


def test_figure1_titles_two_lines_and_one_precision(files: dict[str, Path]) -> None:
    fig = ssplot.figure1([ssio.read(files["cont"]), ssio.read(files["kink"])])
    titles = [ax.get_title(loc="left") for ax in fig.axes[:4]]
    assert all(t.count("\n") <= 1 for t in titles), titles  # were three lines
    # T_half/5 = 0.2667 tau and 0.2170 tau: four significant digits on both sides
    assert "= 0.2667 $\\tau$" in titles[0] and "= 0.2170 $\\tau$" in titles[1]
    # the legend sits in the stress panel's empty lower right, clear of the bulk curve
    fig.canvas.draw()  # type: ignore[attr-defined]
    ax = fig.axes[0]
    box = ax.get_legend().get_window_extent()
    bulk = ax.transData.transform(_gid(fig, "sigma-bulk").get_xydata())  # type: ignore[attr-defined]
    inside = ((bulk[:, 0] >= box.x0) & (bulk[:, 0] <= box.x1) & (bulk[:, 1] >= box.y0)
              & (bulk[:, 1] <= box.y1))
    assert not inside.any()


def test_straight_splice_panels_show_what_moves(files: dict[str, Path]) -> None:
    c = ssio.read(files["st"])
    fig = ssplot.snapshots_figure(c)
    got = {ln.get_gid(): ln for ax in fig.axes for ln in ax.lines}
    # (b): s_m(t) against t/T_half, the file's trajectory arrays (was one dot at 0, 0)
    g, T = c.groups["splice"], float(c.attrs["half_window"])
    np.testing.assert_array_equal(got["s_m"].get_xydata(), np.c_[g["t"] / T, g["s_m"]])
    # (a): the snapshots that lie on each other are drawn earliest widest, free ends marked
    snaps = [got[f"snapshot-{i}"].get_linewidth() for i in range(c.groups["snapshots"]["t"].size)]
    assert all(a > b for a, b in zip(snaps, snaps[1:], strict=False))
    ends = _gid(fig, "free-ends").get_offsets()  # type: ignore[attr-defined]
    snap = c.groups["snapshots"]
    np.testing.assert_array_equal(ends, np.c_[snap["x"][:, 0], snap["y"][:, 0]])


def test_simulation_colour_bar_beside_the_panel_it_colours(files: dict[str, Path]) -> None:
    fig = simulate_plot.overlay_figure(ssio.read(files["sim"]))
    fig.canvas.draw()  # type: ignore[attr-defined]
    ax, bx, bar = fig.axes[0], fig.axes[1], fig.axes[-1]
    assert bar.get_label() == "<colorbar>"
    assert ax.get_position().x1 < bar.get_position().x0 < bx.get_position().x0


def test_diagnostics_axis_spans_the_data_and_work_shows(files: dict[str, Path]) -> None:
    c = ssio.read(files["sim"])
    fig = simulate_plot.diagnostics_figure(c)
    err = c.groups["frames"]["free_end_acceleration_error"]
    err = err[np.isfinite(err) & (err > 0)]
    lo, hi = fig.axes[1].get_ylim()
    assert hi <= 2 * max(err.max(), c.attrs["E"]) * (1 + 1e-12)  # ran to 1e4 over 1e2
    # the tow work is drawn over the kinetic energy, in a line that does not hide it
    ke, w = _gid(fig, "chain-kinetic"), _gid(fig, "chain-work")
    assert w.get_zorder() > ke.get_zorder() and w.get_linewidth() < ke.get_linewidth()  # type: ignore[attr-defined]
    assert w.get_linestyle() == "--" and ke.get_alpha() < 1  # type: ignore[attr-defined]
    assert fig.axes[3].get_ylabel()


def test_compare_panels_labelled_and_deviation_visible(files: dict[str, Path]) -> None:
    c = ssio.read(files["cmp"])
    fig = compare_plot.compare_figure(c)
    dx = fig.axes[3]
    assert dx.get_xlabel() == "$X$ [$\\mathrm{L}$]" and dx.get_ylabel() == "$Y$ [$\\mathrm{L}$]"
    dev = _gid(fig, "deviation")
    T = float(c.attrs["half_window"])
    np.testing.assert_array_equal(dev.get_xydata(),  # type: ignore[attr-defined]
                                  np.c_[c.groups["frames"]["t"] / T,
                                        c.groups["frames"]["deviation"]])
    assert dev.get_linewidth() > 2 and dev.get_alpha() < 1  # a band the others lie on  # type: ignore[attr-defined]


def test_true_error_marks_are_in_the_legend() -> None:
    k = np.linspace(0, 1.2, 7)
    cols = {n: k + 0.1 for n in ("deviation_at_zero", "max_deviation",
                                 "free_end_acceleration_error")}
    fig = kinks_plot.true_error_figure(k, k + 0.2, cols, e_min=0.328)
    for ax in fig.axes[:2]:
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert "least on the grid" in texts and "E's minimum, kink 0.328 rad" in texts


@pytest.mark.parametrize("narrow", [False, True])
def test_sweep_annotation_clear_of_the_minimum_line(files: dict[str, Path], tmp_path: Path,
                                                    narrow: bool) -> None:
    if narrow:
        src = files["narrow"]
    else:
        src = tmp_path / "w.h5"
        invoke("sweep", "--num", "301", "-o", src)
    c = ssio.read(src)
    fig = ssplot.sweep_figure(c)
    fig.canvas.draw()  # type: ignore[attr-defined]
    bx = fig.axes[1]
    text = next(t for t in bx.texts if t.get_text().startswith("least E"))
    box = text.get_window_extent()
    x = bx.transData.transform((c.attrs["minimum_kink"], 0.0))[0]
    assert not box.x0 <= x <= box.x1  # the dashed line ran through it
    got = {ln.get_gid(): ln for ax in fig.axes for ln in ax.lines}
    if narrow:  # the close-up would be the whole grid: the slope instead, not (a) again
        g = c.groups["sweep"]
        np.testing.assert_array_equal(got["dE"].get_xydata(),
                                      np.c_[g["kink"], np.gradient(g["E"], g["kink"])])
        assert "E-closeup" not in got
    else:
        assert "E-closeup" in got and "dE" not in got
