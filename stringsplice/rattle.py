"""RATTLE for the chain in node coordinates: second order, time-reversible, O(N) per step.

The chain of module ``chain`` written with its node positions q_j and velocities v_j
(j = 0..N, node N the towed end, prescribed) and the holonomic constraints
g_k = (|q_{k+1} - q_k|^2 - h_k^2)/2 = 0. One step of length dt (Andersen 1983; Hairer,
Lubich & Wanner, Geometric Numerical Integration, VII.1.4):

    q^{n+1} = q^n + dt v^n + dt^2/2 (g + M^-1 G(q^n)^T lam),    g(q^{n+1}) = 0,
    v^{n+1} = (q^{n+1} - q^n)/dt + dt/2 (g + M^-1 G(q^{n+1})^T nu),  G(q^{n+1}) v^{n+1} = 0,

with q_N, v_N the tow's at t + dt. The forces are the link tensions, G^T lam is T_k e_k on
node k and -T_k e_k on node k+1 (eq. vectorwave, discretized), and gravity m_j g with
g = (0, -Geometry.gravity) (0 unless a scene asks for it): a constant force, so the scheme
stays symplectic and symmetric, and the same as RATTLE without gravity in the freely falling
frame (tests/test_tow.py checks that).

* Positions: N equations |D_k(lam)|^2 = h_k^2 whose Jacobian is tridiagonal (link k's new
  chord D_k depends on lam_{k-1}, lam_k, lam_{k+1} only), solved by Newton, O(N) per
  iteration, from the last step's multipliers: 1-3 iterations.
* Velocities: the projection onto D_k . (v_{k+1} - v_k) = 0 in the mass metric, the SPD
  tridiagonal system of ``Chain.project``.

The step's arithmetic is compiled (module ``rattle_step``, numba); this module is the
driver: step sizes, landing on the frames, halving a step that fails, bookkeeping.

The scheme is symplectic and symmetric (reversible) for a symmetric tow, exact for
inextensibility (to the Newton tolerance), and second order. Its step is set by the chain's
own wave speed, not by an error estimate of an explicit method: the fastest wave crosses link
k in h_k / sqrt(T_k/mu), and

    dt = min(courant * min_k h_k / sqrt(max(T_k, 0)/mu), max_turn / max_k |omega_k|),

shortened to land on the frame times. T is the larger of the last step's two multipliers
(position and velocity stage, as tensions). The
explicit kick-drift structure is stable for courant < 1 (the CFL limit of the leapfrog wave
equation); DEFAULT_COURANT = 0.5 keeps a margin for tensions that grow within a step. Measured
on the Figure-2 scenes at N = 1600 (docs/simulation.md, "Step limits"): 0.7 takes 28% fewer
steps but is less accurate after the crack, and from 0.8 Newton fails often enough that the
halved steps cost more than the longer ones save.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from . import rattle_step as kernel
from .errors import ParameterError, plain
from .reprs import summary_repr

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Fraction of the CFL limit h_k / sqrt(T_k / mu) a step may take.
DEFAULT_COURANT = 0.5
#: No link turns by more than this many radians in one step (the accuracy limit where
#: the tension is low: near the free end, and after a kinked start). 0.1 rather than 0.2:
#: the limit binds in a few percent of the steps, around the crack, where it is what sets
#: the time error (kink 4/9, N = 1600: 4% more steps, 28% less error over the window).
DEFAULT_MAX_TURN = 0.1
EPS = kernel.EPS
#: Newton stops when every link's length error | |D_k| - h_k | is below about
#: (CONSTRAINT_TOL h_k + 8 eps M) / 2, M = L + the towed end's largest coordinate, a bound on
#: every node's (the rounding of a difference of positions of that size).
CONSTRAINT_TOL = 1e3 * EPS
#: A step's position-stage tensions count toward the least tension only if their rounding
#: (``Geometry.tension_rounding``) is below this fraction of the largest of them. On CFL
#: steps that rounding is about 2 (1e3 + 8 M/h) eps / courant^2 of the largest tension
#: (1e-12 at N = 100, 1e-10 at N = 6400); on steps far shorter than the chain needs (a
#: window of 8e-12 tau, frames closer than a CFL step) it is larger than the tensions
#: themselves, and those steps end on (or halfway to) a frame, where ``ChainRun``'s
#: tensions come from the tension solve instead, exact at any step.
TENSION_NOISE = 1e-6
#: Newton iterations allowed per step before the step is halved ...
MAX_NEWTON = 10
#: ... at most this many times.
MAX_HALVINGS = 8


class StepFailed(RuntimeError):
    """Newton on the position constraints did not converge within MAX_NEWTON iterations."""


def check_courant(courant: float) -> float:
    """``courant`` in (0, 1], or ParameterError saying what to change."""
    c = float(courant)
    if not (0.0 < c <= 1.0):
        raise ParameterError(
            f"courant must be in (0, 1] (the leapfrog CFL limit is 1), got {plain(courant)}: "
            f"use courant = {DEFAULT_COURANT} or less"
        )
    return c


def check_max_turn(max_turn: float) -> float:
    """``max_turn`` in (0, 1] radians, or ParameterError."""
    c = float(max_turn)
    if not (0.0 < c <= 1.0):
        raise ParameterError(f"max_turn must be in (0, 1] rad, got {plain(max_turn)}")
    return c


@dataclass(frozen=True)
class Geometry:
    """What a RATTLE step needs of the chain: link lengths h_k (N,), inverse free-node
    masses 1/m_j (N,), the line density mu and the gravity g (along -y, default 0);
    ``packed`` is what the compiled step reads,
    one row per ``rattle_step`` name (HK, H2, ...), derived once."""

    hk: FloatArray
    inv_mass: FloatArray
    mu: float
    gravity: float = 0.0
    #: 1/m_N: 0 (default) for a towed node the tow prescribes; > 0 makes node N free, a
    #: pulled end or a free chain (the forced step only: ``integrate(..., forces=...)``)
    inv_mass_tow: float = 0.0
    #: mu / mu_k per link for a chain of varying density (its waves cross link k in
    #: h_k / sqrt(T_k / mu_k)); None: uniform
    wave_weight: FloatArray | None = None
    packed: FloatArray = field(init=False, repr=False)
    #: the tridiagonal bands' mass factors (4, N), ``rattle_step.mass_factors``
    bands: FloatArray = field(init=False, repr=False)
    #: ``tension_rounding``'s constants
    _rounding: tuple[float, float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        hk = np.asarray(self.hk, dtype=np.float64)
        im = np.asarray(self.inv_mass, dtype=np.float64)
        hmin = np.maximum(hk, 0.25 * float(np.mean(hk)))
        # a prescribed towed node N contributes nothing (inv_mass_tow = 0)
        im_pair = im + np.append(im[1:], float(self.inv_mass_tow))
        h2 = hk * hk
        g = np.empty((8, hk.size))
        g[kernel.HK], g[kernel.H2], g[kernel.INV_H], g[kernel.INV_MASS] = hk, h2, 1 / hk, im
        g[kernel.TOL_H2] = CONSTRAINT_TOL * h2
        g[kernel.PROJ_DIAG] = im_pair * h2  # the velocity projection's diagonal
        g[kernel.INV_H2] = 1.0 / h2
        if self.wave_weight is not None:
            g[kernel.INV_H2] *= np.asarray(self.wave_weight, dtype=np.float64)
        # the turning limit counts a link shorter than a quarter of the mean as that long
        g[kernel.INV_TURN2] = 1.0 / (hmin * hmin)
        g.setflags(write=False)
        object.__setattr__(self, "packed", g)
        bands = kernel.mass_factors(im, float(self.inv_mass_tow))
        bands.setflags(write=False)
        object.__setattr__(self, "bands", bands)
        # tension_rounding's terms: max_k CONSTRAINT_TOL h_k / im_pair_k, max_k 1/im_pair_k, L
        object.__setattr__(self, "_rounding", (float(np.max(CONSTRAINT_TOL * hk / im_pair)),
                                               float(np.max(1.0 / im_pair)),
                                               float(np.sum(hk))))

    def tension_rounding(self, dt: float, tow_extent: float) -> float:
        """What the position stage's tensions are known to, at a step dt with the towed end
        within ``tow_extent`` of the origin (either coordinate): Newton stops once every
        |r_k| = ||D_k|^2 - h_k^2| <= CONSTRAINT_TOL h_k^2 + 8 eps M h_k, M = L + tow_extent,
        and with T_k = 2 h_k w_k / dt^2 and dr_k/dw_k = -2 h_k^2 (1/m_k + 1/m_{k+1}) that
        residual is a tension of |r_k| / (h_k (1/m_k + 1/m_{k+1}) dt^2)."""
        a, b, length = self._rounding
        scale = 8.0 * EPS * (length + tow_extent)
        return (a + b * scale) / (dt * dt)

    @property
    def n(self) -> int:
        return int(self.hk.size)


@dataclass
class State:
    """Node positions z = x + i y and velocities v (N+1,) each, complex, and the last
    stages' multipliers as tensions."""

    z: ComplexArray
    v: ComplexArray
    lam: FloatArray  # tensions T_k of the last position stage (N,)
    nu: FloatArray  # tensions T_k of the last velocity stage (N,)

    @classmethod
    def empty(cls, n: int) -> State:
        """Buffers for a chain of n links."""
        return cls(np.empty(n + 1, np.complex128), np.empty(n + 1, np.complex128),
                   np.empty(n), np.empty(n))

    @property
    def x(self) -> FloatArray:
        return self.z.real

    @property
    def y(self) -> FloatArray:
        return self.z.imag

    @property
    def vx(self) -> FloatArray:
        return self.v.real

    @property
    def vy(self) -> FloatArray:
        return self.v.imag


