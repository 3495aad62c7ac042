"""`compare --fit` (stringsplice.fit): the kink, a time offset and a rigid motion come back
from the pseudosolution's own points, moved and noisy, within their stated uncertainties;
from simulate's output moved by a known motion; from far away; the undetermined are named;
tracked CSV data (t, x, y) with any number of points per frame; the wrong-kink warning."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from bounds import within
from cli_support import invoke, strict_json

import stringsplice as ss
from stringsplice.compare import Motion, compare_motion
from stringsplice.fit import (
    GRID_KINKS,
    TOWED_END_TOLERANCE,
    Points,
    Problem,
    fit_motion,
    grid_search,
    local_fit,
    rotate,
    towed_end_distance,
    window,
)
from stringsplice.params import StringParams
from stringsplice.tracked import Track, resample, usable

FAST = ("--n", "12", "--frames", "9")


def moved(kink: float, tau: float, theta: float, b: tuple[float, float], sigma: float,
          rng: np.random.Generator, nt: int = 9, ns: int = 17, span: float = 0.7) -> Motion:
    """The pseudosolution on nt frames over span T (shifted by tau) and ns points, rotated
    by theta, translated by b, with Gaussian noise sigma in each coordinate."""
    ps = ss.Pseudosolution.from_kink(kink)
    t = np.linspace(-span, span, nt) * ps.half_window + tau
    s = np.linspace(0.0, 1.0, ns)
    f = ps.fields(s, t - tau, ("x", "y")).values
    x, y = rotate(theta, f["x"], f["y"])
    return Motion(t, s, x + b[0] + sigma * rng.standard_normal(x.shape),
                  y + b[1] + sigma * rng.standard_normal(y.shape))


def errors_in_sigma(fit: ss.fit.Fit, kink: float, tau: float, theta: float,
                    b: tuple[float, float]) -> list[float]:
    pairs = [(fit.kink, kink, fit.kink_uncertainty),
             (fit.time_offset, tau, fit.time_offset_uncertainty),
             (fit.rotation, theta, fit.rotation_uncertainty),
             (fit.translation[0], b[0], fit.translation_uncertainty[0]),
             (fit.translation[1], b[1], fit.translation_uncertainty[1])]
    assert all(e is not None and e > 0 for _, _, e in pairs)
    return [abs(v - w) / e for v, w, e in pairs]  # type: ignore[operator]


@pytest.mark.parametrize("seed, truth", [
    (1, (0.5, 0.2, 0.7, (0.3, -0.4))),
    (2, (0.05, -0.1, -1.2, (2.0, 1.0))),
])
def test_parameters_come_back_from_noisy_pseudosolution_within_4_sigma(seed: int,
                                                                     truth: tuple) -> None:
    kink, tau, theta, b = truth
    sigma = 2e-3
    fit = fit_motion(moved(kink, tau, theta, b, sigma, np.random.default_rng(seed)))
    assert fit.undetermined == ()
    assert max(errors_in_sigma(fit, kink, tau, theta, b)) < 4
    assert abs(fit.residual - np.sqrt(2) * sigma) < 0.2 * sigma  # RMS |noise| = sqrt(2) sigma


@pytest.mark.slow
def test_the_stated_uncertainties_are_the_spread() -> None:
    """Over 12 noisy copies, the kink's spread matches its stated uncertainty (to 50 %)."""
    rng = np.random.default_rng(3)
    fits = [fit_motion(moved(0.3, 0.1, 0.2, (0.1, 0.0), 3e-3, rng, nt=7, ns=13))
            for _ in range(12)]
    spread = float(np.std([f.kink for f in fits], ddof=1))
    stated = float(np.mean([f.kink_uncertainty for f in fits]))
    assert 0.5 < spread / stated < 1.5, (spread, stated)


