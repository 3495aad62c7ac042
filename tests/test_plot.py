"""Figures: the plotted lines are the file's arrays; images have the expected size and are
not blank; PDF/SVG text stays text; GIFs have one frame per snapshot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_support import colours, files_in, invoke
from figure_checks import snapshot_xy
from matplotlib.figure import Figure
from PIL import Image

import stringsplice as ss
from stringsplice import io as ssio
from stringsplice import plot as ssplot
from stringsplice.plot import solve as solve_plot


def lines(fig: Figure) -> dict[str, np.ndarray]:
    """Every line with a gid, by gid, as (n, 2) data."""
    out = {}
    for ax in fig.axes:
        for ln in ax.lines:
            if ln.get_gid():
                out[ln.get_gid()] = np.asarray(ln.get_xydata())
    return out


def assert_xy(data: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    np.testing.assert_array_equal(data[:, 0], x)
    np.testing.assert_array_equal(data[:, 1], y)


def assert_image(path: Path, size: tuple[float, float]) -> None:
    with Image.open(path) as im:  # matplotlib truncates fractional pixels
        assert abs(im.size[0] - size[0]) <= 1 and abs(im.size[1] - size[1]) <= 1, im.size
        pixels = np.asarray(im.convert("RGB"), dtype=float)
    assert pixels.std() > 10, "blank image"
    assert colours(pixels) > 50  # lines, text, colour map
    # not blank where the data go: the central region has ink too
    h, w = pixels.shape[:2]
    assert pixels[h // 4: 3 * h // 4, w // 4: 3 * w // 4].std() > 5


@pytest.fixture(scope="module")
def solve_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plot") / "k.h5"
    invoke("solve", "--kink", "4/9", "-o", path, "--points", "201", "--fields", "all")
    return path


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plot") / "w.h5"
    invoke("sweep", "--num", "301", "-o", path)
    return path


@pytest.mark.slow
def test_snapshot_lines_are_the_file(solve_file: Path) -> None:
    c = ssio.read(solve_file)
    got = lines(ssplot.snapshots_figure(c))
    snap = c.groups["snapshots"]
    for i in range(snap["t"].size):
        assert_xy(snapshot_xy(got, i), snap["x"][i], snap["y"][i])
        k = int(np.count_nonzero(snap["s"] < snap["s_m"][i]))  # the end piece: s < s_m
        if f"snapshot-{i}-end" in got:
            assert_xy(got[f"snapshot-{i}-end"], snap["x"][i][:k + 1], snap["y"][i][:k + 1])
    traj = c.groups["splice"]
    assert_xy(got["trajectory"], traj["x"], traj["y"])
    hit = np.isin(traj["t"], snap["t"])
    assert_xy(got["splice-points"], traj["x"][hit], traj["y"][hit])
    assert hit.sum() == snap["t"].size


@pytest.mark.slow
def test_snapshot_axes_are_equal_and_shared(solve_file: Path) -> None:
    fig = ssplot.snapshots_figure(ssio.read(solve_file))
    a, b = fig.axes[:2]
    assert a.get_aspect() == 1.0 and b.get_aspect() == 1.0
    assert a.get_shared_x_axes().joined(a, b) and a.get_shared_y_axes().joined(a, b)
    assert a.get_xlabel() == r"$X$ [$\mathrm{L}$]" and a.get_ylabel() == r"$Y$ [$\mathrm{L}$]"


@pytest.fixture(scope="module")
def pull_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Figure 3's scene: the splice point goes down-left, then turns back along its path."""
    path = tmp_path_factory.mktemp("plot") / "p.h5"
    invoke("solve", "--kink", "0", "--scene", "pull", "-o", path, "--points", "101")
    return path


def collections(fig: Figure) -> dict[str, object]:
    return {col.get_gid(): col for ax in fig.axes for col in ax.collections if col.get_gid()}


