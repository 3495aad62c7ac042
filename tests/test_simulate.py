"""The chain simulator on problems with exact answers, its invariants, and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from bounds import between, close, dop853_drift_bound, dop853_energy_bound, shake, shake_tol, within
from scipy.integrate import quad

import stringsplice as ss
from stringsplice.chain import FIRST_TURN, Chain, SimulationFailed, chain_rhs
from stringsplice.integrators import DOP853, Rattle, integrator_named, run_chain
from stringsplice.simulate import (
    DEFAULT_START_SPLICE,
    PseudosolutionTow,
    check_window,
    default_window,
    pseudo_energy,
    simulate,
    simulate_model,
    start_data,
)

EPS = float(np.finfo(np.float64).eps)

#: Both integrators, each with options that make it tight on these small chains.
TIGHT = {"dop853": {"integrator": DOP853(rtol=1e-11, atol=1e-12)},
         "rattle": {"integrator": Rattle(courant=0.05, max_turn=0.005)}}


def own(name: str, **settings: float) -> object:
    """The integrator ``name`` with those of ``settings`` that are its own (these tests
    give both integrators one set of settings). Tolerances shaken in the shaking stage."""
    keep = {"rattle": ("courant", "max_turn"), "dop853": ("rtol", "atol")}[name]
    return integrator_named(name, **{k: shake_tol(v) if k in ("rtol", "atol") else v
                                     for k, v in settings.items() if k in keep})


def straight_pull(a: float, angle: float, x0: float = 1.0):
    """The towed end of a straight string pulled along itself at constant acceleration a."""
    e = np.array([math.cos(angle), math.sin(angle)])

    def tow(t: float) -> np.ndarray:
        return np.array([(x0 + 0.5 * a * t * t) * e, a * t * e, a * e])

    return tow


def fixed(t: float) -> np.ndarray:
    return np.zeros((3, 2))


def circle(radius: float, rate: float):
    def tow(t: float) -> np.ndarray:
        c, s = math.cos(rate * t), math.sin(rate * t)
        return np.array([[radius * c, radius * s], [-radius * rate * s, radius * rate * c],
                         [-radius * rate**2 * c, -radius * rate**2 * s]])

    return tow


# --- exact problems ---------------------------------------------------------------------


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
@pytest.mark.parametrize("grading", [0.0, 0.5])
@pytest.mark.parametrize("end_mass", ["half", "full"])
def test_straight_pull_tension_is_mu_a_s(end_mass: str, grading: float, integrator: str) -> None:
    a, angle, mu = 0.7, 0.3, 1.3
    chain = Chain(16, mu=mu, length=2.0, end_mass=end_mass, grading=grading)
    run = run_chain(chain, straight_pull(a, angle), shake(np.full(16, angle)), np.zeros(16),
                    0.0, 1.0,
                    t_eval=np.linspace(0, 1, 6),
                    integrator=own(integrator, rtol=1e-10, atol=1e-12))  # type: ignore[arg-type]
    # trapezoidal node masses: sigma = mu a s at every link midpoint, exactly; full end
    # masses add the extra mu h_0 / 2 at the free end: mu a (s + h_0/2)
    h0 = chain.links[0]
    expected = mu * a * (chain.s_link + (0.0 if end_mass == "half" else h0 / 2))
    np.testing.assert_allclose(run.tension, np.broadcast_to(expected, run.tension.shape),
                               rtol=1e-12, atol=0)
    # an exact solution: RATTLE keeps it to rounding (6e-14, shaken or not), DOP853 to
    # what its error control allows (the unshaken start is symmetric: 4.9e-14 there)
    if integrator == "rattle":
        close(run.theta, angle, atol=1e-12, observed=6e-14, why="the angles stay put, to "
              "the rounding of the steps")
    else:
        close(run.theta, angle, atol=dop853_drift_bound(run, run.theta), why="the angles "
              "stay put, to DOP853's error control")
    # the nodes move with the towed end: x_j = x_N - (L - s_j) e
    xn = 1.0 + 0.5 * a * run.t**2
    np.testing.assert_allclose(run.x, (xn[:, None] - (2.0 - chain.s)) * math.cos(angle),
                               atol=1e-12)
    assert run.min_tension > 0
    # every node moves at a t: KE = M (a t)^2 / 2, M = mu L ("half") or mu (L + (h_0+h_-1)/2)
    extra = 0.0 if end_mass == "half" else 0.5 * (h0 + chain.links[-1])
    mass = mu * (2.0 + extra)
    assert mass == pytest.approx(float(np.sum(chain.node_mass)), rel=1e-14)
    np.testing.assert_allclose(run.kinetic, 0.5 * mass * (a * run.t) ** 2, rtol=1e-12)


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_rigid_rotation_about_the_towed_end(integrator: str) -> None:
    """A straight chain spinning about its fixed towed end at omega: steady tension.

    With rho = L - s the distance from the pivot, the discrete chain's tension at link
    midpoints is exactly mu omega^2 ((L^2 - rho^2)/2 + h^2/8): the continuum's closed form
    mu omega^2 (L^2 - rho^2)/2 plus the half-mass chain's O(h^2) offset. RATTLE keeps the
    chain straight and its rate exactly (the rotation is a relative equilibrium); its phase
    error is O(dt^2).
    """
    n, w, mu, L = 24, 2.5, 0.8, 1.5
    chain = Chain(n, mu=mu, length=L)
    run = run_chain(chain, fixed, np.full(n, 0.4), shake(np.full(n, w)), 0.0, 2.0,
                    t_eval=np.linspace(0, 2, 9), **TIGHT[integrator])  # type: ignore[arg-type]
    rho = L - chain.s_link
    continuum = mu * w**2 * (L**2 - rho**2) / 2
    discrete = continuum + mu * w**2 * chain.h**2 / 8
    np.testing.assert_allclose(run.tension, np.broadcast_to(discrete, run.tension.shape),
                               rtol=1e-9)
    phase = 1e-9 if integrator == "dop853" else 2e-4
    np.testing.assert_allclose(run.theta, 0.4 + w * run.t[:, None] + 0 * run.theta,
                               atol=phase)
    assert np.max(np.abs(np.diff(run.theta, axis=-1))) < 1e-9  # straight
    np.testing.assert_allclose(run.omega, w, atol=1e-9)
    assert np.max(np.abs(run.tension[0] - continuum)) == pytest.approx(
        mu * w**2 * chain.h**2 / 8, rel=1e-9)


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_rigid_rotation_of_a_graded_chain(integrator: str) -> None:
    """The same spin on a graded chain: T_k = omega^2 sum_{j <= k} m_j rho_j (each node's
    centripetal force, summed from the free end), with the trapezoidal masses."""
    n, w, mu, L = 24, 2.5, 0.8, 1.5
    chain = Chain(n, mu=mu, length=L, grading=0.6)
    run = run_chain(chain, fixed, np.full(n, 0.4), shake(np.full(n, w)), 0.0, 1.0,
                    t_eval=np.linspace(0, 1, 5), **TIGHT[integrator])  # type: ignore[arg-type]
    expected = w**2 * np.cumsum(chain.node_mass[:-1] * (L - chain.s[:-1]))
    np.testing.assert_allclose(run.tension, np.broadcast_to(expected, run.tension.shape),
                               rtol=1e-9)
    np.testing.assert_allclose(run.omega, w, atol=1e-9)


def test_rotation_tension_converges_to_the_continuum_at_second_order() -> None:
    w = 1.7
    errs = []
    for n in (10, 20, 40):
        chain = Chain(n)
        T = chain.tensions(np.zeros(n), np.full(n, w), np.zeros(2))
        rho = 1.0 - chain.s_link
        errs.append(np.max(np.abs(T - w**2 * (1 - rho**2) / 2)))
    assert np.log2(errs[0] / errs[1]) == pytest.approx(2, abs=1e-9)
    assert np.log2(errs[1] / errs[2]) == pytest.approx(2, abs=1e-9)


@pytest.mark.numeric
@pytest.mark.parametrize("tol, grading", [  # 1e-10: 1.8 s; graded: 2.8 s (short steps)
    (1e-6, 0.0), pytest.param(1e-10, 0.0, marks=pytest.mark.slow),
    pytest.param(1e-6, 0.5, marks=pytest.mark.slow)])
def test_energy_balance_to_the_integrator_tolerance(tol: float, grading: float) -> None:
    """KE(t) - KE(t0) = work done by the tow, on a chain whipped around by a circling tow."""
    n = 20
    chain = Chain(n, grading=grading)
    rng = np.random.default_rng(5)
    theta0 = 0.3 * rng.standard_normal(n).cumsum() / math.sqrt(n)
    omega0 = rng.standard_normal(n)
    theta0, omega0, tol = shake(theta0), shake(omega0), shake_tol(tol)
    run = run_chain(chain, circle(0.3, 4.0), theta0, omega0, 0.0, 1.5, integrator=DOP853(tol, tol))
    scale = np.max(np.abs(run.kinetic)) + np.max(np.abs(run.work))
    assert np.max(np.abs(run.work)) > 0.1 * scale  # the tow does real work here
    within(run.energy_residual, dop853_energy_bound(run), why="DOP853's error control, "
           "summed over its steps")
    # that bound is a worst case (0.12 at 1e-6): what it keeps is far tighter, 0.44 tol scale
    # at 1e-6 and 0.17 at 1e-10
    within(run.energy_residual, 100 * tol * scale, observed=0.44 * tol * scale,
           why="DOP853's balance as it is")


@pytest.mark.numeric
def test_rattle_energy_balance_is_second_order_in_the_step() -> None:
    """The same whipped chain with RATTLE: the balance error falls 4x per halved step
    (courant and max_turn halved together)."""
    n = 20
    chain = Chain(n)
    rng = np.random.default_rng(5)
    theta0 = 0.3 * rng.standard_normal(n).cumsum() / math.sqrt(n)
    omega0 = shake(rng.standard_normal(n))
    res = []
    for c in (0.2, 0.1, 0.05):
        run = run_chain(chain, circle(0.3, 4.0), theta0, omega0, 0.0, 1.5,
                        integrator=Rattle(c, c / 4))
        assert np.max(np.abs(run.link_lengths - chain.links)) < 1e-14
        res.append(run.relative_energy_residual)
    orders = np.log2(np.array(res[:-1]) / res[1:])
    close(orders, 2.0, atol=0.25, why="second order")
    within(res[0], 6e-3, observed=5.2e-4, why="RATTLE's balance at courant 0.2")


def wobbling_tow(t: float) -> np.ndarray:
    """A towed end that speeds up and slows down along its path: a . v != 0."""
    return np.array([
        [0.3 * math.sin(3 * t) + 0.2 * t * t, 0.1 * math.cos(2 * t)],
        [0.9 * math.cos(3 * t) + 0.4 * t, -0.2 * math.sin(2 * t)],
        [-2.7 * math.sin(3 * t) + 0.4, -0.4 * math.cos(2 * t)],
    ])


@pytest.mark.numeric
@pytest.mark.parametrize("end_mass", ["half", "full"])
@pytest.mark.parametrize(("integrator", "tol"), [
    ("rattle", 1e-6), ("dop853", 1e-6),
    pytest.param("dop853", 1e-10, marks=pytest.mark.slow),  # 0.8 s; 1e-6 shows the bound
    # a step of 5e-4 of the CFL limit: too slow for the default suite
    pytest.param("rattle", 1e-10, marks=pytest.mark.slow)])
def test_energy_balance_with_a_tow_that_speeds_up(end_mass: str, tol: float,
                                                  integrator: str) -> None:
    """The tow's power includes m_N a_N . v_N, the towed node's own kinetic energy change:
    with a . v != 0 at the towed end, leaving it out would break the balance by
    Delta(m_N |v_N|^2 / 2), here more than 1e3 tol of the kinetic energy."""
    n = 16
    chain = Chain(n, mu=1.3, length=1.2, end_mass=end_mass)
    rng = np.random.default_rng(6)
    theta0 = 0.4 * rng.standard_normal(n).cumsum() / math.sqrt(n)
    omega0 = shake(0.5 * rng.standard_normal(n))
    # RATTLE's balance is second order in the step: courant sqrt(tol) stands for tol
    opts = {"integrator": DOP853(shake_tol(tol), shake_tol(tol)) if integrator == "dop853"
            else Rattle(50 * math.sqrt(tol), 12 * math.sqrt(tol))}
    run = run_chain(chain, wobbling_tow, theta0, omega0, 0.0, 2.0,
                    t_eval=np.linspace(0, 2, 41), **opts)  # type: ignore[arg-type]
    v_tow = np.array([wobbling_tow(float(t))[1] for t in run.t])
    towed_ke = 0.5 * chain.node_mass[-1] * np.sum(v_tow**2, axis=1)
    ke_max = float(np.max(run.kinetic))
    assert np.max(np.abs(towed_ke - towed_ke[0])) > 1e3 * tol * ke_max  # the term matters
    # over the energy exchanged (issue 25), no gravity: max |W| and max |KE - KE(t0)|
    exchanged = max(float(np.max(np.abs(run.work))),
                    float(np.max(np.abs(run.kinetic - run.kinetic[0]))))
    assert run.relative_energy_residual == pytest.approx(
        float(np.max(np.abs(run.energy_residual))) / exchanged, rel=1e-15)
    if integrator == "dop853":
        within(run.energy_residual, dop853_energy_bound(run), why="DOP853's error control, "
               "summed over its steps")
    else:  # second order: 1.1 to 30 tol over the energy exchanged at courant 50 sqrt(tol)
        within(run.relative_energy_residual, 500 * tol, observed=30 * tol,
               why="RATTLE's second order at courant 50 sqrt(tol)")
    if integrator == "rattle":  # and on a graded chain, to t = 1.8: at t = 1.83 its light
        # tip links snap (tension -11), and there the balance at tol = 1e-10 is set by
        # rounding over 2.5e5 steps, not by the step: 1.3e-8 with the compiled step and
        # 6.5e-9 with the numpy one, where to t = 1.8 it is 12-16 tol at tol = 1e-6, 1e-8
        # and 1e-10 alike (second order)
        graded = run_chain(Chain(n, mu=1.3, length=1.2, end_mass=end_mass, grading=0.5),
                           wobbling_tow, theta0, omega0, 0.0, 1.8, **opts)  # type: ignore
        within(graded.relative_energy_residual, 500 * tol, observed=43 * tol,
               why="RATTLE's second order at courant 50 sqrt(tol), graded")


@pytest.mark.numeric
@pytest.mark.parametrize("integrator, grading", [  # DOP853 at 1e-12: 2 to 3 s
    ("rattle", 0.0), ("rattle", 0.5), pytest.param("dop853", 0.0, marks=pytest.mark.slow),
    pytest.param("dop853", 0.5, marks=pytest.mark.slow)])
def test_positions_and_velocities_are_rebuilt_from_the_towed_end(integrator: str,
                                                                 grading: float) -> None:
    """The reconstruction x_k = x_N - h sum_{i >= k} e_i and its time derivative: every
    chord has length h and the angle theta_k (to rounding), the last node is the towed
    end, and the node velocities are the time derivatives of the node positions (central
    differences of the dense output, to their O(dt^2))."""
    n = 40
    chain = Chain(n, length=3.0, grading=grading)
    rng = np.random.default_rng(1)
    dt = 1e-5  # the random start whips: third derivatives ~ 1e5, dt^2 x_ttt / 6 ~ 3e-6
    centres = np.linspace(0.1, 0.9, 5)
    frames = np.sort(np.concatenate([centres - dt, centres, centres + dt]))
    tow = circle(0.5, 3.0)
    run = run_chain(chain, tow, shake(rng.uniform(-3, 3, n)), rng.standard_normal(n), 0.0, 1.0,
                    t_eval=frames,
                    integrator=own(integrator, rtol=1e-12, atol=1e-12))  # type: ignore[arg-type]
    scale = max(np.max(np.abs(run.x)), np.max(np.abs(run.y)))
    assert np.max(np.abs(run.link_lengths - chain.links)) <= 8 * EPS * scale
    chord = np.arctan2(np.diff(run.y, axis=-1), np.diff(run.x, axis=-1))
    wrapped = np.angle(np.exp(1j * (chord - run.theta)))
    assert np.max(np.abs(wrapped)) < 1e-12
    tows = np.array([tow(float(t)) for t in run.t])
    np.testing.assert_allclose(run.x[:, -1], tows[:, 0, 0], rtol=0, atol=4 * EPS)
    np.testing.assert_allclose(run.vy[:, -1], tows[:, 1, 1], rtol=0, atol=4 * EPS)
    mid = slice(1, None, 3)
    dxdt = (run.x[2::3] - run.x[0::3]) / (2 * dt)
    dydt = (run.y[2::3] - run.y[0::3]) / (2 * dt)
    # the central difference's truncation dt^2 |x_ttt| / 6 (x_ttt from the velocities'
    # second differences; twice it, for the scheme's own O(dt^2) between its positions and
    # velocities), the frames' error over 2 dt (DOP853's dense output: tol (1 + |theta|)
    # per angle, times the length; RATTLE lands on them) and rounding
    for v, d in ((run.vx, dxdt), (run.vy, dydt)):
        x3 = (v[2::3] - 2 * v[1::3] + v[0::3]) / dt**2
        frames_err = (0.0 if integrator == "rattle"
                      else 1e-12 * chain.length * (1 + float(np.max(np.abs(run.theta)))))
        allowed = (2 * dt**2 * float(np.max(np.abs(x3))) / 6 + frames_err / dt
                   + 4 * EPS * scale / dt)
        close(d, v[mid], atol=allowed, why="central differences of the frames: O(dt^2)")


def lagrange_reference(m: np.ndarray, x: np.ndarray, v: np.ndarray, a_tow: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Tensions (N,) and node accelerations (N+1, 2) of a chain in full coordinates.

    Independent of the package's reduced coordinates: the free nodes' 2N accelerations and
    N multipliers from the dense saddle-point system M a = G^T lam, G a = r, where G is the
    Jacobian of the constraints g_k = |x_{k+1} - x_k|^2 / 2 (row k: -d_k at node k, +d_k at
    node k+1, d_k = x_{k+1} - x_k) and r_k = -|v_{k+1} - v_k|^2 (minus d_{N-1} . a_N for the
    last link, whose outer node is the prescribed towed end). The force of link k on node k
    is -lam_k d_k = T_k e_k, so T_k = -lam_k |d_k|.
    """
    n = x.shape[0] - 1
    d, dv = np.diff(x, axis=0), np.diff(v, axis=0)
    G = np.zeros((n, 2 * n))
    r = -np.sum(dv * dv, axis=1)
    for k in range(n):
        G[k, 2 * k:2 * k + 2] = -d[k]
        if k + 1 < n:
            G[k, 2 * k + 2:2 * k + 4] = d[k]
        else:
            r[k] -= d[k] @ a_tow
    K = np.block([[np.diag(np.repeat(m[:n], 2)), -G.T], [G, np.zeros((n, n))]])
    sol = np.linalg.solve(K, np.concatenate([np.zeros(2 * n), r]))
    a = np.vstack([sol[:2 * n].reshape(n, 2), a_tow])
    return -sol[2 * n:] * np.linalg.norm(d, axis=1), a


