"""A chain of N rigid links: the inextensible string discretized, and its integrators.

Nodes j = 0..N sit at arc lengths s_j (``graded_nodes``: s_j = j L/N for a uniform chain);
node 0 is the free end, node N the towed end, whose motion is prescribed. Link k = 0..N-1
joins nodes k and k+1, has length h_k = s_{k+1} - s_k, the angle theta_k, unit vectors
e_k = (cos theta_k, sin theta_k), n_k = (-sin theta_k, cos theta_k) and tension T_k (T > 0
pulls). The state is (theta, omega = dtheta/dt): positions are rebuilt from the towed end
backwards, x_k = x_N - sum_{i >= k} h_i e_i, so every link keeps its length to rounding and
inextensibility (eq. vectorconstraint) holds by construction.

Integrators (``run_chain(integrator=...)``):

* "rattle" (default; module ``rattle``): RATTLE in node coordinates, the length constraints
  solved by Newton on their tridiagonal Jacobian and the velocities projected by the same
  SPD tridiagonal system as the tensions. Why: the chain is a wave equation whose fastest
  wave crosses a link in h_k / sqrt(T_k/mu); any explicit method must resolve that, so the
  step is O(h) and N steps of O(N) work are the floor. DOP853 pays that floor with 12
  right-hand sides per step and an 8th-order error estimate that buys nothing once the
  space error (first order here, the kink and the free end) dominates. RATTLE pays it with
  2-4 tridiagonal solves per step (compiled, module ``rattle_step``), is second order,
  symplectic and time-reversible (as the string is: t -> -t with the tow), conserves the link
  lengths exactly, and its step is the CFL limit times a documented Courant number (0.5)
  rather than an error estimate.
* "dop853": scipy's DOP853 on (theta, omega, W) with one tension solve per right-hand side,
  kept for comparison (``rtol``, ``atol``).

Grading: near the free end sigma ~ mu a s (the end piece's acceleration a), so waves slow
down like sqrt(s); equal wave-crossing time per link asks h(s) ~ sqrt(s) there. A uniform
chain's first link is crossed in sqrt(2 h / a), much longer than the towed end's links, so
the tip is under-resolved at no saving; graded links put the resolution where the whip is
at the cost of a factor (1 + g) in steps (the longest link is (L + g L)/N).

Node masses m_j: mu (h_{j-1} + h_j)/2 at interior nodes and, by default ("half"), mu h_0/2
and mu h_{N-1}/2 at the two end nodes. That is the trapezoidal rule for the mass and kinetic
energy integrals: the lumped chain then approximates eq. vectorwave to O(h^2), where full
masses mu h at the ends are only O(h). (The towed node's mass only enters the energy accounting.)

Equations of motion (node j < N, T_{-1} = 0 beyond the free end):

    m_j a_j = T_j e_j - T_{j-1} e_{j-1},

the discrete eq. vectorwave. Differentiating each link's constraint |x_{k+1} - x_k| = h_k
twice, e_k . (a_{k+1} - a_k) = -h_k omega_k^2, gives for the tensions the tridiagonal system

    (1/m_k + 1/m_{k+1}) T_k - cos(theta_{k+1} - theta_k) T_{k+1} / m_{k+1}
                            - cos(theta_k - theta_{k-1}) T_{k-1} / m_k = h_k omega_k^2,

with, in the last row (k = N-1, the link at the towed end), only 1/m_{N-1} on the diagonal and
e_{N-1} . a_N added to the right-hand side: the towed end's prescribed acceleration. The matrix
is symmetric with positive diagonal, diagonally dominant and strictly so in the first row
(the half-mass free end), hence positive definite: LAPACK's dptsv (L D L^T, no pivoting)
solves it stably in O(N). The normal projection n_k . (a_{k+1} - a_k) = h_k alpha_k gives

    h_k alpha_k = T_{k+1} sin(theta_{k+1} - theta_k) / m_{k+1}
                - T_{k-1} sin(theta_k - theta_{k-1}) / m_k

(for k = N-1 the first term is n_{N-1} . a_N). One right-hand side is a handful of
length-N array operations and one tridiagonal solve: O(N).

Energy: the tow does work on the chain at the rate P = (T_{N-1} e_{N-1} + m_N a_N) . v_N;
DOP853 carries W = int P dt as one more state, RATTLE sums the trapezoid of its two kicks on
the towed end per step, so KE(t) - KE(t0) - W(t) = 0 up to the integrator's error (the
rigid links do no net work): O(dt^2) for RATTLE.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dptsv

from .errors import DomainError, ParameterError, StringspliceError
from .model import evenly_spaced
from .params import positive
from .rattle import (
    DEFAULT_COURANT,
    DEFAULT_MAX_TURN,
    Geometry,
    State,
    StepFailed,
    cfl_step,
    check_courant,
    check_max_turn,
    integrate,
)
from .reprs import summary_repr

if TYPE_CHECKING:
    from scipy.integrate import DOP853

FloatArray = NDArray[np.float64]
EndMass = Literal["half", "full"]
END_MASSES = ("half", "full")
StartModel = Literal["mass", "links"]
STARTS = ("mass", "links")

#: The integrator's first step turns no link by more than this (rad): see run_chain.
FIRST_TURN = 0.1
#: RATTLE refuses a run whose first step would need more steps than this for the window.
MAX_RATTLE_STEPS = 10**8
#: A graded chain (grading > 0) needs at least this many links in its graded zone.
MIN_GRADED_LINKS = 4

#: A prescribed motion of the towed end: t -> array (3, 2) of its position, velocity and
#: acceleration (rows), each (x, y).
TowMotion = Callable[[float], ArrayLike]


class SimulationFailed(RuntimeError, StringspliceError):
    """The integrator could not continue (step size underflow, a non-finite state, ...).

    Attributes
    ----------
    t : the simulated time it had reached.
    """

    def __init__(self, message: str, t: float) -> None:
        self.t = t
        super().__init__(message)

    def __reduce__(self) -> tuple[type, tuple[str, float], dict[str, object]]:
        return (type(self), (str(self.args[0]), self.t), self.__dict__)  # e.g. from a worker


def check_grading(grading: object) -> float:
    """``grading`` as a float in [0, 1], or ParameterError."""
    try:
        g = float(grading)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"grading must be a number in [0, 1], got {grading!r}") from None
    if isinstance(grading, bool) or not 0.0 <= g <= 1.0:
        raise ParameterError(
            f"grading must be in [0, 1] (0: uniform links; g: links ~ sqrt(s) for s < g L), "
            f"got {grading!r}"
        )
    return g


def graded_nodes(n: int, length: float, grading: float) -> FloatArray:
    """Node arc lengths s_j = L S(j/N), shape (N+1,), for a grading g = s_g/L in [0, 1].

    S has ds/du proportional to sqrt(s) on the graded zone s < s_g and is linear beyond:

        s = s_g (u/u_g)^2 (u <= u_g),  s = s_g (1 + 2 (u - u_g)/u_g) (u >= u_g),
        u_g = 2 s_g / (L + s_g),

    so link lengths are h_k ~ h_u sqrt(s/s_g) near the free end and h_u = (L + s_g)/N beyond:
    near the tip sigma ~ mu a s, the wave speed is sqrt(a s), and every graded link is
    crossed by a wave in the same time h_u / sqrt(a s_g). g = 0 is the uniform chain
    (s_j = j L/N exactly), g = 1 is s = L u^2 throughout.
    """
    u = np.arange(n + 1, dtype=np.float64) / n
    if grading == 0.0:
        return length * u
    sg = grading * length
    ug = 2.0 * sg / (length + sg)
    s = np.where(u <= ug, sg * (u / ug) ** 2, sg * (1.0 + 2.0 * (u - ug) / ug))
    s[-1] = length
    return np.asarray(s, dtype=np.float64)


@dataclass(frozen=True)
class Chain:
    """N rigid links with point masses at the N+1 nodes, uniform or graded toward the tip.

    ``grading`` g in [0, 1] (``graded_nodes``): 0 (default) gives links h = L/N; g > 0
    shrinks them like sqrt(s) over s < g L, and needs at least MIN_GRADED_LINKS links there.
    ``end_mass="half"`` (default) gives trapezoidal node masses mu (h_{j-1} + h_j)/2 (mu h/2
    at the two ends); ``"full"`` puts mu h_0 and mu h_{N-1} at the ends (first order; kept to
    measure the difference).
    """

    n: int
    mu: float = 1.0
    length: float = 1.0
    end_mass: EndMass = "half"
    grading: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 2:
            raise ParameterError(f"the chain needs at least 2 links, got n = {self.n!r}")
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "mu", positive("mu", self.mu))
        object.__setattr__(self, "length", positive("length", self.length))
        if self.end_mass not in END_MASSES:
            raise ParameterError(
                f"end_mass must be one of {END_MASSES}, got {self.end_mass!r}"
            )
        object.__setattr__(self, "grading", check_grading(self.grading))
        g = self.grading
        if g > 0 and self.n * 2 * g / (1 + g) < MIN_GRADED_LINKS:
            need = math.ceil(MIN_GRADED_LINKS * (1 + g) / (2 * g))
            raise ParameterError(
                f"a chain of {self.n} links is too short for grading {g!r}: its graded zone "
                f"s < {g!r} L would hold fewer than {MIN_GRADED_LINKS} links; use n >= {need} "
                "or a larger grading (0 for a uniform chain)"
            )
        s = graded_nodes(self.n, self.length, g)
        object.__setattr__(self, "_s", s)
        object.__setattr__(self, "_hk", np.diff(s))

    @property
    def h(self) -> float:
        """Mean link length L/N (every link's, for a uniform chain)."""
        return self.length / self.n

    @property
    def links(self) -> FloatArray:
        """Link lengths h_k = s_{k+1} - s_k, shape (N,) (a copy)."""
        return np.array(self._hk)  # type: ignore[attr-defined]

    @property
    def s(self) -> FloatArray:
        """Arc length of the nodes s_j, shape (N+1,) (j L/N for a uniform chain)."""
        return np.array(self._s)  # type: ignore[attr-defined]

    @property
    def s_link(self) -> FloatArray:
        """Arc length of the link midpoints (s_k + s_{k+1})/2, shape (N,): where T_k lives."""
        s = self._s  # type: ignore[attr-defined]
        return np.asarray(0.5 * (s[:-1] + s[1:]), dtype=np.float64)

    @property
    def node_mass(self) -> FloatArray:
        """m_j, shape (N+1,), summing to mu L ("half") or mu (L + (h_0 + h_{N-1})/2)."""
        hk = self._hk  # type: ignore[attr-defined]
        m = np.empty(self.n + 1)
        m[1:-1] = 0.5 * self.mu * (hk[:-1] + hk[1:])
        f = 0.5 if self.end_mass == "half" else 1.0
        m[0], m[-1] = f * self.mu * hk[0], f * self.mu * hk[-1]
        return m

    # --- kinematics -------------------------------------------------------------------

    def positions(self, theta: ArrayLike, x_tow: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Node positions (x, y), each (..., N+1), from link angles (..., N) and the towed
        end's position (..., 2): x_k = x_N - h sum_{i >= k} e_i."""
        th = np.asarray(theta, dtype=np.float64)
        xt = np.asarray(x_tow, dtype=np.float64)
        return (self._from_tow(np.cos(th), xt[..., 0]), self._from_tow(np.sin(th), xt[..., 1]))

    def velocities(
        self, theta: ArrayLike, omega: ArrayLike, v_tow: ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """Node velocities, each (..., N+1): v_k = v_N - h sum_{i >= k} omega_i n_i."""
        th = np.asarray(theta, dtype=np.float64)
        om = np.asarray(omega, dtype=np.float64)
        vt = np.asarray(v_tow, dtype=np.float64)
        return (
            self._from_tow(-om * np.sin(th), vt[..., 0]),
            self._from_tow(om * np.cos(th), vt[..., 1]),
        )

    def _from_tow(self, comp: FloatArray, end: FloatArray) -> FloatArray:
        hk = self._hk  # type: ignore[attr-defined]
        tail = np.cumsum((hk * comp)[..., ::-1], axis=-1)[..., ::-1]  # sum over i >= k
        out = np.empty(comp.shape[:-1] + (self.n + 1,))
        out[..., -1] = end
        out[..., :-1] = end[..., None] - tail
        return out

    def project(
        self, x: ArrayLike, y: ArrayLike, vx: ArrayLike, vy: ArrayLike,
        start: StartModel = "mass",
    ) -> tuple[FloatArray, FloatArray, float]:
        """The chain state (theta, omega), each (N,), for node positions and velocities
        (N+1,) of a continuum motion, and the kinetic energy distance it removes.

        theta_k is the angle of the chord x_{k+1} - x_k (unwrapped along the chain).
        ``start="mass"`` (default) projects the velocities u_j onto the chain's constraints
        e_k . (v_{k+1} - v_k) = 0 in the mass metric, keeping the towed end's: v minimizes
        sum_j m_j |v_j - u_j|^2, i.e.

            v_j = u_j + (J_j e_j - J_{j-1} e_{j-1}) / m_j,   A J = (e_k . (u_{k+1} - u_k))_k,

        with A the tension matrix: the velocity the nodes keep if the links turned rigid at
        once, through impulsive tensions J (docs/simulation.md derives why this is the
        physical answer). ``start="links"`` instead keeps each link's normal relative
        velocity, omega_k = n_k . (u_{k+1} - u_k) / h_k, and drops its stretching rate, the
        velocities then rebuilt from the towed end. The third value is
        sum_j m_j |u_j - v_j|^2 / 2: for "mass" the energy the inelastic impulse dissipates
        (Carnot); zero for a motion that keeps every chord's length.
        """
        if start not in STARTS:
            raise ParameterError(f"start must be one of {STARTS}, got {start!r}")
        arrs = [np.asarray(a, dtype=np.float64) for a in (x, y, vx, vy)]
        if any(a.shape != (self.n + 1,) for a in arrs):
            raise ParameterError(f"node arrays must have shape ({self.n + 1},)")
        if not all(np.all(np.isfinite(a)) for a in arrs):
            raise ParameterError("node positions and velocities must be finite")
        x, y, ux, uy = arrs
        dx, dy = np.diff(x), np.diff(y)
        if np.any(np.hypot(dx, dy) <= 0):
            raise ParameterError("two neighbouring nodes coincide: the link angle is undefined")
        theta = np.unwrap(np.arctan2(dy, dx))
        c, s = np.cos(theta), np.sin(theta)
        hk = self._hk  # type: ignore[attr-defined]
        if start == "links":
            omega = (-s * np.diff(ux) + c * np.diff(uy)) / hk
            vx_, vy_ = self.velocities(theta, omega, np.array([ux[-1], uy[-1]]))
        else:
            vx_, vy_ = self._mass_projection(theta, c, s, ux, uy)
            omega = (-s * np.diff(vx_) + c * np.diff(vy_)) / hk
        removed = 0.5 * float(np.sum(self.node_mass * ((ux - vx_) ** 2 + (uy - vy_) ** 2)))
        return theta, omega, removed

    def _mass_projection(self, theta: FloatArray, c: FloatArray, s: FloatArray,
                         ux: FloatArray, uy: FloatArray) -> tuple[FloatArray, FloatArray]:
        """v = u + M^-1 G^T J with A J = e_k . (u_{k+1} - u_k) (``project``)."""
        im = self._inv_mass
        diag = im.copy()
        diag[:-1] += im[1:]
        off = -np.cos(np.diff(theta)) * im[1:]
        stretch = c * np.diff(ux) + s * np.diff(uy)
        _, _, J, info = dptsv(diag, off, stretch)
        if info != 0:  # pragma: no cover - positive definite for finite input
            raise ParameterError(f"velocity projection failed (LAPACK dptsv info = {info})")
        fx, fy = J * c, J * s  # impulse of link k on node k is +J_k e_k, on node k+1 -J_k e_k
        vx_, vy_ = ux.copy(), uy.copy()
        vx_[:-1] += fx * im
        vy_[:-1] += fy * im
        vx_[1:-1] -= fx[:-1] * im[1:]
        vy_[1:-1] -= fy[:-1] * im[1:]
        return vx_, vy_

    def kinetic_energy(self, vx: ArrayLike, vy: ArrayLike) -> FloatArray:
        """sum_j m_j |v_j|^2 / 2 over all N+1 nodes, for velocities (..., N+1)."""
        vx, vy = np.asarray(vx, dtype=np.float64), np.asarray(vy, dtype=np.float64)
        return np.asarray(0.5 * np.sum(self.node_mass * (vx * vx + vy * vy), axis=-1),
                          dtype=np.float64)

    # --- dynamics ---------------------------------------------------------------------

    def tensions(self, theta: ArrayLike, omega: ArrayLike, a_tow: ArrayLike) -> FloatArray:
        """Link tensions T (N,) for a state, given the towed end's acceleration (2,)."""
        th = np.asarray(theta, dtype=np.float64)
        return self._tensions(th, np.asarray(omega, dtype=np.float64),
                              np.asarray(a_tow, dtype=np.float64),
                              np.cos(th), np.sin(th), np.diff(th))

    def _tensions(self, th: FloatArray, om: FloatArray, a: FloatArray, c: FloatArray,
                  s: FloatArray, dth: FloatArray) -> FloatArray:
        im = self._inv_mass
        diag = im.copy()
        diag[:-1] += im[1:]
        off = -np.cos(dth) * im[1:]
        rhs = self._hk * om * om  # type: ignore[attr-defined]
        rhs[-1] += c[-1] * a[0] + s[-1] * a[1]
        _, _, tension, info = dptsv(diag, off, rhs)
        if info != 0:
            # only for a non-finite state (the matrix is positive definite otherwise): NaN
            # makes the integrator reject a trial step; run_chain refuses a non-finite state
            return np.full(self.n, np.nan)
        return tension

    def angular_accelerations(
        self, theta: ArrayLike, omega: ArrayLike, a_tow: ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """(T, alpha): tensions and d omega/dt, each (N,), for a state and a_tow (2,)."""
        th = np.asarray(theta, dtype=np.float64)
        a = np.asarray(a_tow, dtype=np.float64)
        c, s, dth = np.cos(th), np.sin(th), np.diff(th)
        tension = self._tensions(th, np.asarray(omega, dtype=np.float64), a, c, s, dth)
        return tension, self._alpha(tension, a, c, s, dth)

    def _alpha(self, tension: FloatArray, a: FloatArray, c: FloatArray, s: FloatArray,
               dth: FloatArray) -> FloatArray:
        w = np.sin(dth) * self._inv_mass[1:]
        ha = np.zeros(self.n)
        ha[:-1] = tension[1:] * w
        ha[1:] -= tension[:-1] * w
        ha[-1] += c[-1] * a[1] - s[-1] * a[0]
        return ha / self._hk  # type: ignore[attr-defined]

    @property
    def _inv_mass(self) -> FloatArray:
        """1/m_j for the free nodes j = 0..N-1."""
        return 1.0 / self.node_mass[:-1]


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
    kinetic : kinetic energy (nt,); work : work done by the tow since t[0] (nt,).
    min_tension, min_tension_time, min_tension_s : the least tension over every accepted
        step and frame, and where it occurred (compression if negative).
    nfev, nsteps : right-hand-side evaluations (DOP853) or tridiagonal solves (RATTLE), and
        accepted steps. rtol, atol : DOP853's tolerances (unused by RATTLE).
    wall_time : seconds spent integrating. integrator : "rattle" or "dop853".
    cpu_time : the process's CPU seconds spent integrating (robust to other jobs' load).
    courant, max_turn : RATTLE's step limits (None for DOP853).
    tip_max_speed, tip_max_time, tip_max_x, tip_max_y : the free end's greatest speed over
        every accepted step and frame, when and where (the whip's crack).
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
    nfev: int
    nsteps: int
    rtol: float
    atol: float
    wall_time: float
    integrator: str = "dop853"
    cpu_time: float = math.nan
    courant: float | None = None
    max_turn: float | None = None
    tip_max_speed: float = math.nan
    tip_max_time: float = math.nan
    tip_max_x: float = math.nan
    tip_max_y: float = math.nan

    @property
    def energy_residual(self) -> FloatArray:
        """KE(t) - KE(t0) - W(t) (nt,): zero for an exact integration."""
        return self.kinetic - self.kinetic[0] - self.work

    @property
    def relative_energy_residual(self) -> float:
        """max |KE(t) - KE(t0) - W(t)| / max KE over the frames: the energy balance as a
        fraction of the chain's kinetic energy (0 for a chain that never moves)."""
        res = float(np.max(np.abs(self.energy_residual)))
        scale = float(np.max(self.kinetic))
        if res == 0.0:
            return 0.0
        return res / scale if scale > 0 else math.inf

    @property
    def free_end_acceleration(self) -> FloatArray:
        """The free node's acceleration a_0 = T_0 e_0 / m_0 at each frame, (nt, 2)."""
        a = self.tension[:, 0] / self.chain.node_mass[0]
        return np.stack([a * np.cos(self.theta[:, 0]), a * np.sin(self.theta[:, 0])], axis=-1)

    @property
    def link_lengths(self) -> FloatArray:
        """|x_{k+1} - x_k| at every frame (nt, N): h to rounding."""
        return np.hypot(np.diff(self.x, axis=-1), np.diff(self.y, axis=-1))


def _tow_array(tow: TowMotion, t: float) -> FloatArray:
    arr = np.asarray(tow(t), dtype=np.float64)
    if arr.shape != (3, 2):
        raise ParameterError(
            f"the towed-end motion must return an array of shape (3, 2) "
            f"(position, velocity, acceleration), got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise SimulationFailed(f"the towed end's motion is not finite at t = {t!r}", t)
    return arr


def check_tolerances(rtol: float, atol: float) -> tuple[float, float]:
    """Both tolerances positive and finite, rtol at least scipy's floor (100 eps)."""
    rtol, atol = positive("rtol", rtol), positive("atol", atol)
    floor = 100 * np.finfo(np.float64).eps  # scipy's RK solvers raise rtol to this anyway
    if rtol < floor:
        raise ParameterError(f"rtol must be at least 100*eps = {floor!r}, got {rtol!r}")
    return rtol, atol


def chain_rhs(chain: Chain, tow: TowMotion) -> Callable[[float, FloatArray], FloatArray]:
    """The first-order system y' = f(t, y) for y = (theta (N), omega (N), W), W the tow's work.

    f = (omega, alpha, P): one tridiagonal solve and O(N) array operations per call.
    """
    n = chain.n
    m_tow = float(chain.node_mass[-1])

    def rhs(t: float, y: FloatArray) -> FloatArray:
        th, om = y[:n], y[n:2 * n]
        tw = _tow_array(tow, t)
        out = np.empty(2 * n + 1)
        # A trial stage of a step too long for the chain's fastest mode can overflow; its
        # error estimate is then not finite and DOP853 rejects the step and shrinks it.
        # Accepted states are checked in run_chain.
        with np.errstate(over="ignore", invalid="ignore"):
            c, s, dth = np.cos(th), np.sin(th), np.diff(th)
            tension = chain._tensions(th, om, tw[2], c, s, dth)
            out[:n] = om
            out[n:2 * n] = chain._alpha(tension, tw[2], c, s, dth)
            out[2 * n] = (tension[-1] * (c[-1] * tw[1, 0] + s[-1] * tw[1, 1])
                          + m_tow * (tw[2] @ tw[1]))
        return out

    return rhs


Integrator = Literal["rattle", "dop853"]
INTEGRATORS = ("rattle", "dop853")
DEFAULT_INTEGRATOR: Integrator = "rattle"


def check_integrator(integrator: object) -> Integrator:
    """``integrator`` if it is one of INTEGRATORS, else ParameterError."""
    if integrator not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    return integrator  # type: ignore[return-value]


def _check_state(chain: Chain, theta0: ArrayLike, omega0: ArrayLike, t0: float, t1: float,
                 t_eval: ArrayLike | None) -> tuple[float, float, FloatArray, FloatArray,
                                                    FloatArray]:
    """(t0, t1, theta0, omega0, frames) as checked copies (never alias the caller's)."""
    t0, t1 = float(t0), float(t1)
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 <= t0:
        raise DomainError(f"need finite t0 < t1, got t0 = {t0!r}, t1 = {t1!r}")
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


def run_chain(
    chain: Chain,
    tow: TowMotion,
    theta0: ArrayLike,
    omega0: ArrayLike,
    t0: float,
    t1: float,
    *,
    t_eval: ArrayLike | None = None,
    integrator: Integrator = DEFAULT_INTEGRATOR,
    rtol: float = 1e-8,
    atol: float = 1e-8,
    courant: float = DEFAULT_COURANT,
    max_turn: float = DEFAULT_MAX_TURN,
    max_step: float = math.inf,
    progress: Callable[[float], None] | None = None,
) -> ChainRun:
    """Integrate the chain from the state (theta0, omega0) at t0 to t1.

    Parameters
    ----------
    tow : the towed end's motion, t -> (3, 2) array (position, velocity, acceleration).
    theta0, omega0 : initial link angles and rates, (N,) each (see ``Chain.project``).
    t_eval : frame times in [t0, t1], increasing; default 101 evenly spaced.
    integrator : "rattle" (default; module ``rattle``: steps of ``courant`` times the CFL
        limit, no link turning more than ``max_turn`` rad per step, landing on the frames)
        or "dop853" (scipy's, with tolerances ``rtol``, ``atol`` on every state).
    max_step : the longest step either may take.
    progress : called with the simulated time after every accepted step.
    """
    t0, t1, th0, om0, frames = _check_state(chain, theta0, omega0, t0, t1, t_eval)
    rtol, atol = check_tolerances(rtol, atol)
    if check_integrator(integrator) == "dop853":
        states, stats = _run_dop853(chain, tow, th0, om0, t0, t1, frames, rtol, atol,
                                    max_step, progress)
        return _chain_run(chain, tow, frames, states, stats, (rtol, atol), "dop853")
    courant, max_turn = check_courant(courant), check_max_turn(max_turn)
    if not float(max_step) > 0:
        raise ParameterError(f"max_step must be positive, got {max_step!r}")
    states, stats = _run_rattle(chain, tow, th0, om0, t0, frames, courant, max_turn,
                                max_step, progress)
    run = _chain_run(chain, tow, frames, states, stats, (rtol, atol), "rattle")
    return dataclasses.replace(run, courant=courant, max_turn=max_turn)


@dataclass(frozen=True)
class _Stats:
    """What an integrator reports besides the states: the least tension (value, time, s),
    the free end's greatest speed (speed, t, x, y), right-hand sides (or tridiagonal
    solves), steps, seconds."""

    min_tension: tuple[float, float, float]
    tip_max: tuple[float, float, float, float]
    nfev: int
    nsteps: int
    wall_time: float
    cpu_time: float


def _run_dop853(chain: Chain, tow: TowMotion, th0: FloatArray, om0: FloatArray, t0: float,
                t1: float, frames: FloatArray, rtol: float, atol: float, max_step: float,
                progress: Callable[[float], None] | None) -> tuple[FloatArray, _Stats]:
    """DOP853 on (theta, omega, W): the loop ``solve_ivp(method="DOP853", t_eval=...)``
    runs, written out to report progress, count steps, track the least tension at every
    step and stop at the first non-finite state. Returns the states (nt, 2N+1)."""
    n = chain.n
    y0 = np.concatenate([th0, om0, [0.0]])
    # DOP853's own first step (Hairer's estimate from |y| and |f|) ignores how fast the
    # links turn: after a kinked start is projected, the link beside the kink spins at
    # |omega| ~ 1/h (842 at N = 3200), and that first trial step turned it by 2.7 rad and
    # overflowed. Start instead with a step that turns no link by more than FIRST_TURN rad;
    # the controller grows it by up to 10x per step.
    w_max = float(np.max(np.abs(om0)))
    first_step = min(FIRST_TURN / w_max, t1 - t0, max_step) if w_max > 0 else None
    # imported here: scipy.integrate takes 0.7 s to import (scipy.special, sparse, optimize),
    # a third of a RATTLE run's start-up, and only this integrator uses it
    from scipy.integrate import DOP853

    solver = DOP853(chain_rhs(chain, tow), t0, y0, t1, rtol=rtol, atol=atol,
                    max_step=max_step, first_step=first_step)
    states = np.empty((frames.size, 2 * n + 1))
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
    return states, _Stats(low, tip, int(solver.nfev), nsteps, time.perf_counter() - start,
                          time.process_time() - cpu)


def _dop853_step(solver: DOP853) -> None:
    """One accepted DOP853 step, or SimulationFailed."""
    t_old = solver.t
    # A trial step too long for the chain's fastest mode can still overflow (the
    # right-hand side tolerates it, see chain_rhs); scipy's error estimate of such a
    # step is then NaN, which numpy would report as "invalid value encountered in dot"
    # before DOP853 rejects the step and shrinks it. Accepted states are checked below.
    with np.errstate(over="ignore", invalid="ignore"):
        message = solver.step()
    if solver.status == "failed":
        raise SimulationFailed(f"the integrator stopped at t = {solver.t!r}: {message}",
                               solver.t)
    if not np.all(np.isfinite(solver.y)):
        raise SimulationFailed(f"the chain's state became non-finite at t = {solver.t!r}",
                               solver.t)
    if solver.t == t_old:  # pragma: no cover - DOP853 reports this as "failed"
        raise SimulationFailed(f"no progress at t = {solver.t!r}", solver.t)


def _tip(chain: Chain, tow: TowMotion, t: float, y: FloatArray,
         best: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """(speed, t, x, y) of the free node if it is faster now than ``best``, else best:
    v_0 = v_N - sum_i h_i omega_i n_i, x_0 = x_N - sum_i h_i e_i."""
    n, hk = chain.n, chain._hk  # type: ignore[attr-defined]
    th, om = y[:n], y[n:2 * n]
    tw = _tow_array(tow, t)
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
    tension = chain.tensions(y[:n], y[n:2 * n], _tow_array(tow, t)[2])
    i = int(np.argmin(tension))
    if tension[i] < low[0]:
        return float(tension[i]), t, float(chain.s_link[i])
    return low


def _run_rattle(chain: Chain, tow: TowMotion, th0: FloatArray, om0: FloatArray, t0: float,
                frames: FloatArray, courant: float, max_turn: float, max_step: float,
                progress: Callable[[float], None] | None) -> tuple[FloatArray, _Stats]:
    """RATTLE (module ``rattle``) from the link-angle state; returns (theta, omega, W)
    at the frames like ``_run_dop853``, W including the towed node's own kinetic energy."""
    tw0 = _tow_array(tow, t0)
    x, y = chain.positions(th0, tw0[0])
    vx, vy = chain.velocities(th0, om0, tw0[1])
    tension = chain.tensions(th0, om0, tw0[2])
    geo = Geometry(chain.links, chain._inv_mass, chain.mu)
    state = State(x + 1j * y, vx + 1j * vy, tension.copy(), tension.copy())
    dt0 = min(cfl_step(geo, state, courant, max_turn), max_step)
    span = float(frames[-1]) - t0
    if span > 0 and dt0 * MAX_RATTLE_STEPS < span:
        raise ParameterError(
            f"RATTLE's first step, {dt0:.3g}, would need more than {MAX_RATTLE_STEPS:.0e} "
            f"steps for the {span:.3g} to go: the chain's waves (or its fastest link) are "
            "too fast for this chain; use fewer links, a smaller grading, or "
            "integrator='dop853'"
        )

    def tow_checked(t: float) -> FloatArray:
        return _tow_array(tow, t)

    try:
        res = integrate(geo, tow_checked, state, frames, t0, courant=courant,
                        max_turn=max_turn, max_step=max_step, progress=progress)
    except StepFailed as e:
        raise SimulationFailed(
            f"RATTLE could not take a step: {e}; lower courant (now {courant!r}) or "
            f"max_turn (now {max_turn!r}), or use integrator='dop853'", math.nan) from None
    if not (np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.vx))):
        raise SimulationFailed("the chain's state became non-finite", math.nan)
    theta = np.unwrap(np.arctan2(np.diff(res.y, axis=-1), np.diff(res.x, axis=-1)), axis=-1)
    # link 0's angle as followed through every step (from th0[0]), the others relative to it
    theta += (th0[0] - math.atan2(math.sin(th0[0]), math.cos(th0[0])) + res.angle
              - theta[:, 0])[:, None]
    c, s = np.cos(theta), np.sin(theta)
    omega = (c * np.diff(res.vy, axis=-1) - s * np.diff(res.vx, axis=-1)) / chain.links
    tows = np.array([_tow_array(tow, float(t)) for t in frames])
    m_tow = float(chain.node_mass[-1])
    own = 0.5 * m_tow * (np.sum(tows[:, 1] ** 2, axis=-1) - float(tw0[1] @ tw0[1]))
    states = np.concatenate([theta, omega, (res.work + own)[:, None]], axis=-1)
    v, tm, i = res.min_tension
    low = (v, tm, float(chain.s_link[i]))
    return states, _Stats(low, res.tip_max, res.nsolves, res.nsteps, res.wall_time,
                          res.cpu_time)


def _chain_run(chain: Chain, tow: TowMotion, frames: FloatArray, states: FloatArray,
               stats: _Stats, tols: tuple[float, float], integrator: Integrator) -> ChainRun:
    """The ChainRun of states (nt, 2N+1) = (theta, omega, W) at the frames."""
    n = chain.n
    theta, omega, work = states[:, :n], states[:, n:2 * n], states[:, 2 * n]
    tows = np.array([_tow_array(tow, float(t)) for t in frames])
    x, y = chain.positions(theta, tows[:, 0])
    vx, vy = chain.velocities(theta, omega, tows[:, 1])
    tension = np.array([chain.tensions(theta[i], omega[i], tows[i, 2])
                        for i in range(frames.size)])
    tmin, tmin_t, tmin_s = stats.min_tension
    fi, li = (int(v) for v in np.unravel_index(int(np.argmin(tension)), tension.shape))
    if tension[fi, li] < tmin:
        tmin, tmin_t, tmin_s = float(tension[fi, li]), float(frames[fi]), float(chain.s_link[li])
    return ChainRun(
        chain=chain, t=frames, theta=theta.copy(), omega=omega.copy(), x=x, y=y, vx=vx, vy=vy,
        tension=tension, kinetic=chain.kinetic_energy(vx, vy), work=work.copy(),
        min_tension=tmin, min_tension_time=tmin_t, min_tension_s=tmin_s,
        nfev=stats.nfev, nsteps=stats.nsteps, rtol=tols[0], atol=tols[1],
        wall_time=stats.wall_time, cpu_time=stats.cpu_time, integrator=integrator,
        tip_max_speed=stats.tip_max[0],
        tip_max_time=stats.tip_max[1], tip_max_x=stats.tip_max[2], tip_max_y=stats.tip_max[3],
    )