@pytest.mark.slow
def test_trajectory_is_coloured_by_t_like_the_snapshots(solve_file: Path) -> None:
    c = ssio.read(solve_file)
    fig = ssplot.snapshots_figure(c)
    lc = collections(fig)["trajectory-t"]
    traj = c.groups["splice"]
    segs = lc.get_segments()  # type: ignore[attr-defined]
    np.testing.assert_array_equal(np.vstack([segs[0][:1], [sg[1] for sg in segs]]),
                                  np.c_[traj["x"], traj["y"]])
    np.testing.assert_array_equal(lc.get_array(),  # type: ignore[attr-defined]
                                  (traj["t"][:-1] + traj["t"][1:]) / 2)
    T = c.attrs["half_window"]
    snap_ax = fig.axes[0]
    assert lc.cmap.name == ssplot.CMAP  # type: ignore[attr-defined]
    assert (lc.norm.vmin, lc.norm.vmax) == (-T, T)  # type: ignore[attr-defined]
    first = next(ln for ln in snap_ax.lines if ln.get_gid() == "snapshot-0-end")
    assert first.get_color() == lc.cmap(lc.norm(c.groups["snapshots"]["t"][0]))  # type: ignore[attr-defined]


@pytest.mark.slow
def test_colour_bar_is_t_over_T(solve_file: Path) -> None:
    # "t [T]" beside a title naming T the half window read as t in units of T; under both
    # panels, the bar is horizontal
    fig = ssplot.snapshots_figure(ssio.read(solve_file))
    bar = fig.axes[-1]
    assert bar.get_xlabel() == r"time $t\,/\,T_{1/2}$"
    assert bar.get_xlim() == (-1.0, 1.0)


@pytest.mark.slow
def test_reversal_is_found_and_drawn_against_time(pull_file: Path) -> None:
    c = ssio.read(pull_file)
    traj = c.groups["splice"]
    turns = ssplot.reversals(traj["x"], traj["y"])
    assert turns.size == 1  # "initially moves down and to the left, then reverses course"
    i = int(turns[0])
    assert traj["x"][i] < traj["x"][0] and traj["y"][i] < traj["y"][0]
    T = c.attrs["half_window"]
    assert -0.5 < traj["t"][i] / T < -0.4
    fig = ssplot.snapshots_figure(c)
    # (a) the t < 0 snapshots, one small panel each, then (b), (c) and (d) the turn
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert sorted({t[:3] for t in titles if t.startswith("(")}) == ["(a)", "(b)", "(c)", "(d)"]
    snap = c.groups["snapshots"]
    early = np.flatnonzero(snap["t"] < 0)
    for ax, k in zip(fig.axes[:early.size], early, strict=True):  # one frame a panel
        assert {ln.get_gid() for ln in ax.lines} <= {f"snapshot-{k}", f"snapshot-{k}-end",
                                                     "splice-points"}
    got = lines(fig)
    assert_xy(got["trajectory"], traj["x"], traj["y"])
    assert_xy(got["trajectory-reversal"], traj["x"][i:i + 1], traj["y"][i:i + 1])
    # (d): the stretch's distance from the turning point against t/T_half, computed here
    turn = got["turn"]
    start = int(np.flatnonzero(traj["t"] / T == turn[0, 0])[0])
    stretch = slice(start, start + len(turn))
    assert start <= i < start + len(turn)  # the stretch holds the reversal
    assert_xy(turn, traj["t"][stretch] / T,
              np.hypot(traj["x"][stretch] - traj["x"][i], traj["y"][stretch] - traj["y"][i]))
    assert_xy(got["turn-reversal"], traj["t"][i:i + 1] / T, [0.0])
    # the sym scene never turns back: no turn panel
    for kink in (0.0, 4 / 9):
        ps = ss.Pseudosolution.from_kink(kink, scene="sym")
        sm, x, y = ps.splice_trajectory(np.linspace(-ps.half_window, ps.half_window, 1001))
        assert ssplot.reversals(x, y).size == 0


