"""Any towed path (docs/towing.md): the chain against results derived outside this project.

* The hanging chain (top fixed, g = L = 1): mode k of lateral displacement
  a J0(j_{0,k} sqrt(s/L)) swings with period 4 pi / j_{0,k} (Rayleigh; e.g. Goldstein's
  Classical Mechanics, the hanging chain problem): 5.22548, 2.27648, 1.45213.
* A straight string towed along its own tangent at constant speed stays straight and
  tension-free (exact: the rigid translation satisfies every equation with T = 0).
* Uniform gravity is the chain without it towed in the freely falling frame (equivalence).
* The pseudosolution's towed end, sampled into a CSV path, with its start as a shape file,
  reproduces simulate --kink 0 (the files compared with h5py alone).
* Energy: tow work = kinetic + potential energy change, to RATTLE's second order.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from bounds import between, close, dop853_energy_bound, shake, shake_tol, within
from cli_support import invoke

from stringsplice.chain import Chain
from stringsplice.errors import DataError, ParameterError
from stringsplice.integrators import DOP853, Rattle, run_chain
from stringsplice.shapes import HangingMode, StraightShape, builtin_shape, sampled
from stringsplice.tow import MIN_POINTS, PathTow, towed_run

#: 4 pi / j_{0,k}, k = 1, 2, 3 (j_{0,k} from Abramowitz & Stegun, table 9.5)
PERIODS = {1: 4 * math.pi / 2.404825557695773, 2: 4 * math.pi / 5.520078110286311,
           3: 4 * math.pi / 8.653727912911013}


def _csv(path: Path, **cols: np.ndarray) -> Path:
    np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",",
               header=",".join(cols), comments="")
    return path


def _fixed(t1: float, m: int = MIN_POINTS) -> PathTow:
    t = np.linspace(0.0, t1, m)
    return PathTow(t, 0 * t, 0 * t)


def period(x: np.ndarray, t: np.ndarray) -> float:
    """Twice the mean spacing of the zero crossings of x(t), linearly interpolated."""
    i = np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    assert tc.size >= 3
    return 2 * float(np.mean(np.diff(tc)))


def test_the_periods_are_the_bessel_zeros() -> None:
    # the shapes' j_{0,k} (scipy) against the tabulated zeros, and J0 vanishing there
    for k, p in PERIODS.items():
        assert HangingMode(k, 0.01).period(1.0, 1.0) == pytest.approx(p, rel=1e-14)
    # the quoted values' rounding: half a unit in their last place
    for k, quoted in ((1, 5.22548), (2, 2.27648), (3, 1.45213)):
        close(PERIODS[k], quoted, atol=5e-6, why="the quoted digits")


def test_the_hanging_chain_swings_in_its_first_mode_from_the_command_line(
        tmp_path: Path) -> None:
    """simulate --tow (a fixed point) --shape hanging:1:0.01 --gravity 1 at N = 200: the
    free end's period within 0.5% of 5.22548 (measured 1.2e-5 relative)."""
    t = np.linspace(0.0, 8.0, 9)
    top = _csv(tmp_path / "top.csv", t=t, x=0 * t, y=0 * t)
    out = tmp_path / "hang.h5"
    res = invoke("simulate", "--tow", top, "--shape", "hanging:1:0.01", "--gravity", "1",
                 "--n", "200", "--frames", "401", "--json", "-o", out)
    summary = json.loads(res.stdout)
    assert summary["gravity"] == 1.0 and summary["compression"] is False
    with h5py.File(out) as f:
        assert f.attrs["kind"] == "tow"
        p = period(f["frames/x_free"][()], f["frames/t"][()])
    assert p == pytest.approx(PERIODS[1], rel=5e-3)
    close(p, PERIODS[1], rtol=2e-4, observed=1.2e-5, why="the first mode's period at N = 200")


@pytest.mark.numeric
@pytest.mark.parametrize("k", [2, pytest.param(3, marks=pytest.mark.slow)])  # 0.5 s each
def test_the_second_and_third_modes(k: int) -> None:
    """N = 200, amplitude scaled so every mode has the same largest slope (a j^2 / 4 =
    0.0145): periods within 0.5% (measured 4.6e-5 and 6.0e-5; docs/towing.md's table
    has the convergence in N)."""
    a = 0.01 * (2.404825557695773 / (2.404825557695773, 5.520078110286311,
                                     8.653727912911013)[k - 1]) ** 2
    chain = Chain(200, gravity=1.0)
    T = 2.2 * PERIODS[k]
    x, y, vx, vy = HangingMode(k, a).nodes(chain.s, 1.0, np.zeros(2))
    x = shake(x)
    times = np.linspace(0.0, T, 1001)
    r = towed_run(chain, _fixed(T), x, y, vx, vy, 0.0, T, times=times)
    assert period(r.run.x[:, 0], times) == pytest.approx(PERIODS[k], rel=5e-3)


