"""A towed chain's start, its energy balance and its tensions made of rounding (issue 25).

* The start is the shape's own velocities made consistent with the links and with the tow's
  velocity at t0 by the impulse of least kinetic energy (Kelvin's theorem for an impulsive
  start of a constrained system). A straight chain jerked across itself: only the towed
  node moves (the end link turns, nothing else can move without stretching a link or
  costing more energy); jerked along itself: it moves as one (the rigid translation is the
  only motion with v_N given that keeps every link's length). Both exact, to rounding.
* ``projection_energy`` is KE(t0) - KE of the start's data over all N+1 nodes; for a tow
  at rest it is minus the energy the impulse dissipates (Pythagoras in the mass metric).
* The energy balance is measured against the energy the run exchanged, not against a
  kinetic energy the start may have put in; a chain that never moves balances to 0.
* A tension within its rounding is no compression; given tow derivatives must be those
  of the samples.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_support import invoke, strict_json

from stringsplice.chain import Chain
from stringsplice.errors import DataError
from stringsplice.shapes import StraightShape
from stringsplice.tow import PathTow, towed_run

EPS = float(np.finfo(np.float64).eps)
#: A node "at rest" after the start moves by rounding only: the rebuild v_j = v_N -
#: h omega n of the end link rounds h (x/h) once (eps |v_N|) and cos(fl(pi/2)) = 6.1e-17
#: leaks 0.28 eps |v_N| into the other component; 2 eps |v_N| covers both.
REST = 2 * EPS


def _csv(path: Path, **cols: np.ndarray) -> Path:
    np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",",
               header=",".join(cols), comments="", fmt="%.17g")
    return path


def _loop(path: Path, a: float, w: float, t1: float, forward: float = 0.0,
          samples: int = 401, across: bool = True, exact: bool = False) -> Path:
    """x = forward t + a sin(w t), y = a (1 - cos(w t)) (swapped if not ``across``), with
    the exact vx, vy columns if ``exact``: at t = 0 the towed end moves at
    (forward + a w, 0) from rest at the origin."""
    t = np.linspace(0.0, t1, samples)
    x, y = forward * t + a * np.sin(w * t), a * (1 - np.cos(w * t))
    vx, vy = forward + a * w * np.cos(w * t), a * w * np.sin(w * t)
    if not across:
        x, y, vx, vy = y, x, vy, vx
    return _csv(path, t=t, x=x, y=y, **({"vx": vx, "vy": vy} if exact else {}))


def _start(h5: Path) -> tuple[np.ndarray, np.ndarray, float, dict[str, object]]:
    with h5py.File(h5) as f:
        return (f["nodes/vx"][0], f["nodes/vy"][0], float(f["frames/kinetic"][0]),
                dict(f.attrs))


def test_a_hanging_chain_jerked_sideways_keeps_all_but_its_towed_node_at_rest(
        tmp_path: Path) -> None:
    """Issue 25's scene: x = 0.3 sin 3t, y = 0.3 (1 - cos 3t) towing a hanging chain,
    gravity 1, N = 100, t in [0, 2]. Before, every node started at vx = 0.9 (KE0 = 0.405,
    projection_energy 0). With the path's exact vx, vy the tow moves at (0.9, 0) and every
    other node is at rest; from positions alone the spline's velocity at t0 has a part
    along the chain (-5.5e-7), which moves every node with it: v_j = (e . v_N) e."""
    m_tow = Chain(100).node_mass[-1]
    for exact in (False, True):  # the whole scene with the exact velocities, below
        path = _loop(tmp_path / f"side-{exact}.csv", 0.3, 3.0, 2.0, exact=exact)
        out = tmp_path / f"side-{exact}.h5"
        res = invoke("simulate", "--tow", path, "--shape", "hanging", "--gravity", "1",
                     "--n", "100", "--t0", "0", "--t1", "2" if exact else "0.1", "--json",
                     "-o", out)
        summary = strict_json(res.stdout)
        vx, vy, ke0, _ = _start(out)
        v_tow = PathTow(*np.loadtxt(path, delimiter=",", skiprows=1).T)(0.0)[1]
        if exact:  # 0.3 * 3 rounds to 0.9 - 1 ulp
            assert v_tow[0] == pytest.approx(0.9, rel=2 * EPS) and v_tow[1] == 0.0
        np.testing.assert_array_equal([vx[-1], vy[-1]], v_tow)  # the towed node: the tow's
        speed = float(np.hypot(*v_tow))
        # the hanging chain's e = (0, 1): the rest moves with the tow's vertical velocity
        assert float(np.max(np.hypot(vx[:-1], vy[:-1] - v_tow[1]))) <= REST * speed
        ke_want = 0.5 * m_tow * speed**2 + 0.5 * (1 - m_tow) * v_tow[1] ** 2
        assert ke0 == pytest.approx(ke_want, rel=1e-12)  # exact: 0.002025
        assert summary["projection_energy"] == pytest.approx(ke0, rel=1e-12)  # from rest
    with h5py.File(out) as f:
        ke, pe, w = (f[f"frames/{k}"][()] for k in ("kinetic", "potential", "work"))
        r = f["frames/energy_residual"][()]
    # the figure is over the energy exchanged, recomputed here from the file's frames
    exchanged = max(np.max(np.abs(w)), np.max(np.abs(ke - ke[0])), np.max(np.abs(pe - pe[0])))
    assert summary["energy_scale"] == pytest.approx(exchanged, rel=1e-12)
    assert summary["max_relative_energy_residual"] == pytest.approx(
        np.max(np.abs(r)) / exchanged, rel=1e-12)


def test_a_straight_chain_jerked_along_itself_moves_as_one(tmp_path: Path) -> None:
    """The chain along x (straight:0), its towed end jerked along x at 0.72: every node at
    (0.72, 0), KE0 = M 0.72^2 / 2, all given by the impulse (projection_energy = KE0;
    before, 0.0)."""
    path = _loop(tmp_path / "whip.csv", 0.3, 2.4, 0.5, exact=True)
    out = tmp_path / "whip.h5"
    res = invoke("simulate", "--tow", path, "--shape", "straight:0", "--n", "200", "--json",
                 "-o", out)
    vx, vy, ke0, _ = _start(out)
    assert (vx[-1], vy[-1]) == (0.72, 0.0)
    assert float(np.max(np.hypot(vx - 0.72, vy))) <= REST * 0.72
    assert ke0 == pytest.approx(0.5 * 0.72**2, rel=1e-12)  # M = mu L = 1
    assert strict_json(res.stdout)["projection_energy"] == pytest.approx(ke0, rel=1e-12)


def test_the_impulse_is_kelvins_least_energy_start() -> None:
    """Chain.start with the towed end's velocity given: across a straight chain only the
    end link turns (omega elsewhere exactly 0 for a chain along x), along it every link
    keeps still; for a tow at rest, projection_energy is minus the dissipated energy
    (KE(u) = KE(v) + KE(u - v), the projection being orthogonal in the mass metric), and
    the start is the nearest rigid-link motion: any other is farther from u."""
    chain = Chain(40)
    x, y, vx, vy = StraightShape(0.0).nodes(chain.s, 1.0, np.zeros(2))
    across = chain.start(x, y, vx, vy, v_end=[0.0, 0.9])
    assert np.all(across.omega[:-1] == 0.0)
    assert across.omega[-1] == pytest.approx(0.9 / chain.links[-1], rel=1e-15)
    assert float(np.max(np.abs(across.vy[:-1]))) <= REST * 0.9 and np.all(across.vx == 0.0)
    along = chain.start(x, y, vx, vy, v_end=[0.9, 0.0])
    assert np.all(along.omega == 0.0) and np.all(along.vx == 0.9)
    assert along.energy == pytest.approx(0.5 * 0.81, rel=1e-14) and along.kinetic_before == 0
    rng = np.random.default_rng(25)
    theta = np.cumsum(0.2 * rng.standard_normal(chain.n))
    x, y = chain.positions(theta, np.zeros(2))
    ux, uy = rng.standard_normal(chain.n + 1), rng.standard_normal(chain.n + 1)
    ux[-1] = uy[-1] = 0.0
    st = chain.start(x, y, ux, uy)
    assert st.energy < 0 and st.energy == pytest.approx(-st.dissipated, rel=1e-10)
    for _ in range(10):  # Kelvin: the start is the rigid-link motion nearest u
        wx, wy = chain.velocities(theta, st.omega + 0.01 * rng.standard_normal(chain.n),
                                  np.zeros(2))
        far = 0.5 * np.sum(chain.node_mass * ((wx - ux) ** 2 + (wy - uy) ** 2))
        assert far > st.dissipated


def test_a_shape_files_own_velocities_are_kept(tmp_path: Path) -> None:
    """A hanging shape file with vx = 1 on every node under a fixed tow: every node but the
    towed one keeps vx = 1 (moving across the links is consistent with them), KE0 =
    (M - m_N) / 2, and the impulse took m_N / 2 (the tow holds its node still:
    projection_energy < 0). Before, KE0 was 0. vy = 1 along the chain cannot be kept with
    the top fixed: the impulse takes it all."""
    t = np.linspace(0.0, 1.0, 9)
    top = _csv(tmp_path / "top.csv", t=t, x=0 * t, y=0 * t)
    s = np.linspace(0.0, 1.0, 101)
    m_tow = Chain(100).node_mass[-1]
    for col, ke_want, energy_want in (("vx", 0.5 * (1 - m_tow), -0.5 * m_tow),
                                      ("vy", 0.0, -0.5)):
        v = {"vx": 0 * s, "vy": 0 * s}
        v[col] = 1 + 0 * s
        shape = _csv(tmp_path / f"shape-{col}.csv", s=s, x=0 * s, y=s - 1, **v)
        out = tmp_path / f"{col}.h5"
        res = invoke("simulate", "--tow", top, "--shape", shape, "--gravity", "1", "--n",
                     "100", "--t1", "0.1", "--json", "-o", out)
        _, _, ke0, _ = _start(out)
        assert ke0 == pytest.approx(ke_want, abs=1e-14)
        assert strict_json(res.stdout)["projection_energy"] == pytest.approx(energy_want,
                                                                             rel=1e-12)


def test_the_wand_starts_hanging_at_rest_as_the_docs_say(tmp_path: Path) -> None:
    """docs/towing.md's wand (x = 0.2 t + 0.2 sin 4t, y = 0.2 (1 - cos 4t), N = 400, "the
    ribbon starts hanging at rest"; its path with the exact vx, vy, as studies.towing
    writes it): at t0 only the towed node moves, at (1, 0). Before, every node did
    (KE0 = 0.50)."""
    path = _loop(tmp_path / "wand.csv", 0.2, 4.0, 6.0, forward=0.2, samples=601, exact=True)
    out = tmp_path / "wand.h5"
    res = invoke("simulate", "--tow", path, "--shape", "hanging", "--gravity", "1",
                 "--n", "400", "--t1", "0.05", "--frames", "3", "--json", "-o", out)
    vx, vy, ke0, _ = _start(out)
    assert (vx[-1], vy[-1]) == (1.0, 0.0)
    assert float(np.max(np.hypot(vx[:-1], vy[:-1]))) <= REST
    assert ke0 == pytest.approx(0.5 * Chain(400).node_mass[-1] * vx[-1] ** 2, rel=1e-12)
    assert strict_json(res.stdout)["projection_energy"] == pytest.approx(ke0, rel=1e-12)


def test_a_motionless_chain_balances_to_zero_not_to_one(tmp_path: Path) -> None:
    """A hanging chain under a fixed tow never moves: its energy residual is rounding
    (9e-34) over an energy exchanged of rounding; measured against the energies' rounding
    (ENERGY_ROUNDING (N+1) eps |PE|) its figure is 1.7e-21, where it was 1.0."""
    t = np.linspace(0.0, 8.0, 9)
    top = _csv(tmp_path / "top.csv", t=t, x=0 * t, y=0 * t)
    res = invoke("simulate", "--tow", top, "--shape", "hanging", "--gravity", "1", "--n",
                 "100", "--json")
    summary = strict_json(res.stdout)
    assert summary["max_relative_energy_residual"] < 1e-12  # measured 1.7e-21
    assert summary["compression"] is False and "warning" not in res.stderr


def test_a_tow_over_a_tiny_span_reports_real_tensions(tmp_path: Path) -> None:
    """A fixed tow over 8e-12 tau: RATTLE's steps are 8e-14, where its multipliers are
    rounding (2 h w / dt^2: -5.9e9 before, and a compression warning). Its least tension
    is now the tension solve's at the frames: the hanging chain's free link, m_0 g = 0.005
    (the static tension, mu g s at s = h / 2), to rounding."""
    t = np.linspace(0.0, 8e-12, 9)
    tiny = _csv(tmp_path / "tiny.csv", t=t, x=0 * t, y=0 * t)
    res = invoke("simulate", "--tow", tiny, "--shape", "hanging", "--gravity", "1", "--n",
                 "100", "--json")
    summary = strict_json(res.stdout)
    assert summary["min_tension"] == pytest.approx(0.005, rel=1e-9)  # measured 1.1e-13
    assert summary["compression"] is False and "warning" not in res.stderr


def test_compression_is_beyond_the_tensions_rounding() -> None:
    """A slack chain's tensions are rounding (-6e-15 for a chain at rest, -2.3e-11 for one
    towed along its tangent by a path of 201 samples, whose spline acceleration is 1.9e-11
    of rounding): no compression. A chain pushed from its towed end at acceleration 1 is
    compressed by the mass ahead of each link, T_k = -(m_0 + ... + m_k): still flagged."""
    chain = Chain(50)
    t = np.linspace(0.0, 2.0, 201)
    times = np.linspace(0.0, 2.0, 11)
    x, y, vx, vy = StraightShape(0.0).nodes(chain.s, 1.0, np.zeros(2))
    rest = np.linspace(0.0, 2.0, 9)
    for tow in (PathTow(rest, 0 * rest, 0 * rest), PathTow(t, 1.3 * t, 0 * t)):
        run = towed_run(chain, tow, x, y, vx, vy, 0.0, 2.0, times=times).run
        assert abs(run.min_tension) < 1e-9 and not run.compression
        assert abs(run.min_tension) <= run.tension_rounding
    pushed = towed_run(chain, PathTow(t, -0.5 * t * t, 0 * t), x, y, vx, vy, 0.0, 2.0,
                       times=times).run
    ahead = np.cumsum(chain.node_mass[:-1])
    np.testing.assert_allclose(pushed.tension[-1], -ahead, rtol=1e-8)
    assert pushed.compression and pushed.tension_rounding < 1e-9


def test_given_tow_velocities_must_be_the_samples_derivatives(tmp_path: Path) -> None:
    """x fixed with vx = 100 (accepted before) is refused, in one line from the command
    line too; a circle's exact derivatives pass (the trapezoid's (w dt)^2 / 12 = 2e-4
    here, DERIVATIVE_TOL 0.1), and accelerations that are not the velocities' are
    refused as well."""
    t = np.linspace(0.0, 2.0, 41)
    PathTow(t, np.sin(t), np.cos(t), np.cos(t), -np.sin(t), -np.sin(t), -np.cos(t))
    with pytest.raises(DataError, match="vx, vy are not the derivatives"):
        PathTow(t, 0 * t, 0 * t, 100 + 0 * t, 0 * t)
    with pytest.raises(DataError, match="ax, ay are not the derivatives"):
        PathTow(t, np.sin(t), np.cos(t), np.cos(t), -np.sin(t), np.sin(t), np.cos(t))
    bad = _csv(tmp_path / "bad.csv", t=t, x=0 * t, y=0 * t, vx=100 + 0 * t, vy=0 * t)
    res = invoke("simulate", "--tow", bad, "--shape", "hanging", ok=False)
    assert res.exit_code == 2 and "not the derivatives" in res.stderr
    assert "Traceback" not in res.output


def test_a_tow_run_warns_of_its_energy_balance_and_names_the_jump(tmp_path: Path) -> None:
    """A whip jerked sideways cracks at t = 1.79 (N = 100). DOP853 at rtol = atol = 1e-2
    loses 5.6% of the energy exchanged there, 5.6% between two frames (measured): the tow
    run warns as simulate --kink does, naming the frames, which bracket the crack. At
    1e-8 it is 3e-4 (RATTLE, measured), below ENERGY_WARN = 1e-3: no warning."""
    path = _loop(tmp_path / "whip.csv", 0.3, 2.4, 2.0, across=False)
    args = ("simulate", "--tow", path, "--shape", "straight:0", "--n", "100", "--json")
    res = invoke(*args, "--integrator", "dop853", "--rtol", "1e-2", "--atol", "1e-2")
    summary = strict_json(res.stdout)
    assert summary["max_relative_energy_residual"] > 1e-2  # measured 0.0565
    (line,) = [ln for ln in res.stderr.splitlines() if "energy balance" in ln]
    t0, t1 = summary["max_energy_jump_t0"], summary["max_energy_jump_t1"]
    assert f"between the frames at t = {t0:.6g} and {t1:.6g}" in line
    assert t0 <= summary["max_tip_speed_t"] + 0.05 and t1 >= summary["max_tip_speed_t"] - 0.05
    quiet = invoke(*args)
    assert "energy balance" not in quiet.stderr
    assert json.loads(quiet.stdout)["max_relative_energy_residual"] < 1e-3
    assert math.isfinite(json.loads(quiet.stdout)["energy_scale"])
