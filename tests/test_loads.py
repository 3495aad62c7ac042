"""The loads of issue 30 (stringsplice.loads) against classical results: a free chain falling
broadside through linear and quadratic drag, falling along itself through tangential drag,
carried by a flow; a straight chain pulled along itself by a constant force; the hanging
chain with a tip mass (the Bessel J0/Y0 eigen-equation, and its pendulum limit); the energy
balance with drag; and the refusals."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import mpmath as mp
import numpy as np
import pytest
from bounds import between, close, within
from cli_support import invoke

from stringsplice.chain import Chain
from stringsplice.errors import ParameterError
from stringsplice.loads import FreeEnd
from stringsplice.model import evenly_spaced
from stringsplice.shapes import HangingMode, builtin_shape, tip_mode
from stringsplice.tow import simulate_towed


def _csv(path: Path, **cols: np.ndarray) -> Path:
    np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",",
               header=",".join(cols), comments="")
    return path


def _free(chain: Chain, shape: str, t1: float, frames: int, tow: FreeEnd | None = None):
    return simulate_towed(chain, tow or FreeEnd(), builtin_shape(shape), 0.0, t1,
                          evenly_spaced(0.0, t1, frames)).run


def test_a_chain_falling_broadside_through_linear_drag_from_the_command_line(
        tmp_path: Path) -> None:
    """The issue's command: every node's fall speed at t = 1 within 1e-3 of
    (mu g / CN)(1 - e^(-CN t / mu)) = (1/2)(1 - e^-2) (measured 2.3e-5: the predicted
    velocity's O(dt^2) at dt = 0.01, the frames' spacing)."""
    out = tmp_path / "fall.h5"
    res = invoke("simulate", "--tow", "none", "--shape", "straight:0", "--gravity", "1",
                 "--drag-normal", "2", "--drag-law", "linear", "--json", "-o", out)
    summary = json.loads(res.stdout)
    assert summary["tow"] == "none" and summary["drag_normal"] == 2.0
    assert summary["t1"] == 1.0 and summary["drag_law"] == "linear"
    with h5py.File(out) as f:
        assert f.attrs["drag_normal"] == 2.0
        vy = f["nodes/vy"][-1]
        t = f["nodes/t"][-1]
    assert t == 1.0
    close(-vy, 0.5 * (1 - math.exp(-2.0)), atol=1e-3, why="the issue's bound")


def test_linear_drag_is_second_order_in_the_step() -> None:
    """The drag is evaluated at the predicted new velocity (module loads), so halving the
    step (the frames' spacing) quarters the error: observed orders 2.03, 2.02."""
    exact = 0.5 * (1 - math.exp(-2.0))
    errors = []
    for frames in (11, 21, 41):
        run = _free(Chain(10, gravity=1.0, drag_normal=2.0), "straight:0", 1.0, frames)
        errors.append(abs(-float(run.vy[-1, 0]) - exact))
    for a, b in zip(errors, errors[1:], strict=False):
        between(math.log2(a / b), 1.8, 2.2, why="second order (RATTLE's)")


def test_quadratic_drag_reaches_the_terminal_speed() -> None:
    """Quadratic normal drag CN = 4: v(t) = v_T tanh(g t / v_T), v_T = sqrt(mu g / CN) =
    0.5, at t = 1 within 5e-4 (measured 2.7e-5) and at t = 8 (terminal to e^-32) within
    1e-10 (measured 1.0e-12)."""
    run = _free(Chain(10, gravity=1.0, drag_normal=4.0, drag_law="quadratic"),
                "straight:0", 8.0, 801)
    vt = math.sqrt(1.0 / 4.0)
    close(-run.vy[100], vt * math.tanh(1.0 / vt), atol=5e-4, why="tanh at t = 1")
    close(-run.vy[-1], vt, atol=1e-10, why="the terminal speed")


@pytest.mark.parametrize("cn", [1e3, 1e6])
def test_quadratic_drag_from_rest_limits_the_first_step(cn: float) -> None:
    """Quadratic drag's rate 2 C |w| / mu is zero at rest, so the step limit at the start
    saw none and the first step was the frames' whole spacing (CN = 1000, N = 10, 2
    frames: v(1) = +499, not -0.0316). A step is now redone, shortened by the excess,
    while its end's rate r times dt exceeds 2 courant (``rattle.RATE_BOUND``: the step is
    Heun's method for the drag, stable for r dt <= 2; CN = 1e6 needs a shortening of 2e-6,
    past 8 halvings). Falling broadside the chain moves as one body, and its terminal
    speed sqrt(mu g / CN) is the scheme's exact fixed point (zero acceleration there),
    approached with relaxation rate 2 sqrt(CN g / mu) >= 63 (e^-63 by t = 1), so v(1) is
    it to rounding: within 1e-12 (measured 1e-15, 9e-17) at every node; sideways, to
    rounding of the drag forces' scale sqrt(CN) (1e-13 sqrt(CN); measured 5.4e-12 at
    CN = 1e6)."""
    run = _free(Chain(10, gravity=1.0, drag_normal=cn, drag_law="quadratic"),
                "straight:0", 1.0, 2)
    close(-run.vy[-1], math.sqrt(1 / cn), atol=1e-12,
          why="the terminal speed, the scheme's fixed point")
    close(run.vx[-1], 0.0, atol=1e-13 * math.sqrt(cn), why="no sideways motion")


def test_the_energy_warning_advises_only_an_integrator_that_runs_the_scene() -> None:
    """The energy warning names --integrator dop853 only where DOP853 runs the chain: not
    with drag or a stretch (declared rattle-only), nor a free or pulled end."""
    from types import SimpleNamespace

    from stringsplice.cli.output import energy_line
    from stringsplice.options import runs_under

    bad = SimpleNamespace(relative=0.1, relative_jump=0.1, scale=1.0, jump_t0=0.0,
                          jump_t1=1.0)
    assert runs_under(Chain(10), "dop853") and runs_under(Chain(10, tip_mass=1.0), "dop853")
    for chain in (Chain(10, drag_normal=1.0), Chain(10, drag_tangent=0.1),
                  Chain(10, stretch=100.0)):
        assert not runs_under(chain, "dop853") and runs_under(chain, "rattle")
    assert "dop853" in str(energy_line(bad))
    line = str(energy_line(bad, dop853=False))
    assert "dop853" not in line and "--courant" in line


def test_tangential_drag_and_a_flow() -> None:
    """A chain hanging free falls along itself through tangential drag CT = 1:
    v = (mu g / CT)(1 - e^(-CT t/mu)); a chain at rest across a flow U = (0, 0.3) with
    normal drag CN = 3 (no gravity) is carried up to U: v = U (1 - e^(-CN t/mu)); both
    within 3e-4 at t = 1 (frames 0.01 apart; measured 1.5e-5 and 1.7e-5)."""
    run = _free(Chain(10, gravity=1.0, drag_tangent=1.0), "hanging", 1.0, 101)
    close(-run.vy[-1], 1 - math.exp(-1.0), atol=3e-4, why="tangential drag")
    close(run.vx[-1], 0.0, atol=1e-12, why="no sideways motion")
    run = _free(Chain(10, drag_normal=3.0, flow="0,0.3"), "straight:0", 1.0, 101)
    close(run.vy[-1], 0.3 * (1 - math.exp(-3.0)), atol=3e-4, why="carried by the flow")


@pytest.mark.parametrize("tip", [0.0, 0.5])
def test_a_straight_chain_pulled_along_itself(tip: float) -> None:
    """A constant F = 1 along a straight chain (and its tip mass M) moves it as one body:
    x_N(t) = F t^2 / (2 (mu L + M)), within 1e-6 at t = 1 (rigid translation: RATTLE is
    exact, measured 4.5e-14); the tension falls from F (1 - m_N / (mu L + M)) at the pulled
    node to the tip's m_0 a, and W = F x_N."""
    t = np.linspace(0.0, 1.0, 5)
    pull = FreeEnd(t, np.ones(5), np.zeros(5), source="pull")
    run = _free(Chain(50, tip_mass=tip), "straight:0", 1.0, 11, pull)
    a = 1.0 / (1.0 + tip)
    close(run.x[-1, -1], a / 2, atol=1e-6, why="the issue's bound")
    close(run.x[-1] - run.x[0], a / 2, atol=1e-6, why="every node moves with it")
    m = Chain(50, tip_mass=tip).node_mass
    close(run.tension[-1, [0, -1]], [m[0] * a, 1 - m[-1] * a], atol=1e-9,
          why="the tensions of a rigid body pulled at one end")
    close(run.work[-1], a / 2, atol=1e-9, why="F times the distance")


def test_pulled_from_the_command_line(tmp_path: Path) -> None:
    """``--pull`` with a constant F = 1 on straight:0 and --tip-mass 0.5: the towed node
    at t = 1 within 1e-6 of F t^2 / (2 (mu L + M)) = 1/3."""
    t = np.linspace(0.0, 1.0, 3)
    pull = _csv(tmp_path / "pull.csv", t=t, fx=1 + 0 * t, fy=0 * t)
    out = tmp_path / "pull.h5"
    res = invoke("simulate", "--pull", pull, "--shape", "straight:0", "--tip-mass", "0.5",
                 "--n", "40", "--frames", "11", "--json", "-o", out)
    summary = json.loads(res.stdout)
    assert summary["tow"] == f"pull {pull}" and summary["tip_mass"] == 0.5
    with h5py.File(out) as f:
        close(f["frames/x_tow"][-1], 1 / 3, atol=1e-6, why="the issue's bound")


def _mp_tip_root(tip: float, guess: float) -> mp.mpf:
    """The eigen-equation's root, written from the continuum alone (mpmath, 30 digits):
    y = a J0(u) + b Y0(u), u = 2 w sqrt(s + tip), y = 0 at s = 1, M y_tt = g M y_s at s = 0."""
    mp.mp.dps = 30
    tip_ = mp.mpf(tip)

    def det(w):
        u0, u1 = 2 * w * mp.sqrt(tip_), 2 * w * mp.sqrt(1 + tip_)
        row0 = (-mp.besselj(1, u0) + u0 / 2 * mp.besselj(0, u0),
                -mp.bessely(1, u0) + u0 / 2 * mp.bessely(0, u0))
        return row0[0] * mp.bessely(0, u1) - row0[1] * mp.besselj(0, u1)

    return mp.findroot(det, guess)


@pytest.mark.parametrize("tip, mode", [(0.1, 1), (1.0, 1), (10.0, 1), (1.0, 3), (100.0, 2),
                                       (100.0, 4)])
def test_the_tip_mass_modes_are_the_eigen_equation(tip: float, mode: int) -> None:
    """``shapes.tip_mode`` against mpmath's root to 1e-12, heavy tips' higher modes too
    (M = 100 mu L, mode 2: w = 31.526, beyond the old grid's 4 (k + 1); below the bound
    k pi sqrt(1 + tip) the grid now reaches past), and the mode's shape is the equation's:
    y = 0 at the top (to rounding), the mass's own equation M y_tt = T y_s at s = 0 (T = g M
    there: y_s = -w^2 y, with L = g = 1; to 1e-9 of the mode's largest slope, measured
    7.7e-11 at most), and (sigma y_s)_s = -w^2 y, sigma = s + tip, inside by central
    differences, h = 1e-4: to 1e-4 of the mode's amplitude (truncation h^2 k^4 / 12 < 1e-5,
    k = w / sqrt(tip) its wavenumber, plus rounding ~ 4 eps (1 + tip) / h^2 < 5e-5;
    measured 9e-6 at most)."""
    from scipy.special import j0, j1, y0, y1

    w, b = tip_mode(tip, mode)
    close(w, float(_mp_tip_root(tip, w)), rtol=1e-12, why="root finding")
    assert w < mode * math.pi * math.sqrt(1 + tip)  # the grid's bound
    shape = HangingMode(mode, 0.01, tip)
    scale = 0.01 * max(1.0, float(np.max(np.abs(j0(2 * w * np.sqrt(tip)) + b * y0(
        2 * w * np.sqrt(tip))))))
    close(shape.lateral(np.array([1.0]), 1.0), 0.0, atol=1e-12 * scale, why="rounding")
    h = 1e-4
    s = np.linspace(h, 1 - h, 101)

    def y(x: np.ndarray) -> np.ndarray:
        return shape.lateral(np.clip(x, 0.0, 1.0), 1.0)

    ys = (y(s + h) - y(s - h)) / (2 * h)
    lhs = ((s + h / 2 + tip) * (y(s + h) - y(s)) - (s - h / 2 + tip) * (y(s) - y(s - h))) / h**2
    amp = float(np.max(np.abs(y(s))))
    close(lhs / w**2, -y(s), atol=1e-4 * amp, why="the equation inside, O(h^2)")
    u0 = 2 * w * math.sqrt(tip)  # y_s(0) in closed form: dy/du du/ds, du/ds = 2 w^2 / u
    y_s0 = -(j1(u0) + b * y1(u0)) * 2 * w * w / u0 * 0.01 / (j0(u0) + b * y0(u0))
    close(y_s0 + w * w * 0.01, 0.0, atol=1e-9 * float(np.max(np.abs(ys))),
          why="the mass's equation at s = 0, to rounding of the mode's slope")
    close((y(np.array([h])) - y(np.array([0.0])))[0] / h, y_s0,
          atol=1e-3 * float(np.max(np.abs(ys))),
          why="the shape's slope at the mass, O(h): measured 1.5e-7 of it at most")


def test_the_tip_mass_limits() -> None:
    """M -> 0 is the J0 chain (w -> j01 / 2); M >> mu L the pendulum with the string's
    mass, w^2 = (g/L)(1 + eps/6 - 7 eps^2/90 + c3 eps^3 + ...), eps = mu L / M, c3 =
    0.04418 (mpmath's roots at eps = 1e-4, 1e-5, 40 digits): at eps = 1e-2 and 1e-3 within
    0.1 eps^3 (the next term's size, c3 < 0.1; measured 4.39e-8, 4.40e-11), and that
    remainder third order in eps (ratio 1000 (1 + (c4/c3) (1e-2 - 1e-3)), c4/c3 ~ -0.7
    from the same roots: 900 to 1100 asked; measured 996)."""
    close(tip_mode(1e-8, 1)[0], 2.404825557695773 / 2, rtol=1e-6, why="M -> 0: J0's root")
    rest = []
    for eps in (1e-2, 1e-3):
        w, _ = tip_mode(1 / eps, 1)
        rest.append(w * w - (1 + eps / 6 - 7 * eps * eps / 90))
        close(rest[-1], 0.0, atol=0.1 * eps**3, why="the pendulum's next term")
    between(rest[0] / rest[1], 900.0, 1100.0, why="the remainder third order in eps")


def test_the_hanging_chain_with_a_tip_mass_from_the_command_line(tmp_path: Path) -> None:
    """The issue's command (a fixed top, --tip-mass 1, N = 200): the free end's first
    period (twice the mean spacing of its zero crossings over two periods) within 1e-4
    relative of the eigen-equation's 2 pi / w (mpmath; measured 7.5e-6)."""
    t = np.arange(14.0)
    top = _csv(tmp_path / "fixed.csv", t=t, x=0 * t, y=0 * t)
    out = tmp_path / "tip.h5"
    invoke("simulate", "--tow", top, "--shape", "hanging:1:0.01", "--gravity", "1",
           "--tip-mass", "1", "--n", "200", "--frames", "601", "--t1", "12", "-o", out)
    with h5py.File(out) as f:
        x, tt = f["frames/x_free"][()], f["frames/t"][()]
        assert f.attrs["tip_mass"] == 1.0
    i = np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)
    tc = tt[i] - x[i] * (tt[i + 1] - tt[i]) / (x[i + 1] - x[i])
    assert tc.size >= 4
    exact = 2 * math.pi / float(_mp_tip_root(1.0, 1.05))
    close(2 * float(np.mean(np.diff(tc))), exact, rtol=1e-4, why="the issue's bound")