@pytest.mark.numeric
def test_the_period_converges_in_n() -> None:
    """Mode 1: the error shrinks as N grows (N = 25: 4e-4; N = 100: 3e-5)."""
    errs = []
    for n in (25, 100):
        chain = Chain(n, gravity=1.0)
        T = 1.6 * PERIODS[1]
        x, y, vx, vy = HangingMode(1, 0.01).nodes(chain.s, 1.0, np.zeros(2))
        x = shake(x)
        times = np.linspace(0.0, T, 801)
        r = towed_run(chain, _fixed(T), x, y, vx, vy, 0.0, T, times=times)
        errs.append(abs(period(r.run.x[:, 0], times) / PERIODS[1] - 1))
    within(errs[1] / errs[0], 1 / 4, why="second order: 1/16 from N = 25 to 100")


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_a_string_towed_along_its_tangent_stays_straight_and_slack(integrator: str) -> None:
    theta, v = 0.7, 1.3
    t = np.linspace(0.0, 2.0, 9)
    e = np.array([math.cos(theta), math.sin(theta)])
    tow = PathTow(t, v * t * e[0], v * t * e[1])
    chain = Chain(50)
    x, y, vx, vy = StraightShape(theta).nodes(chain.s, 1.0, np.zeros(2))
    x, y = shake(x), shake(y)
    r = towed_run(chain, tow, x, y, vx, vy, 0.0, 2.0, times=np.linspace(0, 2, 11),
                  integrator=integrator).run
    assert np.max(np.abs(r.tension)) < 1e-10
    back = 1.0 - chain.s
    for i, ti in enumerate(r.t):
        np.testing.assert_allclose(r.x[i], v * ti * e[0] - back * e[0], atol=1e-12)
        np.testing.assert_allclose(r.y[i], v * ti * e[1] - back * e[1], atol=1e-12)
    np.testing.assert_allclose(r.vx[-1], v * e[0], atol=1e-12)


@pytest.mark.numeric
def test_gravity_is_the_falling_frame() -> None:
    """RATTLE with g and a fixed top against RATTLE without g, towed up at +g t^2/2 (the
    freely falling frame), shifted back: the same steps, positions to rounding."""
    g, T = 1.0, 3.0
    t = np.linspace(0.0, T, 61)
    chain_g, chain_0 = Chain(60, gravity=g), Chain(60)
    x, y, vx, vy = HangingMode(1, 0.05).nodes(chain_g.s, 1.0, np.zeros(2))
    x = shake(x)
    times = np.linspace(0.0, T, 7)
    lab = towed_run(chain_g, PathTow(t, 0 * t, 0 * t), x, y, vx, vy, 0.0, T, times=times).run
    up = PathTow(t, 0 * t, 0.5 * g * t * t, 0 * t, g * t, 0 * t, g + 0 * t)
    fall = towed_run(chain_0, up, x, y, vx, vy, 0.0, T, times=times).run
    np.testing.assert_allclose(lab.x, fall.x, atol=1e-10)
    np.testing.assert_allclose(lab.y, fall.y - 0.5 * g * times[:, None] ** 2, atol=1e-10)
    np.testing.assert_allclose(lab.tension, fall.tension, atol=1e-8)
    assert lab.nsteps == fall.nsteps


@pytest.mark.numeric
def test_both_integrators_agree_under_gravity() -> None:
    """The hanging chain's third mode at N = 30 for one period: DOP853 (1e-10) and RATTLE
    agree to RATTLE's second-order error (measured 2.1e-6 of L)."""
    chain = Chain(30, gravity=1.0)
    T = PERIODS[3]
    x, y, vx, vy = HangingMode(3, 0.002).nodes(chain.s, 1.0, np.zeros(2))
    x, tol = shake(x), shake_tol(1e-10)
    times = np.linspace(0.0, T, 5)
    runs = [towed_run(chain, _fixed(T), x, y, vx, vy, 0.0, T, times=times, **kw).run
            for kw in ({}, {"integrator": DOP853(tol, tol)})]
    gap = np.hypot(runs[0].x - runs[1].x, runs[0].y - runs[1].y)
    within(gap, 1e-4, observed=2.1e-6, why="RATTLE's O(dt^2) against DOP853 at 1e-10")
    assert float(np.max(np.abs(runs[0].x[:, 0]))) > 1e-3  # it did swing: a = 0.002 at s = 0