class Stepper:
    """The compiled step with its work arrays, allocated once per chain."""

    def __init__(self, geo: Geometry) -> None:
        self.geo = geo
        self.work = np.empty((7, geo.n))
        self.chords = np.empty((2, geo.n), np.complex128)
        self.out = np.empty(kernel.OUT_SIZE)
        self.length = float(np.sum(geo.hk))

    def __call__(self, st: State, dt: float, tow_new: FloatArray, v_tow_old: complex,
                 new: State) -> int:
        """One step of length dt from st into new; tow_new (3, 2) is the towed end at
        t + dt, v_tow_old its velocity at t. Returns the tridiagonal solves, or -1 if the
        step failed (Newton did not converge, or a solve was not finite). ``out`` then holds
        the step's summary (rattle_step.WAVE ...)."""
        return int(kernel.step(
            st.z, st.v, st.lam, dt, complex(tow_new[0, 0], tow_new[0, 1]),
            complex(tow_new[1, 0], tow_new[1, 1]), v_tow_old, self.geo.packed, self.geo.bands,
            self.work, self.chords, new.z, new.v, new.lam, new.nu, MAX_NEWTON, self.length,
            self.out, float(self.geo.gravity)))


def _limits(geo: Geometry, wave: float, rate2: float, courant: float, max_turn: float
            ) -> float:
    """min(courant sqrt(mu / wave), max_turn / sqrt(rate2)), either term dropped at 0."""
    dt_wave = courant * math.sqrt(geo.mu / wave) if wave > 0 else math.inf
    dt_turn = max_turn / math.sqrt(rate2) if rate2 > 0 else math.inf
    return min(dt_wave, dt_turn)


