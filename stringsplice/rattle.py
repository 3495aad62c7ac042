"""RATTLE for the chain in node coordinates: second order, time-reversible, O(N) per step.

The chain of module ``chain`` written with its node positions q_j and velocities v_j
(j = 0..N, node N the towed end, prescribed) and the holonomic constraints
g_k = (|q_{k+1} - q_k|^2 - h_k^2)/2 = 0. One step of length dt (Andersen 1983; Hairer,
Lubich & Wanner, Geometric Numerical Integration, VII.1.4):

    q^{n+1} = q^n + dt v^n + dt^2/2 M^-1 G(q^n)^T lam,    g(q^{n+1}) = 0,
    v^{n+1} = (q^{n+1} - q^n)/dt + dt/2 M^-1 G(q^{n+1})^T nu,  G(q^{n+1}) v^{n+1} = 0,

with q_N, v_N the tow's at t + dt. The forces are the link tensions only, so
G^T lam is T_k e_k on node k and -T_k e_k on node k+1 (eq. vectorwave, discretized).

* Positions: N equations |D_k(lam)|^2 = h_k^2 whose Jacobian is tridiagonal (link k's new
  chord D_k depends on lam_{k-1}, lam_k, lam_{k+1} only), solved by Newton with LAPACK's
  dgtsv, O(N) per iteration, from the last step's multipliers: 2-3 iterations.
* Velocities: the projection onto D_k . (v_{k+1} - v_k) = 0 in the mass metric, the SPD
  tridiagonal system of ``Chain.project`` (dptsv).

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

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgtsv, dptsv

from .errors import ParameterError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Fraction of the CFL limit h_k / sqrt(T_k / mu) a step may take.
DEFAULT_COURANT = 0.5
#: No link turns by more than this many radians in one step (the accuracy limit where
#: the tension is low: near the free end, and after a kinked start). 0.1 rather than 0.2:
#: the limit binds in a few percent of the steps, around the crack, where it is what sets
#: the time error (kink 4/9, N = 1600: 4% more steps, 28% less error over the window).
DEFAULT_MAX_TURN = 0.1
EPS = float(np.finfo(np.float64).eps)
#: Newton stops when every link's length error | |D_k| - h_k | is below CONSTRAINT_TOL h_k
#: plus 8 eps max|q| (the rounding of a difference of positions of that size).
CONSTRAINT_TOL = 1e3 * EPS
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
            f"courant must be in (0, 1] (the leapfrog CFL limit is 1), got {courant!r}: "
            f"use courant = {DEFAULT_COURANT} or less"
        )
    return c


def check_max_turn(max_turn: float) -> float:
    """``max_turn`` in (0, 1] radians, or ParameterError."""
    c = float(max_turn)
    if not (0.0 < c <= 1.0):
        raise ParameterError(f"max_turn must be in (0, 1] rad, got {max_turn!r}")
    return c


@dataclass(frozen=True)
class Geometry:
    """What a RATTLE step needs of the chain: link lengths h_k (N,), inverse free-node
    masses 1/m_j (N,) and the line density mu; the rest is derived once."""

    hk: FloatArray
    inv_mass: FloatArray
    mu: float
    h2: FloatArray = field(init=False, repr=False)  # h_k^2
    inv_h: FloatArray = field(init=False, repr=False)  # 1/h_k
    inv_h2: FloatArray = field(init=False, repr=False)  # 1/h_k^2
    #: 1/max(h_k, hbar/4)^2: the turning limit counts a link shorter than a quarter of the
    #: mean as that long
    inv_turn2: FloatArray = field(init=False, repr=False)
    #: 1/m_k + 1/m_{k+1} on link k; the towed node N (prescribed) contributes nothing
    im_pair: FloatArray = field(init=False, repr=False)
    #: the velocity projection's diagonal (1/m_k + 1/m_{k+1}) h_k^2 and the mass factor
    #: -1/m_{k+1} of its off-diagonal
    proj_diag: FloatArray = field(init=False, repr=False)
    neg_im_next: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        hmin = np.maximum(self.hk, 0.25 * float(np.mean(self.hk)))
        im_pair = self.inv_mass + np.append(self.inv_mass[1:], 0.0)
        h2 = self.hk * self.hk
        for name, value in (("h2", h2), ("inv_h", 1.0 / self.hk), ("inv_h2", 1.0 / h2),
                            ("inv_turn2", 1.0 / (hmin * hmin)), ("im_pair", im_pair),
                            ("proj_diag", im_pair * h2), ("neg_im_next", -self.inv_mass[1:])):
            object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        return int(self.hk.size)


@dataclass
class State:
    """Node positions z = x + i y and velocities v (N+1,) each, complex (one array op per
    vector op), and the last stages' multipliers as tensions."""

    z: ComplexArray
    v: ComplexArray
    lam: FloatArray  # tensions T_k of the last position stage (N,)
    nu: FloatArray  # tensions T_k of the last velocity stage (N,)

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