def test_drag_enters_the_energy_balance() -> None:
    """A hanging chain swinging under a fixed top through quadratic drag loses energy
    (W < 0: the drag's work) and the balance KE + PE - W stays a check: its residual below
    1e-3 of the energy exchanged (measured 3.8e-5 of 7.9e-3; W = -2.4e-3)."""
    chain = Chain(40, gravity=1.0, drag_normal=1.0, drag_tangent=0.2, drag_law="quadratic")
    t = np.linspace(0.0, 3.0, 8)
    from stringsplice.tow import PathTow

    tow = PathTow(t, 0 * t, 0 * t)
    run = simulate_towed(chain, tow, HangingMode(1, 0.2), 0.0, 3.0,
                         evenly_spaced(0.0, 3.0, 61)).run
    assert run.work[-1] < 0
    within(run.relative_energy_residual, 1e-3, why="the balance with drag",
           observed=3.8e-5)


def _wobbling_tow(t: float) -> np.ndarray:
    """A towed end that speeds up and slows down along its path (test_simulate's)."""
    return np.array([[0.3 * math.sin(3 * t) + 0.2 * t * t, 0.1 * math.cos(2 * t)],
                     [0.9 * math.cos(3 * t) + 0.4 * t, -0.2 * math.sin(2 * t)],
                     [-2.7 * math.sin(3 * t) + 0.4, -0.4 * math.cos(2 * t)]])


