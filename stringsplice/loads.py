"""Loads beyond tension, bending and gravity (issue 30): drag, a tip mass, a pulled end and
a free chain, through RATTLE's force seam (``rattle.ForceModel``).

**Drag** (``Chain(drag_normal=CN, drag_tangent=CT, drag_law=..., flow=...)``): on each
link k, of length h_k and tangent e_k, moving at its midpoint's velocity
v_k = (v_k + v_{k+1}) / 2 relative to a uniform flow U (default 0), the force

    f_k = -h_k [CN |w_n|^p w_n + CT |w_t|^p w_t],   w = v_k - U,
    w_t = (w . e_k) e_k,  w_n = w - w_t,

p = 0 (``linear``) or 1 (``quadratic``), half of it on each of the link's nodes (so a
uniform chain moving as one feels the same drag per unit mass everywhere, its half-mass
ends included). Its power on the nodes is exactly sum_k f_k . v_k (midpoint velocities):
it joins the tow's work W, so the energy balance KE + PE - W stays a check with drag on
(W then holds the energy the drag dissipated, with its sign). The forced step evaluates
forces between its two stages at the new positions; a velocity-dependent force needs the
new velocities too, which are not known yet, so it is evaluated at the second-order
prediction v* = 2 (q^{n+1} - q^n)/dt - v^n (``predicts``: (q^{n+1} - q^n)/dt is RATTLE's
half-step velocity, so v* - v^{n+1} = O(dt^2)) and the scheme stays second order, but it is
not symmetric: the predictor looks back to v^n only, so a step of -dt does not undo a step
of dt (for a force -r v on a free node the two compose to v (1 + (r dt)^4 / 4), not v), and
RATTLE's symplectic, time-reversible properties hold without drag only (drag dissipates:
there is no reversible flow to follow). Its
explicit step: a node's drag rate r_j = (sum of its links' h_k/2 c_k) / m_j, c_k = C (linear)
or 2 C |w| (quadratic: the derivative), must keep r dt below about 1; it joins the step
limit as omega2 = 4 r^2 (``rattle.forced_limit``: dt <= courant / r). Quadratic drag's rate
is zero at rest, which that limit, taken at a step's start, cannot see: a step whose end
(at the predicted velocities) has r dt > 2 courant is redone, shortened by the excess
(``Evaluation.rate``, ``rattle.RATE_BOUND``: the step is Heun's method for the drag,
stable for r dt <= 2).

**A tip mass** (``Chain(tip_mass=M)``) adds M to the free node's mass m_0: every measure
weighted by the node masses (tensions, energies, the tow's work) counts it; it feels no
drag of its own.

**A line density** (``Chain(density="linear:M0:M1" | "power:A")``): node masses are the
density's exact integrals over the nodes' cells, so every measure weighted by them counts
it; RATTLE's wave limit is each link's own, h_k / sqrt(T_k / mu(s_k))
(``Geometry.wave_weight``).

**A free towed end**: ``FreeEnd`` (``--tow none``: nothing holds node N) and a pulled end
(``FreeEnd(force=...)``, ``--pull``: a prescribed force F(t) on node N). Node N then has
its own mass m_N (the lumped mu h_{N-1}/2) and moves as the others do (``Geometry``'s
``inv_mass_tow``); its work is F . v_N, and the frames' tensions come from the chain's
tension system with node N free (``free_tensions``). Only RATTLE runs it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import drag_step
from . import rattle_step as kernel
from .chain import Chain
from .errors import DomainError, ParameterError, plain
from .forces import ElasticForces
from .rattle import Evaluation

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: A free chain's window when nothing else sets it (``--tow none`` without --t0, --t1).
FREE_WINDOW = (0.0, 1.0)


@dataclass(frozen=True)
class FreeEnd:
    """A towed end that nothing prescribes: node N free (``force`` None, ``--tow none``)
    or pulled by a force F(t) sampled at ``t`` (``fx``, ``fy``: linear between samples,
    refused outside them). Called at t it gives the (3, 2) array a tow gives: the start's
    position ``anchor`` and velocity ``velocity`` (where the shape's s = L end starts),
    and no acceleration; the integrator follows node N itself (``free_run``)."""

    t: FloatArray | None = None
    fx: FloatArray | None = None
    fy: FloatArray | None = None
    anchor: tuple[float, float] = (0.0, 0.0)
    velocity: tuple[float, float] = (0.0, 0.0)
    source: str = "none"
    free_end: bool = field(default=True, init=False)

    def __post_init__(self) -> None:
        if self.t is None:
            return
        t, fx, fy = (np.array(a, dtype=np.float64).reshape(-1)
                     for a in (self.t, self.fx, self.fy))
        if t.size < 2 or fx.shape != t.shape or fy.shape != t.shape:
            raise ParameterError(f"{self.source}: need at least 2 samples of t, fx, fy, "
                                 "each as long as t")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))):
            raise ParameterError(f"{self.source}: t, fx, fy must be finite")
        if np.any(np.diff(t) <= 0):
            raise ParameterError(f"{self.source}: t must increase strictly")
        for name, a in (("t", t), ("fx", fx), ("fy", fy)):
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def pulled(self) -> bool:
        return self.t is not None

    @property
    def window(self) -> tuple[float, float]:
        """The force's span, or FREE_WINDOW for a free end."""
        if self.t is None:
            return FREE_WINDOW
        return float(self.t[0]), float(self.t[-1])

    def check_window(self, t0: float, t1: float) -> None:
        """DomainError unless the force's samples cover [t0, t1]."""
        a, b = self.window
        if self.pulled and not (a <= t0 and t1 <= b):
            raise DomainError(f"{self.source} covers [{plain(a)}, {plain(b)}], not the "
                              f"run's window [{plain(t0)}, {plain(t1)}]")

    def force(self, t: float) -> complex:
        """F(t) on node N (0 for a free end)."""
        if self.t is None or self.fx is None or self.fy is None:
            return 0j
        return complex(float(np.interp(t, self.t, self.fx)),
                       float(np.interp(t, self.t, self.fy)))

    def started(self, x: float, y: float, vx: float, vy: float) -> FreeEnd:
        """This end starting at (x, y) with velocity (vx, vy)."""
        return FreeEnd(self.t, self.fx, self.fy, (float(x), float(y)),
                       (float(vx), float(vy)), self.source)

    def __call__(self, t: float) -> FloatArray:
        return np.array([self.anchor, self.velocity, (0.0, 0.0)], dtype=np.float64)


def is_free(tow: object) -> bool:
    """True for a tow that leaves node N free (``FreeEnd``)."""
    return bool(getattr(tow, "free_end", False))


def drag_forces(chain: Chain, z: ComplexArray, v: ComplexArray, out: ComplexArray,
                rate: FloatArray) -> float:
    """The drag forces on the nodes (module docstring) into ``out`` (N+1,), their rates'
    numerators sum h_k c_k / 2 into ``rate`` (N+1,); returns their power sum_k f_k . v_k
    (compiled: ``drag_step.drag``)."""
    flow = 0j if chain.flow is None else complex(*chain.flow)
    return float(drag_step.drag(z, v, chain._hk, float(chain.drag_normal),  # type: ignore[attr-defined]
                                float(chain.drag_tangent), chain.drag_law == "quadratic",
                                flow, out, rate))


class LoadForces:
    """The ``rattle.ForceModel`` of the loads (drag, a pulled end) with the chain's
    elastic forces and gravity: ``predicts`` asks the step for its predicted velocities
    (module docstring). ``drag_power`` is the last evaluation's."""

    predicts = True

    def __init__(self, chain: Chain, tow: object) -> None:
        self.chain = chain
        self.elastic = ElasticForces(chain) if chain.elastic else None
        self.constrained = chain.stretch is None
        m = chain.node_mass
        self.im = 1.0 / m[:-1]
        self.free = is_free(tow)
        self.im_tow = 1.0 / float(m[-1]) if self.free else 0.0
        self.im_all = np.append(self.im, self.im_tow)
        self.pull = tow if isinstance(tow, FreeEnd) and tow.pulled else None
        self.drag = np.zeros(chain.n + 1, np.complex128)
        self.rate = np.zeros(chain.n + 1)
        self.drag_power = 0.0

    def evaluate(self, t: float, tow: FloatArray, z: ComplexArray, v: ComplexArray,
                 forces: ComplexArray, acc: ComplexArray) -> Evaluation:
        """The forces at positions z, velocities v (the step's predicted ones) and time t."""
        if self.elastic is not None:
            ev = self.elastic.evaluate(t, tow, z, v, forces, acc)
        else:
            forces[:] = 0.0
            ev = Evaluation(0.0)
        power, omega2 = ev.power, ev.omega2
        if self.chain.dragged:
            self.drag_power = drag_forces(self.chain, z, v, self.drag, self.rate)
            forces += self.drag
            power += self.drag_power
            r = float(np.max(self.rate * self.im_all))
            omega2 += 4.0 * r * r
        else:
            r = 0.0
        if self.pull is not None:
            f = self.pull.force(t)
            forces[-1] += f
            power += f.real * v[-1].real + f.imag * v[-1].imag
        kernel.accelerations(forces, self.im, self.im_tow, float(self.chain.gravity), acc)
        return ev._replace(omega2=omega2, power=power, rate=r)


def scene_forces(chain: Chain, tow: object) -> ElasticForces | LoadForces | None:
    """The force model a run needs: none for the flexible, inextensible chain towed by a
    path (its step is the one it always ran), the elastic forces alone, or the loads."""
    if chain.dragged or is_free(tow):
        return LoadForces(chain, tow)
    return ElasticForces(chain) if chain.elastic else None


def free_tensions(chain: Chain, theta: FloatArray, omega: FloatArray,
                  forces: ComplexArray, a_tow: FloatArray | None = None) -> FloatArray:
    """Link tensions T (N,) for a state and the node forces F (N+1,) other than tension
    and gravity: ``Chain.tensions``'s system, e_k . (F_{k+1}/m_{k+1} - F_k/m_k) added on
    the right. Node N free (``a_tow`` None): its 1/m_N on the last diagonal; prescribed,
    moving with acceleration ``a_tow`` (2,): e_{N-1} . (a_N + (0, g)) on the last right
    side instead, and its force (the tow's to hold) left out."""
    from scipy.linalg.lapack import dptsv

    im = 1.0 / chain.node_mass
    th = np.asarray(theta, dtype=np.float64)
    c, s = np.cos(th), np.sin(th)
    f = forces * im
    diag = im[:-1] + im[1:]
    if a_tow is not None:
        f[-1], diag[-1] = 0.0, im[-2]
    off = -np.cos(np.diff(th)) * im[1:-1]
    df = np.diff(f)
    rhs = chain.links * omega * omega + c * df.real + s * df.imag
    if a_tow is not None:
        rhs[-1] += c[-1] * float(a_tow[0]) + s[-1] * (float(a_tow[1]) + chain.gravity)
    _, _, tension, info = dptsv(diag, off, rhs)
    if info != 0:  # pragma: no cover - positive definite for a finite state
        return np.full(chain.n, np.nan)
    return np.asarray(tension, dtype=np.float64)


def towed_tensions(chain: Chain, tows: FloatArray, theta: FloatArray, omega: FloatArray,
                   z: ComplexArray, v: ComplexArray) -> FloatArray:
    """The frames' tensions (nt, N) of a chain with drag towed along a path (``tows``
    (nt, 3, 2)): ``free_tensions`` with the loads' forces (drag, bending) at each frame,
    as the step feels them (``Chain.tensions`` knows bending only)."""
    model = LoadForces(chain, None)
    return np.array([free_tensions(chain, theta[i], omega[i],
                                   frame_forces(model, tows[i], 0.0, z[i], v[i]), tows[i, 2])
                     for i in range(tows.shape[0])])


def check_free(chain: Chain, integrator_name: str) -> None:
    """A free or pulled end runs under RATTLE, hinged (nothing holds a clamp), with the
    trapezoid's end masses: ``end_mass="full"`` would give the moving node N mu h_{N-1}, a
    chain of mu (L + h) that falls and is pulled as no string of mass mu L does (the pull
    F/(mu (L + h) + M)), so it is refused rather than run."""
    if integrator_name != "rattle":
        raise ParameterError("a free or pulled towed end (--tow none, --pull) runs under the "
                             "rattle integrator only")
    if chain.towed_end == "clamped":
        raise ParameterError("a free or pulled towed end has nothing to clamp it: use "
                             "towed_end='hinge'")
    if chain.end_mass != "half":
        raise ParameterError("a free or pulled towed end moves with its own mass: "
                             "end_mass='full' would give it mu h, a chain of mu (L + h); "
                             "use end_mass='half'")


def frame_forces(model: LoadForces, tow: FreeEnd | ArrayLike, t: float, z: ComplexArray,
                 v: ComplexArray) -> ComplexArray:
    """The model's node forces (tension and gravity aside) at one frame."""
    forces = np.zeros(z.size, np.complex128)
    acc = np.zeros(z.size, np.complex128)
    tw = np.zeros((3, 2)) if isinstance(tow, FreeEnd) else np.asarray(tow)
    model.evaluate(t, tw, z, v, forces, acc)
    return forces


def drag_power(chain: Chain, x: FloatArray, y: FloatArray, vx: FloatArray, vy: FloatArray
               ) -> FloatArray:
    """The drag's power sum_k f_k . v_k at each frame (nt,) (zeros without drag)."""
    out = np.zeros(x.shape[0])
    if not chain.dragged:
        return out
    f = np.zeros(x.shape[1], np.complex128)
    r = np.zeros(x.shape[1])
    for i in range(x.shape[0]):
        out[i] = drag_forces(chain, x[i] + 1j * y[i], vx[i] + 1j * vy[i], f, r)
    return out


def handle_series(chain: Chain, tension: FloatArray, theta: FloatArray, vx: FloatArray,
                  vy: FloatArray, x: FloatArray, y: FloatArray) -> dict[str, FloatArray]:
    """The towed end's force on the handle at each frame: the last link's pull,
    F = -T_{N-1} e_{N-1} ((nt,) each of ``fx_handle``, ``fy_handle``), and its power into
    the chain through the handle, ``handle_power`` = T_{N-1} e_{N-1} . v_N (the tow's power
    less what moves and lifts node N's own mass); with drag, its power ``drag_power``
    (``drag_power``, <= 0 in still air)."""
    t_last, th = tension[:, -1], theta[:, -1]
    c, s = np.cos(th), np.sin(th)
    out = {"fx_handle": -t_last * c, "fy_handle": -t_last * s,
           "handle_power": t_last * (c * vx[:, -1] + s * vy[:, -1])}
    if chain.dragged:
        out["drag_power"] = drag_power(chain, x, y, vx, vy)
    return {k: np.asarray(v, dtype=np.float64) for k, v in out.items()}


__all__ = ["FREE_WINDOW", "FreeEnd", "LoadForces", "check_free", "drag_forces", "drag_power",
           "frame_forces", "free_tensions", "handle_series", "is_free", "scene_forces",
           "towed_tensions"]
