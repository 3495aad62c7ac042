"""Bending stiffness and stretch (issue 29; module stringsplice.forces): the force seam,
the elastic forces against their energy, and classical results.

References: the clamped-free (cantilever) Euler-Bernoulli beam, omega_k = (beta_k L)^2
sqrt(EI / (mu L^4)) with beta_1 L = 1.875104068711961, beta_2 L = 4.694091132974175
(the roots of cos x cosh x = -1), and its static deflection under a uniform load,
delta = mu g L^4 / (8 EI); the hanging elastic bar's static stretch mu g L^2 / (2 EA); the
axial wave speed sqrt(EA / mu).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from stringsplice import elastic_step, rattle
from stringsplice import rattle_step as kernel
from stringsplice.chain import Chain
from stringsplice.errors import ParameterError
from stringsplice.forces import ElasticForces, linear_omega2, stiffness_step
from stringsplice.integrators import DOP853, Rattle, run_chain
from stringsplice.pseudosolution import Pseudosolution
from stringsplice.simulate import default_window, simulate, simulate_model

BETA = (1.875104068711961, 4.694091132974175)


def fixed(t: float) -> np.ndarray:
    return np.zeros((3, 2))


def cantilever_mode(xi: np.ndarray, k: int) -> np.ndarray:
    """The cantilever's mode k (0, 1) at distance xi from the clamp (L = 1)."""
    b = BETA[k]
    sig = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b))
    return np.cosh(b * xi) - np.cos(b * xi) - sig * (np.sinh(b * xi) - np.sin(b * xi))


def crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The instants y crosses 0, linearly interpolated."""
    i = np.flatnonzero(np.sign(y[:-1]) != np.sign(y[1:]))
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def cantilever_period(n: int, k: int = 0, ei: float = 0.01, amp: float = 1e-3,
                      frames: int = 801) -> tuple[float, float]:
    """(measured, exact) period of mode k: the chain along +x to a clamp at the origin
    (clamp angle 0), no gravity, started at rest in the continuum mode shape; twice the
    spacing of the free end's two zero crossings in 0.8 of a period."""
    chain = Chain(n, bending=ei, towed_end="clamped", clamp_angle=0.0)
    xi = 1.0 - chain.s
    w = amp * cantilever_mode(xi, k) / abs(cantilever_mode(np.ones(1), k)[0])
    st = chain.start(-xi, w, np.zeros_like(w), np.zeros_like(w), "mass", np.zeros(2))
    exact = 2 * math.pi / (BETA[k] ** 2 * math.sqrt(ei))
    t = np.linspace(0.0, 0.8 * exact, frames)
    run = run_chain(chain, fixed, st.theta, st.omega, 0.0, t[-1], t_eval=t)
    tc = crossings(t, run.y[:, 0])
    assert tc.size == 2
    return 2 * float(tc[1] - tc[0]), exact


@pytest.mark.slow  # 94000 steps: 3 s here idle, 15 s on the busy machine
def test_the_cantilevers_first_frequency_within_half_a_percent_at_n_100() -> None:
    # the check: omega_1 = 1.87510^2 sqrt(EI / (mu L^4)), period 17.87 at EI = 0.01
    period, exact = cantilever_period(100)
    assert exact == pytest.approx(17.870, abs=1e-3)
    # measured 1.0e-4 (docs/simulation.md's table); asked 0.5%
    assert abs(period / exact - 1) < 5e-3


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_the_cantilevers_second_frequency_within_half_a_percent_at_n_100() -> None:
    period, exact = cantilever_period(100, k=1)
    assert abs(period / exact - 1) < 5e-3  # measured 1.4e-3


def test_the_cantilevers_frequency_converges_at_second_order() -> None:
    # the clamp's half-length term makes the staggered scheme second order at both ends:
    # the error falls 4x per halving (measured 1.4e-3, 3.5e-4 at N = 25, 50: 4.0x); a
    # first-order clamp (lbar_N = h) would fall 2x
    e25, e50 = (abs(p / x - 1) for p, x in (cantilever_period(25), cantilever_period(50)))
    assert 3.0 < e25 / e50 < 5.3
    assert e25 < 5e-3  # within the 0.5% already at N = 25


