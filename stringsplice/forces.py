"""Bending stiffness and stretch: the chain as a discrete elastic rod (issue 29).

**Bending** (``Chain(bending=EI)``, EI in mu L^3 tau^-2): the energy

    E_b = sum_j (EI / lbar_j) (1 - t_{j-1} . t_j) = sum_j (EI / lbar_j) (1 - cos psi_j)
        = sum_j (EI / (2 lbar_j)) |t_j - t_{j-1}|^2,

over the interior nodes j = 1..N-1, t_k = d_k / |d_k| the links' unit tangents, psi_j the
turning angle between links j-1 and j and lbar_j = (h_{j-1} + h_j)/2 the node's share of
arc length (Voronoi): with kappa_j = |t_j - t_{j-1}| / lbar_j = 2 sin(psi_j/2) / lbar_j,
E_b is the midpoint rule of EI kappa^2 / 2 ds. The moment is M_j = dE_b/dpsi_j =
(EI / lbar_j) sin psi_j.

Why this form and not psi^2 / 2 (atan2 of the chords' cross and dot) or the discrete
elastic rod's (2 tan(psi/2))^2 / 2 (Bergou et al. 2008): all three are psi^2/2 to O(psi^4),
so they agree to O(h^2 kappa^2) on a resolved curve and all give the same second-order
scheme (the cantilever's tests hold for any of them). They differ where the chain folds
(psi -> pi: the whip's tip after the crack, a slack ribbon): 2 tan(psi/2) is infinite there
and so is its stiffness, which would stop an explicit step; psi^2/2 is finite but its
gradient jumps from +pi EI/lbar to -pi EI/lbar as psi passes pi (a force discontinuity,
which a second-order integrator does not forgive); 1 - cos psi is smooth at every angle,
its moment and stiffness bounded. It is also the cheapest: no transcendental function (an
atan2 per node cost about as much as the whole RATTLE step at N = 1600, measured), and for
rigid links it is, on the constraint manifold, the quadratic form
sum_j (EI / (2 lbar_j)) |d_j / h_j - d_{j-1} / h_{j-1}|^2, so the bending stiffness is
exactly the linear one below at every configuration. The price: it softens for large turns
(the moment peaks at psi = pi/2), i.e. a kinked chain resists a sharp corner less than a
linear-elastic rod would; at psi = 0.3 rad per link the moment is 1.5% below EI psi/lbar.

Boundary conditions. The free end s = 0 is moment-free (no term). The towed end is a
``hinge`` (moment-free, default) or ``clamped``: a term (EI / lbar_N) (1 - t_{N-1} . t_c)
with t_c the clamp's direction theta_c (``clamp_angle``, or the tow path's tangent line,
``tangent_line``) and lbar_N = h_{N-1}/2: theta_{N-1} lives at the last link's midpoint,
half a link from the clamp, so (theta_c - theta_{N-1}) / (h/2) is the one-sided
difference of theta' there, and E_b is the midpoint rule of int_0^L EI theta'^2 / 2 ds
over cells that tile [h/2, L] (the last one the half cell beside the clamp: a ghost link
reflected through it), with theta' = 0 in the free end's half cell: the staggered scheme
whose Neumann (free) and Dirichlet (clamped) ends are both second order, so the
cantilever's frequencies converge at O(h^2) (tests/test_bending.py; lbar_N = h would make
it first order). A clamp that turns with the tow does work M_N dtheta_c/dt on the chain,
counted in the tow's work W.

Forces: dE_b/dt_k = -(c_k t_{k-1} + c_{k+1} t_{k+1}) (c_j = EI / lbar_j), projected across
the link and divided by |d_k| (``elastic_step.bending``); for rigid links that is the
torque tau_k = dE_b/dtheta_k = M_k - M_{k+1} along n_k / h_k (``Chain.bending_forces``).

**The explicit step bending adds.** Linearized about a straight chain with lumped node
masses m = mu h, transverse displacements w_j obey m w_j'' = -(EI/h^3) (delta^4 w)_j, the
plane wave w_j = exp(i (k j h - omega t)) has omega^2 = 16 (EI / (mu h^4)) sin^4(k h / 2),
at most omega_max = 4 sqrt(EI/mu) / h^2, and leapfrog (Stormer-Verlet, RATTLE's kicks and
drift) is stable for omega dt < 2:

    dt < h^2 / (2 sqrt(EI / mu)).

For graded links and the ends the bound is Gershgorin's on M^-1 K (``linear_omega2``; the
same 16 EI / (mu h^4) in a uniform chain's interior), exact for rigid links (above;
for links of changing length the geometric stiffness 3 |a_k| / |d_k|^2 per link is added,
``elastic_step``), and it is added to the chain's own
wave limit as squares (``rattle.forced_limit``): dt = courant / sqrt(T/(mu h^2) +
omega2 / 4), courant 0.5 as for the flexible chain.

**Stretch** (``Chain(stretch=EA)``, EA in mu L tau^-2): link k a spring of rest length h_k,
T_k = EA (|d_k| / h_k - 1), E_s = sum_k EA h_k (|d_k|/h_k - 1)^2 / 2. The chain has no
constraints then, and RATTLE's stages are velocity Verlet on the nodes (symplectic, second
order). Its axial waves, speed sqrt(EA/mu), have omega_max = 2 sqrt(EA/mu) / h, so

    dt < h_min / sqrt(EA / mu)

(Gershgorin per node: 2 (1/m_j) sum of its links' max(EA / h_k, |T_k| / |d_k|)), times the
courant number. The tension field is EA's strain.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import elastic_step as ek
from .chain import Chain
from .rattle import Evaluation

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def inverse_masses(chain: Chain) -> FloatArray:
    """1/m_j over all N+1 nodes, node N's 0 (the tow prescribes it)."""
    im = np.zeros(chain.n + 1)
    im[:-1] = 1.0 / chain.node_mass[:-1]
    return im