def test_a_moving_tow_through_quadratic_drag_keeps_a_second_order_balance() -> None:
    """A hanging chain (N = 20) dragged about by a wobbling tow through quadratic drag
    (CN = 1, CT = 0.3), the drag taking 0.85 of the 1.0 exchanged (its power's trapezoid
    over the frames): the balance KE + PE - W, W the tow's and the drag's work, falls 4x
    per halved step (max_step 0.004, 0.002, 0.001, each dividing the frames' 0.016
    spacing: measured 1.29e-4, 3.18e-5, 7.92e-6, orders 2.02, 2.01; 1.8 to 2.2 asked;
    with the drag at the step's start velocity instead of the predicted one, order 1.09)."""
    from stringsplice.integrators import run_chain
    from stringsplice.loads import drag_power

    chain = Chain(20, gravity=1.0, drag_normal=1.0, drag_tangent=0.3, drag_law="quadratic")
    theta0, res = np.full(20, -math.pi / 2), []
    for max_step in (0.004, 0.002, 0.001):
        run = run_chain(chain, _wobbling_tow, theta0, np.zeros(20), 0.0, 1.6,
                        max_step=max_step)
        res.append(run.relative_energy_residual)
    lost = float(np.trapezoid(drag_power(chain, run.x, run.y, run.vx, run.vy), run.t))
    assert lost < -0.5 * run.energy_balance.scale  # the drag is most of what is exchanged
    for a, b in zip(res, res[1:], strict=False):
        between(math.log2(a / b), 1.8, 2.2, why="second order with drag and a moving tow")
    within(res[0], 2e-3, why="the balance at max_step 0.004", observed=1.29e-4)


