"""Solve files (``kind = "solve"``): one kink's constants, its fields on a (t, s) grid and the
splice point's trajectory (docs/hdf5-format.md)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import plain
from ..model import Model
from ..pseudosolution import Pseudosolution
from ..splice import SPLICE_VALUES, Splice
from ..straight import StraightSplice
from .atomic import check_interrupted
from .hdf5 import FloatArray, new_file, scale, variable
from .names import INFO

#: Points of the dense splice-point trajectory (about; the frame times are always included).
TRAJECTORY_POINTS = 1001
#: (t, s) values computed and written per block, so that memory stays bounded.
BLOCK_VALUES = 1 << 20


def splice_attrs(splice: Splice, digits: int | None = None) -> dict[str, Any]:
    """Root attributes for one kink's constants: float64 values, and, for a high-precision
    splice, each value also as a decimal string ``<name>_decimal`` of ``digits`` digits."""
    flt = splice.as_float()
    out: dict[str, Any] = {n: float(getattr(flt, n)) for n in SPLICE_VALUES}
    p = splice.params
    out.update(mu=p.mu, mu_tilde=p.mu_tilde, length=p.length, precision=splice.precision)
    if splice.precision == "high":
        import mpmath

        n = 40 if digits is None else digits
        out["digits"] = n
        for name in SPLICE_VALUES:
            out[f"{name}_decimal"] = mpmath.nstr(getattr(splice, name), n, strip_zeros=False)
    return out


def straight_attrs(m: StraightSplice) -> dict[str, Any]:
    """Root attributes of Appendix B's straight splice: its constants and the string's."""
    p = m.params
    return {"model": "straight", "c2": m.c2, "kink": m.kink, "phi_b": m.phi_b,
            "phi_e": m.phi_e, "half_window": m.half_window, "mu": p.mu, "length": p.length,
            "precision": "double", "scene": "none", "scene_vx": 0.0, "scene_vy": 0.0,
            "t0_skipped": "t = 0 is singular (velocity ~ |t|^(-1/2)) and left out"}


def model_attrs(m: Model, splice: Splice | None, digits: int | None) -> dict[str, Any]:
    """Root attributes for a pseudosolution (its splice constants and scene) or for
    Appendix B's straight splice."""
    if isinstance(m, StraightSplice):
        return straight_attrs(m)
    if not isinstance(m, Pseudosolution):
        raise TypeError(f"cannot write a {type(m).__name__}")
    sp = m.splice if splice is None else splice
    return {"model": "pseudosolution", **splice_attrs(sp, digits), "scene": m.scene.name,
            "scene_vx": m.scene.vx, "scene_vy": m.scene.vy}


def trajectory_times(frame_times: FloatArray, half_window: float,
                     points: int = TRAJECTORY_POINTS) -> FloatArray:
    """About ``points`` instants over [-T, T] that contain every frame time exactly, so a
    plot can mark the splice point of each snapshot on the trajectory."""
    knots = np.unique(np.concatenate([[-half_window, half_window], frame_times]))
    if knots.size < 2:
        return knots
    per = max(1, int(np.ceil((points - 1) / (knots.size - 1))))
    pieces = [np.linspace(a, b, per + 1)[:-1] for a, b in zip(knots[:-1], knots[1:], strict=True)]
    return np.concatenate([*pieces, knots[-1:]])


def write_solve(
    path: str | os.PathLike[str],
    ps: Model,
    *,
    t: FloatArray,
    s: FloatArray,
    names: Sequence[str],
    splice_trajectory: bool = True,
    splice: Splice | None = None,
    digits: int | None = None,
    attrs: Mapping[str, Any] | None = None,
    force: bool = False,
) -> Path:
    """Compute the model ``ps``'s fields ``names`` on the grid t x s and write them, with
    the splice trajectory, to ``path`` (layout in docs/hdf5-format.md). Returns the path.
    ``ps`` is a Pseudosolution or Appendix B's StraightSplice (root attribute ``model``).

    The fields are computed a block of frames at a time (at most about ``BLOCK_VALUES``
    values), so memory does not grow with ``frames``. ``splice`` (default ``ps.splice``) may
    be the high-precision solve whose decimal strings are stored too.
    """
    t = np.asarray(t, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    root: dict[str, Any] = {
        **model_attrs(ps, splice, digits),
        "frames": int(t.size), "points": int(s.size),
        "fields": ",".join([*names, *(["splice"] if splice_trajectory else [])]),
        **(attrs or {}),
    }
    with new_file(path, force, "solve", root) as out:
        f = out.file
        f.attrs["title"] = (f"stringsplice pseudosolution, kink {plain(root['kink'])}, "
                            f"scene {root['scene']}" if root["model"] == "pseudosolution"
                            else f"stringsplice straight splice (Appendix B), c2 "
                            f"{plain(root['c2'])}, kink {plain(root['kink'])}")
        if names:
            _write_snapshots(out, ps, t, s, names)
        if splice_trajectory:
            _write_trajectory(f, ps, t)
    return Path(path)


def _write_snapshots(out: Any, ps: Model, t: FloatArray, s: FloatArray,
                     names: Sequence[str]) -> None:
    """The group ``snapshots``: s_m(t) and the fields on t x s, a block of frames at a time."""
    g = out.file.create_group("snapshots")
    g.attrs["description"] = "the string at evenly spaced instants over [-T, T]"
    ts, ss = scale(g, "t", t), scale(g, "s", s)
    variable(g, "s_m", [ts], ps.splice_point(t))
    # chunk by frame (a plot reads one frame cheaply); gzip+shuffle saves ~20%
    opts: dict[str, Any] = {"chunks": (1, s.size), "compression": "gzip",
                            "compression_opts": 4, "shuffle": True}
    dsets = {n: variable(g, n, [ts, ss], **opts) for n in names}
    step = max(1, BLOCK_VALUES // max(1, s.size))
    for i in range(0, t.size, step):
        check_interrupted()  # one lost in h5py's callbacks stops here
        out.check()  # a full disk stops here, not after every frame
        block = ps.fields(s, t[i:i + step], names)
        for n in names:
            dsets[n][i:i + step] = block.values[n]


def _write_trajectory(f: Any, ps: Model, t: FloatArray) -> None:
    """The group ``splice``: the splice point's trajectory, densely sampled over [-T, T]."""
    g = f.create_group("splice")
    g.attrs["description"] = "the splice point's trajectory, densely sampled over [-T, T]"
    tt = trajectory_times(t, ps.half_window)
    if ps.singular_at_zero:
        tt = tt[tt != 0]
    sm, x, y = ps.splice_trajectory(tt)
    ts = scale(g, "t", tt)
    for n, v in (("s_m", sm), ("x", x), ("y", y)):
        ds = variable(g, n, [ts], v)
        if n != "s_m":
            ds.attrs["long_name"] = f"splice-point {INFO[n][0]}"