def static_cantilever(chain: Chain) -> np.ndarray:
    """The discrete cantilever's equilibrium under gravity (clamp angle 0): each link's
    torque balance M_{k+1} = M_k - g h_k cos(theta_k) W_k (W_k the mass at and beyond
    node k toward the free end), M_0 = 0, shot from theta_0 to the clamp's
    M_N = c_N (0 - theta_{N-1})."""
    c, h, m, g = chain.bending_stiffness, chain.links, chain.node_mass, chain.gravity
    w = np.cumsum(m[:-1])

    def shoot(th0: float) -> tuple[np.ndarray, float]:
        th = np.empty(chain.n)
        th[0], moment = th0, 0.0
        for k in range(chain.n):
            moment -= g * h[k] * math.cos(th[k]) * w[k]
            if k + 1 < chain.n:
                th[k + 1] = th[k] + moment / c[k + 1]
        return th, moment / c[-1] + th[-1]

    return shoot(brentq(lambda a: shoot(a)[1], -1.0, 1.0, xtol=1e-15))[0]


def test_the_cantilevers_static_deflection() -> None:
    # delta = mu g L^4 / (8 EI) at small load (g L^3 / EI = 1e-3: the nonlinear
    # correction is O(1e-6) of delta); the discrete equilibrium converges at O(h^2):
    # measured errors 1.6e-3, 4.0e-4, 1.0e-4 at N = 25, 50, 100 (1/N^2 to 0.1%)
    ei, g = 0.01, 1e-5
    delta = g / (8 * ei)
    errors = []
    for n in (25, 50, 100):
        chain = Chain(n, gravity=g, bending=ei, towed_end="clamped", clamp_angle=0.0)
        _, y = chain.positions(static_cantilever(chain), np.zeros(2))
        errors.append(abs(-y[0] / delta - 1))
    assert errors[-1] < 2e-4
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(4.0, rel=0.05)


def test_the_dynamic_cantilever_rests_at_its_static_deflection() -> None:
    # started at the discrete equilibrium (the torque balance above, independent of the
    # integrator's forces), RATTLE with bending and gravity keeps it: the free end moves
    # by rounding only (measured 3e-13 of delta over 2 tau), far below the O(h^2)
    # distance to the continuum (1e-4 of delta at N = 100, 4e-4 here)
    ei, g, n = 0.01, 1e-5, 50
    chain = Chain(n, gravity=g, bending=ei, towed_end="clamped", clamp_angle=0.0)
    th = static_cantilever(chain)
    t = np.linspace(0.0, 2.0, 21)
    run = run_chain(chain, fixed, th, np.zeros(n), 0.0, 2.0, t_eval=t)
    _, y = chain.positions(th, np.zeros(2))
    assert np.max(np.abs(run.y[:, 0] - y[0])) < 1e-8 * (g / (8 * ei))


def numeric_gradient(f, x: np.ndarray, step: float = 1e-6) -> np.ndarray:
    g = np.empty_like(x)
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = step
        g[i] = (f(x + e) - f(x - e)) / (2 * step)
    return g