def _kick(geo: Geometry, c: ComplexArray, w: FloatArray) -> ComplexArray:
    """Node displacements (N+1,) of link impulses w_k along chords c_k (N,): +w_k c_k on
    node k, -w_k c_k on node k+1, divided by the node masses; none at node N."""
    f = w * c
    d = np.zeros(geo.n + 1, dtype=np.complex128)
    d[:-1] = f
    d[1:-1] -= f[:-1]
    d[:-1] *= geo.inv_mass
    return d


def _dot(a: ComplexArray, b: ComplexArray) -> FloatArray:
    """a . b for 2-vectors stored as complex numbers: Re(a conj(b))."""
    return np.asarray(a.real * b.real + a.imag * b.imag, dtype=np.float64)


def _square(a: ComplexArray) -> FloatArray:
    """|a|^2 elementwise, two real operations."""
    s = np.square(a.real)
    s += np.square(a.imag)
    return s


def solve_positions(geo: Geometry, p: ComplexArray, d: ComplexArray, w0: FloatArray
                    ) -> tuple[ComplexArray, FloatArray, int]:
    """Positions q = p + kick(w) (N+1,) with every |q_{k+1} - q_k| = h_k, by Newton in w.

    p: the unconstrained drift q^n + dt v^n (towed node: its new position); d: the old
    chords d_k (N,), along which the impulses act; w0: the first guess. The new chords are
    linear in w, D = P + A w with P the chords of p and A tridiagonal (complex):
    -(1/m_k + 1/m_{k+1}) d_k on the diagonal (1/m_N = 0), d_{k+1}/m_{k+1} above,
    d_{k-1}/m_k below; the Jacobian of r_k = (|D_k|^2 - h_k^2)/2 in w is D_k . A_kj, also
    tridiagonal (dgtsv). Returns (q, w, solves).
    """
    im, h2 = geo.inv_mass, geo.h2
    a0 = -geo.im_pair * d
    aup = im[1:] * d[1:]
    alo = im[1:] * d[:-1]
    c0, cup, clo = a0.conj(), aup.conj(), alo.conj()
    w = w0.copy()
    P = p[1:] - p[:-1]
    D = a0 * w
    D += P
    D[:-1] += aup * w[1:]
    D[1:] += alo * w[:-1]
    scale = 8.0 * EPS * float(np.max(np.abs(p)))
    tol = 0.5 * (CONSTRAINT_TOL * geo.hk + scale) * geo.hk  # on r_k ~ h_k (|D_k| - h_k)
    for it in range(MAX_NEWTON):
        r = _square(D)
        r -= h2
        r *= 0.5
        if np.all(np.abs(r) <= tol):  # False for NaN: a diverging step ends in StepFailed
            f = w * d  # q = p + kick(w): node j moves by (f_j - f_{j-1}) / m_j
            q = p.copy()
            q[:-1] += f * im
            q[1:-1] -= f[:-1] * im[1:]
            return q, w, it
        diag = (D * c0).real
        upper = (D[:-1] * cup).real
        lower = (D[1:] * clo).real
        _, _, _, step, info = dgtsv(lower, diag, upper, r, overwrite_d=1, overwrite_b=1)
        if info != 0:
            break
        w -= step
        D -= a0 * step
        D[:-1] -= aup * step[1:]
        D[1:] -= alo * step[:-1]
    raise StepFailed("Newton on the link lengths did not converge")


