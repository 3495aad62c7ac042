"""HDF5 files of chain simulations (``kind = "simulate"``), written by the same core as solve
files (:mod:`.hdf5`).

Same root provenance, atomic write, dimension scales on every axis and ``units`` /
``long_name`` on every dataset as solve files (docs/hdf5-format.md), so ``io.read`` and
``xarray.open_dataset(path, engine="h5netcdf", group=...)`` read them. Layout:

* root attributes: the provenance, the splice constants and string parameters (as in solve
  files), the scene, and the run: ``n``, ``end_mass``, ``integrator``, ``grading``,
  ``start``, ``t0``, ``t1``, ``rtol``, ``atol``,
  ``frames``, ``min_tension`` (+ ``_t``, ``_s``), ``compression`` (int8), ``nsteps``,
  ``nfev``, ``wall_time``, ``projection_energy``, ``max_deviation``,
  ``max_energy_residual`` and ``max_relative_energy_residual`` (over the largest kinetic
  energy; ``max_relative_pseudo_energy_residual`` for the pseudosolution),
  ``free_end_acceleration_error_t0``;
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
from ..pseudosolution import Pseudosolution
from ..simulate import Simulation
from .hdf5 import new_file, scale, variable
from .names import SIM_INFO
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
    """Root attributes describing the run (besides the provenance)."""
    r = sim.run
    return {
        **splice_attrs(model.splice),
        "scene": sim.scene.name, "scene_vx": sim.scene.vx, "scene_vy": sim.scene.vy,
        "n": sim.n, "end_mass": r.chain.end_mass, "t0": sim.t0, "t1": sim.t1,
        "rtol": r.rtol, "atol": r.atol, "frames": int(sim.t.size),
        "min_tension": r.min_tension, "min_tension_t": r.min_tension_time,
        "min_tension_s": r.min_tension_s, "compression": bool(sim.compression),
        "nsteps": r.nsteps, "nfev": r.nfev, "wall_time": r.wall_time,
        "projection_energy": sim.projection_energy,
        "integrator": r.integrator, "grading": r.chain.grading, "start": sim.start,
        "max_deviation": float(np.max(sim.deviation)),
        "max_energy_residual": float(np.max(np.abs(sim.energy_residual))),
        "max_relative_energy_residual": sim.relative_energy_residual,
        "max_relative_pseudo_energy_residual": sim.pseudo_relative_energy_residual,
        "free_end_acceleration_error_t0": float(sim.free_end_acceleration_error[0]),
    }


def write_simulation(path: str | os.PathLike[str], sim: Simulation, model: Pseudosolution,
                     *, attrs: Mapping[str, Any] | None = None, force: bool = False) -> Path:
    """Write ``sim`` (a simulation of ``model``) to ``path`` atomically. Returns the path."""
    r = sim.run
    root = {**simulation_attrs(sim, model), **(attrs or {})}
    with new_file(path, force, "simulate", root) as out:
        f = out.file
        f.attrs["title"] = (f"stringsplice chain simulation, kink {plain(sim.kink)}, "
                            f"scene {sim.scene.name}, N = {sim.n}")
        g = f.create_group("nodes")
        g.attrs["description"] = GROUP_DESCRIPTIONS["nodes"]
        ts, ss = _scale(g, "t", sim.t), _scale(g, "s", r.chain.s)
        for name, v in (("x", r.x), ("y", r.y), ("vx", r.vx), ("vy", r.vy),
                        ("x_pseudo", sim.pseudo_x), ("y_pseudo", sim.pseudo_y),
                        ("vx_pseudo", sim.pseudo_vx), ("vy_pseudo", sim.pseudo_vy)):
            _dataset(g, name, v, (ts, ss))
        g = f.create_group("links")
        g.attrs["description"] = GROUP_DESCRIPTIONS["links"]
        ts, ss = _scale(g, "t", sim.t), _scale(g, "s", r.chain.s_link)
        for name, v in (("tension", r.tension), ("sigma_pseudo", sim.pseudo_sigma),
                        ("theta", r.theta)):
            _dataset(g, name, v, (ts, ss))
        g = f.create_group("frames")
        g.attrs["description"] = GROUP_DESCRIPTIONS["frames"]
        ts = _scale(g, "t", sim.t)
        for name, v in (
            ("x_free", r.x[:, 0]), ("y_free", r.y[:, 0]),
            ("x_free_pseudo", sim.pseudo_x[:, 0]), ("y_free_pseudo", sim.pseudo_y[:, 0]),
            ("ax_free", sim.free_end_acceleration[:, 0]),
            ("ay_free", sim.free_end_acceleration[:, 1]),
            ("ax_free_pseudo", sim.pseudo_free_end_acceleration[:, 0]),
            ("ay_free_pseudo", sim.pseudo_free_end_acceleration[:, 1]),
            ("free_end_acceleration_error", sim.free_end_acceleration_error),
            ("s_m", sim.splice_point), ("deviation", sim.deviation),
            ("free_end_distance", sim.free_end_distance),
            ("min_tension", np.min(r.tension, axis=1)), ("kinetic", r.kinetic),
            ("work", r.work), ("energy_residual", sim.energy_residual),
            ("kinetic_pseudo", sim.pseudo_kinetic), ("work_pseudo", sim.pseudo_work),
        ):
            _dataset(g, name, v, (ts,))
    return Path(path)