def linear_omega2(chain: Chain) -> float:
    """Gershgorin's bound on omega^2 of the bending stiffness linearized about a straight
    chain: max_i (1/m_i) sum_j c_j |g_j(i)| sum_l |g_j(l)|, g_j the gradient of psi_j in
    the transverse displacements (1/h_{j-1}, -(1/h_{j-1} + 1/h_j), 1/h_j) at nodes
    j-1, j, j+1 (at a clamp: 1/h_{N-1}, -1/h_{N-1}), the prescribed node N left out.
    16 EI / (mu h^4) inside a uniform chain. 0 without bending."""
    if chain.bending == 0.0:
        return 0.0
    n, hk, c = chain.n, chain.links, chain.bending_stiffness
    im = inverse_masses(chain)
    g = np.zeros((n + 1, 3))  # g_j at nodes j-1, j, j+1
    g[1:-1, 0], g[1:-1, 2] = 1.0 / hk[:-1], 1.0 / hk[1:]
    g[1:-1, 1] = -(g[1:-1, 0] + g[1:-1, 2])
    g[-1, 0], g[-1, 1] = 1.0 / hk[-1], -1.0 / hk[-1]
    free = np.ones(n + 3)
    free[n + 1:] = 0.0  # node N prescribed (and the padding beyond it)
    cols = np.arange(n + 1)[:, None] + np.arange(-1, 2)[None, :]  # node of each entry
    ok = (cols >= 0) & (free[np.clip(cols, 0, n + 2)] > 0)
    a = np.where(ok, np.abs(g), 0.0)
    weight = c * a.sum(axis=1)  # c_j sum_l |g_j(l)|
    row = np.zeros(n + 3)
    np.add.at(row, np.clip(cols, 0, n + 2).ravel(), (a * weight[:, None]).ravel())
    return float(np.max(row[:n + 1] * im))