def cfl_step(geo: Geometry, st: State, courant: float, max_turn: float) -> float:
    """The step the wave speed and the links' turning rates allow (module docstring):
    min_k h_k / sqrt(T_k/mu) = sqrt(mu / max_k (T_k / h_k^2)), T the larger of the last
    step's position- and velocity-stage tensions, and the fastest link's
    rate |v_{k+1} - v_k| / max(h_k, hbar/4), hbar = L/N: a graded chain's shortest links,
    of little mass, may turn by up to 4 max_turn per step (their Newton is the hardest;
    ``integrate`` halves a step whose Newton fails). The compiled step returns the same two
    maxima for the state it makes."""
    g = geo.packed
    wave = float((np.maximum(st.lam, st.nu) * g[kernel.INV_H2]).max())
    dv = np.diff(st.v)
    rate2 = float(((dv.real**2 + dv.imag**2) * g[kernel.INV_TURN2]).max())
    return _limits(geo, wave, rate2, courant, max_turn)


@dataclass(frozen=True)
class RattleResult:
    """Node states at the frames, (nt, N+1) each; the free link's angle, followed through
    every step (nt,); the tow's work since t0 (nt,); the least tension seen at any step
    (value, time, link index) whose tensions are not rounding (TENSION_NOISE) and the
    largest rounding of those steps' tensions (``Geometry.tension_rounding``); the free
    end's greatest speed at any step (speed, t, x, y); steps, tridiagonal solves, wall and
    CPU seconds."""

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    x: FloatArray
    angle: FloatArray
    y: FloatArray
    vx: FloatArray
    vy: FloatArray
    work: FloatArray
    min_tension: tuple[float, float, int]
    tip_max: tuple[float, float, float, float]
    nsteps: int
    nsolves: int
    wall_time: float
    cpu_time: float
    tension_rounding: float = 0.0


