"""A chain of N rigid links: the inextensible string discretized, and its integrators.

Nodes j = 0..N sit at arc lengths s_j (``graded_nodes``: s_j = j L/N for a uniform chain);
node 0 is the free end, node N the towed end, whose motion is prescribed. Link k = 0..N-1
joins nodes k and k+1, has length h_k = s_{k+1} - s_k, the angle theta_k, unit vectors
e_k = (cos theta_k, sin theta_k), n_k = (-sin theta_k, cos theta_k) and tension T_k (T > 0
pulls). The state is (theta, omega = dtheta/dt): positions are rebuilt from the towed end
backwards, x_k = x_N - sum_{i >= k} h_i e_i, so every link keeps its length to rounding and
inextensibility (eq. vectorconstraint) holds by construction.

Integrators (module ``integrators``: ``run_chain(..., integrator=Rattle())``):

* ``Rattle`` (default; module ``rattle``): RATTLE in node coordinates, the length constraints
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
* ``DOP853``: scipy's DOP853 on (theta, omega, W) with one tension solve per right-hand side,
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

Gravity (``Chain(gravity=g)``, default 0): a force m_j (0, -g) on every node,

    m_j a_j = T_j e_j - T_{j-1} e_{j-1} + m_j (0, -g).

It is uniform, so it cancels from every relative acceleration a_{k+1} - a_k but the last
link's, where the towed end's a_N is prescribed: the tensions and alpha above are those of
the chain without gravity towed with a_N - (0, -g) (the equivalence principle, ``falling``).
The tow then also holds its own node up, P gains m_N g v_N,y, and the balance is
KE(t) - KE(t0) + PE(t) - PE(t0) - W(t) = 0 with PE = g sum_j m_j y_j over all N+1 nodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dptsv

from .errors import ParameterError, StringspliceError, plain
from .params import positive
from .reprs import summary_repr

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
EndMass = Literal["half", "full"]
END_MASSES = ("half", "full")
StartModel = Literal["mass", "links"]
STARTS = ("mass", "links")
TowedEnd = Literal["hinge", "clamped"]
TOWED_ENDS = ("hinge", "clamped")
DragLaw = Literal["linear", "quadratic"]
DRAG_LAWS = ("linear", "quadratic")

#: DOP853's first step turns no link by more than this (rad): see integrators.DOP853.
FIRST_TURN = 0.1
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
        raise ParameterError(f"grading must be a number in [0, 1], got {plain(grading)}") from None
    if isinstance(grading, bool) or not 0.0 <= g <= 1.0:
        raise ParameterError(
            f"grading must be in [0, 1] (0: uniform links; g: links ~ sqrt(s) for s < g L), "
            f"got {plain(grading)}"
        )
    return g


def check_gravity(gravity: object) -> float:
    """``gravity`` as a finite float >= 0 (g along -y), or ParameterError."""
    try:
        g = float(gravity)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"gravity must be a number >= 0, got {gravity!r}") from None
    if isinstance(gravity, bool) or not (math.isfinite(g) and g >= 0.0):
        raise ParameterError(
            f"gravity must be a finite number >= 0 (g, pulling along -y), got {gravity!r}")
    return g


def check_stiffness(name: str, value: object, *, none_ok: bool = False) -> float | None:
    """A bending or stretch stiffness as a finite float (bending: >= 0; stretch: > 0, or
    None for an inextensible chain), or ParameterError."""
    if value is None and none_ok:
        return None
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {plain(value)}") from None
    low_ok = v > 0.0 if none_ok else v >= 0.0
    if isinstance(value, bool) or not (math.isfinite(v) and low_ok):
        what = "> 0 (absent: inextensible)" if none_ok else ">= 0 (0: perfectly flexible)"
        raise ParameterError(f"{name} must be a finite number {what}, got {plain(value)}")
    return v


def check_towed_end(towed_end: object, clamp_angle: object) -> float | None:
    """``towed_end`` one of TOWED_ENDS and ``clamp_angle`` None or finite (only when
    clamped), or ParameterError; returns the clamp angle as a float (or None)."""
    if towed_end not in TOWED_ENDS:
        raise ParameterError(f"towed_end must be one of {TOWED_ENDS}, got {towed_end!r}")
    if clamp_angle is None:
        return None
    if towed_end != "clamped":
        raise ParameterError("clamp_angle is the clamped towed end's direction: give it "
                             "with towed_end='clamped'")
    try:
        a = float(clamp_angle)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"clamp_angle must be a number (rad), got {plain(clamp_angle)}"
                             ) from None
    if isinstance(clamp_angle, bool) or not math.isfinite(a):
        raise ParameterError(f"clamp_angle must be finite (rad), got {plain(clamp_angle)}")
    return a


def check_loads(tip_mass: object, drag: tuple[object, object], law: object,
                flow: object) -> tuple[float, float, float, tuple[float, float] | None]:
    """A tip mass >= 0, drag coefficients >= 0, a law of DRAG_LAWS and a flow (None, two
    finite numbers, or their text "VX,VY"), checked (module ``loads``), or ParameterError."""
    values = []
    for name, v in (("tip_mass", tip_mass), ("drag_normal", drag[0]),
                    ("drag_tangent", drag[1])):
        try:
            x = float(v)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            x = math.nan
        if isinstance(v, bool) or not (math.isfinite(x) and x >= 0.0):
            raise ParameterError(f"{name} must be a finite number >= 0 (0: none), got "
                                 f"{plain(v)}")
        values.append(x)
    if law not in DRAG_LAWS:
        raise ParameterError(f"drag_law must be one of {DRAG_LAWS}, got {law!r}")
    if (law != "linear" or flow is not None) and values[1] == values[2] == 0.0:
        raise ParameterError("drag_law and flow act through the drag, which is 0: give "
                             "drag_normal or drag_tangent too")
    if flow is None:
        return values[0], values[1], values[2], None
    parts = flow.split(",") if isinstance(flow, str) else flow
    try:
        vx, vy = (float(x) for x in parts)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ParameterError(f"flow must be two numbers VX,VY, got {plain(flow)}") from None
    if not (math.isfinite(vx) and math.isfinite(vy)):
        raise ParameterError(f"flow must be finite, got {plain(flow)}")
    return values[0], values[1], values[2], (vx, vy)


#: The most samples a ``table:`` density holds (``--density PATH``'s rows).
MAX_DENSITY_SAMPLES = 1000


def density_table(s: ArrayLike, mu: ArrayLike) -> str:
    """The ``table:`` form of samples of mu(s)/mu at s/L (``check_density``), exact
    (repr): what ``--density PATH`` runs and records."""
    pairs = zip(np.asarray(s, dtype=np.float64).tolist(),
                np.asarray(mu, dtype=np.float64).tolist(), strict=True)
    return "table:" + ";".join(f"{a!r},{b!r}" for a, b in pairs)


def _table(text: str) -> tuple[float, ...]:
    """``table:``'s samples as (s_0, ..., s_K, mu_0, ..., mu_K), or ParameterError: at
    least 2 and at most MAX_DENSITY_SAMPLES, finite, s increasing strictly from 0 to 1,
    mu >= 0 and > 0 but at s = 0 (every link then has mass)."""
    try:
        rows = [tuple(float(x) for x in r.split(",")) for r in text.split(";")]
        s, mu = (np.array(c, dtype=np.float64) for c in zip(*rows, strict=True))
    except ValueError:
        raise ParameterError("density table: need pairs s,mu separated by ';'") from None
    if not 2 <= s.size <= MAX_DENSITY_SAMPLES:
        raise ParameterError(f"density table: need 2 to {MAX_DENSITY_SAMPLES} samples, "
                             f"got {s.size}")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(mu))):
        raise ParameterError("density table: s and mu must be finite")
    if s[0] != 0.0 or s[-1] != 1.0 or np.any(np.diff(s) <= 0):
        raise ParameterError("density table: s (in units of L, from the free end) must "
                             "increase strictly from 0 to 1")
    if mu[0] < 0 or np.any(mu[1:] <= 0):
        raise ParameterError("density table: mu (in units of mu) must be > 0 (>= 0 at s = 0)")
    return (*s.tolist(), *mu.tolist())


def check_density(density: object) -> tuple[str, tuple[float, ...]] | None:
    """A line density's form (module ``loads``): None (uniform), ``linear:M0:M1`` (mu(s) =
    mu (M0 + (M1 - M0) s/L), M0, M1 >= 0, not both 0), ``power:A`` (mu(s) = mu (s/L)^A,
    0 <= A <= 10) or ``table:S,M;S,M;...`` (samples of mu(s)/mu at s/L, ``_table``;
    linear between them), s from the free end; as (kind, numbers), or ParameterError."""
    if density is None:
        return None
    from .numerals import evaluate

    if str(density).startswith("table:"):
        return "table", _table(str(density)[6:])
    parts = [p.strip() for p in str(density).split(":")]
    try:
        values = tuple(float(evaluate(p)) for p in parts[1:])
    except ValueError:
        values = ()
    if parts[0] == "linear" and len(values) == 2 and all(
            math.isfinite(v) and v >= 0 for v in values) and sum(values) > 0:
        return "linear", values
    if parts[0] == "power" and len(values) == 1 and 0.0 <= values[0] <= 10.0:
        return "power", values
    raise ParameterError(f"density must be linear:M0:M1 (M0, M1 >= 0, not both 0), "
                         f"power:A (0 <= A <= 10) or a file of columns s,mu, got "
                         f"{plain(density)}")


def table_integral(s: FloatArray, mu: FloatArray, x: FloatArray) -> FloatArray:
    """The integral from 0 to x of the samples' piecewise-linear interpolant (exactly: the
    trapezoid over whole intervals, plus the part of x's own)."""
    whole = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s) * (mu[:-1] + mu[1:]))])
    i = np.clip(np.searchsorted(s, x, side="right") - 1, 0, s.size - 2)
    d = x - s[i]
    slope = (mu[i + 1] - mu[i]) / (s[i + 1] - s[i])
    return np.asarray(whole[i] + mu[i] * d + 0.5 * slope * d * d, dtype=np.float64)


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
class ChainStart:
    """A chain's state at t0 made from a continuum motion's node data (``Chain.start``).

    Attributes
    ----------
    theta, omega : link angles and rates (N,): the integrators' initial state.
    vx, vy : the node velocities a run starts from (N+1,), rebuilt from the towed end's.
    kinetic_before : sum_j m_j |u_j|^2 / 2 over all N+1 nodes, u the given velocities (the
        towed node at its given u_N, the shape's own).
    kinetic_after : the same of (vx, vy), the towed node at the tow's velocity: KE(t0) of
        the run's energy balance.
    dissipated : sum_j m_j |u_j - v_j|^2 / 2, u_N the tow's (``Chain.project``'s third
        value): for "mass", the energy the impulsive tensions dissipate (Carnot).
    """

    __repr__ = summary_repr

    theta: FloatArray
    omega: FloatArray
    vx: FloatArray
    vy: FloatArray
    kinetic_before: float
    kinetic_after: float
    dissipated: float

    @property
    def energy(self) -> float:
        """kinetic_after - kinetic_before: the energy the start's impulse gave the chain
        (> 0, e.g. a chain at rest jerked by its tow) or took (< 0), over all N+1 nodes.
        For "mass" it is m_N (|v_N|^2 - |u_N|^2) / 2 (the towed node set to the tow's
        velocity) plus the work of the towed end's impulse, J_{N-1} e_{N-1} . v_N, less
        the dissipated energy (docs/simulation.md, "The start")."""
        return self.kinetic_after - self.kinetic_before