def test_far_away_the_global_minimum_is_found() -> None:
    kink, tau, theta, b = 0.9, -0.15, 2.5, (3.0, -1.0)  # a half turn, 3 L away
    m = moved(kink, tau, theta, b, 0.0, np.random.default_rng(0), nt=11, ns=21)
    fit = fit_motion(m)
    for got, want in ((fit.kink, kink), (fit.time_offset, tau), (fit.rotation, theta),
                      (fit.translation[0], b[0]), (fit.translation[1], b[1])):
        assert abs(got - want) < 1e-8
    assert fit.residual < 1e-10
    # the global stage alone starts within one grid step of the kink
    prob = Problem.make(Points.from_motion(m), StringParams())
    assert abs(grid_search(prob)[0][0] - kink) <= prob.kink_max / (GRID_KINKS - 1)


def test_a_local_fit_from_the_truth_stays_and_from_a_start_outside_returns() -> None:
    m = moved(0.3, 0.05, -0.4, (0.2, 0.1), 0.0, np.random.default_rng(0))
    p = Points.from_motion(m)
    fit = local_fit(p, (0.3, 0.05, -0.4, 0.2, 0.1))
    assert abs(fit.kink - 0.3) < 1e-9 and fit.residual < 1e-10
    fit = local_fit(p, (1.4, 0.5, 3.0, -1.0, 1.0))  # outside the window: clipped into it
    assert abs(fit.kink - 0.3) < 1e-6


def test_window_is_the_half_window() -> None:
    for k in (0.0, 0.3, 4 / 9, 1.2):
        assert window(k, StringParams()) == pytest.approx(
            ss.Pseudosolution.from_kink(k).half_window, rel=1e-14)


def one_instant(t: float, ns: int = 21) -> Motion:
    ps = ss.Pseudosolution.from_kink(0.4)
    s = np.linspace(0, 1, ns)
    f = ps.fields(s, [t], ("x", "y")).values
    return Motion(np.array([t]), s, f["x"], f["y"])


def test_one_instant_at_t0_cannot_tell_the_kink(tmp_path: Path) -> None:
    """At t = 0 the end piece has no length (s_m = 0): the kink has no effect."""
    fit = fit_motion(one_instant(0.0))
    assert fit.undetermined == ("kink",)
    assert fit.as_dict()["kink"] is None and fit.kink_uncertainty is None
    m = one_instant(0.0)
    path = tmp_path / "one.h5"
    with h5py.File(path, "w") as f:
        f["t"], f["s"], f["x"], f["y"] = m.t, m.s, m.x, m.y
    r = invoke("compare", path, "--fit", "--json")
    got = strict_json(r.stdout)["fit"]
    assert got["kink"] is None and got["kink_uncertainty"] is None
    assert got["undetermined"] == ["kink"] and got["rotation"] is not None
    assert r.stderr.count("\n") == 1 and "cannot determine kink" in r.stderr
    lines = invoke("compare", path, "--fit").stdout.splitlines()
    assert lines[1].split()[:3] == ["fit", "kink", "n/a"]
    assert lines[3].split()[:2] == ["fit", "rotation"] and "+-" in lines[3]


def test_two_points_determine_nothing_and_one_noisy_instant_is_honest() -> None:
    fit = fit_motion(one_instant(-0.5, ns=2))  # 4 numbers, 5 unknowns
    assert len(fit.undetermined) >= 1 and fit.kink_uncertainty is None
    m = one_instant(-0.5)  # one frame away from t = 0: the shape fixes kink and t - tau
    rng = np.random.default_rng(4)
    noisy = Motion(m.t, m.s, m.x + 1e-3 * rng.standard_normal(m.x.shape),
                   m.y + 1e-3 * rng.standard_normal(m.y.shape))
    fit = fit_motion(noisy)
    assert fit.undetermined == ()
    assert abs(fit.kink - 0.4) < 4 * fit.kink_uncertainty  # type: ignore[operator]


@pytest.fixture(scope="module")
def simfile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("fit") / "sim.h5"
    invoke("simulate", "--kink", "4/9", *FAST, "-o", path)
    return path


