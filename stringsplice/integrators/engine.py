"""The integrators' numerics: their runs, the work bound, and ``ChainRun``.

The declarations (the classes ``Rattle`` and ``DOP853``, whose fields are their settings)
are light modules of this package (``rattle``, ``dop853``); their ``run`` calls
:class:`RattleRun` or :class:`DOP853Run` here (``self`` the declaration), so that the
command line reads them without numpy. ``run.run_chain`` takes any integrator (the
protocol ``protocol.Integrator``) and makes the :class:`ChainRun` (``chain_run``), which
keeps the object, so what a file or a table records (``registry.described``) is what ran.
This module imports no declaration and not the registry (they import it, lazily).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..chain import FIRST_TURN, Chain, SimulationFailed, TowMotion, chain_rhs, tow_array
from ..errors import DomainError, ParameterError, plain
from ..forces import stiffness_step
from ..freechain import free_run, free_start
from ..loads import check_free, is_free, scene_forces, towed_tensions
from ..model import evenly_spaced
from ..rattle import Geometry, State, StepFailed, cfl_step, integrate
from ..reprs import summary_repr
from .protocol import Integrator, Progress, RunStats

if TYPE_CHECKING:
    from scipy.integrate import DOP853 as ScipyDOP853

FloatArray = NDArray[np.float64]

#: The most work a chain run may take, in link-steps: estimated steps x (N + STEP_OVERHEAD)
#: x the integrator's ``step_cost`` (``check_work``). 2e9 is about 5 times the largest
#: default-window run the command line allows (N = 10^4: 4.6e8) and about 6 minutes at the
#: 1.7e-7 s a link-step RATTLE takes on the shared 2-core machine (N = 1600).
MAX_WORK = 2e9
#: What a step costs besides its links, in links: the driver and the tow's evaluation
#: (measured 1.3e-4 s a RATTLE step at N = 10 to 400, against 1.7e-7 s a link).
STEP_OVERHEAD = 800
#: The coarsest float64 spacing of the run's times, as a fraction of its step (or of the
#: frames' spacing, if finer): above it each step's t + dt is rounded by more than 0.1%
#: (at t ~ 1e15 tau, spacing 0.125, RATTLE said "lower courant", DOP853 ran on t + dt ==
#: t).
CLOCK_RESOLUTION = 1e-3
EPS = float(np.finfo(np.float64).eps)


class RattleRun:
    """``integrators.rattle.Rattle.run``: RATTLE (module ``rattle``) landing on the frames,
    ``self`` the Rattle with its settings."""

    @staticmethod
    def run(self: Any, chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
            t0: float, t1: float, frames: FloatArray, max_step: float,
            progress: Progress) -> tuple[FloatArray | NodeStates, RunStats]:
        if is_free(tow):  # nothing prescribes node N (module freechain)
            return free_chain_run(self, chain, tow, theta0, omega0, t0, frames, max_step,
                                  progress)
        tw0 = tow_array(tow, t0)
        geo = Geometry(chain.links, chain._inv_mass, chain.mu, chain.gravity,
                       wave_weight=chain.wave_weight)
        state = _rattle_state(chain, theta0, omega0, tw0)
        model = scene_forces(chain, tow)
        # bending's or stretch's own step limit (module forces) joins the work estimate
        stiff = stiffness_step(chain, self.courant) if model is not None else math.inf
        check_work(chain, tow, state, t0, frames, self, min(max_step, stiff))

        def tow_checked(t: float) -> FloatArray:
            return tow_array(tow, t)

        try:
            res = integrate(geo, tow_checked, state, frames, t0, courant=self.courant,
                            max_turn=self.max_turn, max_step=max_step, progress=progress,
                            forces=model)
        except StepFailed as e:
            raise SimulationFailed(
                f"RATTLE could not take a step: {e}; lower courant (now {plain(self.courant)}) or "
                f"max_turn (now {plain(self.max_turn)}), or use the dop853 integrator",
                math.nan) from None
        if not (np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.vx))):
            raise SimulationFailed("the chain's state became non-finite", math.nan)
        theta = np.unwrap(np.arctan2(np.diff(res.y, axis=-1), np.diff(res.x, axis=-1)),
                          axis=-1)
        # link 0's angle as followed through every step (from theta0[0]), the others
        # relative to it
        theta += (theta0[0] - math.atan2(math.sin(theta0[0]), math.cos(theta0[0]))
                  + res.angle - theta[:, 0])[:, None]
        tows = np.array([tow_array(tow, float(t)) for t in frames])
        m_tow = float(chain.node_mass[-1])
        own = 0.5 * m_tow * (np.sum(tows[:, 1] ** 2, axis=-1) - float(tw0[1] @ tw0[1]))
        if chain.gravity:  # and lifts it: m_N g (y_N - y_N(t0))
            own = own + m_tow * chain.gravity * (tows[:, 0, 1] - tw0[0, 1])
        v, tm, i = res.min_tension
        low = (v, tm, float(chain.s_link[i]))
        stats = RunStats(low, res.tip_max, res.nsolves, res.nsteps, res.wall_time,
                         res.cpu_time, res.tension_rounding)
        if chain.stretch is not None:  # node states: the links' lengths are the strain's
            return NodeStates(theta, res.x, res.y, res.vx, res.vy, res.work + own), stats
        c, s = np.cos(theta), np.sin(theta)
        omega = (c * np.diff(res.vy, axis=-1) - s * np.diff(res.vx, axis=-1)) / chain.links
        states = np.concatenate([theta, omega, (res.work + own)[:, None]], axis=-1)
        return states, stats


def free_chain_run(rattle: Any, chain: Chain, tow: Any, theta0: FloatArray,
                   omega0: FloatArray, t0: float, frames: FloatArray, max_step: float,
                   progress: Progress) -> tuple[NodeStates, RunStats]:
    """``RattleRun.run`` for a free or pulled towed end (``loads.FreeEnd``, module
    ``freechain``): node states, their tensions the free chain's."""
    check_free(chain, rattle.name)
    start = free_start(chain, tow, theta0, omega0, t0)
    stiff = stiffness_step(chain, rattle.courant) if chain.elastic else math.inf
    check_work(chain, tow, start[0], t0, frames, rattle, min(max_step, stiff))
    try:
        out = free_run(chain, tow, start, theta0, t0, frames,
                       (rattle.courant, rattle.max_turn, max_step), progress)
    except StepFailed as e:
        raise SimulationFailed(f"RATTLE could not take a step: {e}; lower courant (now "
                               f"{plain(rattle.courant)}) or max_turn (now "
                               f"{plain(rattle.max_turn)})", math.nan) from None
    if not (np.all(np.isfinite(out.x)) and np.all(np.isfinite(out.vx))):
        raise SimulationFailed("the chain's state became non-finite", math.nan)
    res = out.result
    v, tm, i = res.min_tension
    stats = RunStats((v, tm, float(chain.s_link[i])), res.tip_max, res.nsolves, res.nsteps,
                     res.wall_time, res.cpu_time, res.tension_rounding)
    tension = None if chain.stretch is not None else out.tension
    return NodeStates(out.theta, out.x, out.y, out.vx, out.vy, out.work, tension), stats


