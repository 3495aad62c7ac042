"""Compare files (``kind = "compare"``): someone's motion beside the pseudosolution on the
same points, and optionally our chain (docs/compare.md). Written by the core of
:mod:`.hdf5`: root provenance, atomic write, dimension scales, units and long_name.

* root attributes: the splice constants and string parameters, the scene, ``source`` (the
  data's path) and the summary: ``max_deviation``, ``final_deviation``,
  ``max_free_end_distance``, ``max_free_end_acceleration_error``, ``max_tension_error``
  (those the data allow), and with a chain ``n``, ``chain_max_deviation``,
  ``data_chain_max_deviation``;
* group ``nodes`` (dims t, s): ``x``, ``y`` (the data), ``x_pseudo``, ``y_pseudo``,
  with a chain ``x_chain``, ``y_chain``;
* group ``frames`` (dim t): ``deviation``, ``length_error``, ``free_end_distance``,
  ``tension_error``, ``chain_deviation``, ``data_chain_deviation`` (those present);
* group ``acceleration`` (dim t, the frames compared): ``ax_free``, ``ay_free``,
  ``ax_free_pseudo``, ``ay_free_pseudo``, ``free_end_acceleration_error``;
* group ``sigma`` (dims t, s), if the data hold it: ``sigma``, ``sigma_pseudo``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..compare import ChainComparison, Comparison
from ..errors import plain
from ..measures import measures
from ..pseudosolution import Pseudosolution
from .hdf5 import new_file, scale, set_attrs, variable
from .memory import Group, in_memory
from .names import COMPARE_INFO
from .reader import Contents
from .solve import splice_attrs


def _group(f: h5py.File, name: str, group: Group) -> None:
    g = f.create_group(name)
    g.attrs["description"] = group.description
    scales = [scale(g, k, np.asarray(v, dtype=np.float64), COMPARE_INFO)
              for k, v in group.axes.items()]
    for k, v in group.data.items():
        if v is not None:
            variable(g, k, scales, np.asarray(v, dtype=np.float64), COMPARE_INFO)


def compare_summary(c: Comparison, chain: ChainComparison | None,
                    model: Pseudosolution) -> dict[str, Any]:
    """The comparison's numbers, under the names simulate uses (None where the data do
    not allow one); the measures are ``stringsplice.measures``'."""
    m = measures(model, c.t, c.deviation, c.acceleration_t, c.free_end_acceleration_error)
    out: dict[str, Any] = {
        "kink": c.kink, "E": c.E, "frames": int(c.t.size), "points": int(c.motion.s.size),
        "t0": float(c.t[0]), "t1": float(c.t[-1]), **m.values(),
        "free_end_acceleration_from": m.transient_end,
        "max_free_end_distance": c.max_free_end_distance,
        "max_free_end_acceleration_error": c.max_free_end_acceleration_error,
        "acceleration_frames": int(c.acceleration_t.size),
        "max_tension_error": c.max_tension_error,
        "max_length_error": float(np.max(np.abs(c.length_error))),
    }
    if chain is not None:
        out.update(n=chain.n, chain_max_deviation=float(np.max(chain.deviation)),
                   chain_final_deviation=float(chain.deviation[-1]),
                   data_chain_max_deviation=float(np.max(chain.data_deviation)))
    return out


def compare_groups(c: Comparison, chain: ChainComparison | None = None) -> dict[str, Group]:
    """The file's groups (module docstring), as written and as ``compare_contents``
    gives them in memory."""
    m, ch = c.motion, chain
    a, ap = c.free_end_acceleration, c.pseudo_free_end_acceleration
    groups = {
        "nodes": Group("the data, the pseudosolution (and the chain) at the data's points",
                       {"t": m.t, "s": m.s}, {
            "x": m.x, "y": m.y, "x_pseudo": c.pseudo_x, "y_pseudo": c.pseudo_y,
            "x_chain": None if ch is None else ch.x, "y_chain": None if ch is None else ch.y}),
        "frames": Group("one value per frame", {"t": m.t}, {
            "deviation": c.deviation, "length_error": c.length_error,
            "free_end_distance": c.free_end_distance, "tension_error": c.tension_error,
            "chain_deviation": None if ch is None else ch.deviation,
            "data_chain_deviation": None if ch is None else ch.data_deviation}),
        "acceleration": Group(
            "the free end's acceleration, second differences in t, where compared",
            {"t": c.acceleration_t}, {
                "ax_free": a[:, 0], "ay_free": a[:, 1], "ax_free_pseudo": ap[:, 0],
                "ay_free_pseudo": ap[:, 1],
                "free_end_acceleration_error": c.free_end_acceleration_error}),
    }
    if m.sigma is not None:
        groups["sigma"] = Group("the data's stress beside the pseudosolution's",
                                {"t": m.t, "s": m.s if m.s_sigma is None else m.s_sigma},
                                {"sigma": m.sigma, "sigma_pseudo": c.pseudo_sigma})
    return groups


def _root(c: Comparison, model: Pseudosolution, chain: ChainComparison | None
          ) -> dict[str, Any]:
    summary = {k: v for k, v in compare_summary(c, chain, model).items() if v is not None}
    return {**splice_attrs(model.splice), "scene": model.scene.name,
            "scene_vx": model.scene.vx, "scene_vy": model.scene.vy, "source": c.motion.source,
            **summary}


def _title(c: Comparison) -> str:
    return f"stringsplice comparison of {c.motion.source} with kink {plain(c.kink)}"


def compare_contents(c: Comparison, model: Pseudosolution,
                     chain: ChainComparison | None = None) -> Contents:
    """What ``io.read`` gives for the file ``write_compare`` would write, built in memory,
    for the plots."""
    return in_memory("compare", {"title": _title(c), **_root(c, model, chain)},
                     compare_groups(c, chain), COMPARE_INFO)


def write_compare(path: str | os.PathLike[str], c: Comparison, model: Pseudosolution,
                  chain: ChainComparison | None = None, *,
                  attrs: Mapping[str, Any] | None = None, force: bool = False) -> Path:
    """Write the comparison to ``path`` atomically (layout above). Returns the path."""
    with new_file(path, force, "compare", {**_root(c, model, chain), **(attrs or {})}) as out:
        f = out.file
        set_attrs(f, {"title": _title(c)})
        for name, group in compare_groups(c, chain).items():
            _group(f, name, group)
    return Path(path)