def test_arrows_mark_both_legs_and_never_overlap(pull_file: Path) -> None:
    traj = ssio.read(pull_file).groups["splice"]
    x, y = traj["x"], traj["y"]
    turns = ssplot.reversals(x, y)
    at = ssplot.arrow_positions(x, y, turns)
    i = int(turns[0])
    assert any(a < i for a in at) and any(a > i for a in at)  # out, and back
    extent = max(np.ptp(x), np.ptp(y))
    for a in at:
        for b in at:
            if a < b:
                assert np.hypot(x[a] - x[b], y[a] - y[b]) >= extent / 12
    # and in the stretch (d) draws, an arrow on each leg there too
    keep, _ = solve_plot.reversal_box(ssio.read(pull_file), i)
    sx, sy = x[keep], y[keep]
    st = ssplot.reversals(sx, sy)
    zat = ssplot.arrow_positions(sx, sy, st)
    assert any(a < st[0] for a in zat) and any(a > st[0] for a in zat)


@pytest.mark.slow  # 2 figures; test_only_what_the_file_holds stays
def test_splice_only_file_draws_the_trajectory(tmp_path: Path) -> None:
    # --fields splice holds the trajectory: "holds nothing to plot" was wrong
    src = tmp_path / "s.h5"
    invoke("solve", "--kink", "0", "--scene", "pull", "--fields", "splice", "-o", src)
    out = invoke("plot", src, "-o", tmp_path).stdout.split()
    assert [Path(p).name for p in out] == ["s-trajectory.png"]
    c = ssio.read(src)
    fig = ssplot.trajectory_figure(c)
    assert_xy(lines(fig)["trajectory"], c.groups["splice"]["x"], c.groups["splice"]["y"])
    w, h = fig.get_size_inches() * 150
    assert_image(tmp_path / "s-trajectory.png", (w, h))


@pytest.mark.slow
def test_tall_scene_has_no_wide_margins(tmp_path: Path) -> None:
    # scene none: the data are 3.4 times as tall as wide; the panels are made narrow
    src = tmp_path / "n.h5"
    invoke("solve", "--kink", "0.4", "--scene", "none", "--frames", "5", "--points", "50",
           "-o", src)
    fig = ssplot.snapshots_figure(ssio.read(src))
    fig.canvas.draw()
    fw = fig.get_size_inches()[0]
    boxes = [ax.get_position().width * fw for ax in fig.axes[:2]]
    slot = (fw - 1.0) / 2  # each panel's share of the width, the colour bar aside
    assert all(b > 0.6 * slot for b in boxes), (boxes, slot)


def test_figure1_is_at_t_over_5_and_pieces_join_to_the_file(solve_file: Path) -> None:
    c = ssio.read(solve_file)
    i = ssplot.figure1_frame(c)
    snap = c.groups["snapshots"]
    assert snap["t"][i] == pytest.approx(0.2 * c.attrs["half_window"], rel=1e-12)
    got = lines(ssplot.stress_curvature_figure(c))
    for name in ("sigma", "kappa"):
        joined = np.concatenate([got[f"{name}-end"], got[f"{name}-bulk"]])
        assert_xy(joined, snap["s"], snap[name][i])
        end = got[f"{name}-end"][:, 0]
        assert np.all(end < snap["s_m"][i]) and np.all(got[f"{name}-bulk"][:, 0] >= end.max())
    fig = ssplot.stress_curvature_figure(c)
    assert r"$\sigma$" in fig.axes[0].get_ylabel() and r"$\kappa$" in fig.axes[1].get_ylabel()
    assert "$t = T_{1/2}/5$" in fig.get_suptitle()


def test_sweep_lines_are_the_file_and_minimum_marked(sweep_file: Path) -> None:
    c = ssio.read(sweep_file)
    got = lines(ssplot.sweep_figure(c))
    g = c.groups["sweep"]
    for name in ("E", "c", "d2"):
        assert_xy(got[name], g["kink"], g[name])
    near = ssplot.closeup_mask(g["kink"], c.attrs["minimum_kink"])
    assert_xy(got["E-closeup"], g["kink"][near], g["E"][near])
    assert_xy(got["E-least"], np.array([c.attrs["minimum_kink"]]),
              np.array([c.attrs["minimum_E"]]))
    assert got["E-minimum"][0, 0] == c.attrs["minimum_kink"]


