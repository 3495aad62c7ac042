"""Tracked data (t, x, y) with arc lengths as unknowns (issue 28): the fit projects each
point onto the model curve (errors in variables), so chords and noise no longer bias it;
unusable frames are dropped and counted; the comparison measures each point's distance
from the curve, not a linear resampling's; known parameters held fixed (--fix); the misfit
verdict; camera coordinates (--scale, --flip-y)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bounds import within
from cli_support import invoke, strict_json

import stringsplice as ss
from stringsplice.fit import fit_points, rotate
from stringsplice.projection import project
from stringsplice.tracked import Track, compare_track, usable

TRUTH = (4 / 9, 0.12, 0.7, (0.3, -0.2))


def tracked(kink: float, tau: float, theta: float, b: tuple[float, float], sigma: float,
            counts: tuple[int, int], rng: np.random.Generator, nt: int = 9) -> Track:
    """The pseudosolution on nt frames over +-0.75 T (shifted by tau), each with a random
    number of points in ``counts`` at random s, rotated, translated, with noise sigma."""
    ps = ss.Pseudosolution.from_kink(kink)
    ts, xs, ys = [], [], []
    for ti in np.linspace(-0.75, 0.75, nt) * ps.half_window:
        n = int(rng.integers(counts[0], counts[1] + 1))
        s = np.sort(rng.uniform(0, 1, n))
        f = ps.evaluate(s, np.full(n, ti), ("x", "y"))
        x, y = rotate(theta, f["x"], f["y"])
        ts.append(np.full(n, ti + tau))
        xs.append(x + b[0] + sigma * rng.standard_normal(n))
        ys.append(y + b[1] + sigma * rng.standard_normal(n))
    return Track(np.concatenate(ts), np.concatenate(xs), np.concatenate(ys))


def write(track: Track, path: Path, x_of: float = 1.0, y_of: float = 1.0) -> Path:
    rows = [f"{t!r},{x * x_of!r},{y * y_of!r}" for t, x, y in
            zip(track.t.tolist(), track.x.tolist(), track.y.tolist(), strict=True)]
    path.write_text("\n".join(["t,x,y", *rows]) + "\n")
    return path


def values(fit: ss.fit.Fit) -> list[float]:
    return [fit.kink, fit.time_offset, fit.rotation, *fit.translation]


def test_projection_finds_the_arc_length_of_points_on_the_curve() -> None:
    """Points on the curve come back at their own s (to rounding); the guess may be off by
    5 % of L (the polyline's error)."""
    ps = ss.Pseudosolution.from_kink(4 / 9)
    rng = np.random.default_rng(3)
    t = np.repeat(np.linspace(-0.8, 0.8, 7) * ps.half_window, 40)
    s = rng.uniform(0, 1, t.size)
    f = ps.evaluate(s, t, ("x", "y"))
    p = project(ps, t, f["x"], f["y"], np.clip(s + rng.uniform(-0.05, 0.05, s.size), 0, 1),
                1.0)
    within(np.abs(p.s - s), 1e-12, why="Newton's quadratic convergence from 2e-5 L")
    within(np.hypot(p.x - f["x"], p.y - f["y"]), 1e-12, why="the same")


def test_exact_tracked_points_give_the_truth_not_a_chord_bias() -> None:
    """Random spacing and no noise: the polyline's s are chords (main's fit was biased by
    4 to 6 of its uncertainties); projected, every parameter comes back to rounding."""
    track = tracked(*TRUTH, 0.0, (25, 25), np.random.default_rng(1))
    fit = fit_points(track.points(1.0))
    truth = [TRUTH[0], TRUTH[1], TRUTH[2], *TRUTH[3]]
    within(np.subtract(values(fit), truth), 1e-9, why="exact data: the fit's tolerances "
           "(1e-12) through the conditioning; measured 1.1e-16")
    assert not fit.misfit


def test_noisy_tracked_points_are_fitted_within_their_uncertainties() -> None:
    """30 points a frame at 3e-3 L (main refused every frame: its polyline 2 % rule): each
    parameter within 4 of its uncertainty, the scatter and the noise estimate within 30 %
    of the noise, no misfit."""
    sigma = 3e-3
    track = tracked(*TRUTH, sigma, (30, 30), np.random.default_rng(2))
    kept, dropped = usable(track, 1.0)
    assert dropped == 0
    fit = fit_points(kept.points(1.0))
    truth = [TRUTH[0], TRUTH[1], TRUTH[2], *TRUTH[3]]
    errs = [fit.kink_uncertainty, fit.time_offset_uncertainty, fit.rotation_uncertainty,
            *fit.translation_uncertainty]
    assert all(e is not None and e > 0 for e in errs)
    pulls = [(v - w) / e for v, w, e in zip(values(fit), truth, errs, strict=True)]  # type: ignore[operator]
    assert max(abs(p) for p in pulls) < 4, pulls  # a normal pull beyond 4: p = 6e-5
    # the scatter estimates sigma to 1/sqrt(2 dof) = 3 %; the data-only estimate is high
    # by the curve's bending between sparse points (docs/compare.md)
    assert fit.scatter is not None and fit.noise is not None
    assert abs(fit.scatter / sigma - 1) < 0.3 and abs(fit.noise / sigma - 1) < 0.3
    assert not fit.misfit


def test_tracked_data_is_compared_at_its_own_points(tmp_path: Path) -> None:
    """Issue 28: on the pseudosolution with noise 1e-4 L at 30-50 random points a frame,
    main's linear resampling reported max_deviation 0.0083 (chords across the curve and the
    kink); each point's distance from the curve is of the order of the noise."""
    sigma = 1e-4
    track = tracked(0.3, 0.0, 0.0, (0.0, 0.0), sigma, (30, 50), np.random.default_rng(4))
    r = invoke("compare", write(track, tmp_path / "tr.csv"), "--kink", "0.3", "--json")
    assert "warning" not in r.stderr, r.stderr  # the last points short of L: no towed-end
    got = strict_json(r.stdout)
    # the largest normal distance of 379 points (measured 3.4e-4 L): P(|N| > 5 sigma) 379
    # times is 2e-4
    assert sigma < got["max_deviation"] < 5 * sigma, got["max_deviation"]
    c = compare_track(ss.Pseudosolution.from_kink(0.3), track.points(1.0))
    assert c.max_deviation == got["max_deviation"]


def test_unusable_frames_are_dropped_with_a_note(tmp_path: Path) -> None:
    """A frame that is half the string (a polyline 0.5 L long) is dropped and counted; the
    fit runs on the rest."""
    track = tracked(*TRUTH, 1e-3, (30, 30), np.random.default_rng(5), nt=6)
    idx = track.frames()
    cut = np.setdiff1d(np.arange(track.t.size), idx[2][15:])  # frame 3 stops half way
    path = write(Track(track.t[cut], track.x[cut], track.y[cut]), tmp_path / "cut.csv")
    r = invoke("compare", path, "--fit", "--json")
    assert "note: 1 of 6 frames dropped" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    got = strict_json(r.stdout)
    assert got["frames"] == 5
    assert abs(got["fit"]["kink"] - TRUTH[0]) < 4 * got["fit"]["kink_uncertainty"]


def test_known_parameters_held_fixed_in_the_library_and_the_command(tmp_path: Path) -> None:
    """--fix (lmfit's vary=False): a fixed parameter keeps its value exactly, has no
    uncertainty, is named in ``fixed``; the others are fitted as before."""
    track = tracked(*TRUTH, 2e-3, (30, 40), np.random.default_rng(6))
    kept, _ = usable(track, 1.0)
    fixed = {"rotation": TRUTH[2], "translation": TRUTH[3], "time_offset": TRUTH[1]}
    fit = fit_points(kept.points(1.0), fixed=fixed)
    assert fit.fixed == ("time_offset", "rotation", "translation_x", "translation_y")
    assert (fit.rotation, fit.translation) == (TRUTH[2], TRUTH[3])
    assert abs(fit.time_offset - TRUTH[1]) < 1e-15  # the clock's origin added back
    assert fit.rotation_uncertainty is None and fit.kink_uncertainty is not None
    assert abs(fit.kink - TRUTH[0]) < 4 * fit.kink_uncertainty
    path = write(track, tmp_path / "tr.csv")
    got = strict_json(invoke("compare", path, "--fit", "--fix", "rotation=0.7", "--fix",
                             "translation=0.3,-0.2", "--fix", "time_offset=0.12",
                             "--json").stdout)["fit"]
    assert got["kink"] == fit.kink and got["fixed"] == list(fit.fixed)
    every = strict_json(invoke("compare", path, "--fit", "--fix", "kink=4/9", "--fix",
                               "rotation=0.7", "--fix", "translation=0.3,-0.2", "--fix",
                               "time_offset=0.12", "--json").stdout)["fit"]
    assert every["kink"] == 4 / 9 and every["kink_uncertainty"] is None
    assert every["scatter"] == pytest.approx(2e-3, rel=0.3)  # nothing fitted: the noise


@pytest.mark.parametrize("args, want", [
    (("--fix", "spin=0"), "NAME one of kink, time_offset, rotation, translation"),
    (("--fix", "rotation"), "write NAME=VALUE"),
    (("--fix", "rotation=abc"), "'rotation=abc'"),
    (("--fix", "translation=1"), "translation takes 2 numbers"),
    (("--fix", "kink=2"), "the kink must be in [0, pi/2)"),
    (("--fix", "rotation=0", "--fix", "rotation=1"), "rotation is fixed twice"),
    (("--noise", "0"), "is not positive"),
    (("--scale", "-3px"), "must be > 0"),
])
def test_bad_fixes_are_one_line(tmp_path: Path, args: tuple[str, ...], want: str) -> None:
    path = write(tracked(*TRUTH, 0.0, (10, 10), np.random.default_rng(0), nt=3),
                 tmp_path / "tr.csv")
    r = invoke("compare", path, "--fit", *args, ok=False)
    assert r.exit_code == 2 and want in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_fix_and_noise_apply_to_fit_only(tmp_path: Path) -> None:
    path = write(tracked(*TRUTH, 0.0, (10, 10), np.random.default_rng(0), nt=3),
                 tmp_path / "tr.csv")
    for args in (("--fix", "rotation=0"), ("--noise", "1e-3"), ("--bootstrap", "3")):
        r = invoke("compare", path, "--kink", "0.3", *args, ok=False)
        assert r.exit_code == 2 and "applies to --fit only" in r.stderr, r.stderr
    with pytest.raises(ss.errors.ParameterError, match="cannot fix 'spin'"):
        fit_points(Track(np.zeros(3), np.arange(3.0), np.zeros(3)).points(1.0),
                   fixed={"spin": 0.0})


def test_the_misfit_warning_fires_on_model_error_not_on_noise(tmp_path: Path) -> None:
    """Noise alone: the scatter is the noise, no warning. A smooth distortion of 0.02 L
    (model error, as a real string's) under the same noise: the one-line warning with the
    residual and the noise (the calibration's largest ratio on true data: 1.21, against
    MISFIT_RATIO = 3)."""
    track = tracked(*TRUTH, 1e-3, (30, 40), np.random.default_rng(8), nt=5)
    r = invoke("compare", write(track, tmp_path / "ok.csv"), "--fit", "--json")
    assert "warning" not in r.stderr and not strict_json(r.stdout)["fit"]["misfit"]
    s = track.arc_lengths(1.0)
    bent = Track(track.t, track.x + 0.02 * np.sin(3 * s), track.y)
    r = invoke("compare", write(bent, tmp_path / "bent.csv"), "--fit", "--json")
    fit = strict_json(r.stdout)["fit"]
    assert fit["misfit"] and fit["scatter"] > 3 * fit["noise"]
    line = [x for x in r.stderr.splitlines() if x.startswith("warning")]
    assert len(line) == 1 and line[0].startswith(
        "warning: the data does not follow a pseudosolution: residual "), r.stderr
    given = strict_json(invoke("compare", tmp_path / "bent.csv", "--fit", "--noise", "0.5",
                               "--json").stdout)["fit"]
    assert given["noise"] == 0.5 and given["noise_given"] and not given["misfit"]


@pytest.mark.slow  # the default suite under a minute (docs/testing.md)
def test_camera_coordinates_scale_and_flip(tmp_path: Path) -> None:
    """Pixels with y down: --scale 0.002 --flip-y, or --scale 500px --flip-y (L = 1 is 500
    px), give the fit of the data in L (to rounding: 1e-9 of the unit's conversion)."""
    track = tracked(*TRUTH, 1e-3, (20, 30), np.random.default_rng(9), nt=4)
    plain = strict_json(invoke("compare", write(track, tmp_path / "l.csv"), "--fit",
                               "--json").stdout)["fit"]
    px = write(track, tmp_path / "px.csv", x_of=500.0, y_of=-500.0)
    for scale in ("0.002", "500px"):
        got = strict_json(invoke("compare", px, "--fit", "--scale", scale, "--flip-y",
                                 "--json").stdout)["fit"]
        for name in ("kink", "time_offset", "rotation"):
            assert got[name] == pytest.approx(plain[name], abs=1e-9), (scale, name)
        np.testing.assert_allclose(got["translation"], plain["translation"], atol=1e-9)


def test_fixes_from_a_config_file(tmp_path: Path) -> None:
    """--config: ``fix`` a list of NAME=VALUE strings, ``noise`` and ``scale`` as typed."""
    path = write(tracked(*TRUTH, 0.0, (10, 10), np.random.default_rng(0), nt=3),
                 tmp_path / "tr.csv")
    (tmp_path / "c.toml").write_text('fix = ["rotation=0.7", "translation=0.3,-0.2"]\n'
                                     'noise = 0.002\nscale = "1"\n')
    got = strict_json(invoke("compare", path, "--fit", "--config", tmp_path / "c.toml",
                             "--json").stdout)["fit"]
    assert got["fixed"] == ["rotation", "translation_x", "translation_y"]
    assert got["noise"] == 0.002 and got["rotation"] == 0.7
    (tmp_path / "c.toml").write_text('fix = "rotation=0.7"\n')
    r = invoke("compare", path, "--fit", "--config", tmp_path / "c.toml", ok=False)
    assert r.exit_code == 2 and "must be a list of strings" in r.stderr, r.stderr


@pytest.mark.slow  # 24 fits: about 20 s
def test_the_calibrations_pulls_are_honest() -> None:
    """studies.fit_calibration's table (docs/compare.md): over 24 seeds of tracked data
    (noise 1e-3 to 5e-3 L, 20-60 random points a frame) the RMS of each parameter's pull.
    The window is derived: for 24 standard normal pulls, P(RMS < 0.5) = P(chi2_24 < 6)
    and P(RMS > 1.6) = P(chi2_24 > 61) are each below 1e-4 (measured 1.09-1.23). The
    misfit verdict's input on true data stays below MISFIT_RATIO / 2 (measured 1.21)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from stringsplice.fit import MISFIT_RATIO
    from studies.fit_calibration import calibrate

    z, est, ratio = calibrate(known=False)
    rms = np.sqrt(np.mean(np.square(z), axis=0))
    assert np.all((rms > 0.5) & (rms < 1.6)), rms
    assert np.max(ratio) < MISFIT_RATIO / 2, ratio


def test_a_grid_in_pixels_is_scaled_with_its_arc_lengths(tmp_path: Path) -> None:
    """An HDF5 grid whose x, y and s are in pixels (y down): --scale 0.01 --flip-y gives
    the comparison of the grid in L (to rounding)."""
    import h5py

    ps = ss.Pseudosolution.from_kink(0.3)
    t, s = np.linspace(-0.6, 0.6, 5) * ps.half_window, np.linspace(0, 1, 21)
    f = ps.fields(s, t, ("x", "y")).values
    with h5py.File(tmp_path / "px.h5", "w") as h:
        h["t"], h["s"], h["x"], h["y"] = t, 100 * s, 100 * f["x"], -100 * f["y"]
    got = strict_json(invoke("compare", tmp_path / "px.h5", "--kink", "0.3", "--scale",
                             "0.01", "--flip-y", "--json").stdout)
    within(got["max_deviation"], 1e-12, why="the pseudosolution itself, scaled by 100 and "
           "back: rounding")


def test_the_towed_end_warning_on_tracked_data_counts_the_distance_across() -> None:
    """Tracked points need not reach s = L: the towed-end check takes each frame's last
    point's distance from the curve at its projected s (main compared it with X_ps(L):
    0.019 L for random points short of the end, a false warning). A camera rotated by
    0.05 rad moves the far end across the curve by about 0.05 L x its distance from the
    rotation's centre: caught (measured 0.051 L), the unrotated 9.6e-5 L (the noise)."""
    from stringsplice.fit import TOWED_END_TOLERANCE, towed_end_distance

    ps = ss.Pseudosolution.from_kink(0.3)
    for theta, warns in ((0.0, False), (0.05, True)):
        track = tracked(0.3, 0.0, theta, (0.0, 0.0), 1e-4, (30, 50),
                        np.random.default_rng(4))
        rms = float(np.sqrt(np.mean(towed_end_distance(compare_track(
            ps, track.points(1.0))) ** 2)))
        assert (rms > TOWED_END_TOLERANCE) is warns, (theta, rms)


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_the_bootstrap_over_frames(tmp_path: Path) -> None:
    """--bootstrap N: N refits of the frames drawn with replacement, None for a fixed
    parameter; the same seed, the same spreads; one frame cannot be resampled (the spreads'
    size: the slow test below)."""
    from stringsplice.fit import bootstrap

    track = tracked(*TRUTH, 2e-3, (15, 20), np.random.default_rng(6), nt=4)
    points = track.points(1.0)
    fixed = {"rotation": TRUTH[2]}
    fit = fit_points(points, fixed=fixed)
    b = bootstrap(points, fit, 3, fixed=fixed)
    assert b.n == b.tried == 3 and b.spread[2] is None
    stated = [fit.kink_uncertainty, fit.time_offset_uncertainty, None,
              *fit.translation_uncertainty]
    assert all((v is None) == (e is None) for v, e in zip(b.spread, stated, strict=True))
    assert bootstrap(points, fit, 3, fixed=fixed) == b
    assert set(b.as_dict()) == {"n", "tried", "kink", "time_offset", "rotation",
                                "translation_x", "translation_y"}
    first = track.frames()[0]
    with pytest.raises(ss.errors.DataError, match="2 frames or more"):
        bootstrap(Track(track.t[first], track.x[first], track.y[first]).points(1.0), fit, 3)
    got = strict_json(invoke("compare", write(track, tmp_path / "tr.csv"), "--fit",
                             "--bootstrap", "2", "--json").stdout)["fit"]["bootstrap"]
    assert got["n"] == 2


@pytest.mark.slow  # 20 refits: about 2 s
def test_the_bootstraps_spread_is_the_stated_uncertainty_on_a_pseudosolution() -> None:
    """Where the stated uncertainties are honest (noise only, the calibration), 20 draws of
    9 frames give each parameter's spread within a factor 20 of them (measured 0.98 to
    1.91 times; a chain's data, with model error correlated within frames: 3 times,
    docs/compare.md)."""
    from stringsplice.fit import bootstrap

    track = tracked(*TRUTH, 2e-3, (30, 40), np.random.default_rng(6))
    points = track.points(1.0)
    fit = fit_points(points)
    b = bootstrap(points, fit, 20)
    stated = [fit.kink_uncertainty, fit.time_offset_uncertainty, fit.rotation_uncertainty,
              *fit.translation_uncertainty]
    for v, e in zip(b.spread, stated, strict=True):
        assert v is not None and e is not None and e / 20 < v < 20 * e, (v, e)