@pytest.mark.parametrize("grading", [0.0, 1.0])
@pytest.mark.parametrize("end_mass", ["half", "full"])
@pytest.mark.parametrize("n", [2, 3, 5, 8, 13, 20])
def test_right_hand_side_matches_a_full_coordinate_lagrange_chain(end_mass: str, n: int,
                                                                  grading: float) -> None:
    """chain_rhs (theta, omega, W) -> (omega, alpha, P) against the dense Lagrange-multiplier
    chain at random states: tensions, angular accelerations n_k . (a_{k+1} - a_k) / h, and the
    tow's power as the kinetic energy's rate sum_j m_j a_j . v_j over all N+1 nodes."""
    rng = np.random.default_rng(100 * n + len(end_mass))
    worst = 0.0
    for trial in range(10):
        chain = Chain(n, mu=rng.uniform(0.3, 3), length=rng.uniform(0.5, 3),
                      end_mass=end_mass, grading=grading if n >= 4 else 0.0)  # type: ignore
        theta = rng.uniform(-4, 4, n) if trial % 2 else np.cumsum(rng.normal(0, 0.5, n))
        omega = rng.normal(0, 3, n)
        tow = np.array([rng.normal(size=2), rng.normal(size=2), rng.normal(0, 5, size=2)])
        x, y = chain.positions(theta, tow[0])
        vx, vy = chain.velocities(theta, omega, tow[1])
        xs, vs = np.stack([x, y], -1), np.stack([vx, vy], -1)
        T_ref, a_ref = lagrange_reference(chain.node_mass, xs, vs, tow[2])
        nrm = np.stack([-np.sin(theta), np.cos(theta)], -1)
        alpha_ref = np.sum(nrm * np.diff(a_ref, axis=0), axis=1) / chain.links
        power_ref = float(np.sum(chain.node_mass[:, None] * a_ref * vs))

        f = chain_rhs(chain, lambda t, tow=tow: tow)(0.0, np.concatenate([theta, omega, [0.0]]))
        np.testing.assert_array_equal(f[:n], omega)
        T, alpha = chain.angular_accelerations(theta, omega, tow[2])
        np.testing.assert_array_equal(f[n:2 * n], alpha)
        sT = max(1.0, float(np.max(np.abs(T_ref))))
        sa = max(1.0, float(np.max(np.abs(alpha_ref))))
        sp = max(1.0, float(np.sum(chain.node_mass * np.sum(vs * vs, 1))), abs(power_ref))
        worst = max(worst, float(np.max(np.abs(T - T_ref))) / sT,
                    float(np.max(np.abs(alpha - alpha_ref))) / sa,
                    abs(f[-1] - power_ref) / sp)
    assert worst < 1e-11, worst