@pytest.mark.parametrize("towed_end", ["hinge", "clamped"])
def test_the_bending_forces_are_minus_the_energys_gradient(towed_end: str) -> None:
    # both implementations, the compiled one on node positions (any link lengths) and
    # Chain.bending_forces on link angles, against central differences of the energy;
    # random angles up to 3 rad between links (folds included). Differences of O(1)
    # energies at step 1e-6: truncation 1e-12, rounding 1e-10 (measured < 3e-9)
    rng = np.random.default_rng(29)
    n, clamp = 7, 0.4
    chain = Chain(n, bending=0.3, towed_end=towed_end,  # type: ignore[arg-type]
                  clamp_angle=clamp if towed_end == "clamped" else None)
    theta = np.cumsum(rng.uniform(-3.0, 3.0, n))
    tc = clamp if towed_end == "clamped" else None
    q = np.cumsum(rng.uniform(0.5, 1.5, n + 1) * np.exp(1j * rng.uniform(-3, 3, n + 1)))
    ef = ElasticForces(chain)

    def energy_of(xy: np.ndarray) -> float:
        z = xy[:n + 1] + 1j * xy[n + 1:]
        th = np.unwrap(np.angle(np.diff(z)))
        return float(chain.bending_energy(th, tc))

    forces, acc = np.zeros(n + 1, complex), np.zeros(n + 1, complex)
    out = np.zeros(elastic_step.OUT_SIZE)
    elastic_step.bending(q, ef.stiff, ef.fixed_clamp, ef.im, forces, out, ef.inv_h, False)
    grad = numeric_gradient(energy_of, np.concatenate([q.real, q.imag]))
    assert np.allclose(forces.real, -grad[:n + 1], atol=1e-7)
    assert np.allclose(forces.imag, -grad[n + 1:], atol=1e-7)
    energy = energy_of(np.concatenate([q.real, q.imag]))
    assert out[elastic_step.ENERGY] == pytest.approx(energy, rel=1e-12)
    # on rigid links (|d_k| = h_k; the model then takes 1/|d_k| = 1/h_k) the angle form
    # is the same force
    z = np.concatenate([[0.0], np.cumsum(chain.links * np.exp(1j * theta))])
    ef.evaluate(0.0, fixed(0.0), z, z, forces, acc)
    assert np.allclose(forces, chain.bending_forces(theta, tc), atol=1e-12)


def test_the_linear_bending_bound_is_the_dispersion_relations() -> None:
    # inside a uniform chain omega_max = 4 sqrt(EI/mu) / h^2 (the plane wave's
    # 16 EI sin^4(kh/2) / (mu h^4) at kh = pi): Gershgorin is exact there, and the discrete
    # cantilever's largest eigenfrequency is just below it (measured 3999.03 of 4000)
    n, ei = 100, 0.01
    chain = Chain(n, bending=ei, towed_end="clamped", clamp_angle=0.0)
    h = 1.0 / n
    assert math.sqrt(linear_omega2(chain)) == pytest.approx(4 * math.sqrt(ei) / h**2,
                                                             rel=1e-12)
    assert stiffness_step(chain, 1.0) == pytest.approx(h**2 / (2 * math.sqrt(ei)), rel=1e-12)
    assert stiffness_step(Chain(n)) == math.inf


class GravityOnly:
    """A force model with gravity alone, through the forced step."""

    constrained = True

    def __init__(self, chain: Chain, im_tow: float = 0.0) -> None:
        self.im, self.g, self.im_tow = 1.0 / chain.node_mass[:-1], chain.gravity, im_tow

    def evaluate(self, t, tow, z, v, forces, acc):  # type: ignore[no-untyped-def]
        forces[:] = 0.0
        kernel.accelerations(forces, self.im, self.im_tow, self.g, acc)
        return rattle.Evaluation(0.0)


def _setup(chain: Chain, tow, theta: np.ndarray, omega: np.ndarray) -> rattle.State:
    tw = tow(0.0)
    x, y = chain.positions(theta, tw[0])
    vx, vy = chain.velocities(theta, omega, tw[1])
    t = chain.tensions(theta, omega, tw[2])
    return rattle.State(x + 1j * y, vx + 1j * vy, t.copy(), t.copy())