def tow_step(chain: Chain, tow: TowMotion, times: FloatArray, courant: float) -> float:
    """The CFL step the tow's own motion implies: courant h_min / c, c^2 = T / mu with the
    tension a towed string needs, T / mu ~ L max|a| + max|v|^2 + g L over ``times`` (a
    start at rest without gravity has no tension yet, and its first step says nothing)."""
    tows = np.array([tow_array(tow, float(t)) for t in times])
    c2 = (chain.length * float(np.max(np.hypot(tows[:, 2, 0], tows[:, 2, 1])))
          + float(np.max(np.sum(tows[:, 1] ** 2, axis=-1))) + chain.gravity * chain.length)
    return courant * float(np.min(chain.links)) / math.sqrt(c2) if c2 > 0 else math.inf


def check_work(chain: Chain, tow: TowMotion, state: State, t0: float, frames: FloatArray,
               integrator: Integrator, max_step: float = math.inf) -> None:
    """Refuse, before the run, one whose estimated work is above MAX_WORK: steps = the
    window over the least of the start's step at the integrator's limits (RATTLE's courant
    and max_turn; DOP853's stability, courant and max_turn 1), the tow's CFL step
    (``tow_step``, at up to 1001 of the frames) and ``max_step``, plus the frames; work =
    steps x (N + STEP_OVERHEAD) x the integrator's ``step_cost`` (1 if it has none).
    ParameterError saying what to change."""
    span = float(frames[-1]) - t0
    if not span > 0:
        return
    name = integrator.name
    courant = float(getattr(integrator, "courant", 1.0))
    geo = Geometry(chain.links, chain._inv_mass, chain.mu, chain.gravity,
                   wave_weight=chain.wave_weight)
    dt = cfl_step(geo, state, courant, float(getattr(integrator, "max_turn", 1.0)))
    sample = frames[np.unique(np.linspace(0, frames.size - 1, min(frames.size, 1001)
                                          ).astype(int))]
    step = min(dt, max_step, tow_step(chain, tow, np.concatenate([[t0], sample]), courant))
    spacing = float(np.spacing(max(abs(t0), abs(float(frames[-1])))))
    fine = min(step, span / frames.size)  # the step, or the frames' spacing if finer
    if spacing > CLOCK_RESOLUTION * fine:
        raise ParameterError(
            f"times near {max(abs(t0), abs(float(frames[-1]))):.3g} tau are {spacing:.2g} "
            f"apart in float64, too coarse for the run's steps and frames of about "
            f"{fine:.2g} (t + dt rounds): shift the clock, so that the run's times are "
            "near 0")
    steps = span / step + frames.size if step > 0 else math.inf
    work = steps * (chain.n + STEP_OVERHEAD) * float(getattr(integrator, "step_cost", 1.0))
    if not work <= MAX_WORK:
        fix = "fewer links, a smaller grading or the rattle integrator" if name != "rattle" \
            else "fewer links or a smaller grading"
        raise ParameterError(
            f"this run would take about {steps:.2g} {name} steps (of {step:.2g} over the "
            f"{span:.3g} tau window) on {chain.n} links, {work:.2g} link-steps, more than "
            f"the {MAX_WORK:.0e} a run may take (N = 10^4 over simulate's default window "
            f"takes 4.6e8): shorten the window, or use {fix}")


