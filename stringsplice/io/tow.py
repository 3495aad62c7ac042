"""HDF5 files of a chain towed along any path (``kind = "tow"``): a simulate file's layout
(:mod:`.simulate`) without the pseudosolution beside it.

* root attributes: the provenance and ``Towed.summary()`` (``tow``, ``shape``, ``gravity``,
  ``n``, ``mu``, ``length``, the integrator and its statistics, the energy balance);
* group ``nodes`` (dims t, s): the chain's ``x``, ``y``, ``vx``, ``vy``;
* group ``links`` (dims t, s at the link midpoints): ``tension`` and ``theta``;
* group ``frames`` (dim t): ``x_free``, ``y_free``, ``ax_free``, ``ay_free``, ``x_tow``,
  ``y_tow``, ``min_tension``, ``kinetic``, ``potential``, ``work``, ``energy_residual``,
  the force on the handle ``fx_handle``, ``fy_handle``, ``handle_power`` and, with drag,
  ``drag_power`` (``loads.handle_series``).

``compare FILE --kink K`` holds such a file against any kink (``io.external`` reads it as a
simulate file's chain).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..loads import handle_series
from ..tow import Towed
from .hdf5 import new_file, scale, set_attrs, variable
from .names import TOW_INFO

GROUP_DESCRIPTIONS = {
    "nodes": "the chain at its nodes s_j (from the free end), at each frame",
    "links": "at the link midpoints: the chain's tension and link angle",
    "frames": "one value per frame: the ends' trajectories, energy",
}


def write_towed(path: str | os.PathLike[str], towed: Towed, *,
                attrs: Mapping[str, Any] | None = None, force: bool = False) -> Path:
    """Write ``towed`` to ``path`` atomically (module docstring). Returns the path."""
    r = towed.run
    root = {**towed.summary(), **(attrs or {})}
    grids = {"nodes": r.chain.s, "links": r.chain.s_link}
    data = {"nodes": (("x", r.x), ("y", r.y), ("vx", r.vx), ("vy", r.vy)),
            "links": (("tension", r.tension), ("theta", r.theta))}
    if r.chain.bending:  # issue 29: the rod's curvature and moment at the nodes
        data["nodes"] += (("curvature", r.curvature), ("bending_moment", r.bending_moment))
    a = r.free_end_acceleration
    pe = r.potential if r.potential is not None else np.zeros_like(r.kinetic)
    frames = (("x_free", r.x[:, 0]), ("y_free", r.y[:, 0]), ("ax_free", a[:, 0]),
              ("ay_free", a[:, 1]), ("x_tow", r.x[:, -1]), ("y_tow", r.y[:, -1]),
              ("min_tension", np.min(r.tension, axis=1)), ("kinetic", r.kinetic),
              ("potential", pe), ("work", r.work), ("energy_residual", towed.energy_residual),
              *handle_series(r.chain, r.tension, r.theta, r.vx, r.vy, r.x, r.y).items())
    with new_file(path, force, "tow", root) as out:
        f = out.file
        set_attrs(f, {"title": f"stringsplice chain towed along {towed.tow}, from "
                               f"{towed.shape}, N = {towed.n}, g = {towed.gravity!r}"})
        for name in ("nodes", "links"):
            g = f.create_group(name)
            g.attrs["description"] = GROUP_DESCRIPTIONS[name]
            ts = scale(g, "t", np.asarray(r.t, dtype=np.float64), TOW_INFO)
            ss = scale(g, "s", np.asarray(grids[name], dtype=np.float64), TOW_INFO)
            for k, v in data[name]:
                variable(g, k, (ts, ss), np.asarray(v, dtype=np.float64), TOW_INFO,
                         chunks=(1, v.shape[1]), compression="gzip", compression_opts=4,
                         shuffle=True)
        g = f.create_group("frames")
        g.attrs["description"] = GROUP_DESCRIPTIONS["frames"]
        ts = scale(g, "t", np.asarray(r.t, dtype=np.float64), TOW_INFO)
        for k, v in frames:
            variable(g, k, (ts,), np.asarray(v, dtype=np.float64), TOW_INFO)
    return Path(path)
