"""HDF5 files of chain simulations (``kind = "simulate"``), written by the same core as solve
files (:mod:`.hdf5`).

Same root provenance, atomic write, dimension scales on every axis and ``units`` /
``long_name`` on every dataset as solve files (docs/hdf5-format.md), so ``io.read`` and
``xarray.open_dataset(path, engine="h5netcdf", group=...)`` read them. Layout:

* root attributes: the provenance, the splice constants and string parameters (as in solve
  files), the scene, and the run's summary (``simulate.run_summary``, what ``stringsplice
  simulate`` prints): ``n``, ``end_mass``, ``grading``, ``start``, ``t0``, ``t1``,
  ``frames``, ``integrator`` and exactly its settings (rattle: ``courant``, ``max_turn``;
  dop853: ``rtol``, ``atol``), ``min_tension`` (+ ``_t``, ``_s``), ``tension_rounding``,
  ``compression`` (int8: beyond that rounding), ``nsteps``, ``nsolves`` (tridiagonal
  solves), ``wall_time``, ``projection_energy`` (KE(t0) minus the start data's),
  ``max_deviation``, ``final_deviation``, ``max_free_end_distance``,
  ``max_energy_residual``, ``energy_scale`` (the energy exchanged) and
  ``max_relative_energy_residual`` (over it), ``max_energy_jump`` (+ ``_t0``, ``_t1``;
  ``max_pseudo_energy_residual`` and ``max_relative_pseudo_energy_residual``, over its
  largest kinetic energy, for the pseudosolution), ``free_end_acceleration_error_t0`` (the
  start's impulse), and the measures of ``stringsplice.measures``: ``deviation_at_zero``,
  ``max_deviation``, ``final_deviation``, ``free_end_acceleration_error`` (with
  ``free_end_acceleration_from`` and ``acceleration_frames``); with ``simulate --refine``
  also ``refine_n`` and each measure's ``_uncertainty`` (``_order``, ``_richardson`` with
  three levels). Files written before these layouts had ``rtol``, ``atol`` under either
  integrator and ``nfev`` for ``nsolves``; they still read (``recorded_integrator`` gives
  rattle's defaults, which they ran);
* group ``nodes`` (dims t, s; s = the nodes j L / N): ``x``, ``y``, ``vx``, ``vy`` of the
  chain and ``x_pseudo``, ``y_pseudo``, ``vx_pseudo``, ``vy_pseudo``;
* group ``links`` (dims t, s; s = the link midpoints): ``tension`` of the chain beside the
  pseudosolution's ``sigma_pseudo``, and the link angle ``theta``;
* group ``frames`` (dim t): the free-end trajectories ``x_free``, ``y_free``,
  ``x_free_pseudo``, ``y_free_pseudo``, the free-end accelerations ``ax_free``, ``ay_free``,
  ``ax_free_pseudo``, ``ay_free_pseudo`` (infinite at t = 0) and their relative difference
  ``free_end_acceleration_error`` (NaN at t = 0), the splice point ``s_m``, ``deviation``,
  ``free_end_distance``, ``min_tension``, ``kinetic``, ``work``, ``energy_residual``,
  ``kinetic_pseudo``, ``work_pseudo``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import plain
from ..integrators import Integrator, recorded
from ..loads import handle_series
from ..pseudosolution import Pseudosolution
from ..simulate import Simulation, run_summary
from .hdf5 import new_file, scale, set_attrs, variable
from .memory import Group, in_memory
from .names import SIM_INFO
from .reader import Contents
from .solve import splice_attrs

GROUP_DESCRIPTIONS = {
    "nodes": "chain and pseudosolution at the chain's nodes s_j = j L / N, at each frame",
    "links": "at the link midpoints (j + 1/2) L / N: chain tension beside the "
             "pseudosolution's stress",
    "frames": "one value per frame: trajectories, differences, energy",
}


def _scale(g: h5py.Group, name: str, values: np.ndarray) -> h5py.Dataset:
    return scale(g, name, np.asarray(values, dtype=np.float64), SIM_INFO)


def _dataset(g: h5py.Group, name: str, values: np.ndarray,
             scales: tuple[h5py.Dataset, ...] = ()) -> h5py.Dataset:
    values = np.asarray(values, dtype=np.float64)
    opts: dict[str, Any] = {}
    if values.ndim == 2:  # one frame per chunk, as in solve files
        opts = {"chunks": (1, values.shape[1]), "compression": "gzip",
                "compression_opts": 4, "shuffle": True}
    return variable(g, name, scales, values, SIM_INFO, **opts)


def simulation_attrs(sim: Simulation, model: Pseudosolution) -> dict[str, Any]:
    """Root attributes describing the run (besides the provenance): the splice, the scene
    and the run's summary (``simulate.run_summary``, the numbers ``simulate`` prints), the
    integrator with exactly its own settings."""
    return {**splice_attrs(model.splice), "scene_vx": sim.scene.vx,
            "scene_vy": sim.scene.vy, **run_summary(sim, model)}


def recorded_integrator(attrs: Mapping[str, Any]) -> Integrator:
    """The integrator a simulate file's root attributes describe (``integrators.recorded``:
    files from before settings were recorded give the defaults they ran with)."""
    return recorded(attrs)


def simulation_groups(sim: Simulation) -> dict[str, Group]:
    """The file's groups (module docstring), as written and as ``simulation_contents``
    gives them in memory."""
    r = sim.run
    bent = ({"curvature": r.curvature, "bending_moment": r.bending_moment}
            if r.chain.bending else {})  # issue 29: the rod's, at the nodes
    return {
        "nodes": Group(GROUP_DESCRIPTIONS["nodes"], {"t": sim.t, "s": r.chain.s}, {
            "x": r.x, "y": r.y, "vx": r.vx, "vy": r.vy, "x_pseudo": sim.pseudo_x,
            "y_pseudo": sim.pseudo_y, "vx_pseudo": sim.pseudo_vx, "vy_pseudo": sim.pseudo_vy,
            **bent}),
        "links": Group(GROUP_DESCRIPTIONS["links"], {"t": sim.t, "s": r.chain.s_link}, {
            "tension": r.tension, "sigma_pseudo": sim.pseudo_sigma, "theta": r.theta}),
        "frames": Group(GROUP_DESCRIPTIONS["frames"], {"t": sim.t}, {
            "x_free": r.x[:, 0], "y_free": r.y[:, 0],
            "x_free_pseudo": sim.pseudo_x[:, 0], "y_free_pseudo": sim.pseudo_y[:, 0],
            "ax_free": sim.free_end_acceleration[:, 0],
            "ay_free": sim.free_end_acceleration[:, 1],
            "ax_free_pseudo": sim.pseudo_free_end_acceleration[:, 0],
            "ay_free_pseudo": sim.pseudo_free_end_acceleration[:, 1],
            "free_end_acceleration_error": sim.free_end_acceleration_error,
            "s_m": sim.splice_point, "deviation": sim.deviation,
            "free_end_distance": sim.free_end_distance,
            "min_tension": np.min(r.tension, axis=1), "kinetic": r.kinetic,
            "work": r.work, "energy_residual": sim.energy_residual,
            "kinetic_pseudo": sim.pseudo_kinetic, "work_pseudo": sim.pseudo_work,
            **handle_series(r.chain, r.tension, r.theta, r.vx, r.vy, r.x, r.y)}),
    }


def _title(sim: Simulation) -> str:
    return (f"stringsplice chain simulation, kink {plain(sim.kink)}, scene {sim.scene.name}, "
            f"N = {sim.n}")


def simulation_contents(sim: Simulation, model: Pseudosolution | None = None) -> Contents:
    """What ``io.read`` gives for the file ``write_simulation`` would write, built in
    memory, for the plots (``model``: the pseudosolution simulated, rebuilt from ``sim``
    if not given)."""
    if model is None:
        sc = sim.scene
        model = Pseudosolution.from_kink(sim.kink, sim.params,
                                         (sc.vx, sc.vy) if sc.name == "custom" else sc.name)
    attrs = {"title": _title(sim), **simulation_attrs(sim, model)}
    return in_memory("simulate", attrs, simulation_groups(sim), SIM_INFO)


def write_simulation(path: str | os.PathLike[str], sim: Simulation, model: Pseudosolution,
                     *, attrs: Mapping[str, Any] | None = None, force: bool = False) -> Path:
    """Write ``sim`` (a simulation of ``model``) to ``path`` atomically. Returns the path."""
    root = {**simulation_attrs(sim, model), **(attrs or {})}
    with new_file(path, force, "simulate", root) as out:
        f = out.file
        set_attrs(f, {"title": _title(sim)})
        for name, group in simulation_groups(sim).items():
            g = f.create_group(name)
            g.attrs["description"] = group.description
            scales = tuple(_scale(g, k, np.asarray(v)) for k, v in group.axes.items())
            for k, v in group.data.items():
                values = np.asarray(v)
                _dataset(g, k, values, scales[:values.ndim])
    return Path(path)