def check_run_work(chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
                   t0: float, frames: FloatArray, integrator: Integrator,
                   max_step: float = math.inf) -> None:
    """``check_work`` for the start (theta0, omega0) (N,) at t0: what every integrator
    checks before it runs, and a sweep before its first kink (``kinksweep.preflight``)."""
    state = _rattle_state(chain, np.asarray(theta0, dtype=np.float64),
                          np.asarray(omega0, dtype=np.float64), tow_array(tow, t0))
    check_work(chain, tow, state, t0, np.asarray(frames, dtype=np.float64),
               integrator, max_step)


def _rattle_state(chain: Chain, theta0: FloatArray, omega0: FloatArray,
                  tw0: FloatArray) -> State:
    """RATTLE's node state (positions, velocities, both multipliers) from link angles. An
    extensible chain starts at the rigid chain's tensions T_k (``stretched_start``), its
    multipliers 0 (it has no constraints)."""
    if chain.stretch is not None:
        return stretched_start(chain, theta0, omega0, tw0)
    x, y = chain.positions(theta0, tw0[0])
    vx, vy = chain.velocities(theta0, omega0, tw0[1])
    if chain.bending:
        tension = chain.tensions(theta0, omega0, tw0[2], tw0[1])
    else:
        tension = chain.tensions(theta0, omega0, tw0[2])
    return State(x + 1j * y, vx + 1j * vy, tension.copy(), tension.copy())


def stretched_start(chain: Chain, theta0: FloatArray, omega0: FloatArray,
                    tw0: FloatArray) -> State:
    """An extensible chain's start: the rigid chain's state (``Chain.start``'s angles and
    rates), each link stretched to h_k (1 + T_k / EA) by the rigid chain's tensions T_k
    then, the velocities the rigid ones. Started unstrained instead, every link would
    carry an axial oscillation of tension amplitude T_k (a step load): as EA grows it gets
    faster, not smaller, so the tension field (and the free end's acceleration) would not
    approach the rigid chain's; started at its tensions, it does (docs/simulation.md)."""
    ea = float(chain.stretch or math.inf)
    tension = chain.tensions(theta0, omega0, tw0[2], tw0[1] if chain.bending else None)
    d = chain.links * (1.0 + tension / ea) * np.exp(1j * theta0)
    z = np.empty(chain.n + 1, np.complex128)
    z[-1] = complex(tw0[0, 0], tw0[0, 1])
    z[:-1] = z[-1] - np.cumsum(d[::-1])[::-1]
    vx, vy = chain.velocities(theta0, omega0, tw0[1])
    return State(z, vx + 1j * vy, np.zeros(chain.n), np.zeros(chain.n))