def test_refusals(tmp_path: Path) -> None:
    """A free end under DOP853, beside --kink, or --pull beside --tow; a negative tip mass,
    --end-mass full with a free or pulled end, and an unreadable flow: one line, exit 2."""
    r = invoke("simulate", "--tow", "none", "--shape", "hanging", "--integrator", "dop853",
               "--n", "10", ok=False)
    assert r.exit_code == 2 and "rattle" in r.output
    r = invoke("simulate", "--tow", "none", "--kink", "0", ok=False)
    assert r.exit_code == 2 and "pseudosolution" in r.output
    t = np.linspace(0.0, 1.0, 3)
    pull = _csv(tmp_path / "pull.csv", t=t, fx=t, fy=t)
    r = invoke("simulate", "--pull", pull, "--tow", pull, "--shape", "hanging", ok=False)
    assert r.exit_code == 2 and "give one of them" in r.output
    r = invoke("simulate", "--tow", "none", "--shape", "hanging", "--drag-normal", "1",
               "--integrator", "dop853", ok=False)
    assert r.exit_code == 2 and "rattle" in r.output
    r = invoke("simulate", "--tow", "none", "--shape", "hanging", "--tip-mass", "-1", ok=False)
    assert r.exit_code == 2
    for scene in (("--pull", pull), ("--tow", "none")):  # node N would weigh mu h
        r = invoke("simulate", *scene, "--shape", "straight:0", "--end-mass", "full",
                   "--n", "10", ok=False)
        assert r.exit_code == 2 and "end_mass='full'" in r.output
        assert "Traceback" not in r.output
    with pytest.raises(ParameterError, match="flow"):
        Chain(10, flow="1", drag_normal=1.0)
    with pytest.raises(ParameterError, match="act through the drag"):  # would be ignored
        Chain(10, drag_law="quadratic")
    with pytest.raises(ParameterError, match="act through the drag"):
        Chain(10, flow="1,0")
    with pytest.raises(ParameterError, match="tip_mass"):
        Chain(10, tip_mass=math.nan)


def _discrete_mode(chain: Chain) -> tuple[float, np.ndarray]:
    """The hanging chain's first mode, its own (linearized about hanging straight down, top
    fixed): m_j u_j'' = T_j (u_{j+1} - u_j)/h_j - T_{j-1} (u_j - u_{j-1})/h_{j-1}, T_k = g
    times the mass below link k; (omega, the mode at nodes 0..N-1, largest 1)."""
    from scipy.linalg import eigh_tridiagonal

    h, m = chain.links, chain.node_mass
    k = chain.gravity * np.cumsum(m)[:-1] / h
    r = 1 / np.sqrt(m[:-1])
    w2, v = eigh_tridiagonal((k + np.concatenate([[0.0], k[:-1]])) * r * r,
                             -k[:-1] * r[:-1] * r[1:], select="i", select_range=(0, 0))
    mode = v[:, 0] * r
    return math.sqrt(w2[0]), mode / mode[np.argmax(np.abs(mode))]