def test_node_equations_hold_for_the_computed_tensions_and_accelerations() -> None:
    """m_j a_j = T_j e_j - T_{j-1} e_{j-1}, with a_j rebuilt from (theta, omega, alpha)."""
    n = 30
    chain = Chain(n)
    rng = np.random.default_rng(3)
    theta, omega, acc = rng.uniform(-2, 2, n), rng.standard_normal(n), rng.standard_normal(2)
    T, alpha = chain.angular_accelerations(theta, omega, acc)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    nrm = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    # a_k = a_N - h sum_{i >= k} (alpha_i n_i - omega_i^2 e_i)
    inc = chain.h * (alpha[:, None] * nrm - (omega**2)[:, None] * e)
    a = np.vstack([acc - np.cumsum(inc[::-1], axis=0)[::-1], acc])
    force = T[:, None] * e
    force[1:] -= T[:-1, None] * e[:-1]
    np.testing.assert_allclose(chain.node_mass[:-1, None] * a[:-1], force, atol=1e-11)


def test_projection_keeps_a_rigid_motion_and_removes_stretching() -> None:
    n = 12
    chain = Chain(n)
    theta = np.linspace(0.1, 1.0, n)
    x, y = chain.positions(theta, np.array([0.2, -0.1]))
    vx, vy = chain.velocities(theta, np.full(n, 0.7), np.array([0.3, 0.1]))
    th, om, removed = chain.project(x, y, vx, vy)
    np.testing.assert_allclose(th, theta, atol=1e-14)
    np.testing.assert_allclose(om, 0.7, atol=1e-12)
    assert removed == pytest.approx(0.0, abs=1e-28)
    # a velocity field that stretches one link: the projection makes it rigid
    vx2 = vx.copy()
    vx2[:5] -= 0.5
    th, om, removed = chain.project(x, y, vx2, vy)
    ux, uy = chain.velocities(th, om, np.array([vx2[-1], vy[-1]]))
    dist = 0.5 * float(np.sum(chain.node_mass * ((ux - vx2) ** 2 + (uy - vy) ** 2)))
    assert removed > 0 and removed == pytest.approx(dist, rel=1e-12)
    # it is the closest rigid-link velocity in the mass metric: any other is farther
    rng = np.random.default_rng(4)
    for _ in range(20):
        wx, wy = chain.velocities(th, om + 0.01 * rng.standard_normal(n), [vx2[-1], vy[-1]])
        assert 0.5 * np.sum(chain.node_mass * ((wx - vx2) ** 2 + (wy - vy) ** 2)) > dist
    # projection inputs are not modified
    assert vx2[0] == vx[0] - 0.5


