"""The real string, simulated: a chain towed by the pseudosolution's own towed end.

The towed end s = L follows the pseudosolution's motion of that point, which for |t| < T lies
on the exact bulk solution (module ``bulk``: position, velocity and acceleration in closed
form, plus the scene's uniform velocity). The chain (module ``chain``) starts at t0 from the
pseudosolution's shape and velocity there, projected onto its constraints, and its motion is
compared with the pseudosolution on the same frames: the nodes s_j = j L/N for positions, the
link midpoints for tensions.

The window. The pseudosolution exists for |t| <= T, T = sqrt(mu_tilde L^(3/2) / (c^2+1)); at
|t| = T the splice point reaches s = L and the whole string is the straight end piece. For
continuous tangents (c = 0) T is also the instant at which s = L is the bulk's critical point
s_c, where w = (mu_tilde L^(3/2) - t^2)^(1/2) = 0 and the towed end's angular velocity and
acceleration (both ~ 1/w) diverge. A simulation therefore needs -T < t0 < t1 < T. The default
is the same fraction of the window for every kink, (t0, t1) = (-f T, f T) with
f = 0.8^(3/4) = 0.846: the instants at which the splice point is at s_m = 0.8 L. There the
towed end's acceleration is at most 1/sqrt(1 - f^2) = 1.9 times its t = 0 value (c = 0; less
for c > 0, where w >= c |t| > 0), the run covers the splice point's trip to the free end and
back, and s_m(t0) is a node of every chain whose N is a multiple of 5, so that a kinked start
is projected onto the chain the same way for every such N (see ``Chain.project``: the link
that straddles a kink stretches at a rate set by where the kink falls inside it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import STARTS, Chain, EndMass, SimulationFailed, StartModel, TowedEnd
from .errors import DomainError, ParameterError, plain
from .integrators import (
    DEFAULT_INTEGRATOR,
    ChainRun,
    EnergyBalance,
    Integrator,
    as_integrator,
    described,
    integrator_named,
    owners,
    run_chain,
)
from .model import evenly_spaced
from .options import (
    DEFAULT_END_MASS,
    DEFAULT_FRAMES,
    DEFAULT_GRADING,
    DEFAULT_N,
    DEFAULT_START,
    SimulateOptions,
    check_frames,
    elastic_recorded,
    loads_recorded,
)
from .params import StringParams
from .pseudosolution import Pseudosolution, Scene
from .reprs import summary_repr

FloatArray = NDArray[np.float64]

#: The default window starts and ends when the splice point is at s_m = 0.8 L ...
DEFAULT_START_SPLICE = 0.8
#: ... that is, (t0, t1) = (-f T, f T), f = 0.8^(3/4) (s_m = L |t/T|^(4/3), eq. sm).
DEFAULT_WINDOW_FRACTION = DEFAULT_START_SPLICE**0.75
__all__ = [
    "DEFAULT_END_MASS", "DEFAULT_FRAMES", "DEFAULT_GRADING", "DEFAULT_INTEGRATOR",
    "DEFAULT_START", "DEFAULT_N", "DEFAULT_START_SPLICE",
    "DEFAULT_WINDOW_FRACTION",
    "PseudosolutionTow", "Simulation", "SimulateOptions", "SimulationFailed", "check_time",
    "check_window", "default_window",
    "pseudo_energy", "run_summary", "simulate", "simulate_model", "start_data", "SPLICE_NODE_TOL",
]


def default_window(model: Pseudosolution) -> tuple[float, float]:
    """(t0, t1) = (-f T, f T), f = 0.8^(3/4): s_m = 0.8 L at both ends (module docstring)."""
    T = model.half_window
    return -DEFAULT_WINDOW_FRACTION * T, DEFAULT_WINDOW_FRACTION * T


def check_time(model: Pseudosolution, name: str, value: float) -> float:
    """Return ``value`` as a float, or raise DomainError unless -T < value < T."""
    T = model.half_window
    v = float(value)
    if not math.isfinite(v):
        raise DomainError(f"{name} must be a finite number, got {v!r}")
    if abs(v) >= T:
        raise DomainError(
            f"{name} = {v!r} is outside the open window (-T, T) = ({-T:.6g}, {T:.6g}): "
            "at |t| >= T the splice point has reached the towed end s = L, where the "
            "towed end's motion is singular (kink 0) or no longer the bulk's"
        )
    return v


def check_window(model: Pseudosolution, t0: float, t1: float) -> tuple[float, float]:
    """Return (t0, t1) as floats, or raise DomainError unless -T < t0 < t1 < T."""
    t0, t1 = check_time(model, "t0", t0), check_time(model, "t1", t1)
    if t1 <= t0:
        raise DomainError(f"t1 must be later than t0, got t0 = {plain(t0)}, t1 = {plain(t1)}")
    return t0, t1


@dataclass(frozen=True)
class PseudosolutionTow:
    """The towed end's motion in a pseudosolution: the bulk at s = L plus the scene velocity,

        X = X^b(L, t) + V t,  dX/dt = dX^b/dt(L, t) + V,  d^2X/dt^2 = d^2X^b/dt^2(L, t),

    in closed form (module ``bulk``). Calling it returns a (3, 2) array (position, velocity,
    acceleration). Only defined for |t| < T, where s = L is on the bulk.
    """

    model: Pseudosolution
    #: sqrt(mu_tilde) L^(3/4) and V0 = (8 / (3 sqrt(mu_tilde))) L^(1/4), derived once
    _r: float = field(init=False, repr=False, compare=False)
    _v: float = field(init=False, repr=False, compare=False)
    #: the model's half window T, where s = L leaves the bulk
    _T: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        p = self.model.params
        L = p.length
        object.__setattr__(self, "_r", math.sqrt(p.mu_tilde) * L**0.75)
        object.__setattr__(self, "_v", p.speed_coefficient * L**0.25)
        object.__setattr__(self, "_T", float(self.model.half_window))

    def __call__(self, t: float) -> FloatArray:
        # bulk.root/angle/position/velocity/acceleration at s = L, written with scalar math:
        # this runs once per right-hand side, where numpy's per-call overhead would cost 4x.
        m = self.model
        t = float(t)
        L, r, v = m.params.length, self._r, self._v
        at = abs(t)
        if at >= self._T:
            raise DomainError(f"the towed end is on the bulk only for |t| < T, got t = {plain(t)}")
        w = math.sqrt((r - at) * (r + at))
        phi = -(2.0 / 3.0) * math.atan2(t, w)
        ch, sh = math.cos(0.5 * phi), math.sin(0.5 * phi)
        vx, vy = m.scene.vx, m.scene.vy
        return np.array([
            [L * (2 * math.cos(phi) - math.cos(2 * phi)) + vx * t,
             L * (2 * math.sin(phi) + math.sin(2 * phi)) + vy * t],
            [-v * sh + vx, -v * ch + vy],
            [v / 3.0 * ch / w, -v / 3.0 * sh / w],
        ])


def pseudo_energy(model: Pseudosolution, t: FloatArray, order: int = 48) -> tuple[
    FloatArray, FloatArray
]:
    """Kinetic energy of the continuum pseudosolution and the tow's power into it at times t.

    KE = mu s_m |v_end|^2 / 2 (the end piece translates rigidly) + int_{s_m}^{L} mu |v|^2/2 ds
    (Gauss-Legendre of ``order`` points in u, s = s_m + (L - s_m) u^4, which smooths both the
    bulk's (s - s_m)^(1/2) angle at c = 0 and its s^(1/4) speed at t = 0, when s_m = 0).
    Power = sigma^b(L) t^b(L) . v(L).
    """
    t = np.asarray(t, dtype=np.float64)
    L, mu = model.params.length, model.params.mu
    u, wq = np.polynomial.legendre.leggauss(order)
    u, wq = 0.5 * (u + 1.0), 0.5 * wq
    sm = model.splice_point(t)
    s = sm[:, None] + (L - sm[:, None]) * u[None, :] ** 4
    f = model.evaluate(s, t[:, None], ("vx", "vy"))
    jac = 4.0 * (L - sm[:, None]) * u[None, :] ** 3
    ke_bulk = 0.5 * mu * np.sum(wq * jac * (f["vx"] ** 2 + f["vy"] ** 2), axis=-1)
    e = model.evaluate(np.zeros_like(t), t, ("vx", "vy"))  # the end piece, where s_m > 0
    ke_end = np.where(sm > 0, 0.5 * mu * sm * (e["vx"] ** 2 + e["vy"] ** 2), 0.0)
    end = model.evaluate(np.full_like(t, L), t, ("sigma", "phi", "vx", "vy"))
    power = end["sigma"] * (np.cos(end["phi"]) * end["vx"] + np.sin(end["phi"]) * end["vy"])
    return ke_bulk + ke_end, power


def _cumulative_work(model: Pseudosolution, t: FloatArray, order: int = 8) -> FloatArray:
    """int_{t[0]}^{t} P dt at each frame, Gauss-Legendre on every frame interval."""
    u, wq = np.polynomial.legendre.leggauss(order)
    a, b = t[:-1], t[1:]
    tq = 0.5 * (a[:, None] + b[:, None]) + 0.5 * (b - a)[:, None] * u[None, :]
    _, p = pseudo_energy(model, tq.reshape(-1))
    inc = 0.5 * (b - a) * np.sum(wq * p.reshape(tq.shape), axis=-1)
    return np.concatenate([[0.0], np.cumsum(inc)])


@dataclass(frozen=True)
class Simulation:
    """A chain simulation of one pseudosolution scene, with the pseudosolution beside it.

    Attributes
    ----------
    kink, E : the splice's kink (rad) and its relative error E (eq. properr).
    params, scene : the string and the scene's uniform velocity.
    t0, t1 : the simulated window (t0 the run's start, which may precede the first frame
        of ``times``); run : the chain's motion (``ChainRun``) at the frames.
    pseudo_x, pseudo_y, pseudo_vx, pseudo_vy : the pseudosolution's positions and velocities
        at the nodes (nt, N+1).
    pseudo_sigma : its stress at the link midpoints (nt, N), beside ``run.tension``.
    pseudo_free_end_acceleration : its free end's acceleration d^2X/dt^2(0, t) (nt, 2),
        the end piece's; infinite at t = 0, where A(t) ~ |t|^(-2/3).
    splice_point : s_m at each frame (nt,).
    pseudo_kinetic, pseudo_work : the continuum pseudosolution's kinetic energy and the work
        its towed end's tension does on it since t0 (nt,); equal changes mean it balances.
    projection_energy : the kinetic energy the start's impulse gave (> 0) or took (< 0):
        KE(t0) - the pseudosolution's KE at the nodes, over all N+1 nodes
        (``ChainStart.energy``).
    start : how the start was made consistent with rigid links ("mass" or "links").
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    kink: float
    E: float
    params: StringParams
    scene: Scene
    t0: float
    t1: float
    run: ChainRun
    pseudo_x: FloatArray
    pseudo_y: FloatArray
    pseudo_vx: FloatArray
    pseudo_vy: FloatArray
    pseudo_sigma: FloatArray
    pseudo_free_end_acceleration: FloatArray
    splice_point: FloatArray
    pseudo_kinetic: FloatArray
    pseudo_work: FloatArray
    projection_energy: float
    start: str = "mass"

    @property
    def t(self) -> FloatArray:
        return self.run.t

    @property
    def n(self) -> int:
        return self.run.chain.n

    @property
    def free_end(self) -> FloatArray:
        """The chain's free-end trajectory X(0, t), (nt, 2)."""
        return np.stack([self.run.x[:, 0], self.run.y[:, 0]], axis=-1)

    @property
    def pseudo_free_end(self) -> FloatArray:
        """The pseudosolution's free-end trajectory at the same frames, (nt, 2)."""
        return np.stack([self.pseudo_x[:, 0], self.pseudo_y[:, 0]], axis=-1)

    @property
    def deviation(self) -> FloatArray:
        """max over the nodes of |X_sim - X_pseudo| / L at each frame (nt,)."""
        d = np.hypot(self.run.x - self.pseudo_x, self.run.y - self.pseudo_y)
        return np.max(d, axis=-1) / self.params.length

    @property
    def free_end_distance(self) -> FloatArray:
        """|X_sim(0, t) - X_pseudo(0, t)| at each frame (nt,)."""
        return np.hypot(self.run.x[:, 0] - self.pseudo_x[:, 0],
                        self.run.y[:, 0] - self.pseudo_y[:, 0])

    @property
    def free_end_acceleration(self) -> FloatArray:
        """The chain's free-end acceleration T_0 e_0 / m_0 at each frame, (nt, 2)."""
        return self.run.free_end_acceleration

    @property
    def free_end_acceleration_error(self) -> FloatArray:
        """|a_chain(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)| at each frame (nt,).

        The free end's relative acceleration error: the quantity E (eq. properr) bounds
        for the pseudosolution's end piece, measured against the chain. NaN where the
        pseudosolution's acceleration is infinite (t = 0).
        """
        a_p = self.pseudo_free_end_acceleration
        norm_p = np.hypot(a_p[:, 0], a_p[:, 1])
        ok = np.isfinite(norm_p) & (norm_p > 0)
        d = self.free_end_acceleration - np.where(ok[:, None], a_p, 0.0)
        out = np.full(norm_p.shape, np.nan)
        out[ok] = np.hypot(d[ok, 0], d[ok, 1]) / norm_p[ok]
        return out

    @property
    def min_tension(self) -> float:
        return self.run.min_tension

    @property
    def compression(self) -> bool:
        """True if some link was ever compressed, beyond the tensions' rounding
        (``ChainRun.compression``): the string model breaks down there."""
        return self.run.compression

    @property
    def energy_residual(self) -> FloatArray:
        """The chain's KE(t) - KE(t0) - W(t) (nt,)."""
        return self.run.energy_residual

    @property
    def energy_balance(self) -> EnergyBalance:
        """The chain's balance in a few numbers (``integrators.EnergyBalance``)."""
        return self.run.energy_balance

    @property
    def relative_energy_residual(self) -> float:
        """The chain's max |KE - KE(t0) - W| over the energy it exchanged
        (``ChainRun.relative_energy_residual``)."""
        return self.run.relative_energy_residual

    @property
    def pseudo_energy_residual(self) -> FloatArray:
        """The pseudosolution's KE(t) - KE(t0) - W(t) (nt,): zero for a true motion."""
        return self.pseudo_kinetic - self.pseudo_kinetic[0] - self.pseudo_work

    @property
    def pseudo_relative_energy_residual(self) -> float:
        """The pseudosolution's max |KE - KE(t0) - W| / max KE."""
        return float(np.max(np.abs(self.pseudo_energy_residual))
                     / np.max(self.pseudo_kinetic))


def run_summary(sim: Simulation, model: Pseudosolution) -> dict[str, Any]:
    """The run's numbers by name, built once for ``simulate``'s table and JSON and the
    file's root attributes (meanings and units: ``io.names.SUMMARY_INFO``): the
    integrator as its name and its own settings only (``integrators.described``), and the
    true-error measures (``measures.of_simulation``)."""
    from .measures import of_simulation

    r = sim.run
    m = of_simulation(model, sim)
    b = r.energy_balance
    return {
        "kink": sim.kink, "E": sim.E, "half_window": float(model.half_window), "n": sim.n,
        "t0": sim.t0, "t1": sim.t1, **described(r.integrator), "nsteps": r.nsteps,
        "nsolves": r.nsolves, "wall_time": r.wall_time,
        **m.values(), "free_end_acceleration_from": m.transient_end,
        "acceleration_frames": m.acceleration_frames,
        "max_free_end_distance": float(np.max(sim.free_end_distance)),
        "free_end_acceleration_error_t0": float(sim.free_end_acceleration_error[0]),
        "min_tension": r.min_tension, "min_tension_t": r.min_tension_time,
        "min_tension_s": r.min_tension_s, "tension_rounding": r.tension_rounding,
        "compression": bool(sim.compression),
        "max_energy_residual": b.residual, "energy_scale": b.scale,
        "max_relative_energy_residual": b.relative, "max_energy_jump": b.jump,
        "max_energy_jump_t0": b.jump_t0, "max_energy_jump_t1": b.jump_t1,
        "max_pseudo_energy_residual": float(np.max(np.abs(sim.pseudo_energy_residual))),
        "max_relative_pseudo_energy_residual": sim.pseudo_relative_energy_residual,
        "projection_energy": sim.projection_energy,
        "max_tip_speed": r.tip_max_speed, "max_tip_speed_t": r.tip_max_time,
        "scene": sim.scene.name, "mu": sim.params.mu, "mu_tilde": sim.params.mu_tilde,
        "length": sim.params.length, "frames": int(sim.t.size),
        "end_mass": r.chain.end_mass, "grading": r.chain.grading, "start": sim.start,
        **elastic_recorded(r.chain), **loads_recorded(r.chain),
    }


#: A node closer to the splice point than this (times L) sits on it: further than the few
#: ulps by which s_m(t0) misses its exact value, nearer than any link's length.
SPLICE_NODE_TOL = 64 * float(np.finfo(np.float64).eps)


def start_data(model: Pseudosolution, s: FloatArray, t0: float) -> dict[str, FloatArray]:
    """The pseudosolution's x, y, vx, vy at the nodes s at t0, the chain's starting data.

    The velocity jumps at the splice point (by (1 - cos kink) ds_m/dt along the tangent and
    more across it). A node that sits on s_m(t0), to within SPLICE_NODE_TOL L, takes the
    mean of the end piece's and the bulk's velocities there. Which side it took before
    depended on the last bits of s_m(t0). The default window puts s_m(t0) = 0.8 L on a node
    whenever N is a multiple of 5, and there kink 0.9 and the float below it started
    differently (docs/simulation.md, "The start").
    """
    f0 = model.evaluate(s, t0, ("x", "y", "vx", "vy"))
    sm = float(model.splice_point(t0))
    on = np.abs(s - sm) <= SPLICE_NODE_TOL * model.params.length
    if t0 != 0 and on.any():
        sj = s[on]
        end = model.evaluate(sj, t0, ("vx", "vy"), piece="end")
        bulk = model.evaluate(sj, t0, ("vx", "vy"), piece="bulk")
        for name in ("vx", "vy"):
            f0[name][on] = 0.5 * (end[name] + bulk[name])
    return f0


def simulate_model(
    model: Pseudosolution,
    *,
    n: int = DEFAULT_N,
    t0: float | None = None,
    t1: float | None = None,
    frames: int = DEFAULT_FRAMES,
    integrator: Integrator | str = DEFAULT_INTEGRATOR,
    grading: float = DEFAULT_GRADING,
    start: StartModel = DEFAULT_START,
    end_mass: EndMass = DEFAULT_END_MASS,
    progress: Callable[[float], None] | None = None,
    times: ArrayLike | None = None,
    bending: float = 0.0,
    towed_end: TowedEnd = "hinge",
    clamp_angle: float | None = None,
    stretch: float | None = None,
    **loads: Any,
) -> Simulation:
    """Simulate an N-link chain towed by ``model``'s towed end from t0 to t1.

    ``t0``/``t1`` default to ``default_window(model)``; ``frames`` evenly spaced instants in
    [t0, t1] (both included) are recorded, or the increasing instants ``times`` (inside
    [t0, t1]; then ``frames`` is ignored). ``integrator`` ``Rattle()`` (default) or
    ``DOP853(rtol, atol)`` (module ``integrators``; a name gives its defaults);
    ``grading`` in [0, 1] (``Chain``); ``start`` "mass" or "links" (``Chain.project``);
    ``bending``, ``towed_end``, ``clamp_angle``, ``stretch``: the elastic rod (``Chain``);
    ``loads``: ``tip_mass``, ``drag_normal``, ``drag_tangent``, ``drag_law``, ``flow``
    (``Chain``, module ``loads``). ``SimulateOptions(...).kwargs()`` gives these, checked.
    Raises ParameterError or DomainError before any work, and SimulationFailed if the
    integrator cannot go on.
    """
    if not isinstance(model, Pseudosolution):  # e.g. Appendix B's StraightSplice
        raise ParameterError(
            f"simulate tows a chain by a Pseudosolution's bulk at s = L, not by a "
            f"{type(model).__name__}: Appendix B's straight splice is not supported (its "
            "motion is singular at t = 0, velocity ~ |t|^(-1/2), which a run across the "
            "window crosses)")
    p = model.params
    chain = Chain(n, p.mu, p.length, end_mass, grading, 0.0, bending, towed_end,
                  clamp_angle, stretch, **loads)
    d0, d1 = default_window(model)
    t0, t1 = check_window(model, d0 if t0 is None else t0, d1 if t1 is None else t1)
    check_frames(frames)
    integrator = as_integrator(integrator)
    if start not in STARTS:
        raise ParameterError(f"start must be one of {STARTS}, got {start!r}")
    tow = PseudosolutionTow(model)
    times = _recorded(t0, t1, frames, times)

    f0 = start_data(model, chain.s, t0)
    st = chain.start(f0["x"], f0["y"], f0["vx"], f0["vy"], start, tow(t0)[1])
    run = run_chain(chain, tow, st.theta, st.omega, t0, t1, t_eval=times,
                    integrator=integrator, progress=progress)
    return _compare(model, run, times, st.energy, start, t0)


def _compare(model: Pseudosolution, run: ChainRun, times: FloatArray, energy: float,
             start: str, t0: float | None = None) -> Simulation:
    """The Simulation: the chain's run beside the pseudosolution at the same material
    points (the chain's nodes s_j and link midpoints) and frames; ``t0`` the run's start
    (default the first frame: --times may begin after it)."""
    chain = run.chain
    ps = model.evaluate(chain.s[None, :], times[:, None], ("x", "y", "vx", "vy"))
    sig = model.evaluate(chain.s_link[None, :], times[:, None], ("sigma",))["sigma"]
    acc = model.evaluate(np.zeros_like(times), times, ("ax", "ay"))
    ke, _ = pseudo_energy(model, times)
    return Simulation(
        kink=float(model.splice.kink), E=float(model.splice.E), params=model.params,
        scene=model.scene, t0=float(times[0] if t0 is None else t0), t1=float(times[-1]),
        run=run,
        pseudo_x=ps["x"], pseudo_y=ps["y"], pseudo_vx=ps["vx"], pseudo_vy=ps["vy"],
        pseudo_sigma=sig, pseudo_free_end_acceleration=np.stack([acc["ax"], acc["ay"]], -1),
        splice_point=model.splice_point(times), pseudo_kinetic=ke,
        pseudo_work=_cumulative_work(model, times), projection_energy=energy, start=start,
    )


def _recorded(t0: float, t1: float, frames: int, times: ArrayLike | None) -> FloatArray:
    """The recorded instants: ``frames`` evenly spaced over [t0, t1] (``evenly_spaced``:
    t = 0 exact, where the free end's acceleration error is NaN, not 1 beside it), or
    ``times``."""
    if times is None:
        return evenly_spaced(t0, t1, int(frames))
    at = np.array(times, dtype=np.float64).reshape(-1)
    if at.size < 1 or not np.all(np.isfinite(at)) or np.any(np.diff(at) <= 0):
        raise ParameterError("times must be finite and increasing")
    if at[0] < t0 or at[-1] > t1:
        raise DomainError(f"times must lie in [t0, t1] = [{plain(t0)}, {plain(t1)}]")
    return at


def simulate(
    kink: float = 0.0,
    params: StringParams | None = None,
    scene: str | tuple[float, float] = "sym",
    options: SimulateOptions | None = None,
    **settings: Any,
) -> Simulation:
    """``simulate_model(Pseudosolution.from_kink(kink, params, scene), ...)`` with
    ``options`` (default ``SimulateOptions(**settings)``: n, frames, integrator, grading,
    start, end_mass, times), checked before any work.

    >>> sim = simulate(0.0, n=40, frames=5, integrator=DOP853(1e-6, 1e-6))  # doctest: +SKIP
    """
    if options is None:
        stray = [k for k in settings if owners(k)]
        if stray:
            first = owners(stray[0])[0]
            raise ParameterError(
                f"{stray[0]} is a setting of the {first} integrator: pass "
                f"integrator={type(integrator_named(first)).__name__}({stray[0]}=...)")
        options = SimulateOptions(**settings)
    elif settings:
        raise ParameterError("give options or keyword settings, not both")
    return simulate_model(Pseudosolution.from_kink(kink, params, scene), **options.kwargs())


def compared(model: Pseudosolution, run: ChainRun, times: FloatArray, energy: float,
             start: str, t0: float | None = None) -> Simulation:
    """The Simulation of a chain ``run`` (from any tow and start, begun at ``t0``) beside
    ``model``'s pseudosolution on the same nodes and frames (module ``tow``)."""
    return _compare(model, run, times, energy, start, t0)