def test_a_density_weights_the_masses() -> None:
    """Node masses are mu(s)'s exact cell integrals: they sum to its integral (linear:1:3:
    2 mu L; power:2: mu L / 3), and a uniform linear:1:1 is the default chain's to
    rounding; a tip mass adds to node 0."""
    close(Chain(40, density="linear:1:3").node_mass.sum(), 2.0, rtol=1e-14, why="rounding")
    close(Chain(40, density="power:2").node_mass.sum(), 1 / 3, rtol=1e-14, why="rounding")
    close(Chain(40, density="linear:1:1").node_mass, Chain(40).node_mass, rtol=1e-13,
          why="rounding")
    m = Chain(40, density="power:2", tip_mass=0.5).node_mass
    close(m[0] - Chain(40, density="power:2").node_mass[0], 0.5, rtol=1e-14, why="rounding")
    with pytest.raises(ParameterError, match="density"):
        Chain(10, density="linear:0:0")
    with pytest.raises(ParameterError, match="density"):
        Chain(10, density="cubic:1")
    with pytest.raises(ParameterError, match="end_mass"):  # it would be ignored
        Chain(10, density="power:1", end_mass="full")


def test_the_non_uniform_hanging_chain_keeps_its_period() -> None:
    """mu(s) = mu s/L (``power:1``): mu y_tt = (T y_s)_s, T = g mu s^2/(2L), has
    y = s^(-1/2) J1(2 sqrt(lambda s)), lambda = 2 L omega^2 / g, so the first period is
    4 pi sqrt(2 L / g) / j_{1,1} (mpmath's zero). The discrete chain's own period
    converges to it at second order (observed 2.00), and RATTLE started at rest in the
    discrete mode keeps that period, at N = 100, to 3e-5 (measured 8.4e-7; linear:1:3
    2.3e-6)."""
    exact = 4 * math.pi * math.sqrt(2.0) / float(mp.besseljzero(1, 1))
    errs = [2 * math.pi / _discrete_mode(Chain(n, gravity=1.0, density="power:1"))[0]
            - exact for n in (100, 200, 400)]
    for a, b in zip(errs, errs[1:], strict=False):
        between(math.log2(a / b), 1.95, 2.05, why="second order in 1/N")
    for density in ("power:1", "linear:1:3"):
        chain = Chain(100, gravity=1.0, density=density)
        w, mode = _discrete_mode(chain)
        u = np.concatenate([0.01 * mode, [0.0]])
        du, h = np.diff(u), chain.links
        y = np.concatenate([-np.cumsum(np.sqrt(h * h - du * du)[::-1])[::-1], [0.0]])
        own = 2 * math.pi / w
        t = np.linspace(0.0, 2.2 * own + 1, 9)
        from stringsplice.shapes import sampled
        from stringsplice.tow import PathTow

        run = simulate_towed(chain, PathTow(t, 0 * t, 0 * t), sampled(chain.s, u, y), 0.0,
                             2.05 * own, evenly_spaced(0.0, 2.05 * own, 601)).run
        q = (run.x[:, :-1] * chain.node_mass[:-1] * mode).sum(axis=1)
        i = np.flatnonzero(np.sign(q[:-1]) * np.sign(q[1:]) < 0)
        tc = run.t[i] - q[i] * (run.t[i + 1] - run.t[i]) / (q[i + 1] - q[i])
        close(2 * float(np.mean(np.diff(tc))), own, rtol=3e-5,
              why="RATTLE keeps the discrete mode's period")


def test_a_density_from_the_command_line(tmp_path: Path) -> None:
    """``--density`` reaches the run and its file: a chain of mu(s) = mu (1 + 2 s/L)
    hanging at rest holds its weight, T at the top = g 2 mu L (less the top node's own
    weight), and the summary records the form."""
    t = np.arange(8.0)
    top = _csv(tmp_path / "fixed.csv", t=t, x=0 * t, y=0 * t)
    res = invoke("simulate", "--tow", top, "--shape", "hanging", "--gravity", "1", "--t1", "1",
                 "--density", "linear:1:3", "--n", "40", "--frames", "3", "--json",
                 "-o", tmp_path / "d.h5")
    assert json.loads(res.stdout)["density"] == "linear:1:3"
    m = Chain(40, density="linear:1:3").node_mass
    with h5py.File(tmp_path / "d.h5") as f:
        close(f["links/tension"][-1, -1], 2.0 - m[-1], rtol=1e-9, why="rounding")


def test_a_density_from_samples() -> None:
    """``table:`` (``--density PATH``'s form): node masses the exact cell integrals of the
    samples' piecewise-linear interpolant. Samples of linear:1:3 (at s = 0, 0.37, 1) are
    the closed form to rounding (its interpolant is exact): masses to 1e-15, the discrete
    first period to 1e-13; samples of power:2 every d = 0.02 are within the interpolant's
    error, |mu_lin - mu| <= d^2 max|mu''| / 8 = d^2 / 4, over each cell (measured 0.74 of
    it at most)."""
    from stringsplice.chain import density_table, table_integral

    s = np.array([0.0, 0.37, 1.0])
    table = Chain(40, gravity=1.0, density=density_table(s, 1 + 2 * s))
    form = Chain(40, gravity=1.0, density="linear:1:3")
    close(table.node_mass, form.node_mass, atol=1e-15, why="rounding")
    close(_discrete_mode(table)[0], _discrete_mode(form)[0], rtol=1e-13, why="rounding")
    close(table.line_density(table.s_link), form.line_density(form.s_link), atol=1e-15,
          why="rounding: the wave limit's density")
    d = 0.02
    s = np.linspace(0.0, 1.0, 51)
    chain, exact = Chain(30, density=density_table(s, s * s)), Chain(30, density="power:2")
    edges = np.concatenate([[0.0], 0.5 * (chain.s[:-1] + chain.s[1:]), [1.0]])
    worst = np.abs(chain.node_mass - exact.node_mass) / (d * d / 4 * np.diff(edges))
    assert np.max(worst) <= 1.0
    close(table_integral(s, s * s, np.array([0.5, 1.0])), [1 / 24, 1 / 3], atol=d * d / 4,
          why="the interpolant's integral")