@pytest.mark.parametrize("gravity", [0.0, 1.5])
def test_the_forced_step_with_gravity_alone_is_the_plain_step_bit_for_bit(
        gravity: float) -> None:
    # the seam: gravity as accelerations a_j = -g through the forced stages gives the
    # same bits as the plain step's constant kick (x + (-y) is x - y, and 0.5 dt dt a is
    # the same product), so its drift, Newton and projection are the plain ones
    n = 30
    chain = Chain(n, gravity=gravity)

    def tow(t: float) -> np.ndarray:
        return np.array([[0.3 * math.sin(3 * t), 0.2 * t], [0.9 * math.cos(3 * t), 0.2],
                         [-2.7 * math.sin(3 * t), 0.0]])

    rng = np.random.default_rng(1)
    st = _setup(chain, tow, math.pi / 2 + rng.normal(0, 0.3, n), rng.normal(0, 1, n))
    geo = rattle.Geometry(chain.links, 1.0 / chain.node_mass[:-1], chain.mu, gravity)
    # binary frames and steps, the step limit binding throughout: both step schedules
    # (the plain _next_time, the forced even_time) land on the same instants exactly
    frames = np.linspace(0.0, 1.0, 9)
    kw = {"courant": 0.5, "max_turn": 1.0, "max_step": 2.0**-9}
    plain = rattle.integrate(geo, tow, st, frames, 0.0, **kw)
    forced = rattle.integrate(geo, tow, st, frames, 0.0, forces=GravityOnly(chain), **kw)
    assert plain.nsteps == forced.nsteps
    for name in ("x", "y", "vx", "vy", "work"):
        assert np.array_equal(getattr(plain, name), getattr(forced, name)), name


def test_a_free_chain_keeps_its_angular_momentum() -> None:
    # node N free (Geometry.inv_mass_tow > 0, no tow): a spinning, falling chain. RATTLE
    # conserves the angular momentum about the centre of mass exactly for rotation-
    # invariant constraints, up to Newton's tolerance on the lengths (measured drift
    # 3e-12 of it over 1000 steps), its centre falls as g t^2 / 2, and the links keep
    # their lengths
    n, g = 12, 1.0
    chain = Chain(n, gravity=g)
    m = chain.node_mass
    theta = np.linspace(0.0, 1.0, n)
    st = _setup(chain, fixed, theta, np.full(n, 2.0))
    st.lam[:] = st.nu[:] = 0.0
    geo = rattle.Geometry(chain.links, 1.0 / m[:-1], chain.mu, g, 1.0 / m[-1])
    frames = np.linspace(0.0, 2.0, 5)
    res = rattle.integrate(geo, fixed, st, frames, 0.0, courant=0.5, max_turn=0.1,
                           max_step=0.002, forces=GravityOnly(chain, 1.0 / m[-1]))
    z, v = res.x + 1j * res.y, res.vx + 1j * res.vy
    zc = (z * m).sum(axis=1) / m.sum()
    vc = (v * m).sum(axis=1) / m.sum()
    ang = (m * ((z - zc[:, None]).conj() * (v - vc[:, None])).imag).sum(axis=1)
    assert np.allclose(ang, ang[0], rtol=1e-10, atol=0)
    assert np.allclose(zc.imag - zc[0].imag, -0.5 * g * frames**2 + vc[0].imag * frames,
                       atol=1e-12)
    assert np.allclose(np.abs(np.diff(z, axis=1)), chain.links, rtol=1e-12)