# --- the pseudosolution's tow and scenes ---------------------------------------------


@pytest.mark.parametrize("kink", [0.0, 4 / 9, 1.3])
@pytest.mark.parametrize("scene", ["sym", "pull", (0.3, -0.2)])
def test_tow_is_the_pseudosolution_at_s_equals_L(kink: float, scene) -> None:
    ps = ss.Pseudosolution.from_kink(kink, ss.StringParams(1.2, 2.0, 1.7), scene=scene)
    tow = PseudosolutionTow(ps)
    ts = np.linspace(-0.99, 0.99, 41) * ps.half_window
    got = np.array([tow(t) for t in ts])
    f = ps.evaluate(ps.params.length, ts, ("x", "y", "vx", "vy", "ax", "ay"))
    want = np.stack([np.stack([f[a], f[b]], -1) for a, b in (("x", "y"), ("vx", "vy"),
                                                             ("ax", "ay"))], 1)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))


def test_pseudo_energy_matches_adaptive_quadrature() -> None:
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t = np.array([-0.7, -0.2, 0.0, 0.4])
    ke, power = pseudo_energy(ps, t)

    def speed2(s: float, tt: float) -> float:
        f = ps.evaluate(s, tt, ("vx", "vy"))
        return float(f["vx"] ** 2 + f["vy"] ** 2)

    ref = []
    for tt, sm in zip(t, ps.splice_point(t), strict=True):
        pieces = [(0.0, float(sm)), (float(sm), 1.0)] if sm > 0 else [(0.0, 1.0)]
        ref.append(sum(0.5 * quad(speed2, a, b, args=(tt,), epsabs=1e-13, epsrel=1e-12,
                                  limit=200)[0] for a, b in pieces))
    np.testing.assert_allclose(ke, ref, rtol=1e-9)
    # at t = 0 (sym scene): |v| = 2 (1 - s^(1/4)), KE = 2/15
    assert ke[2] == pytest.approx(2 / 15, rel=1e-7)
    end = ps.evaluate(1.0, t, ("sigma", "phi", "vx", "vy"))
    np.testing.assert_allclose(
        power, end["sigma"] * (np.cos(end["phi"]) * end["vx"] + np.sin(end["phi"]) * end["vy"]))