def test_a_density_file_from_the_command_line(tmp_path: Path) -> None:
    """``--density PATH`` (CSV columns s,mu) runs as the ``table:`` of its rows: the
    hanging chain of linear:1:3's samples holds the closed form's tension at the top (to
    rounding), the JSON summary and the file record the table (the printed one its size),
    a config's file name is relative to the config; a file that does not cover [0, L], a
    negative density, a missing column or too many rows: one line, exit 2."""
    from stringsplice.chain import MAX_DENSITY_SAMPLES

    t = np.arange(8.0)
    top = _csv(tmp_path / "fixed.csv", t=t, x=0 * t, y=0 * t)
    s = np.array([0.0, 0.5, 1.0])
    path = _csv(tmp_path / "mu.csv", s=s, mu=1 + 2 * s)
    res = invoke("simulate", "--tow", top, "--shape", "hanging", "--gravity", "1", "--t1", "1",
                 "--density", path, "--n", "40", "--frames", "3", "--json",
                 "-o", tmp_path / "d.h5")
    assert json.loads(res.stdout)["density"] == "table:0.0,1.0;0.5,2.0;1.0,3.0"
    m = Chain(40, density="linear:1:3").node_mass
    with h5py.File(tmp_path / "d.h5") as f:
        close(f["links/tension"][-1, -1], 2.0 - m[-1], rtol=1e-12, why="rounding")
        assert f.attrs["density"] == "table:0.0,1.0;0.5,2.0;1.0,3.0"
    sub = tmp_path / "scene"  # a config's file name is relative to the config
    sub.mkdir()
    _csv(sub / "mu.csv", s=s, mu=1 + 2 * s)
    (sub / "scene.toml").write_text(f'tow = "{top}"\nshape = "hanging"\ndensity = "mu.csv"\n'
                                    'n = 10\nframes = 2\nt1 = 0.1\n')
    res = invoke("simulate", "--config", sub / "scene.toml", "--json")
    assert json.loads(res.stdout)["density"] == "table:0.0,1.0;0.5,2.0;1.0,3.0"
    fine = np.linspace(0.0, 1.0, 100)  # the printed table shows a long table by its size
    res = invoke("simulate", "--tow", top, "--shape", "hanging", "--t1", "0.1", "--n", "10",
                 "--density", _csv(tmp_path / "fine.csv", s=fine, mu=1 + fine), "--frames", "2")
    assert "table: 100 samples s,mu" in res.stdout and len(res.stdout) < 10_000
    many = np.linspace(0.0, 1.0, MAX_DENSITY_SAMPLES + 1)
    for name, cols, words in (("short", {"s": s * 0.9, "mu": s + 1}, "from 0 to 1"),
                              ("neg", {"s": s, "mu": s - 0.5}, "must be > 0"),
                              ("col", {"s": s, "m": s + 1}, "lacks mu"),
                              ("many", {"s": many, "mu": many + 1}, "")):
        r = invoke("simulate", "--tow", top, "--shape", "hanging", "--n", "10", "--density",
                   _csv(tmp_path / f"{name}.csv", **cols), ok=False)
        assert r.exit_code == 2 and words in r.output and "Traceback" not in r.output
        assert len(r.output.strip().splitlines()) == 1


def test_the_force_on_the_handle(tmp_path: Path) -> None:
    """The towed end's force on the handle, -T e at s = L, and its power T e . v_N: a
    chain hanging at rest pulls its fixed top down by its weight less the top node's
    (to 1e-12: the frames' tension solve), with no power; swung sideways from rest,
    x = 0.1 (1 - cos 2t), the handle's power integrated over the frames (trapezoid, 801
    frames) plus the towed node's own kinetic energy is the tow's work W to 1e-4 of W
    (the trapezoid's O(dt^2) and RATTLE's; measured 6.0e-6)."""
    t = np.linspace(0.0, 2.0, 9)
    chain = Chain(50, gravity=1.0)
    from stringsplice.loads import handle_series
    from stringsplice.tow import PathTow

    run = simulate_towed(chain, PathTow(t, 0 * t, 0 * t), builtin_shape("hanging"), 0.0, 2.0,
                         evenly_spaced(0.0, 2.0, 5)).run
    h = handle_series(chain, run.tension, run.theta, run.vx, run.vy, run.x, run.y)
    close(h["fy_handle"], -(1.0 - chain.node_mass[-1]), atol=1e-12, why="rounding")
    close(h["fx_handle"], 0.0, atol=1e-12, why="rounding")
    close(h["handle_power"], 0.0, atol=1e-12, why="rounding")
    assert "drag_power" not in h
    t = np.linspace(0.0, 2.0, 201)
    tow = PathTow(t, 0.1 * (1 - np.cos(2 * t)), 0 * t, 0.2 * np.sin(2 * t), 0 * t)
    run = simulate_towed(chain, tow, builtin_shape("hanging"), 0.0, 2.0,
                         evenly_spaced(0.0, 2.0, 801)).run
    h = handle_series(chain, run.tension, run.theta, run.vx, run.vy, run.x, run.y)
    w = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(run.t) * (h["handle_power"][1:]
                                                                  + h["handle_power"][:-1]))])
    w += 0.5 * chain.node_mass[-1] * (run.vx[:, -1] ** 2 - run.vx[0, -1] ** 2)
    close(w, run.work, atol=1e-4 * float(np.max(np.abs(run.work))), why="the trapezoid")