def project_velocities(geo: Geometry, D: ComplexArray, u: ComplexArray
                       ) -> tuple[ComplexArray, FloatArray]:
    """The mass-metric projection of u (N+1,) onto D_k . (v_{k+1} - v_k) = 0, node N kept:
    v = u + kick(K) with A K = D_k . (u_{k+1} - u_k), A the SPD tension matrix
    (1/m_k + 1/m_{k+1}) |D_k|^2 on the diagonal, -D_k . D_{k+1}/m_{k+1} beside it.
    |D_k|^2 = h_k^2 to the Newton tolerance, so the diagonal is the chain's own (derived
    once). u is updated in place. Returns (v, K)."""
    im = geo.inv_mass
    off = (D[:-1] * D[1:].conj()).real
    off *= geo.neg_im_next
    stretch = (D.conj() * (u[1:] - u[:-1])).real
    _, _, K, info = dptsv(geo.proj_diag, off, stretch, overwrite_e=1)
    if info != 0 or not np.all(np.isfinite(K)):
        raise StepFailed(f"the velocity projection failed (LAPACK dptsv info = {info})")
    f = K * D
    u[:-1] += f * im
    u[1:-1] -= f[:-1] * im[1:]
    return u, K


def rattle_step(geo: Geometry, st: State, dt: float, tow_new: FloatArray
                ) -> tuple[State, int]:
    """One RATTLE step of length dt; tow_new (3, 2) is the towed end at t + dt.

    Multipliers are carried as tensions: the position stage's impulse on link k is
    dt^2 T_k / (2 h_k) along d_k, the velocity stage's dt T_k / (2 h_k) along D_k.
    Also returns the tridiagonal solves it took."""
    hk = geo.hk
    p = st.v * dt
    p += st.z
    p[-1] = complex(tow_new[0, 0], tow_new[0, 1])
    scale = (0.5 * dt * dt) * geo.inv_h
    q, w, solves = solve_positions(geo, p, st.z[1:] - st.z[:-1], st.lam * scale)
    u = q - st.z
    u *= 1.0 / dt
    u[-1] = complex(tow_new[1, 0], tow_new[1, 1])
    v, K = project_velocities(geo, q[1:] - q[:-1], u)
    w /= scale
    K *= (2.0 / dt) * hk
    return State(q, v, w, K), solves + 1


def cfl_step(geo: Geometry, st: State, courant: float, max_turn: float) -> float:
    """The step the wave speed and the links' turning rates allow (module docstring):
    min_k h_k / sqrt(T_k/mu) = sqrt(mu / max_k (T_k / h_k^2)), T the larger of the last
    step's position- and velocity-stage tensions, and the fastest link's
    rate |v_{k+1} - v_k| / max(h_k, hbar/4), hbar = L/N: a graded chain's shortest links,
    of little mass, may turn by up to 4 max_turn per step (their Newton is the hardest;
    ``integrate`` halves a step whose Newton fails)."""
    # the larger of the last step's two tensions: at the crack the tip's grows fast
    wave = float((np.maximum(st.lam, st.nu) * geo.inv_h2).max())
    rate2 = float((_square(st.v[1:] - st.v[:-1]) * geo.inv_turn2).max())
    dt_wave = courant * math.sqrt(geo.mu / wave) if wave > 0 else math.inf
    dt_turn = max_turn / math.sqrt(rate2) if rate2 > 0 else math.inf
    return min(dt_wave, dt_turn)


@dataclass(frozen=True)
class RattleResult:
    """Node states at the frames, (nt, N+1) each; the free link's angle, followed through
    every step (nt,); the tow's work since t0 (nt,); the least tension seen at any step
    (value, time, link index); the free end's greatest speed at any step (speed, t, x, y);
    steps, tridiagonal solves, wall and CPU seconds."""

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


def _tow_power(st: State, tension: FloatArray, tow: FloatArray, hk: FloatArray) -> float:
    """T_{N-1} e_{N-1} . v_N: the power of the tow's pull on the chain."""
    ex = (st.x[-1] - st.x[-2]) / hk[-1]
    ey = (st.y[-1] - st.y[-2]) / hk[-1]
    return float(tension[-1] * (ex * tow[1, 0] + ey * tow[1, 1]))