@dataclass(frozen=True)
class NodeStates:
    """An extensible chain's frames, as its integrator gives them: the chords' angles
    theta (nt, N) (link 0's followed through every step, as for rigid links), node
    positions and velocities x, y, vx, vy (nt, N+1) and the tow's work W since t0 (nt,)."""

    __repr__ = summary_repr

    theta: FloatArray
    x: FloatArray
    y: FloatArray
    vx: FloatArray
    vy: FloatArray
    work: FloatArray
    #: the tensions at the frames when they are not EA's strain (a free rigid chain's)
    tension: FloatArray | None = None


class DOP853Run:
    """``integrators.dop853.DOP853.run``: scipy's DOP853 on (theta, omega, W), ``self``
    the DOP853 with its tolerances."""

    @staticmethod
    def run(self: Any, chain: Chain, tow: TowMotion, theta0: FloatArray, omega0: FloatArray,
            t0: float, t1: float, frames: FloatArray, max_step: float,
            progress: Progress) -> tuple[FloatArray, RunStats]:
        """The loop ``solve_ivp(method="DOP853", t_eval=...)`` runs, written out to report
        progress, count steps, track the least tension at every step and stop at the
        first non-finite state."""
        if is_free(tow) or chain.dragged:
            raise ParameterError("a free or pulled towed end, and drag, run under the "
                                 "rattle integrator only")
        if chain.stretch is not None:
            raise ParameterError("an extensible chain (stretch) has no rigid links for "
                                 "dop853's link angles: use the rattle integrator (velocity "
                                 "Verlet on the nodes)")
        check_run_work(chain, tow, theta0, omega0, t0, frames, self, max_step)
        solver = DOP853Run.solver(self, chain, tow, theta0, omega0, t0, t1, max_step)
        y0 = solver.y.copy()
        states = np.empty((frames.size, 2 * chain.n + 1))
        k = 0
        while k < frames.size and frames[k] == t0:
            states[k] = y0
            k += 1
        low = _least_tension(chain, tow, t0, y0, (math.inf, t0, 0.0))
        tip = _tip(chain, tow, t0, y0, (-1.0, t0, math.nan, math.nan))
        start, cpu = time.perf_counter(), time.process_time()
        nsteps = 0
        while solver.status == "running":
            _dop853_step(solver)
            nsteps += 1
            low = _least_tension(chain, tow, solver.t, solver.y, low)
            tip = _tip(chain, tow, solver.t, solver.y, tip)
            j = k
            while j < frames.size and frames[j] <= solver.t:
                j += 1
            if j > k:
                dense = solver.dense_output()
                for i in range(k, j):
                    states[i] = dense(frames[i])
                k = j
            if progress is not None:
                progress(solver.t)
        return states, RunStats(low, tip, int(solver.nfev), nsteps,
                                time.perf_counter() - start, time.process_time() - cpu)

    @staticmethod
    def solver(self: Any, chain: Chain, tow: TowMotion, theta0: FloatArray,
               omega0: FloatArray, t0: float, t1: float, max_step: float) -> ScipyDOP853:
        y0 = np.concatenate([theta0, omega0, [0.0]])
        # DOP853's own first step (Hairer's estimate from |y| and |f|) ignores how fast the
        # links turn: after a kinked start is projected, the link beside the kink spins at
        # |omega| ~ 1/h (842 at N = 3200), and that first trial step turned it by 2.7 rad
        # and overflowed. Start instead with a step that turns no link by more than
        # FIRST_TURN rad; the controller grows it by up to 10x per step.
        w_max = float(np.max(np.abs(omega0)))
        first_step = min(FIRST_TURN / w_max, t1 - t0, max_step) if w_max > 0 else None
        # imported here: scipy.integrate takes 0.7 s to import (scipy.special, sparse,
        # optimize), a third of a RATTLE run's start-up, and only this integrator uses it
        import scipy.integrate

        # the class's scipy solver (DOP853's: "DOP853"): another of scipy's adaptive
        # methods with rtol and atol is its declaration alone (docs/architecture.md)
        method = getattr(scipy.integrate, self.scipy_method)
        return cast("ScipyDOP853", method(chain_rhs(chain, tow), t0, y0, t1, rtol=self.rtol,
                                          atol=self.atol, max_step=max_step,
                                          first_step=first_step))