def test_the_hanging_stretchy_chains_static_stretch() -> None:
    # mu g L^2 / (2 EA), two ways. Started unstrained at rest (a step load, through the
    # forced step directly), the free end swings about the static stretch between 0 and
    # twice it; averaged over 8 periods of the fixed-free bar's fundamental
    # (4 L / sqrt(EA / mu)) it is within 6.9e-6 of it (measured at EA = 1e2, 1e3, 1e4;
    # asked 1e-4, the higher modes' remainder). run_chain starts it at the rigid chain's
    # tensions (integrators.stretched_start), the static state: it stays there
    n, ea = 100, 1e3
    chain = Chain(n, gravity=1.0, stretch=ea)
    t1 = 8 * 4.0 / math.sqrt(ea)
    t = np.linspace(0.0, t1, 2001)
    z0 = -1j * (1.0 - chain.s)  # unstrained, hanging from the origin
    st = rattle.State(z0.astype(complex), np.zeros(n + 1, complex), np.zeros(n), np.zeros(n))
    geo = rattle.Geometry(chain.links, 1.0 / chain.node_mass[:-1], chain.mu, 1.0)
    res = rattle.integrate(geo, fixed, st, t, 0.0, courant=0.5, max_turn=0.1,
                           max_step=math.inf, forces=ElasticForces(chain))
    stretch = -res.y[:-1, 0] - 1.0
    static = 1.0 / (2 * ea)
    assert np.mean(stretch) / static == pytest.approx(1.0, abs=1e-4)
    assert np.max(stretch) / static == pytest.approx(2.0, abs=1e-3)
    run = run_chain(chain, fixed, np.full(n, math.pi / 2), np.zeros(n), 0.0, t1 / 8,
                    t_eval=t[:251])
    # the midpoint rule of mu g s / EA is exact for the discrete chain's tensions: only
    # rounding moves it (measured 1e-13 of the stretch)
    assert np.allclose(-run.y[:, 0] - 1.0, static, rtol=1e-9, atol=0)
    # the tension field is the strain's: T = EA (|d|/h - 1), mu g (s_k + h/2) here
    assert np.allclose(run.tension, ea * (run.link_lengths / chain.links - 1.0))
    assert np.allclose(run.tension[-1], chain.s_link, rtol=1e-9)
    assert run.relative_energy_residual < 1e-3


def smooth_pull(v0: float, ramp: float):  # type: ignore[no-untyped-def]
    """The towed end at the origin, at rest at t = 0, pulled along +x to speed v0 by a
    smoothstep ramp of duration ``ramp``."""
    def tow(t: float) -> np.ndarray:
        u = min(max(t / ramp, 0.0), 1.0)
        s = u * u * (3 - 2 * u)
        ds = 6 * u * (1 - u) / ramp
        x = v0 * ramp * (u**3 - u**4 / 2) if t < ramp else v0 * (ramp / 2 + t - ramp)
        return np.array([[x, 0.0], [v0 * s, 0.0], [v0 * ds, 0.0]])
    return tow


def test_a_longitudinal_pulse_arrives_at_the_axial_wave_speed() -> None:
    # a straight chain at rest, its towed end pulled along it: the free end stays at rest
    # until the pulse arrives at L / sqrt(EA/mu), then moves at twice the tow's speed (the
    # free end's reflection); it passes the tow's speed at L/c + ramp/2 (the ramp's
    # middle). Measured 0.10497 against 0.105 at N = 200 (dispersion smears the front
    # over about (h^2 L)^(1/3) / c = 0.003); asked within 0.002
    n, ea, ramp, v0 = 200, 100.0, 0.01, 0.1
    chain = Chain(n, stretch=ea)
    t = np.linspace(0.0, 0.15, 1501)
    run = run_chain(chain, smooth_pull(v0, ramp), np.zeros(n), np.zeros(n), 0.0, 0.15,
                    t_eval=t)
    tip = run.vx[:, 0]
    arrival = float(crossings(t, tip - v0)[0])
    assert arrival == pytest.approx(1.0 / math.sqrt(ea) + ramp / 2, abs=2e-3)
    assert np.max(np.abs(tip[t < 0.08])) < 1e-3 * v0
    assert np.max(tip) == pytest.approx(2 * v0, rel=0.1)


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_the_bending_chain_agrees_with_dop853() -> None:
    # the angle coordinates' bending (tensions and alpha with the bending forces, the tow's
    # power through the moments) against RATTLE's node forces, on a whip towed round a
    # circle with a clamp that follows the tow: RATTLE converges to DOP853 at second
    # order (measured 2.1e-3, 6.3e-4, 1.7e-4, 4.6e-5 L apart at courant 0.5 to 0.0625)
    n = 20

    def circle(t: float) -> np.ndarray:
        w = 3.0
        return np.array([[0.4 * math.cos(w * t), 0.4 * math.sin(w * t)],
                         [-0.4 * w * math.sin(w * t), 0.4 * w * math.cos(w * t)],
                         [-0.4 * w * w * math.cos(w * t), -0.4 * w * w * math.sin(w * t)]])

    chain = Chain(n, bending=2e-3, towed_end="clamped")
    theta = np.full(n, math.pi / 2)
    t = np.linspace(0.0, 1.0, 11)
    b = run_chain(chain, circle, theta, np.zeros(n), 0.0, 1.0, t_eval=t,
                  integrator=DOP853(1e-11, 1e-11))
    gaps = []
    for c in (0.125, 0.0625):
        a = run_chain(chain, circle, theta, np.zeros(n), 0.0, 1.0, t_eval=t,
                      integrator=Rattle(courant=c, max_turn=1.0))
        gaps.append(float(np.max(np.hypot(a.x - b.x, a.y - b.y))))
    assert 3.0 < gaps[0] / gaps[1] < 5.3 and gaps[1] < 1e-4
    assert b.relative_energy_residual < 1e-6  # measured 1e-9