def _next_time(t: float, dt: float, frame: float) -> float:
    """t + dt, or the frame time if within one step, in two equal steps if within two."""
    left = frame - t
    t_new = frame if dt >= left else (t + 0.5 * left if 2 * dt >= left else t + dt)
    if t_new - t <= 4 * EPS * max(1.0, abs(t)):
        raise StepFailed(f"the step shrank to {plain(t_new - t)}")
    return t_new


class _Record:
    """The frames and the running extremes of one integration."""

    def __init__(self, nt: int, n1: int, st: State, t0: float) -> None:
        self.z = np.empty((nt, n1), np.complex128)
        self.v = np.empty((nt, n1), np.complex128)
        self.work, self.angle = np.zeros(nt), np.zeros(nt)
        self.low = (float(np.min(st.nu)), t0, int(np.argmin(st.nu)))
        z0, v0 = complex(st.z[0]), complex(st.v[0])
        self.tip = (abs(v0), t0, z0.real, z0.imag)
        self.rounding = 0.0

    def frame(self, k: int, st: State, work: float, angle: float) -> None:
        self.z[k], self.v[k], self.work[k], self.angle[k] = st.z, st.v, work, angle

    def extremes(self, out: FloatArray, st: State, t_old: float, t: float,
                 rounding: float) -> None:
        """The step's least position-stage tension (acting at q^n, time t_old), unless its
        ``rounding`` (``Geometry.tension_rounding``) is more than TENSION_NOISE of its
        largest, and the free end's speed at its end, against the running extremes."""
        if rounding <= TENSION_NOISE * out[kernel.LAM_MAX]:
            self.rounding = max(self.rounding, rounding)
            if out[kernel.LAM_MIN] < self.low[0]:
                self.low = (float(out[kernel.LAM_MIN]), t_old, int(out[kernel.LAM_ARGMIN]))
        if out[kernel.TIP_SPEED] > self.tip[0]:
            z0 = complex(st.z[0])
            self.tip = (float(out[kernel.TIP_SPEED]), t, z0.real, z0.imag)