@pytest.mark.parametrize("kink", [0.0, 4 / 9])
def test_the_bulk_balances_energy_exactly(kink: float) -> None:
    """d/dt of the bulk's KE over [s_m, L] = tow power - the flux out through the splice
    point, sigma t.v + ds_m/dt mu |v|^2/2: the bulk is exact. (The whole pseudosolution does
    not balance; its end piece is not a solution.) Checks the energy quadrature too."""
    ps = ss.Pseudosolution.from_kink(kink)
    h = 1e-5
    u, wq = np.polynomial.legendre.leggauss(60)
    u, wq = 0.5 * (u + 1), 0.5 * wq

    def ke(tt: float) -> float:
        m = float(ps.splice_point(tt))
        s = m + (1 - m) * u**4
        f = ps.evaluate(s, tt, ("vx", "vy"))
        return 0.5 * float(np.sum(wq * 4 * (1 - m) * u**3 * (f["vx"] ** 2 + f["vy"] ** 2)))

    for t in (-0.6, -0.2, 0.3):
        sm = ps.splice_point(t)
        _, power = pseudo_energy(ps, np.array([t]))
        b = ps.evaluate(sm, t, ("sigma", "phi", "vx", "vy"), piece="bulk")
        flux = (b["sigma"] * (np.cos(b["phi"]) * b["vx"] + np.sin(b["phi"]) * b["vy"])
                + ps.splice_speed(t) * (b["vx"] ** 2 + b["vy"] ** 2) / 2)
        dke = (ke(t + h) - ke(t - h)) / (2 * h)
        assert dke == pytest.approx(float(power[0] - flux), abs=1e-9)


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", [  # the order is the chain's: RATTLE shows it, 10x cheaper
    "rattle", pytest.param("dop853", marks=pytest.mark.slow)])