def _visible_tick_labels(ax: object) -> list[str]:
    ax.figure.canvas.draw()  # type: ignore[attr-defined]
    lo, hi = ax.get_ylim()  # type: ignore[attr-defined]
    return [tk.get_text() for tk, v in zip(ax.get_yticklabels(),  # type: ignore[attr-defined]
                                           ax.get_yticks(), strict=True)  # type: ignore[attr-defined]
            if lo <= v <= hi and tk.get_text()]


def test_sweep_axes_near_pi_over_2(tmp_path: Path, sweep_file: Path) -> None:
    # E spans 9 decades and c 8 there: a log axis with labels, and c on a symlog axis
    src = tmp_path / "near.h5"
    invoke("sweep", "--to", "1.5707963", "--num", "200", "-o", src)
    c = ssio.read(src)
    fig = ssplot.sweep_figure(c)
    a, _, cx, _ = fig.axes
    assert a.get_yscale() == "log" and len(_visible_tick_labels(a)) >= 3
    assert cx.get_yscale() == "symlog" and cx.get_ylim()[0] == 0.0
    assert len(_visible_tick_labels(cx)) >= 3
    assert_xy(lines(fig)["c"], c.groups["sweep"]["kink"], c.groups["sweep"]["c"])
    # the default range keeps its 1-2-5 labels and a linear c
    a, _, cx, _ = ssplot.sweep_figure(ssio.read(sweep_file)).axes
    assert {"0.2", "0.5", "1", "2", "5", "10"} <= set(_visible_tick_labels(a))
    assert cx.get_yscale() == "linear"


def test_sweep_title_counts_kinks(tmp_path: Path) -> None:
    src = tmp_path / "one.h5"
    invoke("sweep", "--from", "0.3", "--to", "0.3", "--num", "1", "-o", src)
    assert "1 kink from" in ssplot.sweep_figure(ssio.read(src)).get_suptitle()


@pytest.mark.parametrize("fmt", [  # 2 figures each; test_sweep_plot_image writes a PNG
    pytest.param("png", marks=pytest.mark.slow), pytest.param("pdf", marks=pytest.mark.slow),
    pytest.param("svg", marks=pytest.mark.slow)])
def test_plot_command_formats(tmp_path: Path, solve_file: Path, fmt: str) -> None:
    # both figures in PNG; the vector formats' properties on one (drawing is the cost)
    only = [] if fmt == "png" else ["--only", "snapshots"]
    out = invoke("plot", solve_file, "-o", tmp_path, "--format", fmt, *only).stdout.split()
    names = ["snapshots"] if only else ["snapshots", "stress-curvature"]
    assert sorted(Path(p).name for p in out) == [f"k-{n}.{fmt}" for n in names]
    data = (tmp_path / f"k-snapshots.{fmt}").read_bytes()
    if fmt == "png":
        fig = ssplot.snapshots_figure(ssio.read(solve_file))
        w, h = fig.get_size_inches() * 150
        assert_image(tmp_path / "k-snapshots.png", (w, h))
    elif fmt == "pdf":
        assert data.startswith(b"%PDF") and b"/FontFile2" in data  # TrueType (fonttype 42)
        assert b"/Subtype /Type3" not in data
    else:
        assert b"<text" in data  # text stays text
    # reproducible bytes: the same figure twice is the same file
    again = tmp_path / "again"
    again.mkdir()
    invoke("plot", solve_file, "-o", again, "--format", fmt, "--only", "snapshots")
    assert (again / f"k-snapshots.{fmt}").read_bytes() == data


def test_sweep_plot_image(tmp_path: Path, sweep_file: Path) -> None:
    out = invoke("plot", sweep_file, "-o", tmp_path, "--dpi", "80").stdout.split()
    assert [Path(p).name for p in out] == ["w-sweep.png"]
    w, h = ssplot.sweep_figure(ssio.read(sweep_file)).get_size_inches() * 80
    assert_image(tmp_path / "w-sweep.png", (w, h))


