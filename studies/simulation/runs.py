"""One chain run of a Figure-2 scene, reduced to what the study compares."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from stringsplice.chain import Chain
from stringsplice.integrators import DOP853, Rattle
from stringsplice.pseudosolution import Pseudosolution
from stringsplice.rattle import DEFAULT_COURANT, DEFAULT_MAX_TURN
from stringsplice.simulate import PseudosolutionTow, simulate, start_data

FloatArray = NDArray[np.float64]

#: The Figure-2 scenes: kink 0 and kink 4/9, scene sym, mu_tilde = 16/9 (the defaults).
SCENES = {"kink0": 0.0, "kink4/9": 4 / 9}


@dataclass(frozen=True)
class Setup:
    """What a run is: scene, links, integrator, grading, start, and the step controls."""

    scene: str
    n: int
    integrator: str = "rattle"
    grading: float = 0.0
    start: str = "mass"
    courant: float = DEFAULT_COURANT
    max_turn: float = DEFAULT_MAX_TURN
    rtol: float = 1e-8

    @property
    def label(self) -> str:
        g = "uniform" if self.grading == 0 else f"graded {self.grading:g}"
        return f"{self.integrator} {g}"


@dataclass(frozen=True)
class Physics:
    """The comparison with the pseudosolution: the free end's relative acceleration error
    at t0 (E's analogue), both energy balances over their largest kinetic energy (the
    chain's computed here, as for the pseudosolution: ``ChainRun.relative_energy_residual``
    is over the energy exchanged), the least tension (when, where)."""

    free_end_acceleration_error_t0: float
    relative_energy_residual: float
    pseudo_relative_energy_residual: float
    min_tension: float
    min_tension_time: float
    min_tension_s: float


@dataclass(frozen=True)
class Run:
    """A run's cost, its node states at the frames, and its headline numbers."""

    setup: Setup
    wall_time: float
    cpu_time: float
    nsteps: int
    nfev: int
    t: FloatArray
    s: FloatArray
    x: FloatArray
    y: FloatArray
    tip_speed: FloatArray
    max_deviation: float
    final_deviation: float
    deviation_t0: float
    #: the energy the start's impulse dissipates, sum_j m_j |u_j - v_j|^2 / 2 (Carnot's;
    #: ``ChainStart.dissipated``), not the summary's signed ``projection_energy``
    projection_energy: float
    tip_max: tuple[float, float, float, float]
    physics: Physics

    @property
    def i0(self) -> int:
        """The frame at t = 0 (the window is symmetric, 101 frames)."""
        return int(np.argmin(np.abs(self.t)))


def run(setup: Setup) -> Run:
    """Simulate ``setup`` with 101 frames over the default window."""
    integrator = (Rattle(setup.courant, setup.max_turn) if setup.integrator == "rattle"
                  else DOP853(setup.rtol, setup.rtol))
    sim = simulate(SCENES[setup.scene], n=setup.n, integrator=integrator,
                   grading=setup.grading, start=setup.start)
    r = sim.run
    dev = sim.deviation
    i0 = int(np.argmin(np.abs(sim.t)))
    return Run(
        setup=setup, wall_time=r.wall_time, cpu_time=r.cpu_time, nsteps=r.nsteps,
        nfev=r.nsolves, t=sim.t,
        s=r.chain.s, x=r.x, y=r.y, tip_speed=np.hypot(r.vx[:, 0], r.vy[:, 0]),
        max_deviation=float(np.max(dev)), final_deviation=float(dev[-1]),
        deviation_t0=float(dev[i0]), projection_energy=_dissipated(setup, r.chain, sim.t0),
        tip_max=(r.tip_max_speed, r.tip_max_time, r.tip_max_x, r.tip_max_y),
        physics=Physics(float(sim.free_end_acceleration_error[0]),
                        float(np.max(np.abs(r.energy_residual)) / np.max(r.kinetic)),
                        sim.pseudo_relative_energy_residual,
                        r.min_tension, r.min_tension_time, r.min_tension_s),
    )


def _dissipated(setup: Setup, chain: Chain, t0: float) -> float:
    """The start's dissipated energy for ``setup``'s scene on ``chain`` from t0, as
    ``simulate`` starts it (the towed end at the tow's velocity)."""
    ps = Pseudosolution.from_kink(SCENES[setup.scene])
    f0 = start_data(ps, chain.s, t0)
    v_end = PseudosolutionTow(ps)(t0)[1]
    return chain.start(f0["x"], f0["y"], f0["vx"], f0["vy"], setup.start,  # type: ignore[arg-type]
                       v_end).dissipated