@pytest.mark.parametrize("end_mass, order", [("half", 2.0), ("full", 1.0)])
def test_end_masses_set_the_order_on_a_smooth_motion(end_mass: str, order: float,
                                                     integrator: str) -> None:
    """A chain spinning about its towed end, which oscillates: half end masses converge at
    second order, full ones at first (docs/simulation.md has the longer table)."""

    def tow(t: float) -> np.ndarray:
        return np.array([[0.05 * math.sin(2 * t), 0.0], [0.1 * math.cos(2 * t), 0.0],
                         [-0.2 * math.sin(2 * t), 0.0]])

    X = {}
    for n in (25, 50, 100):
        run = run_chain(Chain(n, end_mass=end_mass), tow, np.zeros(n), shake(np.full(n, 2.0)),
                        0.0, 1.0, t_eval=[0.5, 1.0],
                        integrator=own(integrator, rtol=1e-12, atol=1e-12, courant=0.1))  # type: ignore[arg-type]
        X[n] = np.stack([run.x[:, :: n // 25], run.y[:, :: n // 25]])
    d1 = np.max(np.abs(X[50] - X[25]))
    d2 = np.max(np.abs(X[100] - X[50]))
    close(math.log2(d1 / d2), order, atol=0.15, why="the end masses' order")


def test_default_window_is_where_the_splice_point_is_at_0_8_L() -> None:
    for kink in (0.0, 4 / 9, 1.5):
        ps = ss.Pseudosolution.from_kink(kink)
        t0, t1 = default_window(ps)
        assert t1 == -t0
        np.testing.assert_allclose(ps.splice_point([t0, t1]), DEFAULT_START_SPLICE, rtol=1e-14)


def test_an_odd_number_of_frames_has_t_equals_0_exactly() -> None:
    # raw linspace leaves -5.6e-17 in the middle of this kink's default window (a few 1e-17
    # to 1e-16 for many kinks): a frame beside t = 0, with error 1 where t = 0's is NaN
    # (infinite a_ps)
    ps = ss.Pseudosolution.from_kink(1.05 - 1e-9)
    t0, t1 = default_window(ps)
    assert np.linspace(t0, t1, 101)[50] != 0.0
    sim = simulate_model(ps, n=10, frames=101)
    assert sim.t[50] == 0.0 and math.isnan(sim.free_end_acceleration_error[50])
    np.testing.assert_array_equal(np.delete(sim.t, 50), np.delete(np.linspace(t0, t1, 101), 50))
    assert np.all(sim.t[~np.isnan(sim.free_end_acceleration_error)] != 0.0)


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
@pytest.mark.parametrize("kink", [0.0, 4 / 9])
def test_simulation_of_a_scene(kink: float, integrator: str) -> None:
    sim = simulate(kink, n=20, frames=5, integrator=own(integrator, rtol=1e-6, atol=1e-6))
    nt, n = 5, 20
    assert sim.run.x.shape == sim.pseudo_x.shape == (nt, n + 1)
    assert sim.run.tension.shape == sim.pseudo_sigma.shape == (nt, n)
    assert sim.t[0] == sim.t0 and sim.t[-1] == sim.t1
    # the chain starts on the pseudosolution (up to its O(h^2) chord shortening)
    assert sim.deviation[0] < 2e-3  # measured 7.7e-5 (kink 0), 8.7e-6 (kink 4/9)
    assert sim.free_end_distance[0] <= sim.deviation[0] + 1e-15
    np.testing.assert_array_equal(
        np.hypot(*(sim.free_end - sim.pseudo_free_end).T), sim.free_end_distance)
    # DOP853 to its tolerance; RATTLE's O(dt^2) at its default step
    if integrator == "dop853":
        within(sim.energy_residual, dop853_energy_bound(sim.run), why="DOP853's error "
               "control, summed over its steps")
    else:
        within(sim.energy_residual, 1e-3, observed=9.4e-5, why="RATTLE at its default step")
    # the least tension is tracked over every accepted step, so it is at most the frames'
    # least; compression is flagged exactly when it is negative
    assert sim.run.min_tension <= float(np.min(sim.run.tension))
    assert sim.compression == (sim.run.min_tension < 0)
    assert sim.E == pytest.approx(float(ss.solve(kink).E))
    # the free end's relative acceleration error, undefined only at t = 0 (A ~ |t|^(-2/3))
    assert sim.t[2] == 0.0
    err = sim.free_end_acceleration_error
    assert np.isnan(err[2]) and np.all(np.isfinite(np.delete(err, 2)))
    a_c, a_p = sim.free_end_acceleration, sim.pseudo_free_end_acceleration
    np.testing.assert_allclose(a_c, sim.run.tension[:, :1] / sim.run.chain.node_mass[0]
                               * np.stack([np.cos(sim.run.theta[:, 0]),
                                           np.sin(sim.run.theta[:, 0])], -1), rtol=1e-15)
    np.testing.assert_allclose(
        err[0], np.linalg.norm(a_c[0] - a_p[0]) / np.linalg.norm(a_p[0]), rtol=1e-14)
    f = ss.Pseudosolution.from_kink(kink).evaluate(0.0, sim.t[0], ("ax", "ay"))
    np.testing.assert_array_equal(a_p[0], [f["ax"], f["ay"]])
    # the towed end is the pseudosolution's, exactly
    np.testing.assert_allclose(sim.run.x[:, -1], sim.pseudo_x[:, -1], atol=1e-14)
    np.testing.assert_allclose(sim.run.y[:, -1], sim.pseudo_y[:, -1], atol=1e-14)


def test_a_kinked_start_loses_energy_of_order_h_to_the_projection() -> None:
    """The links beside the kink stretch at O(1) speed; projecting that out costs O(h).

    At the default t0, s_m = 0.8 L is a node of every chain here, so the ratio is clean.
    That node takes the mean of the two sides' velocities (``start_data``), so the link
    before it stretches as fast as the one after it shortens: the projection's impulses
    stay local, and it removes 19x less than with one side's velocity at the node, as
    before (1.7e-5 against 3.2e-4 at N = 100), still 41x more than for continuous tangents.
    """
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t0, _ = default_window(ps)
    removed = []
    for n in (100, 200, 400, 800):
        chain = Chain(n)
        f = start_data(ps, chain.s, t0)  # as simulate starts: the splice node at the mean
        removed.append(chain.project(f["x"], f["y"], f["vx"], f["vy"])[2])
    ratios = np.array(removed[:-1]) / removed[1:]
    for r in ratios:  # first order, approaching 2 (2.00 to 2.02; second order would be 4)
        between(r, 1.8, 2.2, why="first order in h")
    # continuous tangents: no velocity jump, much less to remove
    ps0 = ss.Pseudosolution.from_kink(0.0)
    chain = Chain(100)
    f = ps0.evaluate(chain.s, default_window(ps0)[0], ("x", "y", "vx", "vy"))
    within(chain.project(f["x"], f["y"], f["vx"], f["vy"])[2] / removed[0], 0.25,
           observed=0.024, why="a kink's projection removes far more")


def test_progress_reports_increasing_times() -> None:
    seen: list[float] = []
    ps = ss.Pseudosolution.from_kink(0.3)
    simulate_model(ps, n=10, t0=-0.5, t1=-0.3, frames=3, integrator=DOP853(1e-5, 1e-5),
                   progress=seen.append)
    assert seen and seen[-1] == -0.3 and np.all(np.diff(seen) > 0)


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_compression_between_frames_is_found(integrator: str) -> None:
    """The least tension is tracked at every accepted step, not only at the frames: a
    straight chain pulled along itself at a(t) = cos(2 pi t) has sigma = mu a(t) s, positive
    at both frames t = 0, 1 and -mu s at t = 1/2, in the link at the towed end."""
    n, mu = 8, 1.3
    chain = Chain(n, mu=mu)
    w = 2 * math.pi

    def tow(t: float) -> np.ndarray:
        return np.array([[-math.cos(w * t) / w**2, 0.0], [math.sin(w * t) / w, 0.0],
                         [math.cos(w * t), 0.0]])

    run = run_chain(chain, tow, np.zeros(n), np.zeros(n), 0.0, 1.0, t_eval=[0.0, 1.0],
                    max_step=0.01,
                    integrator=own(integrator, rtol=1e-10, atol=1e-10))  # type: ignore[arg-type]
    assert np.min(run.tension) > 0  # the frames see no compression
    # some step lands within max_step/2 of t = 1/2, where -cos(w t) is within
    # (w max_step / 2)^2 / 2 of its least (4.9e-4)
    close(run.min_tension, -mu * chain.s_link[-1], rtol=(w * 0.01 / 2) ** 2 / 2,
          why="the steps sample the least tension")
    close(run.min_tension_time, 0.5, atol=0.01 / 2, why="the nearest step to t = 1/2")
    assert run.min_tension_s == chain.s_link[-1]
    # and at t0 itself when t0 is not a frame: from t = 1/2 on, a(t) > -1
    run = run_chain(chain, tow, np.zeros(n), np.zeros(n), 0.5, 1.0, t_eval=[1.0],
                    integrator=own(integrator, rtol=1e-10, atol=1e-10))  # type: ignore[arg-type]
    assert run.min_tension_time == 0.5
    assert run.min_tension == pytest.approx(-mu * chain.s_link[-1], rel=1e-12)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("first_turn", [  # N = 3200, 1 s each: 2.7, the overflow, stays
    pytest.param(FIRST_TURN, marks=pytest.mark.slow), 2.7])
def test_a_fine_kinked_start_raises_no_floating_point_warnings(
        monkeypatch: pytest.MonkeyPatch, first_turn: float) -> None:
    """After a kinked start is projected, the link beside the kink spins at |omega| ~ 1/h;
    DOP853's own first trial step turned it by 2.7 rad (N = 3200) and its error estimate
    overflowed into "invalid value" warnings. The first step now turns no link by more than
    FIRST_TURN rad; and a trial step that does overflow (first_turn = 2.7, close to
    DOP853's own choice, overflows on x86-64) is rejected silently."""
    import scipy.integrate

    import stringsplice.integrators.engine as integrators_module

    monkeypatch.setattr(integrators_module, "FIRST_TURN", first_turn)
    seen: dict[str, object] = {}
    real = scipy.integrate.DOP853  # chain imports it when the integrator is chosen

    def spy(*args: object, **kwargs: object) -> object:
        seen.update(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(scipy.integrate, "DOP853", spy)
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t0, _ = default_window(ps)
    sim = simulate_model(ps, n=3200, t0=t0, t1=t0 + 0.004, frames=3,
                         integrator=DOP853(1e-10, 1e-10))
    chain = sim.run.chain
    f = start_data(ps, chain.s, t0)
    _, omega0, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
    w_max = float(np.max(np.abs(omega0)))
    assert w_max * chain.h > 0.1  # the fast link this is about
    assert seen["first_step"] == pytest.approx(first_turn / w_max, rel=1e-15)
    assert np.all(np.isfinite(sim.run.theta))


# --- errors ------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 0, -3, 2.5, True, "4"])
def test_too_few_links(n) -> None:
    with pytest.raises(ss.ParameterError, match="at least 2 links"):
        Chain(n)
    with pytest.raises(ss.ParameterError):
        simulate(0.0, n=n)


@pytest.mark.parametrize("which", ["t0", "t1"])
@pytest.mark.parametrize("frac", [1.0, -1.0, 1.5, -7.0])
def test_times_at_or_beyond_the_singular_edges_are_refused(which: str, frac: float) -> None:
    ps = ss.Pseudosolution.from_kink(0.0)
    T = ps.half_window
    times = {"t0": -0.5 * T, "t1": 0.5 * T}
    times[which] = frac * T
    with pytest.raises(ss.DomainError, match=f"{which} = .* outside the open window") as info:
        simulate_model(ps, n=4, **times)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("t0, t1", [(0.2, 0.2), (0.3, -0.3), (math.nan, 0.1), (0.0, math.inf)])
def test_bad_window(t0: float, t1: float) -> None:
    ps = ss.Pseudosolution.from_kink(0.2)
    with pytest.raises(ss.DomainError):
        check_window(ps, t0, t1)


@pytest.mark.parametrize("name", ["rtol", "atol"])
@pytest.mark.parametrize("value", [0.0, -1e-8, math.nan, math.inf])
def test_bad_tolerances(name: str, value: float) -> None:
    with pytest.raises(ss.ParameterError, match=name):
        DOP853(**{name: value})


def test_rtol_below_the_integrators_floor_is_refused() -> None:
    with pytest.raises(ss.ParameterError, match="100\\*eps"):
        simulate(0.0, n=4, integrator=DOP853(rtol=1e-16))


@pytest.mark.parametrize("name", ["rtol", "atol", "courant", "max_turn"])
def test_a_setting_of_another_integrator_is_refused(name: str) -> None:
    """Issue 18: simulate(rtol=...) meant nothing under rattle; the settings are the
    integrator's own, and one of another integrator is refused, naming its owner."""
    other = "dop853" if name in ("courant", "max_turn") else "rattle"
    with pytest.raises(ss.ParameterError, match=f"{name} is a setting of "):
        simulate(0.0, n=4, **{name: 0.1})
    with pytest.raises(ss.ParameterError, match=f"{name} is a setting of .*, not of {other}"):
        integrator_named(other, **{name: 0.1})


@pytest.mark.parametrize("frames", [1, 0, 2.0, True])
def test_bad_frames(frames) -> None:
    with pytest.raises(ss.ParameterError, match="frames"):
        simulate(0.0, n=4, frames=frames)


def test_bad_tow_and_state() -> None:
    chain = Chain(3)
    with pytest.raises(ss.ParameterError, match="shape \\(3, 2\\)"):
        run_chain(chain, lambda t: np.zeros(6), np.zeros(3), np.zeros(3), 0, 1)
    with pytest.raises(ss.ParameterError, match="theta0"):
        run_chain(chain, fixed, np.zeros(4), np.zeros(3), 0, 1)
    with pytest.raises(ss.ParameterError, match="t_eval"):
        run_chain(chain, fixed, np.zeros(3), np.zeros(3), 0, 1, t_eval=[0.5, 2.0])
    with pytest.raises(ss.DomainError):
        run_chain(chain, fixed, np.zeros(3), np.zeros(3), 1, 0)
    with pytest.raises(ss.ParameterError, match="end_mass"):
        Chain(3, end_mass="none")  # type: ignore[arg-type]


def test_a_tow_that_goes_non_finite_fails_with_the_time() -> None:
    def tow(t: float) -> np.ndarray:
        return np.full((3, 2), math.nan) if t > 0.5 else np.zeros((3, 2))

    with pytest.raises(SimulationFailed, match="not finite at t = ") as info:
        run_chain(Chain(4), tow, np.zeros(4), np.ones(4), 0.0, 1.0)
    assert info.value.t > 0.5
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, ss.StringspliceError)


@pytest.mark.parametrize("integrator", ["euler", "RATTLE", "", None])
def test_unknown_integrator(integrator: object) -> None:
    with pytest.raises(ss.ParameterError, match="integrator must be one of"):
        simulate(0.0, n=4, integrator=integrator)
    with pytest.raises(ss.ParameterError, match="integrator must be one of"):
        run_chain(Chain(3), fixed, np.zeros(3), np.zeros(3), 0, 1,
                  integrator=integrator)  # type: ignore[arg-type]


@pytest.mark.parametrize("grading", [-0.1, 1.01, math.nan, math.inf, "x", True])
def test_grading_out_of_range(grading: object) -> None:
    with pytest.raises(ss.ParameterError, match="grading must be"):
        Chain(40, grading=grading)  # type: ignore[arg-type]


@pytest.mark.parametrize("n, grading", [(4, 0.5), (5, 0.5), (20, 0.1), (2, 1.0)])
def test_a_chain_too_short_for_its_grading(n: int, grading: float) -> None:
    with pytest.raises(ss.ParameterError, match="too short for grading") as info:
        Chain(n, grading=grading)
    assert "\n" not in str(info.value)
    need = int(str(info.value).split("use n >= ")[1].split()[0])
    Chain(need, grading=grading)  # the n the message asks for is enough
    with pytest.raises(ss.ParameterError, match="too short"):
        Chain(need - 1, grading=grading)


@pytest.mark.parametrize("courant", [0.0, -0.5, 1.5, math.nan])
def test_a_courant_number_the_scheme_cannot_take(courant: float) -> None:
    with pytest.raises(ss.ParameterError, match="courant must be in \\(0, 1\\]"):
        run_chain(Chain(3), fixed, np.zeros(3), np.zeros(3), 0, 1,
                  integrator=Rattle(courant=courant))


def test_a_step_too_small_for_the_window_says_what_to_change() -> None:
    """A chain whose links turn so fast that the run would take more than MAX_WORK."""
    chain = Chain(10)
    with pytest.raises(ss.ParameterError, match=r"more than the 2e\+09.*use fewer links") as info:
        run_chain(chain, fixed, np.zeros(10), np.full(10, 1e9), 0.0, 1.0)
    assert "\n" not in str(info.value)


def test_rattle_refuses_a_step_newton_cannot_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    import stringsplice.rattle as rattle

    monkeypatch.setattr(rattle, "MAX_NEWTON", 0)
    with pytest.raises(SimulationFailed, match="lower courant .* or use the dop853 integrator"):
        run_chain(Chain(6), circle(0.3, 4.0), np.zeros(6), np.ones(6), 0.0, 0.1)


def test_unknown_start() -> None:
    with pytest.raises(ss.ParameterError, match="start must be one of"):
        simulate(0.0, n=4, start="energy")  # type: ignore[arg-type]


def test_start_models_agree_on_a_rigid_motion_and_differ_on_a_stretching_one() -> None:
    """Both starts keep a velocity field that keeps the links' lengths; for one that
    stretches a link, "links" keeps every link's normal rate and so moves more energy
    than the mass-metric projection, which is the nearest rigid-link velocity."""
    n = 12
    chain = Chain(n, grading=0.7)
    theta = np.linspace(0.1, 1.0, n)
    x, y = chain.positions(theta, np.array([0.2, -0.1]))
    vx, vy = chain.velocities(theta, np.full(n, 0.7), np.array([0.3, 0.1]))
    for start in ("mass", "links"):
        th, om, removed = chain.project(x, y, vx, vy, start)  # type: ignore[arg-type]
        np.testing.assert_allclose(om, 0.7, atol=1e-12)
        assert removed == pytest.approx(0.0, abs=1e-28)
    vx2 = vx.copy()
    vx2[:5] -= 0.5
    _, om_m, rm = chain.project(x, y, vx2, vy, "mass")
    _, om_l, rl = chain.project(x, y, vx2, vy, "links")
    c, s = np.cos(theta), np.sin(theta)
    np.testing.assert_allclose(om_l, (-s * np.diff(vx2) + c * np.diff(vy)) / chain.links)
    assert 0 < rm < rl
    assert np.max(np.abs(om_m - om_l)) > 0.1


@pytest.mark.numeric
@pytest.mark.parametrize("integrator", [  # the discretization's error: RATTLE shows it
    "rattle", pytest.param("dop853", marks=pytest.mark.slow)])
def test_a_graded_chain_agrees_with_a_uniform_one_on_a_smooth_spin(integrator: str) -> None:
    """The spinning chain with an oscillating towed end, uniform and graded: compared at
    common material points s (interpolated along the chain), the two agree to their
    O(h^2) discretization errors, which shrink 4x per doubling of N."""

    def tow(t: float) -> np.ndarray:
        return np.array([[0.05 * math.sin(2 * t), 0.0], [0.1 * math.cos(2 * t), 0.0],
                         [-0.2 * math.sin(2 * t), 0.0]])

    s_common = np.linspace(0, 1, 41)
    gaps = []
    for n in (40, 80):
        runs = [run_chain(Chain(n, grading=g), tow, np.zeros(n), shake(np.full(n, 2.0)), 0.0, 1.0,
                          t_eval=[1.0], **TIGHT[integrator])  # type: ignore[arg-type]
                for g in (0.0, 0.8)]
        X = [np.interp(s_common, r.chain.s, r.x[-1]) + 1j * np.interp(s_common, r.chain.s,
                                                                      r.y[-1]) for r in runs]
        gaps.append(float(np.max(np.abs(X[0] - X[1]))))
    assert gaps[0] < 2e-3
    between(gaps[0] / gaps[1], 2.5, 5.5, why="O(h^2): 4x per doubled N")


@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_the_free_ends_greatest_speed_is_tracked_at_every_step(integrator: str) -> None:
    """The straight pull: the free end moves at a t, fastest at t1, where it is at
    x_N - L e; and never slower than at any frame."""
    a, angle = 0.7, 0.3
    run = run_chain(Chain(8, length=2.0), straight_pull(a, angle), np.full(8, angle),
                    np.zeros(8), 0.0, 1.0, t_eval=[0.0, 0.5, 1.0],
                    integrator=integrator)  # type: ignore[arg-type]
    assert run.tip_max_speed == pytest.approx(a, rel=1e-12)
    assert run.tip_max_time == 1.0
    assert run.tip_max_x == pytest.approx((1.0 + 0.5 * a - 2.0) * math.cos(angle), rel=1e-12)
    assert run.tip_max_y == pytest.approx((1.0 + 0.5 * a - 2.0) * math.sin(angle), rel=1e-12)


@pytest.mark.parametrize("start", ["mass", "links"])
def test_a_node_on_the_splice_point_starts_the_same_for_the_kink_and_the_float_below(
        start: str) -> None:
    """The default window puts s_m(t0) = 0.8 L on node 16 of 20. The velocity jumps there,
    and before, which side the node took depended on the last bits of s_m(t0): kink 0.9
    and the float below it gave deviations at t = 0 of 0.527 and 0.467 under "links" at
    N = 800. Now the node takes the mean of the two sides, and the two kinks start alike."""
    runs = []
    for kink in (0.9, float(np.nextafter(0.9, 0.0))):
        ps = ss.Pseudosolution.from_kink(kink)
        t0, _ = default_window(ps)
        chain = Chain(20)
        f0 = start_data(ps, chain.s, t0)
        # the mean of the two pieces' velocities at the node, each evaluated on its own
        sm = float(ps.splice_point(t0))
        assert abs(chain.s[16] - sm) < 1e-15
        end = ps.evaluate(chain.s[16], t0, ("vx",), piece="end")["vx"]
        bulk = ps.evaluate(chain.s[16], t0, ("vx",), piece="bulk")["vx"]
        assert abs(float(end - bulk)) > 0.1  # a real jump
        assert f0["vx"][16] == pytest.approx(0.5 * float(end + bulk), rel=1e-14)
        plain = ps.evaluate(np.delete(chain.s, 16), t0, ("vx",))["vx"]
        np.testing.assert_array_equal(np.delete(f0["vx"], 16), plain)  # the others as sampled
        runs.append(simulate_model(ps, n=20, frames=3, start=start))  # type: ignore[arg-type]
    a, b = runs
    np.testing.assert_allclose(a.run.omega[0], b.run.omega[0], rtol=0, atol=1e-9)
    assert a.deviation[1] == pytest.approx(b.deviation[1], abs=1e-9)