@pytest.mark.slow  # draws the figures
def test_the_handle_and_the_drag_in_files_and_figures(tmp_path: Path) -> None:
    """A tow file with drag holds fx_handle, fy_handle, handle_power and drag_power (<= 0
    in still air), reads back, and its figure draws panel (e) from them."""
    from stringsplice.io import read
    from stringsplice.plot.tow import towed_figure

    t = np.arange(8.0)
    top = _csv(tmp_path / "fixed.csv", t=t, x=0 * t, y=0 * t)
    out = tmp_path / "drag.h5"
    invoke("simulate", "--tow", top, "--shape", "hanging:1:0.2", "--gravity", "1",
           "--drag-normal", "1", "--n", "30", "--t1", "2", "--frames", "21", "-o", out)
    c = read(out)
    fr = c.groups["frames"]
    assert np.all(fr["drag_power"] <= 0) and fr["drag_power"].min() < 0
    lines = {ln.get_gid(): ln for ax in towed_figure(c).axes for ln in ax.lines}
    np.testing.assert_array_equal(lines["drag-power"].get_xydata()[:, 1], fr["drag_power"])
    np.testing.assert_array_equal(lines["handle-power"].get_xydata()[:, 1],
                                  fr["handle_power"])


def _drag_reference(chain: Chain, z: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, float]:
    """The drag of the module docstring in numpy, written out: per link, half to each node."""
    d = np.diff(z)
    e = d / np.abs(d)
    vm = 0.5 * (v[:-1] + v[1:])
    w = vm - (0j if chain.flow is None else complex(*chain.flow))
    wt = w.real * e.real + w.imag * e.imag
    wn = w - wt * e
    p = chain.drag_law == "quadratic"
    f = -chain.links * (chain.drag_normal * (np.abs(wn) if p else 1.0) * wn
                        + chain.drag_tangent * (np.abs(wt) if p else 1.0) * wt * e)
    out = np.zeros(z.size, np.complex128)
    out[:-1] += f / 2
    out[1:] += f / 2
    return out, float(np.sum(f.real * vm.real + f.imag * vm.imag))


@pytest.mark.parametrize("law", ["linear", "quadratic"])
def test_the_compiled_drag_is_the_formula(law: str) -> None:
    """``drag_step.drag`` against the numpy reference above on a random chain: forces and
    power to 1e-14 (rounding of O(1) sums)."""
    from stringsplice.loads import drag_forces

    rng = np.random.default_rng(30)
    chain = Chain(25, drag_normal=1.3, drag_tangent=0.4, drag_law=law, flow="0.2,-0.1")
    theta = rng.uniform(-3, 3, 25)
    z = np.concatenate([[0j], np.cumsum(chain.links * np.exp(1j * theta))])
    v = rng.normal(size=26) + 1j * rng.normal(size=26)
    out, rate = np.zeros(26, np.complex128), np.zeros(26)
    power = drag_forces(chain, z, v, out, rate)
    ref, ref_power = _drag_reference(chain, z, v)
    close(out.real, ref.real, atol=1e-14, why="rounding")
    close(out.imag, ref.imag, atol=1e-14, why="rounding")
    close(power, ref_power, atol=1e-14, why="rounding")
    assert np.all(rate > 0)


def test_the_falling_folded_chain_follows_the_energy_conserving_theory() -> None:
    """One end held at the origin, the other released at rest beside it (a fold of diameter
    0.02 L, N = 200): the free end falls faster than g, as the energy-conserving theory
    says (Calkin & March 1989: v^2 = g x (2L - x)/(L - x), integrated here with scipy at
    rtol 1e-12). Where the theory has fallen 0.5 L and 0.75 L the chain is within 2e-2 L
    of it (measured 7e-4, 1.9e-3; free fall is 0.05 and 0.13 L behind) and its speed
    within 0.15 (measured 0.004, 0.013; free fall's speed is 0.22 and 0.71 less)."""
    from scipy.integrate import solve_ivp

    from stringsplice.shapes import sampled
    from stringsplice.tow import PathTow

    times = evenly_spaced(0.0, 1.12, 1121)
    sol = solve_ivp(lambda _, y: [y[1], 1 + y[0] * (2 - y[0]) / (2 * (1 - y[0]) ** 2)],
                    (0.0, 1.12), [0.0, 0.0], t_eval=times, rtol=1e-12, atol=1e-12)
    xt, vt = sol.y
    r = 0.01  # the fold's radius; s from the free end at (2r, 0), down, round, up to (0, 0)
    arm = (1.0 - math.pi * r) / 2
    s = np.linspace(0.0, 1.0, 4001)
    phi = np.clip((s - arm) / r, 0.0, math.pi)
    x = np.where(s <= arm, 2 * r, np.where(s >= arm + math.pi * r, 0.0, r + r * np.cos(phi)))
    y = np.where(s <= arm, -s, np.where(s >= arm + math.pi * r,
                                        -arm + (s - arm - math.pi * r), -arm - r * np.sin(phi)))
    top = np.linspace(0.0, 2.0, 9)
    run = simulate_towed(Chain(200, gravity=1.0), PathTow(top, 0 * top, 0 * top),
                         sampled(s, x, y), 0.0, 1.12, times).run
    for frac in (0.5, 0.75):
        i = int(np.searchsorted(xt, frac))
        close(-run.y[i, 0], xt[i], atol=2e-2, why="the energy-conserving fall")
        close(-run.vy[i, 0], vt[i], atol=0.15, why="its speed")
        assert -run.vy[i, 0] > math.sqrt(2 * xt[i]) + 0.15  # faster than free fall's