def integrate(geo: Geometry, tow: Callable[[float], FloatArray], st: State,
              frames: FloatArray, t0: float, *, courant: float, max_turn: float,
              max_step: float, progress: Callable[[float], None] | None = None,
              forces: ForceModel | None = None) -> RattleResult:
    """Step from t0 through every frame time (increasing, >= t0), landing on each. A step
    whose Newton fails is halved, up to MAX_HALVINGS times (its solves still counted).
    ``forces``: node forces F(q) in both kicks (``ForceModel``, ``integrate_forced``);
    None (default) runs the step without them, gravity aside, as it always ran."""
    if forces is not None:
        return integrate_forced(geo, tow, st, frames, t0, courant=courant,
                                max_turn=max_turn, max_step=max_step, progress=progress,
                                forces=forces)
    nt = frames.size
    stepper = Stepper(geo)
    out = stepper.out  # the step's summary, refilled by every step
    st = State(st.z.copy(), st.v.copy(), st.lam.copy(), st.nu.copy())
    new = State.empty(geo.n)
    rec = _Record(nt, geo.n + 1, st, t0)
    t, W, k, nsteps, nsolves = t0, 0.0, 0, 0, 0
    angle = math.atan2(st.y[1] - st.y[0], st.x[1] - st.x[0])
    tw = tow(t0)
    dt_next = cfl_step(geo, st, courant, max_turn)
    # a first call loads the compiled step from numba's cache (0.1-0.3 s), or compiles it
    # once after installing (about 4 s): made here, its result discarded, so that
    # wall_time and cpu_time are the integration's own
    stepper(st, min(dt_next, max_step), tw, complex(tw[1, 0], tw[1, 1]), new)
    start, cpu = time.perf_counter(), time.process_time()
    while True:
        while k < nt and frames[k] <= t:
            rec.frame(k, st, W, angle)
            k += 1
        if k == nt:
            break
        t_new = _next_time(t, min(dt_next, max_step), float(frames[k]))
        v_old = complex(tw[1, 0], tw[1, 1])
        for _ in range(MAX_HALVINGS + 1):
            tw_new = tow(t_new)
            solves = stepper(st, t_new - t, tw_new, v_old, new)
            if solves >= 0:
                break
            nsolves += MAX_NEWTON
            t_new = t + 0.5 * (t_new - t)
        else:
            raise StepFailed(f"Newton on the link lengths did not converge at t = {plain(t)}, "
                             f"even with the step halved {MAX_HALVINGS} times")
        # trapezoid of the tow's two kicks: the position stage's at q^n, the velocity's at q^n+1
        W += 0.5 * (t_new - t) * (out[kernel.POWER_OLD] + out[kernel.POWER_NEW])
        angle += out[kernel.TURN0]
        nsteps += 1
        nsolves += solves
        st, new = new, st
        extent = max(abs(float(tw_new[0, 0])), abs(float(tw_new[0, 1])))
        rec.extremes(out, st, t, t_new, geo.tension_rounding(t_new - t, extent))
        dt_next = _limits(geo, out[kernel.WAVE], out[kernel.RATE2], courant, max_turn)
        t, tw = t_new, tw_new
        if progress is not None:
            progress(t)
    return RattleResult(rec.z.real.copy(), rec.angle, rec.z.imag.copy(), rec.v.real.copy(),
                        rec.v.imag.copy(), rec.work, rec.low, rec.tip, nsteps, nsolves,
                        time.perf_counter() - start, time.process_time() - cpu, rec.rounding)


# --- the forced step: node forces F(q) in both kicks ------------------------------------


class ForceModel(Protocol):
    """Node forces F(q, t) for the forced step (``integrate_forced``): the seam that
    bending, stretch (module ``forces``) and any later force (drag, a pulled end, a free
    chain, non-uniform masses) plug into. RATTLE with forces,

        q^{n+1} = q^n + dt v^n + dt^2/2 M^-1 (F(q^n) + G^T lam),
        v^{n+1} = (q^{n+1} - q^n)/dt + dt/2 M^-1 (F(q^{n+1}) + G^T nu),

    is the standard symplectic, time-reversible constrained scheme for forces with a
    potential (gravity is the constant one; a velocity-dependent force, drag, breaks both:
    module ``loads``); F(q^{n+1}) of one step is F(q^n) of the next,
    so each step evaluates the model once, between its two stages.

    ``constrained``: False for a chain without length constraints (stretch): the stages
    are then velocity Verlet. ``evaluate`` writes, for the state at time t (``tow``: the
    towed end's (3, 2) position, velocity and acceleration then), the forces F_j on all
    N+1 nodes into ``forces`` and the accelerations F_j / m_j + gravity into ``acc``
    (``rattle_step.accelerations``: node N's 0 while the tow prescribes it), and returns
    an ``Evaluation``. ``v`` is the velocity at the step's start, or, for a model whose
    class attribute ``predicts`` is True (drag, module ``loads``), the step's predicted
    new velocity 2 (q^{n+1} - q^n)/dt - v^n (``ForcedStepper``), so that a
    velocity-dependent force keeps the scheme second order."""

    constrained: bool

    def evaluate(self, t: float, tow: FloatArray, z: ComplexArray, v: ComplexArray,
                 forces: ComplexArray, acc: ComplexArray) -> Evaluation:
        ...