def _wand(t1: float = 2.0) -> PathTow:
    t = np.linspace(0.0, t1, 201)
    return PathTow(t, 0.3 * np.sin(3 * t), 0.2 * (1 - np.cos(3 * t)))


@pytest.mark.numeric
@pytest.mark.parametrize("tol", [1e-8, pytest.param(1e-10, marks=pytest.mark.slow)])
def test_the_energy_balance_with_gravity_is_second_order(tol: float) -> None:
    """A wand circling under gravity, the string hanging from it at 0.5 rad from the
    vertical: |KE + PE - (KE + PE)(t0) - W| shrinks about 4x when RATTLE's steps halve
    (courant 0.4 -> 0.2 and max_turn 0.1 -> 0.05: both limits bind), and DOP853 keeps it
    within what its tolerance allows over its steps (tests/bounds.py, dop853_energy_bound:
    1.7e-6 at 1e-10, where it is 1.5e-7; 1e-10 takes 3.6 s, so the slow stage runs it)."""
    chain = Chain(40, gravity=1.0)
    x, y, vx, vy = StraightShape(math.pi / 2 + 0.5).nodes(chain.s, 1.0, np.zeros(2))
    theta0, omega0, _ = chain.project(x, y, vx, vy)
    theta0 = shake(theta0)
    res = []
    for c in (0.4, 0.2):
        r = run_chain(chain, _wand(), theta0, omega0, 0.0, 2.0,
                      integrator=Rattle(courant=c, max_turn=c / 4))
        res.append(float(np.max(np.abs(r.energy_residual))))
        assert r.potential is not None and np.ptp(r.potential) > 0.1
    between(res[0] / res[1], 3.0, 5.0, why="second order: 4x per halved step")
    tol = shake_tol(tol)
    r = run_chain(chain, _wand(), theta0, omega0, 0.0, 2.0, integrator=DOP853(tol, tol))
    within(r.energy_residual, dop853_energy_bound(r), why="DOP853's error control, summed "
           "over its steps")


def test_a_sampled_pseudosolution_tow_reproduces_simulate(tmp_path: Path) -> None:
    """The pseudosolution's towed end sampled at 201 instants into a CSV (positions only),
    its start at the nodes into a shape CSV: simulate --kink 0 --tow --shape against
    simulate --kink 0, the deviation at t = 0 within 2e-3 (measured 1.4e-10; 5.2e-6 while
    the start moved every node by the spline's velocity error at t0), and the two
    files' chains compared with h5py alone."""
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    ps = Pseudosolution.from_kink(0.0)
    t0, t1 = default_window(ps)
    ts = np.linspace(t0, t1, 201)
    a = np.array([PseudosolutionTow(ps)(v) for v in ts])
    path = _csv(tmp_path / "tow.csv", t=ts, x=a[:, 0, 0], y=a[:, 0, 1])
    s = Chain(400).s
    f0 = start_data(ps, s, t0)
    shape = _csv(tmp_path / "shape.csv", s=s, x=f0["x"], y=f0["y"], vx=f0["vx"], vy=f0["vy"])
    invoke("simulate", "--kink", "0", "-o", tmp_path / "ref.h5")
    res = invoke("simulate", "--kink", "0", "--tow", path, "--shape", shape, "--json", "-o",
                 tmp_path / "p.h5")
    summary = json.loads(res.stdout)
    assert (summary["tow"], summary["shape"], summary["gravity"]) == (str(path), str(shape),
                                                                     0.0)
    with h5py.File(tmp_path / "ref.h5") as f, h5py.File(tmp_path / "p.h5") as g:
        assert g.attrs["kind"] == "simulate" and g.attrs["tow"] == str(path)
        assert "tow" not in f.attrs
        t = f["frames/t"][()]
        i = int(np.flatnonzero(t == 0.0)[0])
        assert abs(g["frames/deviation"][i] - f["frames/deviation"][i]) < 2e-3
        gap = np.hypot(g["nodes/x"][i] - f["nodes/x"][i], g["nodes/y"][i] - f["nodes/y"][i])
        assert float(np.max(gap)) < 2e-3  # measured 6.8e-9 (7.6e-6 before issue 25)
        # outside the project: at t = 0 the kink-0 pseudosolution is its bulk alone, the
        # line X(s, 0) = s (2 cos 0 - cos 0, 2 sin 0 + sin 0) = (s, 0)
        s_, x, y = g["nodes/s"][()], g["nodes/x"][i], g["nodes/y"][i]
        assert float(np.max(np.hypot(x - s_, y))) == pytest.approx(
            float(f["frames/deviation"][i]), abs=2e-3)