@pytest.mark.slow  # 3 s
def test_a_tapered_whip_cracks_faster() -> None:
    """The whip tow of docs/towing.md on power:0.5 and power:1 against the uniform chain,
    N = 100: the free end's greatest speed grows with the taper (measured 7.3, 20.5, 81.8;
    the grid's numbers: asked only to grow by more than half each time)."""
    from stringsplice.tow import PathTow

    t = np.linspace(0.0, 2.0, 401)
    tow = PathTow(t, 0.3 * (1 - np.cos(2.4 * t)), 0.3 * np.sin(2.4 * t),
                  0.72 * np.sin(2.4 * t), 0.72 * np.cos(2.4 * t))
    speeds = [simulate_towed(Chain(100, density=d), tow, builtin_shape("straight:0"), 0.0,
                             2.0, evenly_spaced(0.0, 2.0, 201)).run.tip_max_speed
              for d in (None, "power:0.5", "power:1")]
    assert speeds[1] > 1.5 * speeds[0] and speeds[2] > 1.5 * speeds[1]


def test_a_thrown_free_chain_keeps_its_momentum() -> None:
    """A free chain (tip mass 0.3) thrown with velocities that stretch its links
    (vx = s, vy = sin 3s): the start's least-energy impulse, node N taking its share, is
    internal, so it keeps the momentum sum m_j u_j (to 1e-13) and takes kinetic energy
    (Carnot: projection_energy < 0); then, no force acting, RATTLE keeps the momentum (its
    constraint impulses are equal and opposite) to 1e-13 (measured 4e-15)."""
    from stringsplice.shapes import sampled

    chain = Chain(20, tip_mass=0.3)
    s = chain.s
    m = chain.node_mass
    vx, vy = s.copy(), np.sin(3 * s)
    towed = simulate_towed(chain, FreeEnd(), sampled(s, s - 1, 0 * s, vx, vy), 0.0, 1.0,
                           evenly_spaced(0.0, 1.0, 11))
    run = towed.run
    p0 = [float(np.sum(m * vx)), float(np.sum(m * vy))]
    for i in (0, -1):
        close([np.sum(m * run.vx[i]), np.sum(m * run.vy[i])], p0, atol=1e-13,
              why="momentum: internal impulses")
    assert towed.projection_energy < 0


def test_the_frames_tensions_count_the_drag() -> None:
    """A hanging chain swung through quadratic drag (N = 30, fixed path, 2001 frames): at
    mid-run the free node's acceleration from the frames' tension and its drag,
    (T_0 e_0 + F_0) / m_0 + (0, -g), is its velocity's central difference over the frames
    to 2e-3 (measured 1.1e-4; with the tensions of Chain.tensions, which leave the drag
    out, 0.015); and the
    frames' tension solve with no drag is ``Chain.tensions``'s to 1e-12."""
    from stringsplice.loads import drag_forces, towed_tensions
    from stringsplice.tow import PathTow

    t = np.linspace(0.0, 2.0, 41)
    tow = PathTow(t, 0.2 * np.sin(2 * t), 0 * t)
    chain = Chain(30, gravity=1.0, drag_normal=2.0, drag_law="quadratic")
    run = simulate_towed(chain, tow, HangingMode(1, 0.3), 0.0, 2.0,
                         evenly_spaced(0.0, 2.0, 2001)).run
    i, dt = 1000, float(run.t[1] - run.t[0])
    fd = [(run.vx[i + 1, 0] - run.vx[i - 1, 0]) / (2 * dt),
          (run.vy[i + 1, 0] - run.vy[i - 1, 0]) / (2 * dt)]
    f, rate = np.zeros(31, np.complex128), np.zeros(31)
    drag_forces(chain, run.x[i] + 1j * run.y[i], run.vx[i] + 1j * run.vy[i], f, rate)
    th, m0 = run.theta[i, 0], chain.node_mass[0]
    a0 = [(run.tension[i, 0] * math.cos(th) + f[0].real) / m0,
          (run.tension[i, 0] * math.sin(th) + f[0].imag) / m0 - 1.0]
    close(a0, fd, atol=2e-3, why="Newton's law at the free node")
    plain = Chain(30, gravity=1.0)
    tows = np.array([tow(float(s)) for s in run.t[:5]])
    z, v = run.x[:5] + 1j * run.y[:5], run.vx[:5] + 1j * run.vy[:5]
    tiny = Chain(30, gravity=1.0, drag_normal=1e-300)  # the drag path, no drag to speak of
    want = np.array([plain.tensions(run.theta[k], run.omega[k], tows[k, 2]) for k in range(5)])
    close(towed_tensions(tiny, tows, run.theta[:5], run.omega[:5], z, v), want, atol=1e-12,
          why="rounding")