def test_the_energy_balance_with_bending_and_a_turning_clamp_is_second_order() -> None:
    # the clamp's work M_N dtheta_c/dt counted in W: the residual falls 4x per halved step
    # (measured 4.0x from courant 0.5 to 0.25)
    n = 20

    def circle(t: float) -> np.ndarray:
        w = 3.0
        return np.array([[0.4 * math.cos(w * t), 0.4 * math.sin(w * t)],
                         [-0.4 * w * math.sin(w * t), 0.4 * w * math.cos(w * t)],
                         [-0.4 * w * w * math.cos(w * t), -0.4 * w * w * math.sin(w * t)]])

    chain = Chain(n, bending=2e-3, towed_end="clamped")
    res = [run_chain(chain, circle, np.full(n, math.pi / 2), np.zeros(n), 0.0, 1.0,
                     t_eval=np.linspace(0, 1, 11), integrator=Rattle(courant=c, max_turn=1.0))
           for c in (0.5, 0.25)]
    r1, r2 = (float(np.max(np.abs(r.energy_residual))) for r in res)
    assert 2.8 < r1 / r2 < 5.7


def test_no_bending_and_no_stretch_is_the_flexible_rigid_chain() -> None:
    # bending = 0 and stretch = None are the defaults: the same run, bit for bit
    a = simulate(0.0, n=60, frames=5)
    b = simulate(0.0, n=60, frames=5, bending=0.0, towed_end="hinge", stretch=None)
    assert np.array_equal(a.run.x, b.run.x) and a.run.nsteps == b.run.nsteps


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_ei_to_zero_and_ea_to_infinity_recover_the_flexible_rigid_chain() -> None:
    # kink 0, N = 60 over the first tenth of the window, the rigid runs at courant 0.02
    # (so that RATTLE's own time error, 6e-5 at 0.5, is 1e-6): the distance to the flexible
    # rigid chain falls like EI (measured 1.2e-4 at EI = 1e-6, 10x per decade) and like
    # 1/EA (2.1e-4, 1.9e-5, 1.5e-6 at EA = 1e4, 1e5, 1e6: 11x, 13x per decade; 4.6x from
    # 1e3, not yet asymptotic)
    ps = Pseudosolution.from_kink(0.0)
    t0, t1 = default_window(ps)
    t1 = t0 + 0.1 * (t1 - t0)
    fine = Rattle(courant=0.02)
    base = simulate_model(ps, n=60, frames=5, t1=t1, integrator=fine).run

    def gap(integrator: Rattle, **elastic: float) -> float:
        r = simulate_model(ps, n=60, frames=5, t1=t1, integrator=integrator,
                           **elastic).run  # type: ignore[arg-type]
        return float(np.max(np.hypot(r.x - base.x, r.y - base.y)))

    b1, b2 = gap(fine, bending=1e-5), gap(fine, bending=1e-6)
    assert 7 < b1 / b2 < 14 and b2 < 1e-3
    # the axial waves hold the stretchy chain's step to 1/50 of the rigid one's and less
    s1, s2 = gap(Rattle(), stretch=1e4), gap(Rattle(), stretch=1e5)
    assert 7 < s1 / s2 < 16 and s2 < 1e-4