def stiffness_step(chain: Chain, courant: float = 0.5) -> float:
    """The explicit step the chain's stiffness alone allows at rest (inf for a flexible,
    inextensible chain): courant * 2 / sqrt(omega2), omega2 the linear bending bound plus,
    for a stretchy chain, the axial one at zero strain (2 (1/m_j) sum EA / h_k). What a
    run's work estimate multiplies its steps by (``rattle.forced_limit``)."""
    w2 = linear_omega2(chain)
    if chain.stretch is not None:
        hk, im = chain.links, inverse_masses(chain)
        b = chain.stretch / hk
        row = np.zeros(chain.n + 1)
        row[:-1] += b
        row[1:] += b
        w2 += float(np.max(2.0 * row * im))
    return courant * 2.0 / math.sqrt(w2) if w2 > 0 else math.inf


def tangent_line(tow: FloatArray, last: complex) -> tuple[complex, float]:
    """The direction a clamp that follows the tow holds the last link to, and how fast it
    turns: the tow path's tangent line, along its velocity v (along its acceleration a
    where v = 0, the tangent at a cusp: the pseudosolution's towed end stops at t = 0),
    oriented toward the last link's chord ``last`` (so a tow that reverses does not turn
    the clamp by pi); the rate v x a / |v|^2 (0 where v = 0)."""
    vx, vy, ax, ay = (float(tow[1, 0]), float(tow[1, 1]), float(tow[2, 0]),
                      float(tow[2, 1]))
    speed2 = vx * vx + vy * vy
    ex, ey, rate = vx, vy, 0.0
    if speed2 > 0.0:
        rate = (vx * ay - vy * ax) / speed2
    else:
        ex, ey = (ax, ay) if ax or ay else (1.0, 0.0)
    norm = math.hypot(ex, ey)
    sign = 1.0 if ex * last.real + ey * last.imag >= 0.0 else -1.0
    return complex(sign * ex / norm, sign * ey / norm), rate


class ElasticForces:
    """The ``rattle.ForceModel`` of a chain's bending and stretch (and gravity): forces on
    the node positions, compiled (``elastic_step``). Stateless between calls: the
    driver owns the buffers it passes in."""

    def __init__(self, chain: Chain) -> None:
        self.chain = chain
        self.constrained = chain.stretch is None
        self.im = inverse_masses(chain)
        self.stiff = chain.bending_stiffness
        self.bends = chain.bending > 0.0
        self.follows = chain.towed_end == "clamped" and chain.clamp_angle is None
        a = 0.0 if chain.clamp_angle is None else chain.clamp_angle
        self.fixed_clamp = complex(math.cos(a), math.sin(a))
        self.omega2_linear = linear_omega2(chain)
        self.hk = chain.links
        self.inv_h = 1.0 / self.hk
        self.tension = np.zeros(chain.n)
        self.out_b = np.zeros(ek.OUT_SIZE)
        self.out_s = np.zeros(ek.OUT_SIZE)
        self.total = np.zeros(ek.EVAL_SIZE)
        self.ea = 0.0 if chain.stretch is None else float(chain.stretch)
        self.gravity = float(chain.gravity)
        self.energy = 0.0

    def evaluate(self, t: float, tow: FloatArray, z: ComplexArray, v: ComplexArray,
                 forces: ComplexArray, acc: ComplexArray) -> Evaluation:
        """The forces at positions z and time t (``rattle.ForceModel``), one compiled
        call (``elastic_step.evaluate``); ``energy`` is left as E_b + E_s there."""
        clamp, rate = self.fixed_clamp, 0.0
        if self.follows:
            clamp, rate = tangent_line(tow, z[-1] - z[-2])
        o = self.total
        ek.evaluate(z, self.stiff, clamp, self.im, self.inv_h, self.bends, self.ea, self.hk,
                    forces, self.tension, acc, self.gravity, self.out_b, self.out_s, o)
        self.energy = float(o[ek.TOTAL_ENERGY])
        w2 = self.omega2_linear + float(o[ek.TOTAL_OMEGA2])
        power = float(self.out_b[ek.CLAMP_MOMENT]) * rate if self.bends else 0.0
        if self.constrained:
            return Evaluation(w2, power)
        s = self.out_s
        return Evaluation(w2, power, float(s[ek.T_MIN]), int(s[ek.T_ARGMIN]),
                          float(s[ek.T_MAX]))