@dataclass(frozen=True)
class Chain:
    """N rigid links with point masses at the N+1 nodes, uniform or graded toward the tip.

    ``grading`` g in [0, 1] (``graded_nodes``): 0 (default) gives links h = L/N; g > 0
    shrinks them like sqrt(s) over s < g L, and needs at least MIN_GRADED_LINKS links there.
    ``end_mass="half"`` (default) gives trapezoidal node masses mu (h_{j-1} + h_j)/2 (mu h/2
    at the two ends); ``"full"`` puts mu h_0 and mu h_{N-1} at the ends (first order; kept to
    measure the difference). ``gravity`` g >= 0 pulls every node with m_j g along -y
    (default 0: none; module docstring, "Gravity").

    ``bending`` EI >= 0 (units mu L^3 tau^-2; 0, the default: perfectly flexible) and
    ``stretch`` EA > 0 (mu L tau^-2; None, the default: inextensible) are the elastic
    rod's stiffnesses (module ``forces``); ``towed_end`` "hinge" (default: moment-free) or
    "clamped" (the last link held by bending toward ``clamp_angle``, rad, or, if None,
    the direction of the tow's velocity).

    The loads (module ``loads``): ``tip_mass`` M >= 0 (a mass: M = mu L is the chain's own)
    at the free end, added to node 0's mass; ``drag_normal``, ``drag_tangent`` (>= 0),
    ``drag_law`` ("linear" or "quadratic") and ``flow`` (VX, VY, or its text "VX,VY"): drag
    per unit length on the velocity relative to the flow; ``density`` (``linear:M0:M1`` or
    ``power:A``, in units of mu): the line density along s, node masses its exact cell
    integrals.
    """

    n: int
    mu: float = 1.0
    length: float = 1.0
    end_mass: EndMass = "half"
    grading: float = 0.0
    gravity: float = 0.0
    bending: float = 0.0
    towed_end: TowedEnd = "hinge"
    clamp_angle: float | None = None
    stretch: float | None = None
    tip_mass: float = 0.0
    drag_normal: float = 0.0
    drag_tangent: float = 0.0
    drag_law: DragLaw = "linear"
    flow: tuple[float, float] | None = None
    density: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 2:
            raise ParameterError(f"the chain needs at least 2 links, got n = {plain(self.n)}")
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "mu", positive("mu", self.mu))
        object.__setattr__(self, "length", positive("length", self.length))
        if self.end_mass not in END_MASSES:
            raise ParameterError(
                f"end_mass must be one of {END_MASSES}, got {self.end_mass!r}"
            )
        object.__setattr__(self, "grading", check_grading(self.grading))
        object.__setattr__(self, "gravity", check_gravity(self.gravity))
        object.__setattr__(self, "bending", check_stiffness("bending", self.bending))
        object.__setattr__(self, "stretch",
                           check_stiffness("stretch", self.stretch, none_ok=True))
        object.__setattr__(self, "clamp_angle",
                           check_towed_end(self.towed_end, self.clamp_angle))
        loads = check_loads(self.tip_mass, (self.drag_normal, self.drag_tangent),
                            self.drag_law, self.flow)
        for name, value in zip(("tip_mass", "drag_normal", "drag_tangent", "flow"), loads,
                               strict=True):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_density", check_density(self.density))
        if self.density is not None and self.end_mass != "half":
            raise ParameterError("end_mass='full' is a uniform chain's choice: with a density "
                                 "the node masses are its integrals over the nodes' cells")
        g = self.grading
        if g > 0 and self.n * 2 * g / (1 + g) < MIN_GRADED_LINKS:
            need = math.ceil(MIN_GRADED_LINKS * (1 + g) / (2 * g))
            raise ParameterError(
                f"a chain of {self.n} links is too short for grading {plain(g)}: its graded zone "
                f"s < {plain(g)} L would hold fewer than {MIN_GRADED_LINKS} links; use n >= {need} "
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
        if self.density is not None:
            return self._density_masses()
        m = np.empty(self.n + 1)
        m[1:-1] = 0.5 * self.mu * (hk[:-1] + hk[1:])
        f = 0.5 if self.end_mass == "half" else 1.0
        m[0], m[-1] = f * self.mu * hk[0], f * self.mu * hk[-1]
        if self.tip_mass:  # a point mass at the free end (module ``loads``)
            m[0] += self.tip_mass
        return m

    def line_density(self, s: ArrayLike) -> FloatArray:
        """mu(s) at arc lengths s from the free end (``density``; mu without one)."""
        r = np.asarray(s, dtype=np.float64) / self.length
        form = self._density  # type: ignore[attr-defined]
        if form is None:
            return np.full(r.shape, self.mu)
        kind, v = form
        if kind == "linear":
            return np.asarray(self.mu * (v[0] + (v[1] - v[0]) * r))
        if kind == "table":
            k = len(v) // 2
            return np.asarray(self.mu * np.interp(r, v[:k], v[k:]))
        return np.asarray(self.mu * r ** v[0])

    def _density_masses(self) -> FloatArray:
        """m_j = the integral of mu(s) over node j's cell (midpoint to midpoint, the ends'
        half cells), exactly; plus the tip mass at node 0."""
        s = self._s  # type: ignore[attr-defined]
        edges = np.concatenate([[0.0], 0.5 * (s[:-1] + s[1:]), [self.length]]) / self.length
        kind, v = self._density  # type: ignore[attr-defined]
        if kind == "linear":
            cum = v[0] * edges + 0.5 * (v[1] - v[0]) * edges * edges
        elif kind == "table":
            cum = table_integral(np.array(v[:len(v) // 2]), np.array(v[len(v) // 2:]), edges)
        else:
            cum = edges ** (v[0] + 1.0) / (v[0] + 1.0)
        m = self.mu * self.length * np.diff(cum)
        m[0] += self.tip_mass
        return np.asarray(m, dtype=np.float64)

    @property
    def wave_weight(self) -> FloatArray | None:
        """mu / mu(s_k) at the link midpoints, the wave speed's weight in RATTLE's step
        (``Geometry``: sqrt(T_k / mu(s_k))); None for a uniform chain."""
        if self.density is None:
            return None
        return np.asarray(self.mu / self.line_density(self.s_link), dtype=np.float64)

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
        start: StartModel = "mass", v_end: ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray, float]:
        """``(theta, omega, removed)`` of ``Chain.start`` (which see): the chain state (N,)
        each, and sum_j m_j |u_j - v_j|^2 / 2, the kinetic energy distance between the
        given velocities (u_N replaced by ``v_end`` if given) and the chain's: for "mass"
        the energy the inelastic impulse dissipates (Carnot); zero for a motion that keeps
        every chord's length."""
        st = self.start(x, y, vx, vy, start, v_end)
        return st.theta, st.omega, st.dissipated

    def start(
        self, x: ArrayLike, y: ArrayLike, vx: ArrayLike, vy: ArrayLike,
        start: StartModel = "mass", v_end: ArrayLike | None = None, free: bool = False,
    ) -> ChainStart:
        """The chain's start (``ChainStart``) for node positions and velocities (N+1,) of
        a continuum motion, the towed end then moving at ``v_end`` (2,) (default: u_N, its
        given velocity): a run towed from t0 passes the tow's velocity at t0 here. ``free``
        (a free or pulled towed end, module ``loads``): node N takes its share of the
        impulse like the others ("mass" only), so the impulse conserves momentum.

        theta_k is the angle of the chord x_{k+1} - x_k (unwrapped along the chain).
        ``start="mass"`` (default) is the impulse of least kinetic energy (Kelvin's theorem
        for an impulsive start): v minimizes sum_j m_j |v_j - u_j|^2 subject to
        e_k . (v_{k+1} - v_k) = 0 for every link and v_N = v_end, i.e., with u_N := v_end,

            v_j = u_j + (J_j e_j - J_{j-1} e_{j-1}) / m_j,   A J = (e_k . (u_{k+1} - u_k))_k,

        A the tension matrix, J the impulsive tensions (docs/simulation.md derives why this
        is the physical answer): a straight chain at rest jerked across itself moves only
        at its towed node, jerked along itself it moves as one. ``start="links"`` instead
        keeps each link's normal relative velocity, omega_k = n_k . (u_{k+1} - u_k) / h_k,
        and drops its stretching rate. Either way the node velocities are then rebuilt from
        the towed end (``velocities``), as a run starts from them.
        """
        if start not in STARTS:
            raise ParameterError(f"start must be one of {STARTS}, got {start!r}")
        arrs = [np.array(a, dtype=np.float64) for a in (x, y, vx, vy)]  # copies: u_N is set
        if any(a.shape != (self.n + 1,) for a in arrs):
            raise ParameterError(f"node arrays must have shape ({self.n + 1},)")
        if not all(np.all(np.isfinite(a)) for a in arrs):
            raise ParameterError("node positions and velocities must be finite")
        x, y, ux, uy = arrs
        before = float(self.kinetic_energy(ux, uy))
        if v_end is not None:
            end = np.asarray(v_end, dtype=np.float64).reshape(-1)
            if end.shape != (2,) or not np.all(np.isfinite(end)):
                raise ParameterError("the towed end's velocity must be 2 finite numbers")
            ux[-1], uy[-1] = end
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
            vx_, vy_ = self._mass_projection(theta, c, s, ux, uy, free)
            omega = (-s * np.diff(vx_) + c * np.diff(vy_)) / hk
        removed = 0.5 * float(np.sum(self.node_mass * ((ux - vx_) ** 2 + (uy - vy_) ** 2)))
        v_n = np.array([vx_[-1], vy_[-1]] if free else [ux[-1], uy[-1]])
        rx, ry = self.velocities(theta, omega, v_n)
        return ChainStart(theta, omega, rx, ry, before, float(self.kinetic_energy(rx, ry)),
                          removed)

    def _mass_projection(self, theta: FloatArray, c: FloatArray, s: FloatArray,
                         ux: FloatArray, uy: FloatArray, free: bool = False
                         ) -> tuple[FloatArray, FloatArray]:
        """v = u + M^-1 G^T J with A J = e_k . (u_{k+1} - u_k) (``project``; ``free``: node
        N's 1/m_N in A and its kick too)."""
        im = self._inv_mass
        diag = im.copy()
        diag[:-1] += im[1:]
        im_tow = 1.0 / float(self.node_mass[-1]) if free else 0.0
        diag[-1] += im_tow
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
        if free:
            vx_[-1] -= fx[-1] * im_tow
            vy_[-1] -= fy[-1] * im_tow
        return vx_, vy_

    def potential_energy(self, y: ArrayLike) -> FloatArray:
        """g sum_j m_j y_j over all N+1 nodes, for heights (..., N+1) (0 without gravity)."""
        y = np.asarray(y, dtype=np.float64)
        return np.asarray(self.gravity * np.sum(self.node_mass * y, axis=-1),
                          dtype=np.float64)

    def falling(self, a_tow: FloatArray) -> FloatArray:
        """The towed end's acceleration relative to free fall, a_N - (0, -g) (a_tow itself
        without gravity): uniform gravity acts on the links' shapes and tensions only
        through it (module docstring, "Gravity")."""
        if self.gravity == 0.0:
            return a_tow
        return np.array([a_tow[0], a_tow[1] + self.gravity])

    def kinetic_energy(self, vx: ArrayLike, vy: ArrayLike) -> FloatArray:
        """sum_j m_j |v_j|^2 / 2 over all N+1 nodes, for velocities (..., N+1)."""
        vx, vy = np.asarray(vx, dtype=np.float64), np.asarray(vy, dtype=np.float64)
        return np.asarray(0.5 * np.sum(self.node_mass * (vx * vx + vy * vy), axis=-1),
                          dtype=np.float64)

    # --- elasticity (module ``forces``: the energies and why) -----------------------

    @property
    def dragged(self) -> bool:
        """True if the chain feels drag (a coefficient > 0; module ``loads``)."""
        return self.drag_normal > 0.0 or self.drag_tangent > 0.0

    @property
    def elastic(self) -> bool:
        """True if the chain bends (EI > 0) or stretches (EA given)."""
        return self.bending > 0.0 or self.stretch is not None

    @property
    def bending_stiffness(self) -> FloatArray:
        """c_j = EI / lbar_j (N+1,): lbar_j = (h_{j-1} + h_j)/2 at the interior nodes,
        h_{N-1}/2 at a clamped towed end (0 at a hinge), 0 at the free end."""
        hk = self._hk  # type: ignore[attr-defined]
        c = np.zeros(self.n + 1)
        c[1:-1] = self.bending / (0.5 * (hk[:-1] + hk[1:]))
        if self.towed_end == "clamped":
            c[-1] = self.bending / (0.5 * hk[-1])
        return c

    def clamp_theta(self, v_tow: ArrayLike | None, a_tow: ArrayLike | None = None,
                    theta_last: ArrayLike | None = None) -> FloatArray | None:
        """The clamp's direction theta_c (...,) for the tow's velocities (..., 2): the
        clamp angle if given, else the tow path's tangent line, along the velocity (the
        acceleration ``a_tow`` where the velocity is 0: the tangent at a cusp), taken
        modulo pi by ``turning_angles`` (``forces.tangent_line``), or oriented toward the
        last link's angle ``theta_last`` (...,) if given; None at a hinge."""
        if self.towed_end != "clamped":
            return None
        if self.clamp_angle is not None:
            return np.asarray(self.clamp_angle, dtype=np.float64)
        if v_tow is None:
            raise ParameterError("a clamped end that follows the tow needs its velocity")
        v = np.asarray(v_tow, dtype=np.float64)
        if a_tow is not None:
            still = (v[..., 0] == 0.0) & (v[..., 1] == 0.0)
            v = np.where(still[..., None], np.asarray(a_tow, dtype=np.float64), v)
        tc = np.arctan2(v[..., 1], v[..., 0])
        if theta_last is not None:
            last = np.asarray(theta_last, dtype=np.float64)
            tc = last + np.arctan(np.tan(tc - last))
        return np.asarray(tc, dtype=np.float64)

    def turning_angles(self, theta: ArrayLike, theta_c: ArrayLike | None = None
                       ) -> FloatArray:
        """psi_j (..., N+1): 0 at the free end, theta_j - theta_{j-1} at the interior
        nodes, theta_c - theta_{N-1} at a clamped towed end (0 at a hinge), each wrapped
        to (-pi, pi] (the angle between the two chords, as atan2 of cross and dot)."""
        th = np.asarray(theta, dtype=np.float64)
        psi = np.zeros(th.shape[:-1] + (self.n + 1,))
        d = np.diff(th, axis=-1)
        psi[..., 1:-1] = np.arctan2(np.sin(d), np.cos(d))
        if theta_c is not None and self.towed_end == "clamped":
            e = np.asarray(theta_c, dtype=np.float64) - th[..., -1]
            psi[..., -1] = np.arctan2(np.sin(e), np.cos(e))
            if self.clamp_angle is None:  # the tangent line: its direction nearer the link
                psi[..., -1] = np.arctan(np.tan(psi[..., -1]))
        return psi

    def bending_energy(self, theta: ArrayLike, theta_c: ArrayLike | None = None
                       ) -> FloatArray:
        """E_b = sum_j c_j (1 - cos psi_j) (...,) (module ``forces``): zero for a
        flexible chain."""
        th = np.asarray(theta, dtype=np.float64)
        if self.bending == 0.0:
            return np.zeros(th.shape[:-1])
        psi = self.turning_angles(th, theta_c)
        s = np.sin(0.5 * psi)  # 1 - cos psi = 2 sin^2(psi/2), without cancellation
        return np.asarray(2.0 * np.sum(self.bending_stiffness * s * s, axis=-1),
                          dtype=np.float64)

    def curvature(self, theta: ArrayLike, theta_c: ArrayLike | None = None) -> FloatArray:
        """kappa_j = 2 sin(psi_j / 2) / lbar_j = |t_j - t_{j-1}| / lbar_j, signed (...,
        N+1): the discrete curvature whose EI kappa^2 / 2 lbar_j is E_b's term (at the
        free end 0; at the towed end the clamp's, 0 at a hinge)."""
        c = self.bending_stiffness
        lbar = np.divide(self.bending, c, out=np.zeros_like(c), where=c > 0)
        inv = np.divide(1.0, lbar, out=np.zeros_like(lbar), where=lbar > 0)
        if self.bending == 0.0:  # the geometry's own curvature, flexible chain or not
            hk = self._hk  # type: ignore[attr-defined]
            inv = np.zeros(self.n + 1)
            inv[1:-1] = 2.0 / (hk[:-1] + hk[1:])
        return np.asarray(2.0 * np.sin(0.5 * self.turning_angles(theta, theta_c)) * inv,
                          dtype=np.float64)

    def bending_moments(self, theta: ArrayLike, theta_c: ArrayLike | None = None
                        ) -> FloatArray:
        """M_j = dE_b/dpsi_j = c_j sin psi_j (..., N+1): the bending moment at each node
        (EI kappa_j cos(psi_j / 2): EI kappa to O(psi^2); 0 at the free end and at a
        hinge)."""
        return np.asarray(self.bending_stiffness * np.sin(self.turning_angles(theta, theta_c)),
                          dtype=np.float64)

    def bending_forces(self, theta: ArrayLike, theta_c: ArrayLike | None = None
                       ) -> ComplexArray:
        """F_j (..., N+1) complex, of rigid links: link k's torque tau_k = M_k - M_{k+1}
        pushes node k by tau_k n_k / h_k and node k+1 by minus that (module ``forces``)."""
        th = np.asarray(theta, dtype=np.float64)
        m = self.bending_moments(th, theta_c)
        tau = m[..., :-1] - m[..., 1:]
        f = tau / self._hk * (-np.sin(th) + 1j * np.cos(th))  # type: ignore[attr-defined]
        out = np.zeros(th.shape[:-1] + (self.n + 1,), np.complex128)
        out[..., :-1] += f
        out[..., 1:] -= f
        return out

    def _force_acc(self, th: FloatArray, v_tow: ArrayLike | None,
                   a_tow: ArrayLike | None = None) -> ComplexArray | None:
        """The bending forces' accelerations F_j / m_j (N+1,), node N's 0 (prescribed);
        None for a flexible chain."""
        if self.bending == 0.0:
            return None
        f = self.bending_forces(th, self.clamp_theta(v_tow, a_tow))
        f[:-1] *= self._inv_mass
        f[-1] = 0.0
        return f

    # --- dynamics ---------------------------------------------------------------------

    def tensions(self, theta: ArrayLike, omega: ArrayLike, a_tow: ArrayLike,
                 v_tow: ArrayLike | None = None) -> FloatArray:
        """Link tensions T (N,) for a state, given the towed end's acceleration (2,) (and
        its velocity, which a clamped end following the tow needs)."""
        th = np.asarray(theta, dtype=np.float64)
        return self._tensions(th, np.asarray(omega, dtype=np.float64),
                              np.asarray(a_tow, dtype=np.float64),
                              np.cos(th), np.sin(th), np.diff(th),
                              self._force_acc(th, v_tow, a_tow))

    def _tensions(self, th: FloatArray, om: FloatArray, a: FloatArray, c: FloatArray,
                  s: FloatArray, dth: FloatArray, f: ComplexArray | None = None
                  ) -> FloatArray:
        a = self.falling(a)
        im = self._inv_mass
        diag = im.copy()
        diag[:-1] += im[1:]
        off = -np.cos(dth) * im[1:]
        rhs = self._hk * om * om  # type: ignore[attr-defined]
        rhs[-1] += c[-1] * a[0] + s[-1] * a[1]
        if f is not None:  # e_k . (f_{k+1} - f_k): the forces' share of the stretching
            df = np.diff(f)
            rhs += c * df.real + s * df.imag
        _, _, tension, info = dptsv(diag, off, rhs)
        if info != 0:
            # only for a non-finite state (the matrix is positive definite otherwise): NaN
            # makes the integrator reject a trial step; run_chain refuses a non-finite state
            return np.full(self.n, np.nan)
        return tension

    def angular_accelerations(
        self, theta: ArrayLike, omega: ArrayLike, a_tow: ArrayLike,
        v_tow: ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """(T, alpha): tensions and d omega/dt, each (N,), for a state and a_tow (2,)
        (v_tow: as in ``tensions``)."""
        th = np.asarray(theta, dtype=np.float64)
        a = np.asarray(a_tow, dtype=np.float64)
        c, s, dth = np.cos(th), np.sin(th), np.diff(th)
        f = self._force_acc(th, v_tow, a)
        tension = self._tensions(th, np.asarray(omega, dtype=np.float64), a, c, s, dth, f)
        return tension, self._alpha(tension, a, c, s, dth, f)

    def _alpha(self, tension: FloatArray, a: FloatArray, c: FloatArray, s: FloatArray,
               dth: FloatArray, f: ComplexArray | None = None) -> FloatArray:
        a = self.falling(a)
        w = np.sin(dth) * self._inv_mass[1:]
        ha = np.zeros(self.n)
        ha[:-1] = tension[1:] * w
        ha[1:] -= tension[:-1] * w
        ha[-1] += c[-1] * a[1] - s[-1] * a[0]
        if f is not None:  # n_k . (f_{k+1} - f_k)
            df = np.diff(f)
            ha += c * df.imag - s * df.real
        return ha / self._hk  # type: ignore[attr-defined]

    @property
    def _inv_mass(self) -> FloatArray:
        """1/m_j for the free nodes j = 0..N-1."""
        return 1.0 / self.node_mass[:-1]


def tow_array(tow: TowMotion, t: float) -> FloatArray:
    """``tow(t)`` as a checked (3, 2) array: position, velocity, acceleration."""
    arr = np.asarray(tow(t), dtype=np.float64)
    if arr.shape != (3, 2):
        raise ParameterError(
            f"the towed-end motion must return an array of shape (3, 2) "
            f"(position, velocity, acceleration), got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise SimulationFailed(f"the towed end's motion is not finite at t = {plain(t)}", t)
    return arr


def chain_rhs(chain: Chain, tow: TowMotion) -> Callable[[float, FloatArray], FloatArray]:
    """The first-order system y' = f(t, y) for y = (theta (N), omega (N), W), W the tow's work.

    f = (omega, alpha, P): one tridiagonal solve and O(N) array operations per call.
    """
    n = chain.n
    m_tow = float(chain.node_mass[-1])
    g = chain.gravity
    bends = chain.bending > 0.0

    def rhs(t: float, y: FloatArray) -> FloatArray:
        th, om = y[:n], y[n:2 * n]
        tw = tow_array(tow, t)
        out = np.empty(2 * n + 1)
        # A trial stage of a step too long for the chain's fastest mode can overflow; its
        # error estimate is then not finite and DOP853 rejects the step and shrinks it.
        # Accepted states are checked in run_chain.
        with np.errstate(over="ignore", invalid="ignore"):
            c, s, dth = np.cos(th), np.sin(th), np.diff(th)
            f = chain._force_acc(th, tw[1], tw[2]) if bends else None
            tension = chain._tensions(th, om, tw[2], c, s, dth, f)
            out[:n] = om
            out[n:2 * n] = chain._alpha(tension, tw[2], c, s, dth, f)
            out[2 * n] = (tension[-1] * (c[-1] * tw[1, 0] + s[-1] * tw[1, 1])
                          + m_tow * (tw[2] @ tw[1]))
            if g:  # the tow also holds its own node up: m_N (a_N - (0, -g)) . v_N
                out[2 * n] += m_tow * g * tw[1, 1]
            if bends:
                out[2 * n] += bending_power(chain, th, tw)
        return out

    return rhs


def bending_power(chain: Chain, theta: FloatArray, tow: FloatArray) -> float:
    """The tow's power through the bending moments: -F_N . v_N = tau_{N-1} n_{N-1} . v_N /
    h_{N-1} (holding node N against the last link's torque), plus M_N dtheta_c/dt for a
    clamp that turns with the tow's velocity (dtheta_c/dt = v x a / |v|^2)."""
    m = chain.bending_moments(theta, chain.clamp_theta(tow[1], tow[2]))
    tau = float(m[-2] - m[-1])
    th = float(theta[-1])
    v, a = tow[1], tow[2]
    p = tau * (-math.sin(th) * float(v[0]) + math.cos(th) * float(v[1])) / chain.links[-1]
    speed2 = float(v @ v)
    if chain.towed_end == "clamped" and chain.clamp_angle is None and speed2 > 0.0:
        p += float(m[-1]) * float(v[0] * a[1] - v[1] * a[0]) / speed2
    return p