def test_animation(tmp_path: Path) -> None:
    src = tmp_path / "m.h5"
    invoke("solve", "--kink", "0", "--frames", "4", "--points", "30", "-o", src)
    out = invoke("plot", src, "-o", tmp_path, "--animate", "--fps", "10", "--only",
                 "gif").stdout.split()  # the GIF alone: the figures cost 2 s
    gif = tmp_path / "m-motion.gif"
    assert str(gif) in out
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 4
        # the axes' longer side MOVIE_BOX = 6.4 in at 100 dpi, the labels around it
        assert max(im.size) >= 640, im.size
        im.seek(3)
        assert np.asarray(im.convert("RGB"), dtype=float).std() > 10
    assert not [n for n in files_in(tmp_path) if n.endswith(".tmp") or ".tmp." in n]


@pytest.mark.slow  # 25-frame GIF; test_animation stays
def test_animation_keeps_only_the_last_snapshots(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    # all earlier snapshots stayed drawn: a grey mass, and a cost growing with frames^2
    from matplotlib.collections import LineCollection

    src = tmp_path / "m.h5"
    invoke("solve", "--kink", "0", "--frames", "25", "--points", "40", "-o", src)
    drawn: list[int] = []
    real = LineCollection.set_segments
    monkeypatch.setattr(LineCollection, "set_segments",
                        lambda self, segs: (drawn.append(len(segs)), real(self, segs))[-1])
    ssplot.animate(ssio.read(src), tmp_path / "m.gif")
    assert drawn[1:] == [min(i, ssplot.GHOSTS) for i in range(25)]  # [0]: the constructor
    with Image.open(tmp_path / "m.gif") as im:
        assert im.n_frames == 25


@pytest.mark.slow  # draws; refusal: test_faults_writes
def test_existing_figures_are_refused_before_anything_is_written(tmp_path: Path,
                                                                 solve_file: Path) -> None:
    (tmp_path / "k-stress-curvature.png").write_bytes(b"old")
    r = invoke("plot", solve_file, "-o", tmp_path, ok=False)
    assert r.exit_code == 2 and "exists; pass --force" in r.stderr
    assert files_in(tmp_path) == ["k-stress-curvature.png"]
    assert (tmp_path / "k-stress-curvature.png").read_bytes() == b"old"
    invoke("plot", solve_file, "-o", tmp_path, "--force")
    assert (tmp_path / "k-stress-curvature.png").read_bytes() != b"old"


@pytest.mark.slow  # draws; test_faults_writes refuses before drawing
def test_only_what_the_file_holds(tmp_path: Path) -> None:
    src = tmp_path / "t.h5"
    invoke("solve", "--kink", "0", "--fields", "splice,snapshots", "--frames", "3",
           "--points", "20", "-o", src)
    out = invoke("plot", src, "-o", tmp_path).stdout.split()
    assert [Path(p).name for p in out] == ["t-snapshots.png"]
    bare = tmp_path / "phi.h5"
    invoke("solve", "--kink", "0", "--fields", "angle", "--frames", "3", "--points", "20",
           "-o", bare)
    r = invoke("plot", bare, "-o", tmp_path, ok=False)
    assert r.exit_code == 1 and "holds nothing to plot" in r.stderr
    r = invoke("plot", bare, "-o", tmp_path, "--animate", ok=False)
    assert r.exit_code == 2 and "--animate needs snapshots" in r.stderr


def test_many_frames_are_thinned_evenly() -> None:
    np.testing.assert_array_equal(ssplot.snapshot_indices(11), np.arange(11))
    np.testing.assert_array_equal(ssplot.snapshot_indices(101), np.arange(0, 101, 10))
    assert ssplot.snapshot_indices(1).tolist() == [0]


def test_units_to_tex() -> None:
    # the time unit tau is the Greek letter, never T (the half window T_1/2)
    assert ssplot.units_tex("M L tau^-2") == r"$\mathrm{M}\,\mathrm{L}\,\tau^{-2}$"
    assert ssplot.units_tex("M tau^(-4/3)") == r"$\mathrm{M}\,\tau^{-4/3}$"
    assert ssplot.units_tex("1") == "" and ssplot.units_tex("rad") == "rad"


@pytest.mark.parametrize("kink,diverges", [("0", True), ("4/9", False)])
def test_curvature_divergence_is_marked_only_for_continuous_tangents(
        tmp_path: Path, kink: str, diverges: bool) -> None:
    src = tmp_path / "k.h5"
    invoke("solve", "--kink", kink, "--points", "401", "-o", src)
    c = ssio.read(src)
    fig = ssplot.stress_curvature_figure(c)
    kappa_ax = fig.axes[1]
    marked = any("infty" in t.get_text() for t in kappa_ax.texts)
    assert marked == diverges
    i = ssplot.figure1_frame(c)
    peak = float(np.max(c.groups["snapshots"]["kappa"][i]))
    top = kappa_ax.get_ylim()[1]
    assert (peak > top) == diverges  # a finite peak is shown whole


def _hand_made(path: Path, kind: str, attrs: dict[str, object],
               groups: dict[str, dict[str, np.ndarray]]) -> Path:
    import h5py

    with h5py.File(path, "w") as f:
        f.attrs.update({"format": "stringsplice", "format_version": 1, "kind": kind, **attrs})
        for g, dsets in groups.items():
            grp = f.create_group(g)
            for n, v in dsets.items():
                grp[n] = v
    return path


SOLVE_ATTRS = {"kink": 0.0, "c": 0.0, "d2": 2.4, "phi_e": -1.0, "phi_b": -1.0, "E": 1 / 6,
               "phase_shift": -2.0, "accel_prefactor": 0.7, "half_window": 4 / 3,
               "mu": 1.0, "mu_tilde": 16 / 9, "length": 1.0, "scene": "sym"}
XY = {"t": np.linspace(-1, 1, 3), "s": np.linspace(0, 1, 4), "x": np.zeros((3, 4)),
      "y": np.zeros((3, 4))}


@pytest.mark.parametrize("kind,attrs,groups,missing", [
    ("solve", {k: v for k, v in SOLVE_ATTRS.items() if k != "half_window"},
     {"snapshots": XY}, "missing root attribute 'half_window'"),
    ("solve", SOLVE_ATTRS, {"snapshots": {k: v for k, v in XY.items() if k != "t"}},
     "missing dataset 'snapshots/t'"),
    ("solve", SOLVE_ATTRS, {"snapshots": {**XY, "sigma": np.zeros((3, 4))}},
     "missing dataset 'snapshots/s_m'"),
    ("solve", SOLVE_ATTRS, {"splice": {"t": np.linspace(-1, 1, 5)}},
     "missing dataset 'splice/s_m'"),  # the layout's order: t, s_m, x, y
    ("sweep", {}, {"sweep": {"kink": np.linspace(0, 1, 3), "E": np.ones(3)}},
     "missing root attribute 'minimum_kink'"),
])
def test_malformed_files_are_named_not_a_traceback(
        tmp_path: Path, kind: str, attrs: dict[str, object],
        groups: dict[str, dict[str, np.ndarray]], missing: str) -> None:
    src = _hand_made(tmp_path / "m.h5", kind, attrs, groups)
    r = invoke("plot", src, "-o", tmp_path, ok=False)
    assert r.exit_code == 1
    assert r.stderr == f"Error: malformed stringsplice file '{src}': {missing}\n"
    assert files_in(tmp_path) == ["m.h5"]


def test_truncated_file_names_the_file(tmp_path: Path, solve_file: Path) -> None:
    src = tmp_path / "cut.h5"
    src.write_bytes(solve_file.read_bytes()[:4000])
    r = invoke("plot", src, "-o", tmp_path, ok=False)
    assert r.exit_code == 1
    assert r.stderr.startswith(f"Error: '{src}' is a damaged HDF5 file (")
    assert len(r.stderr.splitlines()) == 1