class Evaluation(NamedTuple):
    """What a ``ForceModel.evaluate`` tells the driver besides the forces.

    omega2 : a bound on the squared angular frequency its stiffness adds (Gershgorin):
        the step is then courant / sqrt(T/(mu h^2) + omega2/4) (the chain's own wave
        limit and this one added as squares; ``forced_limit``).
    power : work the model's time dependence does on the chain per unit time beyond the
        towed node's force (dE/dt at fixed positions: a clamp that turns with the tow),
        counted in the tow's work W.
    t_min, t_argmin, t_max : an unconstrained chain's least tension, its link, and the
        largest |T| (ignored for a constrained one, whose tensions are the multipliers).
    rate : the largest damping rate r (1/time) of a velocity-dependent force (drag) at the
        evaluated state: ``_forced_loop`` redoes a step whose r at its end, times dt,
        exceeds ``RATE_BOUND`` times courant (0: nothing to check).
    """

    omega2: float
    power: float = 0.0
    t_min: float = math.inf
    t_argmin: int = 0
    t_max: float = 0.0
    rate: float = 0.0


#: A step is redone when its end's damping rate r times dt exceeds this times courant,
#: shortened by that excess (at least halved: one retry for a rate that grows with the
#: step, as quadratic drag's from rest, 2 C g dt / mu). The forced step with a force -r v
#: evaluated at the predicted velocity is Heun's method for it,
#: v^{n+1} = (1 - r dt + (r dt)^2 / 2) v^n, stable for r dt <= 2; the limit
#: at a step's start (``forced_limit``: r dt <= courant) cannot see a rate that the step
#: itself makes (quadratic drag, 2 C |w|, is zero at rest), so the step's end is checked
#: too, with this factor of slack over the start's limit (within stability for courant <= 1).
RATE_BOUND = 2.0


def forced_limit(geo: Geometry, wave: float, rate2: float, omega2: float, courant: float,
                 max_turn: float) -> float:
    """``_limits`` with the force model's stiffness: min(courant / sqrt(wave/mu +
    omega2/4), max_turn / sqrt(rate2)). For the leapfrog (Stormer-Verlet) update, a mode
    of angular frequency w is stable for w dt < 2; Gershgorin bounds the chain's fastest
    tension wave by w^2 <= 4 max_k T_k/(mu h_k^2) and the model's by omega2, and the two
    bounds add."""
    stiff = wave / geo.mu + 0.25 * omega2
    dt_wave = courant / math.sqrt(stiff) if stiff > 0 else math.inf
    dt_turn = max_turn / math.sqrt(rate2) if rate2 > 0 else math.inf
    return min(dt_wave, dt_turn)