def test_simulate_output_moved_by_a_known_motion_gives_it_back(simfile: Path,
                                                               tmp_path: Path) -> None:
    """The chain is not the pseudosolution (docs/simulation.md), so its best kink is not
    its start's; but moving and re-timing the file moves the fit by exactly as much, and
    the fit is closer to the chain than the file's own kink."""
    base = strict_json(invoke("compare", simfile, "--fit", "--json").stdout)
    with h5py.File(simfile) as f:
        t, s, x, y = (f[f"nodes/{k}"][()] for k in ("t", "s", "x", "y"))
    tau, theta, b = 0.05, 1.0, (0.5, -2.0)
    mx, my = rotate(theta, x, y)
    path = tmp_path / "moved.h5"
    with h5py.File(path, "w") as f:
        f["t"], f["s"], f["x"], f["y"] = t + tau, s, mx + b[0], my + b[1]
    out = tmp_path / "cmp.h5"
    got = strict_json(invoke("compare", path, "--fit", "--json", "-o", out).stdout)
    f0, f1 = base["fit"], got["fit"]
    with h5py.File(out) as h:  # the file says what was fitted
        assert h.attrs["fit_kink"] == f1["kink"] == h.attrs["kink"]
        assert h.attrs["fit_translation_y"] == f1["translation"][1]
        assert h.attrs["fit_translation_uncertainty_x"] == f1["translation_uncertainty"][0]
    assert abs(f1["kink"] - f0["kink"]) < 1e-6
    assert abs(f1["time_offset"] - f0["time_offset"] - tau) < 1e-6
    assert abs(f1["rotation"] - f0["rotation"] - theta) < 1e-6
    bx, by = rotate(theta, np.array(f0["translation"][0]), np.array(f0["translation"][1]))
    np.testing.assert_allclose(f1["translation"], [bx + b[0], by + b[1]], atol=1e-6)
    own = compare_motion(ss.Pseudosolution.from_kink(4 / 9), Motion(t, s, x, y))
    rms_own = float(np.sqrt(np.mean((own.pseudo_x - x) ** 2 + (own.pseudo_y - y) ** 2)))
    assert f0["residual"] < rms_own
    assert got["kink"] == f1["kink"]  # the comparison is at the fitted kink


def tracked_rows(rng: np.random.Generator, sigma: float = 0.0, kink: float = 0.3
                 ) -> tuple[ss.Pseudosolution, list[str]]:
    """The pseudosolution on 9 frames, each with its own number of points (20 to 60) at
    random s from 0 to 1, rows t,x,y free end first, frames in shuffled order."""
    ps = ss.Pseudosolution.from_kink(kink)
    t = np.linspace(-0.8, 0.8, 9) * ps.half_window
    frames = []
    for ti in t:
        n = int(rng.integers(20, 61))
        s = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, n - 2)), [1.0]])
        f = ps.evaluate(s, ti, ("x", "y"))
        x, y = (f[k] + sigma * rng.standard_normal(n) for k in ("x", "y"))
        frames.append([f"{float(a)!r},{float(ti)!r},{float(c)!r}"
                       for a, c in zip(x, y, strict=True)])
    order = rng.permutation(len(frames))
    return ps, ["x,t,y"] + [r for i in order for r in frames[i]]


def test_tracked_csv_with_any_points_per_frame(tmp_path: Path) -> None:
    ps, rows = tracked_rows(np.random.default_rng(5))
    path = tmp_path / "tracked.csv"
    path.write_text("\n".join(rows) + "\n")
    got = strict_json(invoke("compare", path, "--kink", "0.3", "--json").stdout)
    counts = np.unique([r.split(",")[1] for r in rows[1:]], return_counts=True)[1]
    assert counts.min() < counts.max()  # frames of different sizes
    assert got["frames"] == 9 and got["points"] == counts.max()  # the longest frame's
    # exact points, each at its projected s: the distance is the projection's rounding
    # (Newton from 2e-5 L: measured 5.0e-16; the linear resampling of main gave 7.0e-3)
    within(got["max_deviation"], 1e-12, why="exact points: Newton to rounding")
    fit = strict_json(invoke("compare", path, "--fit", "--json").stdout)["fit"]
    assert abs(fit["kink"] - 0.3) < 1e-6 and abs(fit["time_offset"]) < 1e-6  # exact data


