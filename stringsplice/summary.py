"""A simulation's numbers by name (``run_summary``): ``simulate``'s table and JSON and the
file's root attributes, built once (meanings and units: ``io.names.SUMMARY_INFO``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .integrators import described
from .options import elastic_recorded, loads_recorded
from .pseudosolution import Pseudosolution
from .simulation import Simulation

__all__ = ["run_summary"]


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
