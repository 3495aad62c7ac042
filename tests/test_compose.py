"""The paper's figures as the paper composes them, the straight model through the CLI,
--times, and animations of solve and simulate files (issue 11)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from cli_support import CONFIGS, files_in, invoke
from PIL import Image

import stringsplice.io as ssio
import stringsplice.plot as ssplot


@pytest.fixture(scope="module")
def pair(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    d = tmp_path_factory.mktemp("pair")
    out = []
    for name, kink in (("cont", "0"), ("kink", "4/9")):
        p = d / f"{name}.h5"
        invoke("solve", "--kink", kink, "--points", "81", "-o", p)
        out.append(p)
    return out


def _lines(fig) -> dict[str, list]:
    got: dict[str, list] = {}
    for ax in fig.axes:
        for ln in ax.lines:
            if ln.get_gid():
                got.setdefault(ln.get_gid(), []).append(ln)
    return got


def test_figure1_is_two_by_two_continuous_against_kinked(pair: list[Path]) -> None:
    files = [ssio.read(p) for p in pair]
    fig = ssplot.figure1(files)
    axes = fig.axes
    assert len(axes) == 4
    for col, c in enumerate(files):
        i = ssplot.figure1_frame(c)
        t = c.groups["snapshots"]["t"][i]
        # the caption's instant: t = sqrt(mu_tilde/(c^2+1))/5 for L = 1, computed here
        assert t == pytest.approx(math.sqrt((16 / 9) / (1 + c.attrs["c"] ** 2)) / 5, rel=1e-12)
        for row, name in enumerate(("sigma", "kappa")):
            ax = axes[2 * row + col]
            lines = {ln.get_gid(): ln for ln in ax.lines}
            xy = np.concatenate([lines[f"{name}-end"].get_xydata(),
                                 lines[f"{name}-bulk"].get_xydata()])
            np.testing.assert_array_equal(xy[:, 0], c.groups["snapshots"]["s"])
            np.testing.assert_array_equal(xy[:, 1], c.groups["snapshots"][name][i])
    assert axes[0].get_xlim() == axes[1].get_xlim() == (0.0, 1.0)


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_figure2_panels_share_one_scale(pair: list[Path]) -> None:
    files = [ssio.read(p) for p in pair]
    fig = ssplot.figure2(files)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"][:4]
    limits = {(ax.get_xlim(), ax.get_ylim()) for ax in panels}
    assert len(limits) == 1  # "all images have the same scale"
    (x0, x1), (y0, y1) = limits.pop()
    for c in files:
        for n, lo, hi in (("x", x0, x1), ("y", y0, y1)):
            v = c.groups["snapshots"][n]
            assert lo <= v.min() and v.max() <= hi
    got = _lines(fig)
    snap = files[1].groups["snapshots"]
    k = int(np.count_nonzero(snap["s"] < snap["s_m"][3]))  # the end piece, dashed
    np.testing.assert_array_equal(got["snapshot-3"][1].get_xydata(),
                                  np.c_[snap["x"][3][k:], snap["y"][3][k:]])
    np.testing.assert_array_equal(got["snapshot-3-end"][1].get_xydata(),
                                  np.c_[snap["x"][3][:k + 1], snap["y"][3][:k + 1]])


@pytest.mark.slow  # 3 composed figures; figure1/2 in memory stay
def test_one_command_makes_the_papers_three_figures(tmp_path: Path) -> None:
    out = invoke("plot", "--config", CONFIGS / "paper-figures.toml", "-o", tmp_path).stdout
    assert out.split() == [str(tmp_path / f"figure{k}.png") for k in (1, 2, 3)]
    for k in (1, 2, 3):
        with Image.open(tmp_path / f"figure{k}.png") as im:
            assert im.size[0] > 800 and np.asarray(im.convert("L")).std() > 10


@pytest.mark.slow  # draws; refusals: test_a_bad_input_...
def test_composition_refuses_a_file_without_figure1s_instant(tmp_path: Path,
                                                            pair: list[Path]) -> None:
    ten = tmp_path / "ten.h5"
    invoke("solve", "--kink", "0", "--frames", "10", "--points", "21", "-o", ten)
    r = invoke("plot", ten, pair[1], "--figure", "figure1", "-o", tmp_path, ok=False)
    assert r.exit_code == 1 and "T_half/5" in r.stderr and "--frames 11" in r.stderr
    assert not (tmp_path / "figure1.png").exists()
    r = invoke("plot", ten, "-o", tmp_path)  # one file: drawn, with a warning
    assert "warning:" in r.stderr and "--times" in r.stderr
    r = invoke("plot", ten, "--figure", "figure9", "-o", tmp_path, ok=False)
    assert r.exit_code == 2 and "figure9" in r.stderr


def test_times_are_fractions_of_the_half_window(tmp_path: Path) -> None:
    p = tmp_path / "three.h5"
    invoke("solve", "--kink", "4/9", "--times", "0.2,-1,-0.5", "--points", "11", "-o", p)
    c = ssio.read(p)
    T = c.attrs["half_window"]
    np.testing.assert_allclose(c.groups["snapshots"]["t"] / T, [-1, -0.5, 0.2], rtol=1e-15)
    assert ssplot.has_figure1_instant(c)
    for bad, words in ((("--times", "1.5"), "from -1 to 1"),
                       (("--times", "0.2", "--frames", "5"), "not both")):
        r = invoke("solve", "--kink", "0", *bad, "-o", tmp_path / "x.h5", ok=False)
        assert r.exit_code == 2 and words in r.stderr


@pytest.mark.slow  # figures + GIF; test_tow scene, test_animation stay
def test_simulate_times_and_animation(tmp_path: Path) -> None:
    sim = tmp_path / "sim.h5"
    invoke("simulate", "--kink", "0", "--n", "10",
           "--times", "-0.6,-0.5,-0.4,-0.3", "-o", sim)
    c = ssio.read(sim)
    np.testing.assert_allclose(c.groups["nodes"]["t"] / c.attrs["half_window"],
                               [-0.6, -0.5, -0.4, -0.3], rtol=1e-14)
    out = invoke("plot", sim, "--animate", "-o", tmp_path).stdout.split()
    gif = tmp_path / "sim-motion.gif"
    assert str(gif) in out
    with Image.open(gif) as im:
        assert im.n_frames == 4
    # the GIF alone, after the figures exist: no refusal, nothing else rewritten
    before = {n: (tmp_path / n).stat().st_mtime_ns for n in files_in(tmp_path)}
    out = invoke("plot", sim, "--only", "gif", "-o", tmp_path, "--force").stdout.split()
    assert out == [str(gif)]
    assert (tmp_path / "sim-diagnostics.png").stat().st_mtime_ns == before[
        "sim-diagnostics.png"]
    r = invoke("simulate", "--model", "straight", "--kink", "0.5", ok=False)
    assert r.exit_code == 2 and "not supported" in r.stderr


def test_mp4_is_refused_without_ffmpeg(pair: list[Path], tmp_path: Path) -> None:
    if ssplot.ffmpeg_available():
        pytest.skip("ffmpeg present")
    r = invoke("plot", pair[0], "--animate", "--movie", "mp4", "-o", tmp_path, ok=False)
    assert r.exit_code == 2 and "ffmpeg" in r.stderr and files_in(tmp_path) == []


def test_animation_colours_the_end_piece_and_the_bulk_apart(pair: list[Path]) -> None:
    from stringsplice.plot.animate import _solve_movie

    c = ssio.read(pair[1])
    movie = _solve_movie(c, 60)
    movie.update(8)
    end, bulk = movie.moving[2], movie.moving[3]
    assert end.get_color() != bulk.get_color()
    snap = c.groups["snapshots"]
    k = int(np.count_nonzero(snap["s"] < snap["s_m"][8]))
    np.testing.assert_array_equal(end.get_xydata()[:, 0], snap["x"][8][:k + 1])
    np.testing.assert_array_equal(bulk.get_xydata()[:, 0], snap["x"][8][k:])
    assert ssplot.default_fps(11) == 3 and ssplot.default_fps(101) == 25


@pytest.mark.slow  # draws; the straight jump test below stays
def test_straight_model_through_solve_and_plot(tmp_path: Path) -> None:
    """solve --model straight writes the appendix's fields (checked against eqs. sm2 and
    slope2 written out here, to 1e-12) and plot draws them."""
    st = tmp_path / "st.h5"
    r = invoke("solve", "--model", "straight", "--c2", "1", "--kink", "0.5", "--mu", "2",
               "--points", "41", "-o", st)
    assert "t = 0 left out" in r.stderr
    c = ssio.read(st)
    assert c.attrs["model"] == "straight"
    g = c.groups["snapshots"]
    t, s = g["t"][:, None], g["s"][None, :]
    assert t.size == 10 and not np.any(t == 0)
    c2, mu = 1.0, 2.0
    sm = c2 * np.sqrt(np.abs(t)) / mu
    A = 0.25 * c2 * np.abs(t) ** -1.5
    np.testing.assert_allclose(g["s_m"], sm[:, 0], rtol=1e-12)
    np.testing.assert_allclose(g["sigma"], A * s, rtol=1e-12, atol=0)
    phi = np.where(s < sm, -np.sign(t) * 0.5, 0.0)
    np.testing.assert_allclose(g["x"], (s - sm) * np.cos(phi), rtol=0, atol=1e-12 * 2)
    np.testing.assert_allclose(g["y"], (s - sm) * np.sin(phi), rtol=0, atol=1e-12 * 2)
    assert np.all(g["kappa"] == 0)
    out = invoke("plot", st, "-o", tmp_path).stdout.split()
    assert sorted(Path(p).name for p in out) == ["st-snapshots.png", "st-stress-curvature.png"]
    r = invoke("solve", "--model", "straight", "--kink", "0.5", "--scene", "pull", ok=False)
    assert r.exit_code == 2 and "pseudosolution" in r.stderr
    r = invoke("solve", "--model", "straight", "--kink", "0.5", "--times", "0", "-o",
               tmp_path / "z.h5", ok=False)
    assert r.exit_code == 2 and "t = 0" in r.stderr


def test_straight_jump_condition_from_the_written_fields(tmp_path: Path) -> None:
    """Eq. jump, [sigma dX/ds] + mu ds_m/dt [dX/dt] = 0 at s_m, evaluated from the file's own
    arrays: each piece's stress extrapolated linearly to s_m from its two nearest grid points,
    its tangent angle and velocity at its nearest point (constant on a straight piece), and
    ds_m/dt by central differences of the stored trajectory s_m(t) (second order: a relative
    error of 1e-6 to 2e-5 here, hence the tolerance of 2e-4)."""
    st = tmp_path / "st.h5"
    invoke("solve", "--model", "straight", "--c2", "0.7", "--kink", "pi/3", "--phi-b", "0.2",
           "--fields", "all", "--points", "41", "-o", st)
    c = ssio.read(st)
    g, tr = c.groups["snapshots"], c.groups["splice"]
    assert c.attrs["kink"] == pytest.approx(math.pi / 3, rel=1e-15)
    sdot_all = np.gradient(tr["s_m"], tr["t"])
    s, mu = g["s"], c.attrs["mu"]
    checked = 0
    for i, t in enumerate(g["t"]):
        sm = g["s_m"][i]
        end = np.flatnonzero(s < sm)[-2:]
        bulk = np.flatnonzero(s >= sm)[:2]
        if bulk.size < 2:
            continue  # |t| = T_half: the bulk is the single point s = L
        checked += 1
        side = {}
        for name, (j0, j1), near in (("e", end, end[-1]), ("b", bulk, bulk[0])):
            sig = g["sigma"][i, j0] + (sm - s[j0]) * (g["sigma"][i, j1] - g["sigma"][i, j0]) \
                / (s[j1] - s[j0])
            phi = g["phi"][i, near]
            side[name] = (sig * np.array([np.cos(phi), np.sin(phi)]),
                          np.array([g["vx"][i, near], g["vy"][i, near]]))
        sdot = sdot_all[np.flatnonzero(tr["t"] == t)[0]]
        r = side["b"][0] - side["e"][0] + mu * sdot * (side["b"][1] - side["e"][1])
        scale = max(np.hypot(*side["b"][0]), abs(mu * sdot) * np.hypot(*side["b"][1]))
        assert np.hypot(*r) < 2e-4 * scale, (t, r, scale)
    assert checked == 8


@pytest.mark.slow  # a sweep drawn for a name
def test_a_figure_named_like_its_file_is_not_named_twice(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep.h5"
    invoke("sweep", "--num", "5", "-o", sweep)
    out = invoke("plot", sweep, "-o", tmp_path).stdout.split()
    assert out == [str(tmp_path / "sweep.png")]  # not sweep-sweep.png


def test_a_bad_input_of_a_composition_config_is_named(tmp_path: Path) -> None:
    (tmp_path / "bad.toml").write_text('kink = "pi"\n')
    (tmp_path / "lay.toml").write_text('figures = ["figure3"]\ninputs = ["bad.toml"]\n')
    r = invoke("plot", "--config", tmp_path / "lay.toml", "-o", tmp_path, ok=False)
    assert r.exit_code == 2 and "input bad.toml" in r.stderr and "kink pi" in r.stderr
    assert sorted(files_in(tmp_path)) == ["bad.toml", "lay.toml"]
    (tmp_path / "lay.toml").write_text('figures = ["figure3"]\ninputs = ["x.h5"]\nn = 1\n')
    r = invoke("plot", "--config", tmp_path / "lay.toml", ok=False)
    assert r.exit_code == 2 and "unknown key 'n'" in r.stderr


@pytest.mark.slow  # figures + movie; GIF: test_animation
def test_mp4_goes_through_matplotlibs_ffmpeg_writer(pair: list[Path], tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """With ffmpeg absent here, a stand-in for FFMpegWriter records what it is given: one
    grab per snapshot, at the fps asked, into the temporary file moved into place."""
    import contextlib

    import matplotlib.animation as mpl_animation

    seen: dict[str, object] = {"grabs": 0}

    class FakeWriter:
        def __init__(self, fps: int, codec: str, extra_args: list[str],
                     metadata: dict[str, str]) -> None:
            seen.update(fps=fps, codec=codec, metadata=metadata)

        @classmethod
        def isAvailable(cls) -> bool:  # noqa: N802 (matplotlib's name)
            return True

        @contextlib.contextmanager
        def saving(self, fig, outfile: str, dpi: int):
            seen["size"] = tuple(fig.get_size_inches() * dpi)
            yield self
            Path(outfile).write_bytes(b"mp4")

        def grab_frame(self) -> None:
            seen["grabs"] = int(seen["grabs"]) + 1  # type: ignore[call-overload]

    monkeypatch.setattr(mpl_animation, "FFMpegWriter", FakeWriter)
    out = invoke("plot", pair[0], "--animate", "--movie", "mp4", "--fps", "7", "-o",
                 tmp_path).stdout.split()
    movie = tmp_path / "cont-motion.mp4"
    assert str(movie) in out and movie.read_bytes() == b"mp4"
    assert seen["grabs"] == 11 and seen["fps"] == 7 and seen["codec"] == "h264"
    assert seen["metadata"] == {"comment": ssplot.MARK}  # a later plot may redraw it
    assert not [n for n in files_in(tmp_path) if ".tmp" in n]