def test_a_path_with_derivatives_is_interpolated_to_them() -> None:
    t = np.linspace(0.0, 2.0, 41)
    tow = PathTow(t, np.sin(t), np.cos(t), np.cos(t), -np.sin(t), -np.sin(t), -np.cos(t))
    for v in (0.0, 0.33, 1.234, 2.0):
        np.testing.assert_allclose(tow(v), [[math.sin(v), math.cos(v)],
                                            [math.cos(v), -math.sin(v)],
                                            [-math.sin(v), -math.cos(v)]], atol=1e-5)
    big = repr(PathTow(np.linspace(0, 1, 10**4), np.zeros(10**4), np.zeros(10**4)))
    assert len(big) < 600 and "shape=(10000,)" in big  # arrays summarised
    plain = PathTow(t, np.sin(t), np.cos(t))  # the not-a-knot spline: a within 1e-3
    np.testing.assert_allclose(plain(1.234)[2], [-math.sin(1.234), -math.cos(1.234)],
                               atol=1e-3)


@pytest.mark.parametrize(("t", "x", "why"), [
    (np.linspace(0, 1, 5), None, "fewer than 8"),
    (np.array([0, 1, 2, 3, 2.5, 5, 6, 7.0]), None, "increase strictly"),
    (np.linspace(0, 1, 9), np.array([0, 1, np.nan, 0, 0, 0, 0, 0, 0.0]), "NaN"),
    (np.linspace(0, 1, 9), np.arange(8.0), "has 8 values"),
    (np.linspace(0, 1, 17), np.where(np.arange(17) == 8, 0.3, 0.0), "too rough"),
])
def test_bad_paths_are_refused(t: np.ndarray, x: np.ndarray | None, why: str) -> None:
    x = 0 * t if x is None else x
    with pytest.raises(DataError, match=why):
        PathTow(t, x, 0 * t)


def test_bad_shapes_are_refused() -> None:
    s = np.linspace(0, 1, 11)
    with pytest.raises(DataError, match="the wrong length"):
        sampled(s, 2 * s, 0 * s).check_length(1.0)
    with pytest.raises(DataError, match="fewer than 2"):
        sampled([0.0], [0.0], [0.0])
    with pytest.raises(DataError, match="is 0.5 from where the tow is"):
        sampled(s, s, 0 * s).nodes(s, 1.0, np.array([1.5, 0.0]))
    for text in ("circle", "straight", "hanging:1.5:0.01", "hanging:1:1"):
        with pytest.raises(ParameterError):
            builtin_shape(text)


def _refused(*args: object) -> str:
    res = invoke("simulate", *args, ok=False)
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 + ("Usage:" in res.stderr) * 2 + ("Try" in res.stderr), lines
    return lines[-1]


def test_the_command_line_refuses_bad_paths_and_shapes_in_one_line(tmp_path: Path) -> None:
    t = np.linspace(0.0, 2.0, 9)
    good = _csv(tmp_path / "good.csv", t=t, x=0 * t, y=0 * t)
    few = _csv(tmp_path / "few.csv", t=t[:4], x=0 * t[:4], y=0 * t[:4])
    back = _csv(tmp_path / "back.csv", t=t[::-1], x=0 * t, y=0 * t)
    nan = _csv(tmp_path / "nan.csv", t=t, x=np.where(t == 1.0, np.nan, 0.0), y=0 * t)
    s = np.linspace(0, 1, 11)
    long = _csv(tmp_path / "long.csv", s=s, x=0 * s, y=2 * s - 2)
    hang = ("--shape", "hanging", "--gravity", "1")
    assert "covers t in [0, 2]" in _refused("--tow", good, *hang, "--t1", "3")
    assert "fewer than 8" in _refused("--tow", few, *hang)
    assert "increase strictly" in _refused("--tow", back, *hang)
    assert "NaN" in _refused("--tow", nan, *hang)
    assert "the wrong length" in _refused("--tow", good, "--shape", long)
    assert "not a file or one of" in _refused("--tow", good, "--shape", "loop")
    assert "does not exist" in _refused("--tow", tmp_path / "none.csv", *hang)
    assert "needs --kink" in _refused("--tow", good, *hang, "--times", "0,0.5")
    assert "give '--shape'" in _refused("--tow", good)
    assert "not a finite number >= 0" in _refused("--tow", good, "--shape", "hanging",
                                                  "--gravity", "-1")