def test_bad_elastic_settings_are_refused() -> None:
    for kw in ({"bending": -1.0}, {"bending": math.inf}, {"bending": True},
               {"stretch": 0.0}, {"stretch": -2.0}, {"stretch": math.nan},
               {"towed_end": "glued"}, {"clamp_angle": 0.3},
               {"towed_end": "clamped", "clamp_angle": math.inf}):
        with pytest.raises(ParameterError):
            Chain(10, **kw)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="rattle"):
        run_chain(Chain(10, stretch=1e3), fixed, np.zeros(10), np.zeros(10), 0.0, 1.0,
                  integrator=DOP853())


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_a_clamp_that_follows_a_tow_through_a_stop() -> None:
    # the tow x = t^2 stops at t = 0 and turns back (as the pseudosolution's towed end
    # does in the sym scene): the clamp holds the path's tangent line (along a where
    # v = 0, oriented toward the last link), so it neither flips by pi nor divides by
    # |v| = 0; RATTLE and DOP853 agree (measured 1.6e-5 L apart at N = 20) and balance
    n = 20

    def stop(t: float) -> np.ndarray:
        return np.array([[t * t, 0.0], [2 * t, 0.0], [2.0, 0.0]])

    chain = Chain(n, bending=1e-3, towed_end="clamped", gravity=1.0)
    theta = np.full(n, 0.3)
    t = np.linspace(-0.5, 0.5, 11)
    a = run_chain(chain, stop, theta, np.zeros(n), -0.5, 0.5, t_eval=t,
                  integrator=Rattle(courant=0.1))
    b = run_chain(chain, stop, theta, np.zeros(n), -0.5, 0.5, t_eval=t,
                  integrator=DOP853(1e-10, 1e-10))
    assert np.max(np.hypot(a.x - b.x, a.y - b.y)) < 2e-4
    assert a.relative_energy_residual < 1e-3 and b.relative_energy_residual < 1e-6
    assert np.all(np.abs(np.diff(a.clamp_theta)) < 1.0)  # no jump of pi at the stop


def test_the_diagnostics_draw_the_bending_moment_and_a_flexible_run_none() -> None:
    """Issue 29: the rod's moment in the diagnostics figure, the file's own numbers at four
    frames (a flexible chain's figure has no such panel)."""
    from stringsplice.plot import figures

    model = Pseudosolution.from_kink(0.0)
    bent = simulate_model(model, n=20, frames=5, bending=1e-3)
    fig = figures(bent, model)["diagnostics"]
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.get_lines()
             if str(ln.get_gid()).startswith("bending-moment-")}
    assert sorted(lines) == [f"bending-moment-{i}" for i in (0, 1, 3, 4)]
    for gid, ln in lines.items():  # plotted unchanged: the run's own moments
        i = int(gid.rsplit("-", 1)[1])
        assert np.array_equal(ln.get_ydata(), bent.run.bending_moment[i])
        assert np.array_equal(ln.get_xdata(), bent.run.chain.s)
    assert np.abs(bent.run.bending_moment[1:]).max() > 0  # a moment, not zeros drawn
    flexible = figures(simulate_model(model, n=20, frames=5), model)["diagnostics"]
    assert not [ln for ax in flexible.axes for ln in ax.get_lines()
                if str(ln.get_gid()).startswith("bending-moment-")]