def _dop853_step(solver: ScipyDOP853) -> None:
    """One accepted DOP853 step, or SimulationFailed."""
    t_old = solver.t
    # A trial step too long for the chain's fastest mode can still overflow (the
    # right-hand side tolerates it, see chain_rhs); scipy's error estimate of such a
    # step is then NaN, which numpy would report as "invalid value encountered in dot"
    # before DOP853 rejects the step and shrinks it. Accepted states are checked below.
    with np.errstate(over="ignore", invalid="ignore"):
        message = solver.step()
    if solver.status == "failed":
        raise SimulationFailed(f"the integrator stopped at t = {plain(solver.t)}: {message}",
                               solver.t)
    if not np.all(np.isfinite(solver.y)):
        raise SimulationFailed(f"the chain's state became non-finite at t = {plain(solver.t)}",
                               solver.t)
    if solver.t == t_old:  # pragma: no cover - DOP853 reports this as "failed"
        raise SimulationFailed(f"no progress at t = {plain(solver.t)}", solver.t)


def _tip(chain: Chain, tow: TowMotion, t: float, y: FloatArray,
         best: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """(speed, t, x, y) of the free node if it is faster now than ``best``, else best:
    v_0 = v_N - sum_i h_i omega_i n_i, x_0 = x_N - sum_i h_i e_i."""
    n, hk = chain.n, chain._hk  # type: ignore[attr-defined]
    th, om = y[:n], y[n:2 * n]
    tw = tow_array(tow, t)
    c, s = np.cos(th), np.sin(th)
    vx = tw[1, 0] + float(np.sum(hk * om * s))
    vy = tw[1, 1] - float(np.sum(hk * om * c))
    v = math.hypot(vx, vy)
    if v <= best[0]:
        return best
    return v, t, float(tw[0, 0] - np.sum(hk * c)), float(tw[0, 1] - np.sum(hk * s))


def _least_tension(chain: Chain, tow: TowMotion, t: float, y: FloatArray,
                   low: tuple[float, float, float]) -> tuple[float, float, float]:
    n = chain.n
    tw = tow_array(tow, t)
    if chain.bending:
        tension = chain.tensions(y[:n], y[n:2 * n], tw[2], tw[1])
    else:
        tension = chain.tensions(y[:n], y[n:2 * n], tw[2])
    i = int(np.argmin(tension))
    if tension[i] < low[0]:
        return float(tension[i]), t, float(chain.s_link[i])
    return low


@dataclass(frozen=True)
class ChainRun:
    """The chain's motion at the frame times.

    Attributes
    ----------
    chain : the discretization.
    t : frame times (nt,).
    theta, omega : link angles and rates (nt, N).
    x, y, vx, vy : node positions and velocities (nt, N+1), node 0 the free end.
    tension : link tensions (nt, N), at arc lengths ``chain.s_link``.
    kinetic : kinetic energy (nt,); work : work done by the tow since t[0] (nt,);
    potential : gravity's potential energy g sum_j m_j y_j (nt,; zeros without gravity).
    min_tension, min_tension_time, min_tension_s : the least tension over every accepted
        step (RATTLE: those whose multipliers are not rounding) and frame, and where it
        occurred (``compression`` if below minus ``tension_rounding``).
    nsolves, nsteps : tridiagonal solves in the steps (DOP853: one per right-hand side),
        and accepted steps.
    wall_time : seconds spent integrating.
    integrator : the integrator that ran, with its settings (``Rattle``, ``DOP853``).
    cpu_time : the process's CPU seconds spent integrating (robust to other jobs' load).
    clamp_theta : a clamped towed end's direction at each frame (nt,; None at a hinge).
    curvature, bending_moment : properties, at the nodes (nt, N+1).
    tip_max_speed, tip_max_time, tip_max_x, tip_max_y : the free end's greatest speed over
        every accepted step and frame, when and where (the whip's crack).
    tension_rounding : what the tensions are known to (``tension_rounding``): a least
        tension above minus this is rounding, not compression.
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    chain: Chain
    t: FloatArray
    theta: FloatArray
    omega: FloatArray
    x: FloatArray
    y: FloatArray
    vx: FloatArray
    vy: FloatArray
    tension: FloatArray
    kinetic: FloatArray
    work: FloatArray
    min_tension: float
    min_tension_time: float
    min_tension_s: float
    nsolves: int
    nsteps: int
    wall_time: float
    integrator: Integrator
    cpu_time: float = math.nan
    tip_max_speed: float = math.nan
    tip_max_time: float = math.nan
    tip_max_x: float = math.nan
    tip_max_y: float = math.nan
    potential: FloatArray | None = None
    tension_rounding: float = 0.0
    clamp_theta: FloatArray | None = None

    @property
    def compression(self) -> bool:
        """True if some link's tension fell below minus its rounding: compressed, where
        the string model breaks down (a least tension within the rounding is none)."""
        return self.min_tension < -self.tension_rounding

    @property
    def energy_residual(self) -> FloatArray:
        """KE(t) - KE(t0) + PE(t) - PE(t0) - W(t) (nt,): zero for an exact integration."""
        pe = np.zeros_like(self.kinetic) if self.potential is None else self.potential
        return self.kinetic - self.kinetic[0] + (pe - pe[0]) - self.work

    @property
    def energy_balance(self) -> EnergyBalance:
        """The energy balance in a few numbers (``EnergyBalance``)."""
        return energy_balance(self)

    @property
    def relative_energy_residual(self) -> float:
        """max_t |KE - KE(t0) + PE - PE(t0) - W| over the energy the run exchanged
        (``EnergyBalance.relative``: 0 for a chain that never moves)."""
        return self.energy_balance.relative

    @property
    def free_end_acceleration(self) -> FloatArray:
        """The free node's acceleration a_0 = (T_0 e_0 + F_0) / m_0 at each frame, (nt, 2):
        F_0 = -M_1 n_0 / |d_0| the bending force on it (0 for a flexible chain)."""
        chain = self.chain
        a = self.tension[:, 0] / chain.node_mass[0]
        c, s = np.cos(self.theta[:, 0]), np.sin(self.theta[:, 0])
        out = np.stack([a * c, a * s], axis=-1)
        if chain.bending:
            m1 = chain.bending_stiffness[1] * chain.turning_angles(self.theta)[:, 1]
            f = -m1 / (self.link_lengths[:, 0] * chain.node_mass[0])
            out = out + np.stack([-f * s, f * c], axis=-1)
        return out

    @property
    def curvature(self) -> FloatArray:
        """The discrete curvature kappa_j = 2 sin(psi_j / 2) / lbar_j at the nodes, (nt,
        N+1) (``Chain.curvature``; the clamp's at a clamped towed end)."""
        return self.chain.curvature(self.theta, self.clamp_theta)

    @property
    def bending_moment(self) -> FloatArray:
        """M_j = EI sin(psi_j) / lbar_j at the nodes, (nt, N+1) (0 without bending)."""
        return self.chain.bending_moments(self.theta, self.clamp_theta)

    @property
    def link_lengths(self) -> FloatArray:
        """|x_{k+1} - x_k| at every frame (nt, N): h to rounding."""
        return np.hypot(np.diff(self.x, axis=-1), np.diff(self.y, axis=-1))


#: The energies' rounding (``EnergyBalance.rounding``) in units of (N+1) eps times the
#: largest magnitude summed: KE and PE are sums of N+1 terms (positions and velocities
#: rebuilt from the towed end, each N terms long), W a running sum.
ENERGY_ROUNDING = 16
#: The tensions' rounding at the frames, in units of (N+1) eps times their scale
#: (``frame_tension_rounding``): a tridiagonal solve of N rows of that size.
TENSION_ROUNDING = 8


@dataclass(frozen=True)
class EnergyBalance:
    """The balance r(t) = KE - KE(t0) + PE - PE(t0) - W at the frames, in a few numbers.

    residual : max_t |r|. exchanged : max over the frames of |W|, |KE - KE(t0)| and
    |PE - PE(t0)|, the energy the run moved (a start's kinetic energy is not in it: a chain
    set moving by its start and coasting exchanges nothing). rounding : ENERGY_ROUNDING
    (N+1) eps max_t (KE + |W| + g sum_j m_j (|y_j| + L)), what the energies are known to.
    jump, jump_t0, jump_t1 : the largest |r(t_{i+1}) - r(t_i)| between two frames, and
    those frames (0, t0, t0 for one frame): where the balance broke, if it did.
    """

    residual: float
    exchanged: float
    rounding: float
    jump: float
    jump_t0: float
    jump_t1: float

    @property
    def scale(self) -> float:
        """max(exchanged, rounding): the energy the residual is measured against."""
        return max(self.exchanged, self.rounding)

    @property
    def relative(self) -> float:
        """residual / scale (0 if the residual is 0): the balance's relative figure."""
        return 0.0 if self.residual == 0.0 else self.residual / self.scale

    @property
    def relative_jump(self) -> float:
        """jump / scale (0 if the jump is 0)."""
        return 0.0 if self.jump == 0.0 else self.jump / self.scale


def energy_balance(run: ChainRun) -> EnergyBalance:
    """``EnergyBalance`` of a run's frames."""
    chain = run.chain
    r = run.energy_residual
    pe = np.zeros_like(run.kinetic) if run.potential is None else run.potential
    exchanged = float(max(np.max(np.abs(run.work)), np.max(np.abs(run.kinetic - run.kinetic[0])),
                          np.max(np.abs(pe - pe[0]))))
    heights = chain.potential_energy(np.abs(run.y) + chain.length)
    if chain.elastic:  # the elastic energies are in the potential too
        heights = heights + np.abs(pe)
    size = float(np.max(run.kinetic + np.abs(run.work) + heights))
    rounding = ENERGY_ROUNDING * (chain.n + 1) * EPS * size
    if r.size > 1:
        d = np.abs(np.diff(r))
        i = int(np.argmax(d))
        jump, t0, t1 = float(d[i]), float(run.t[i]), float(run.t[i + 1])
    else:
        jump, t0, t1 = 0.0, float(run.t[0]), float(run.t[0])
    return EnergyBalance(float(np.max(np.abs(r))), exchanged, rounding, jump, t0, t1)


def frame_tension_rounding(chain: Chain, tow: TowMotion, tows: FloatArray,
                           tension: FloatArray, vx: FloatArray, vy: FloatArray) -> float:
    """What the frames' tensions (the tension solve's) are known to: TENSION_ROUNDING (N+1)
    eps times their scale, the largest over the frames of the largest |T_k| and of
    M (|a_N| + g) + 2 KE / L (M the chain's mass), plus M a_r, a_r the tow's acceleration's
    own rounding if the tow says it (``acceleration_rounding``, e.g. ``tow.PathTow``'s):
    a slack chain's tensions are made of the rounding of those terms."""
    mass = float(np.sum(chain.node_mass))
    a_r = float(getattr(tow, "acceleration_rounding", 0.0))
    acc = np.hypot(tows[:, 2, 0], tows[:, 2, 1]) + chain.gravity
    motion = 2.0 * chain.kinetic_energy(vx, vy) / chain.length
    scale = max(float(np.max(np.abs(tension))), float(np.max(mass * acc + motion)))
    return TENSION_ROUNDING * (chain.n + 1) * EPS * scale + mass * a_r


def checked_state(chain: Chain, theta0: ArrayLike, omega0: ArrayLike, t0: float, t1: float,
                 t_eval: ArrayLike | None) -> tuple[float, float, FloatArray, FloatArray,
                                                    FloatArray]:
    """(t0, t1, theta0, omega0, frames) as checked copies (never alias the caller's)."""
    t0, t1 = float(t0), float(t1)
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 <= t0:
        raise DomainError(f"need finite t0 < t1, got t0 = {plain(t0)}, t1 = {plain(t1)}")
    n = chain.n
    th0 = np.array(theta0, dtype=np.float64).reshape(-1)
    om0 = np.array(omega0, dtype=np.float64).reshape(-1)
    if th0.shape != (n,) or om0.shape != (n,):
        raise ParameterError(f"theta0 and omega0 must have shape ({n},)")
    if not (np.all(np.isfinite(th0)) and np.all(np.isfinite(om0))):
        raise ParameterError("theta0 and omega0 must be finite")
    frames = evenly_spaced(t0, t1, 101) if t_eval is None else np.array(t_eval, dtype=np.float64)
    if frames.ndim != 1 or frames.size == 0 or np.any(np.diff(frames) <= 0) or not (
        t0 <= frames[0] and frames[-1] <= t1
    ):
        raise ParameterError("t_eval must be increasing times inside [t0, t1]")
    return t0, t1, th0, om0, frames


def _frames(chain: Chain, tows: FloatArray, states: FloatArray | NodeStates
            ) -> tuple[FloatArray, ...]:
    """(theta, omega, x, y, vx, vy, tension, work) at the frames from an integrator's
    states: (nt, 2N+1) = (theta, omega, W) of rigid links, their tensions solved with
    the bending forces; or an extensible chain's ``NodeStates``, tensions EA's strain."""
    n = chain.n
    if isinstance(states, NodeStates):
        x, y, vx, vy, theta = states.x, states.y, states.vx, states.vy, states.theta
        d = np.diff(x + 1j * y, axis=-1)
        dv = np.diff(vx + 1j * vy, axis=-1)
        r2 = d.real**2 + d.imag**2
        omega = (d.real * dv.imag - d.imag * dv.real) / r2
        tension = float(chain.stretch or 0.0) * (np.sqrt(r2) / chain.links - 1.0)
        if states.tension is not None:
            tension = states.tension
        return theta, omega, x, y, vx, vy, tension, states.work
    theta, omega, work = states[:, :n], states[:, n:2 * n], states[:, 2 * n]
    x, y = chain.positions(theta, tows[:, 0])
    vx, vy = chain.velocities(theta, omega, tows[:, 1])
    if chain.dragged:  # the drag's share of the tensions too (module loads)
        tension = towed_tensions(chain, tows, theta, omega, x + 1j * y, vx + 1j * vy)
    elif chain.bending:
        tension = np.array([chain.tensions(theta[i], omega[i], tows[i, 2], tows[i, 1])
                            for i in range(tows.shape[0])])
    else:
        tension = np.array([chain.tensions(theta[i], omega[i], tows[i, 2])
                            for i in range(tows.shape[0])])
    return theta, omega, x, y, vx, vy, tension, work


def elastic_energy(chain: Chain, theta: FloatArray, x: FloatArray, y: FloatArray,
                   tows: FloatArray) -> FloatArray:
    """E_b + E_s at the frames (nt,) (module ``forces``): the bending energy of the
    chords' turning angles (with the clamp's direction at each frame) and the strain
    energy sum_k EA h_k (|d_k|/h_k - 1)^2 / 2; zeros for a flexible, rigid chain."""
    e = chain.bending_energy(theta, chain.clamp_theta(tows[:, 1], tows[:, 2],
                                                      theta[:, -1]))
    if chain.stretch is not None:
        strain = np.hypot(np.diff(x, axis=-1), np.diff(y, axis=-1)) / chain.links - 1.0
        e = e + 0.5 * chain.stretch * np.sum(chain.links * strain * strain, axis=-1)
    return np.asarray(e, dtype=np.float64)


def chain_run(chain: Chain, tow: TowMotion, frames: FloatArray,
               states: FloatArray | NodeStates, stats: RunStats,
               integrator: Integrator) -> ChainRun:
    """The ChainRun of an integrator's states at the frames (``_frames``)."""
    tows = np.array([tow_array(tow, float(t)) for t in frames])
    theta, omega, x, y, vx, vy, tension, work = _frames(chain, tows, states)
    potential = chain.potential_energy(y)
    if chain.elastic:
        potential = potential + elastic_energy(chain, theta, x, y, tows)
    tmin, tmin_t, tmin_s = stats.min_tension
    fi, li = (int(v) for v in np.unravel_index(int(np.argmin(tension)), tension.shape))
    if tension[fi, li] < tmin:
        tmin, tmin_t, tmin_s = float(tension[fi, li]), float(frames[fi]), float(chain.s_link[li])
    return ChainRun(
        chain=chain, t=frames, theta=theta.copy(), omega=omega.copy(), x=x, y=y, vx=vx, vy=vy,
        tension=tension, kinetic=chain.kinetic_energy(vx, vy), work=work.copy(),
        min_tension=tmin, min_tension_time=tmin_t, min_tension_s=tmin_s,
        nsolves=stats.nsolves, nsteps=stats.nsteps, wall_time=stats.wall_time,
        integrator=integrator, cpu_time=stats.cpu_time, tip_max_speed=stats.tip_max[0],
        tip_max_time=stats.tip_max[1], tip_max_x=stats.tip_max[2], tip_max_y=stats.tip_max[3],
        potential=potential,
        clamp_theta=chain.clamp_theta(tows[:, 1], tows[:, 2], theta[:, -1]),
        tension_rounding=max(stats.tension_rounding,
                             frame_tension_rounding(chain, tow, tows, tension, vx, vy)),
    )