@pytest.mark.slow  # draws, a GIF
def test_a_scene_is_one_config_file_and_its_file_plots_and_compares(tmp_path: Path) -> None:
    """A config names the tow (relative to itself), the shape and gravity; the tow file
    reads back as the run, plots (figure and GIF), and compare holds its nodes against a
    kink."""
    from stringsplice.io import read

    t = np.linspace(-1.0, 1.0, 41)
    _csv(tmp_path / "wand.csv", t=t, x=0.1 * np.sin(2 * t), y=0.1 * np.cos(2 * t))
    cfg = tmp_path / "scene.toml"
    cfg.write_text('tow = "wand.csv"\nshape = "hanging"\ngravity = 1\nn = 40\nframes = 11\n')
    out = tmp_path / "w.h5"
    summary = json.loads(invoke("simulate", "--config", cfg, "--json", "-o", out).stdout)
    assert summary["tow"] == str(tmp_path / "wand.csv") and summary["n"] == 40
    c = read(out)
    assert c.kind == "tow" and c.attrs["gravity"] == 1.0
    np.testing.assert_allclose(c.groups["frames"]["x_tow"], 0.1 * np.sin(2 * c.groups[
        "frames"]["t"]), atol=1e-4)
    res = c.groups["frames"]["energy_residual"]
    assert float(np.max(np.abs(res))) == pytest.approx(summary["max_energy_residual"])
    invoke("plot", out, "-o", tmp_path, "--animate")
    assert (tmp_path / "w-towed.png").stat().st_size > 0
    assert (tmp_path / "w-motion.gif").stat().st_size > 0
    cmp = json.loads(invoke("compare", out, "--kink", "0", "--json").stdout)
    assert cmp["max_deviation"] > 0.1  # a wand is not the pseudosolution's tow
    nodes = json.loads(invoke("compare", out, "--group", "nodes", "--kink", "0",
                              "--json").stdout)
    assert nodes["max_deviation"] == cmp["max_deviation"]  # the same chain, read either way


def test_paths_and_shapes_read_from_hdf5_and_netcdf_as_from_csv(tmp_path: Path) -> None:
    """The same columns in CSV, in HDF5 (root or a group) and in netCDF (xarray) give the
    same path; a FIFO is refused before it is opened, in one line."""
    import os

    import xarray as xr

    from stringsplice.io.paths import read_shape, read_tow

    t = np.linspace(0.0, 1.0, 11)
    x, y = 0.1 * np.sin(t), 0.05 * t**2
    csv_tow = read_tow(_csv(tmp_path / "p.csv", t=t, x=x, y=y))
    with h5py.File(tmp_path / "p.h5", "w") as f:
        g = f.create_group("wand")
        for k, v in (("t", t), ("x", x), ("y", y)):
            f[k] = v
            g[k] = v
    xr.Dataset({"x": ("t", x), "y": ("t", y)}, coords={"t": t}).to_netcdf(
        tmp_path / "p.nc", engine="h5netcdf")
    for tow in (read_tow(tmp_path / "p.h5"), read_tow(tmp_path / "p.h5", group="wand"),
                read_tow(tmp_path / "p.nc")):
        for v in (0.0, 0.37, 1.0):
            np.testing.assert_array_equal(tow(v), csv_tow(v))
    s = np.linspace(0.0, 1.0, 5)
    shape = read_shape(_csv(tmp_path / "s.csv", s=s, x=0 * s, y=s - 1))
    shape.check_length(1.0)
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.csv")
        assert "is a FIFO" in _refused("--tow", tmp_path / "fifo.csv", "--shape", "hanging")