class ForcedStepper(Stepper):
    """The forced step's two compiled stages with the model evaluated between them."""

    def __init__(self, geo: Geometry, model: ForceModel) -> None:
        super().__init__(geo)
        self.model = model
        self.constrained = bool(model.constrained)
        self.im_tow = float(geo.inv_mass_tow)
        self.packed, self.bands = geo.packed, geo.bands
        # a velocity-dependent model (drag) is evaluated at the predicted new velocities
        self.predicted = (np.empty(geo.n + 1, np.complex128)
                          if getattr(model, "predicts", False) else None)

    def forced(self, st: State, dt: float, t_new: float, tow_new: FloatArray,
               v_tow_old: complex, new: State, acc_old: ComplexArray,
               forces_new: ComplexArray, acc_new: ComplexArray) -> tuple[int, Evaluation]:
        """One step from st into new, the old accelerations given; the model evaluated at
        q^{n+1}. Returns (solves, the evaluation), solves -1 if the step failed."""
        (x, y), (vx, vy) = tow_new[0], tow_new[1]
        z_tow = complex(x, y) if not self.im_tow else complex(st.z[-1])  # free: its scale
        solves = int(kernel.positions_forced(
            st.z, st.v, st.lam, dt, z_tow, self.packed, self.work, self.chords, new.z,
            new.lam, MAX_NEWTON, self.length, self.bands, acc_old, self.im_tow,
            self.constrained))
        if solves < 0:
            return -1, Evaluation(math.inf)
        ev = self.model.evaluate(t_new, tow_new, new.z, self._velocities(st, new, dt, tow_new),
                                 forces_new, acc_new)
        if not kernel.velocities_summary(
                st.z, new.z, dt, complex(vx, vy), v_tow_old, self.packed, self.work,
                self.chords, new.v, new.lam, new.nu, self.bands, acc_new, self.im_tow,
                self.constrained, self.out):
            return -1, ev
        return solves + 1, ev


    def _velocities(self, st: State, new: State, dt: float, tow_new: FloatArray
                    ) -> ComplexArray:
        """The velocities the model is evaluated at: the step's start's, or for a model
        that ``predicts`` (drag), the new ones to second order, v* = 2 (q^{n+1} - q^n)/dt
        - v^n ((q^{n+1} - q^n)/dt is the half-step velocity), node N the tow's if it is
        prescribed."""
        if self.predicted is None:
            return st.v
        v = self.predicted
        np.subtract(new.z, st.z, out=v)
        v *= 2.0 / dt
        v -= st.v
        if not self.im_tow:
            v[-1] = complex(float(tow_new[1, 0]), float(tow_new[1, 1]))
        return v


def even_time(t: float, dt: float, frame: float) -> float:
    """t plus the remaining interval to ``frame`` cut into equal steps no longer than dt.
    The forced step's stiff modes (bending, stretch) run at up to courant times the
    leapfrog limit, and a step sequence that changes periodically (a shortened step
    before each frame, as ``_next_time`` makes) pumps them parametrically: a cantilever
    at N = 200, courant 0.4, with 400 frames gained 370x its energy in 27000 steps, and
    none with one frame. Equal steps between frames keep the sequence steady."""
    left = frame - t
    m = math.ceil(left / dt * (1.0 - 1e-12))
    t_new = frame if m <= 1 else t + left / m
    if t_new - t <= 4 * EPS * max(1.0, abs(t)):
        raise StepFailed(f"the step shrank to {plain(t_new - t)}")
    return t_new


def _edge_power(forces: ComplexArray, tow: FloatArray, ev: Evaluation) -> float:
    """What the tow gives the chain through the model at one instant: -F_N . v_N (it holds
    node N against the model's force) plus the model's own ``power``."""
    f = forces[-1]
    return -(f.real * float(tow[1, 0]) + f.imag * float(tow[1, 1])) + ev.power


def _unconstrained(out: FloatArray, ev: Evaluation, new: State) -> None:
    """An unconstrained step's summary: its tensions are the model's, not multipliers."""
    out[kernel.LAM_MIN], out[kernel.LAM_ARGMIN] = ev.t_min, ev.t_argmin
    out[kernel.LAM_MAX], out[kernel.WAVE] = ev.t_max, 0.0


def integrate_forced(geo: Geometry, tow: Callable[[float], FloatArray], st: State,
                     frames: FloatArray, t0: float, *, courant: float, max_turn: float,
                     max_step: float, progress: Callable[[float], None] | None,
                     forces: ForceModel) -> RattleResult:
    """``integrate`` with the node forces of ``forces`` (``ForceModel``) in both kicks;
    the tow's work W also counts the model's force on the towed node and its ``power``
    (trapezoid over each step, as the constraint's)."""
    stepper = ForcedStepper(geo, forces)
    st = State(st.z.copy(), st.v.copy(), st.lam.copy(), st.nu.copy())
    new = State.empty(geo.n)
    rec = _Record(frames.size, geo.n + 1, st, t0)
    buf = [np.zeros(geo.n + 1, np.complex128) for _ in range(4)]  # F, a: old and new
    tw = tow(t0)
    ev = forces.evaluate(t0, tw, st.z, st.v, buf[0], buf[1])
    if not forces.constrained:  # its tensions are the model's: the least so far at t0
        st.lam[:] = st.nu[:] = 0.0
        rec.low = (ev.t_min, t0, ev.t_argmin)
    wave = float((np.maximum(st.lam, st.nu) * geo.packed[kernel.INV_H2]).max())
    dv = np.diff(st.v)
    rate2 = float(((dv.real**2 + dv.imag**2) * geo.packed[kernel.INV_TURN2]).max())
    dt_next = forced_limit(geo, wave, rate2, ev.omega2, courant, max_turn)
    v0 = complex(tw[1, 0], tw[1, 1])
    stepper.forced(st, min(dt_next, max_step), t0, tw, v0, new, buf[1], buf[2], buf[3])
    return _forced_loop(stepper, tow, st, new, rec, frames, t0, buf, ev, dt_next,
                        (courant, max_turn, max_step), progress)