def _try_step(geo: Geometry, st: State, t: float, t_new: float,
              tow: Callable[[float], FloatArray]) -> tuple[State, int, float, FloatArray]:
    """rattle_step to t_new; if Newton fails, halve the step (up to MAX_HALVINGS times).
    Returns the new state, the solves it took (failed tries included), its time, its tow."""
    solves = 0
    for _ in range(MAX_HALVINGS + 1):
        tw_new = tow(t_new)
        try:
            new, k = rattle_step(geo, st, t_new - t, tw_new)
            return new, solves + k, t_new, tw_new
        except StepFailed:
            solves += MAX_NEWTON
            t_new = t + 0.5 * (t_new - t)
    raise StepFailed(f"Newton on the link lengths did not converge at t = {t!r}, even "
                     f"with the step halved {MAX_HALVINGS} times")


def tip_record(st: State, t: float, best: tuple[float, float, float, float]
               ) -> tuple[float, float, float, float]:
    """(speed, t, x, y) of the free node 0 if it is faster now than ``best``, else best."""
    v = math.hypot(float(st.vx[0]), float(st.vy[0]))
    return (v, t, float(st.x[0]), float(st.y[0])) if v > best[0] else best


def _turn(old: State, new: State) -> float:
    """The angle link 0 turned through in a step (|turn| < pi: steps turn it far less)."""
    ax, ay = old.x[1] - old.x[0], old.y[1] - old.y[0]
    bx, by = new.x[1] - new.x[0], new.y[1] - new.y[0]
    return math.atan2(ax * by - ay * bx, ax * bx + ay * by)


def integrate(geo: Geometry, tow: Callable[[float], FloatArray], st: State,
              frames: FloatArray, t0: float, *, courant: float, max_turn: float,
              max_step: float, progress: Callable[[float], None] | None = None
              ) -> RattleResult:
    """Step from t0 through every frame time (increasing, >= t0), landing on each."""
    nt, n1 = frames.size, geo.n + 1
    out = {k: np.empty((nt, n1)) for k in ("x", "y", "vx", "vy")}
    work, angle = np.zeros(nt), np.zeros(nt)
    t, W, k, nsteps, nsolves = t0, 0.0, 0, 0, 0
    a0 = math.atan2(st.y[1] - st.y[0], st.x[1] - st.x[0])
    tw = tow(t0)
    low = (float(np.min(st.nu)), t0, int(np.argmin(st.nu)))
    tip = tip_record(st, t0, (-1.0, t0, math.nan, math.nan))
    start, cpu = time.perf_counter(), time.process_time()
    while k < nt:
        while k < nt and frames[k] <= t:
            for name in out:
                out[name][k] = getattr(st, name)
            work[k], angle[k] = W, a0
            k += 1
        if k == nt:
            break
        dt = min(cfl_step(geo, st, courant, max_turn), max_step)
        left = float(frames[k]) - t  # land on the frame in one or two equal steps
        t_new = float(frames[k]) if dt >= left else (t + 0.5 * left if 2 * dt >= left
                                                     else t + dt)
        if t_new - t <= 4 * EPS * max(1.0, abs(t)):
            raise StepFailed(f"the step shrank to {t_new - t!r}")
        new, solves, t_new, tw_new = _try_step(geo, st, t, t_new, tow)
        # trapezoid of the tow's two kicks: the position stage's at q^n, the velocity's at q^n+1
        W += 0.5 * (t_new - t) * (_tow_power(st, new.lam, tw, geo.hk)
                                  + _tow_power(new, new.nu, tw_new, geo.hk))
        nsteps += 1
        nsolves += solves
        a0 += _turn(st, new)
        i = int(np.argmin(new.lam))  # the position stage's tensions act at q^n, time t
        if new.lam[i] < low[0]:
            low = (float(new.lam[i]), t, i)
        st, t, tw = new, t_new, tw_new
        tip = tip_record(st, t, tip)
        if progress is not None:
            progress(t)
    return RattleResult(out["x"], angle, out["y"], out["vx"], out["vy"], work, low, tip, nsteps,
                        nsolves, time.perf_counter() - start, time.process_time() - cpu)