def test_tracked_resampling_and_arc_length() -> None:
    tr = Track(np.array([1.0, 0.0, 1.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.6, 1.0, 0.6]),
               np.array([0.0, 0.0, 0.0, 0.0, 0.4]))
    np.testing.assert_allclose(tr.arc_length(), [0.0, 0.0, 0.6, 1.0, 1.0])
    p = tr.points(1.0)  # frame by frame, the polyline's s scaled to L as the guess
    assert p.free_s
    np.testing.assert_allclose(p.t, [0.0, 0.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(p.s, [0.0, 1.0, 0.0, 0.6, 1.0])
    m = resample(p, 1.0, 3)
    np.testing.assert_allclose(m.t, [0.0, 1.0])
    np.testing.assert_allclose(m.x, [[0.0, 0.5, 1.0], [0.0, 0.5, 0.6]])
    np.testing.assert_allclose(m.y, [[0.0, 0.0, 0.0], [0.0, 0.0, 0.4]])
    # a polyline 1 % long (noise): s scaled to end at L, the points where they were
    tr = Track(np.zeros(3), np.array([0.0, 0.505, 1.01]), np.zeros(3))
    np.testing.assert_allclose(tr.arc_lengths(1.0), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(resample(tr.points(1.0), 1.0, 5).x,
                               [[0.0, 0.2525, 0.505, 0.7575, 1.01]])
    # frames of one point, or a polyline not L long to 25 %: dropped, counted
    t = np.repeat(np.arange(5.0), 2)
    x = np.tile([0.0, 1.0], 5)
    x[3] = 0.5  # frame 1: 0.5 L long
    kept, dropped = usable(Track(t, x, np.zeros(10)), 1.0)
    assert dropped == 1 and np.unique(kept.t).tolist() == [0.0, 2.0, 3.0, 4.0]
    x[[5, 7]] = 1.3  # frames 2, 3 too: 2 of 5 usable, fewer than MIN_FRAMES
    with pytest.raises(ss.errors.DataError, match="2 of 5 frames usable"):
        usable(Track(t, x, np.zeros(10)), 1.0)
    with pytest.raises(ss.errors.DataError, match="0 of 2 frames usable"):
        usable(Track(np.array([0.0, 1.0]), np.zeros(2), np.zeros(2)), 1.0)


def test_bad_tracked_csv_is_one_line(tmp_path: Path) -> None:
    for text, want in (("t,x,y\n0,0,0\n0,1,x\n", "not a number"),
                       ("t,x,y\n0,0,0\n0,1\n", "fields"),
                       ("t,x,y\n0,0,0\n0.1,1,0\n", "0 of 2 frames usable"),
                       ("t,x,y\n0,0,0\n0,0.5,0\n", "0 of 1 frames usable")):
        (tmp_path / "b.csv").write_text(text)
        r = invoke("compare", tmp_path / "b.csv", "--kink", "0.3", ok=False)
        assert r.exit_code == 2 and want in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_a_wrong_clock_warns_and_the_right_one_does_not(tmp_path: Path) -> None:
    """t in units of T_half rather than tau: the towed end is off by more than the
    tolerance, and compare says so and suggests --fit."""
    ps = ss.Pseudosolution.from_kink(4 / 9)
    T = ps.half_window
    t, s = np.linspace(-0.8, 0.8, 9) * T, np.linspace(0, 1, 21)
    f = ps.fields(s, t, ("x", "y")).values
    for name, tt, warns in (("right.h5", t, False), ("halves.h5", t / T, True)):
        with h5py.File(tmp_path / name, "w") as h:
            h["t"], h["s"], h["x"], h["y"] = tt, s, f["x"], f["y"]
        r = invoke("compare", tmp_path / name, "--kink", "4/9")
        assert ("--fit" in r.stderr) is warns, r.stderr
    c = compare_motion(ps, Motion(t / T, s, f["x"], f["y"]))
    assert np.sqrt(np.mean(towed_end_distance(c) ** 2)) > TOWED_END_TOLERANCE


def test_fit_usage() -> None:
    r = invoke("compare", __file__, "--fit", "--kink", "0.3", ok=False)
    assert r.exit_code == 2 and "--fit" in r.stderr and r.stderr.count("\n") == 1