def _forced_loop(stepper: ForcedStepper, tow: Callable[[float], FloatArray], st: State,
                 new: State, rec: _Record, frames: FloatArray, t0: float,
                 buf: list[ComplexArray], ev: Evaluation, dt_next: float,
                 limits: tuple[float, float, float],
                 progress: Callable[[float], None] | None) -> RattleResult:
    """``integrate_forced``'s steps (``integrate``'s loop with the model between the
    stages, its old forces and accelerations kept from the step before)."""
    geo, out, courant, max_turn, max_step = stepper.geo, stepper.out, *limits
    nt, t, W, k, nsteps, nsolves = frames.size, t0, 0.0, 0, 0, 0
    angle = math.atan2(st.y[1] - st.y[0], st.x[1] - st.x[0])
    tw = tow(t0)
    edge_old = _edge_power(buf[0], tw, ev)
    start, cpu = time.perf_counter(), time.process_time()
    while True:
        while k < nt and frames[k] <= t:
            rec.frame(k, st, W, angle)
            k += 1
        if k == nt:
            break
        t_new = even_time(t, min(dt_next, max_step), float(frames[k]))
        v_old = complex(tw[1, 0], tw[1, 1])
        for _ in range(MAX_HALVINGS + 1):
            tw_new = tow(t_new)
            solves, ev = stepper.forced(st, t_new - t, t_new, tw_new, v_old, new, buf[1],
                                        buf[2], buf[3])
            over = ev.rate * (t_new - t) / (RATE_BOUND * courant)
            if solves >= 0 and over <= 1.0:
                break
            nsolves += MAX_NEWTON if solves < 0 else solves
            t_new = t + (0.5 if solves < 0 else min(0.5, 1.0 / over)) * (t_new - t)
        else:
            raise StepFailed(f"Newton on the link lengths did not converge, or the drag's rate "
                             f"stayed above its bound, at t = {plain(t)}, even with the step "
                             f"halved {MAX_HALVINGS} times")
        if not stepper.constrained:
            _unconstrained(out, ev, new)
        edge_new = _edge_power(buf[2], tw_new, ev)
        W += 0.5 * (t_new - t) * (out[kernel.POWER_OLD] + out[kernel.POWER_NEW]
                                  + edge_old + edge_new)
        angle += out[kernel.TURN0]
        nsteps, nsolves = nsteps + 1, nsolves + solves
        st, new = new, st
        buf[0], buf[1], buf[2], buf[3] = buf[2], buf[3], buf[0], buf[1]
        extent = max(abs(float(tw_new[0, 0])), abs(float(tw_new[0, 1])))
        rec.extremes(out, st, t, t_new, geo.tension_rounding(t_new - t, extent)
                     if stepper.constrained else 0.0)
        dt_next = forced_limit(geo, out[kernel.WAVE], out[kernel.RATE2], ev.omega2, courant,
                               max_turn)
        t, tw, edge_old = t_new, tw_new, edge_new
        if progress is not None:
            progress(t)
    return RattleResult(rec.z.real.copy(), rec.angle, rec.z.imag.copy(), rec.v.real.copy(),
                        rec.v.imag.copy(), rec.work, rec.low, rec.tip, nsteps, nsolves,
                        time.perf_counter() - start, time.process_time() - cpu, rec.rounding)
