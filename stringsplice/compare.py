"""Anyone's motion of the string, against the pseudosolution on the same (t, s) points.

A :class:`Motion` is positions X(s, t) on frames t (nt,) and arc lengths s (ns,), and
optionally the stress sigma on arc lengths ``s_sigma`` (the same as s unless given).
:func:`compare_motion` evaluates the pseudosolution there (``Model.fields``) and measures

* the deviation d(t) = max over s of |X - X_ps| / L, and at the free end s = 0;
* the free end's acceleration error |a - a_ps| / |a_ps|, the analogue of E (eq. properr),
  where a is the three-point second difference in t of X(0, t) and a_ps the same stencil
  applied to the pseudosolution's free end on the same frames: both sides carry the same
  discretization, so data that are the pseudosolution give 0 exactly. The data must hold
  the free end (s[0] = 0) and at least 3 frames; stencils that straddle t = 0, where the
  pseudosolution's end turns through 2 phi_e instantly (A(t) ~ |t|^(-2/3)), are left out;
* the tension error max_s |sigma - sigma_ps| / max_s sigma_ps, if sigma is given.

Pure numerics: no files (the readers are in ``stringsplice.io.external``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import DataError, plain
from .model import Model
from .params import real_array
from .pseudosolution import Pseudosolution
from .reprs import summary_repr

FloatArray = NDArray[np.float64]

#: The data's polygonal length sum |X_{j+1} - X_j| may fall short of s[-1] - s[0] by this
#: fraction of L (chords are shorter than arcs: a kink of 1.2 rad inside one of 50 segments
#: costs 0.4% of L) and may exceed it by the same: an inextensible string is never longer.
LENGTH_TOLERANCE = 0.02
#: s may overshoot [0, L] by this fraction of L (rounding in someone else's grid).
S_SLACK = 1e-9
#: Frames are "evenly spaced" (for --chain) if within this fraction of T of a linspace.
EVEN_FRAMES_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Motion:
    """A motion of the string: t (nt,), s (ns,), x and y (nt, ns); sigma (nt, n_sigma) on
    arc lengths s_sigma (n_sigma,), or None. ``source`` names where it came from."""

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    t: FloatArray
    s: FloatArray
    x: FloatArray
    y: FloatArray
    sigma: FloatArray | None = None
    s_sigma: FloatArray | None = None
    source: str = "data"

    def __post_init__(self) -> None:
        for name in ("t", "s", "x", "y", "sigma", "s_sigma"):  # real, as new arrays
            if getattr(self, name) is not None:
                object.__setattr__(self, name, real_array(name, getattr(self, name),
                                                          self.source, copy=False))
        check_motion(self)


def _axis(m: Motion, name: str, a: FloatArray) -> None:
    if a.ndim != 1 or a.size < 1:
        raise DataError(f"{m.source}: {name} must be a 1-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise DataError(f"{m.source}: {name} holds NaN or infinite values")
    if a.size > 1 and not np.all(np.diff(a) > 0):
        i = int(np.argmin(np.diff(a) > 0))
        raise DataError(f"{m.source}: {name} must increase strictly, but {name}[{i}] = "
                        f"{plain(a[i])} >= {name}[{i + 1}] = {plain(a[i + 1])}")


def check_motion(m: Motion) -> None:
    """Raise DataError for arrays that are not a motion: shapes, order, NaN."""
    _axis(m, "t", m.t)
    _axis(m, "s", m.s)
    fields = [("x", m.x, m.s), ("y", m.y, m.s)]
    if m.sigma is not None:
        s_sigma = m.s if m.s_sigma is None else m.s_sigma
        _axis(m, "s of sigma", s_sigma)
        fields.append(("sigma", m.sigma, s_sigma))
    elif m.s_sigma is not None:
        raise DataError(f"{m.source}: s_sigma given without sigma")
    for name, v, s in fields:
        want = (m.t.size, s.size)
        if v.shape != want:
            raise DataError(f"{m.source}: {name} has shape {v.shape}, but (len(t), len(s)) "
                            f"= {want}")
        if not np.all(np.isfinite(v)):
            i, j = (int(k[0]) for k in np.nonzero(~np.isfinite(v)))
            raise DataError(f"{m.source}: {name} is NaN or infinite at t = {plain(m.t[i])}, "
                            f"s = {plain(s[j])}")


def check_domain(m: Motion, model: Model, inextensible: bool = True) -> None:
    """Raise DataError unless every s is in [0, L] and t in (-T, T), and the data are a
    string of length L: they reach the towed end (s[-1] >= L - max(LENGTH_TOLERANCE L,
    the last spacing of s)), and (``inextensible``) at every frame the polygon through the
    points is as long as the arc s[0]..s[-1] it samples, to LENGTH_TOLERANCE L."""
    L, T = model.params.length, model.half_window
    for name, s in (("s", m.s), ("s of sigma", m.s_sigma)):
        if s is not None and (s[0] < -S_SLACK * L or s[-1] > L * (1 + S_SLACK)):
            raise DataError(f"{m.source}: {name} runs from {plain(s[0])} to {plain(s[-1])}, "
                            f"outside [0, L] = [0, {plain(L)}]: is --length right?")
    if m.t[0] <= -T or m.t[-1] >= T:
        raise DataError(f"{m.source}: t runs from {plain(m.t[0])} to {plain(m.t[-1])}, outside the "
                        f"pseudosolution's open window (-T, T) = ({-T:.6g}, {T:.6g})")
    gap = max(LENGTH_TOLERANCE * L, float(m.s[-1] - m.s[-2]) if m.s.size > 1 else 0.0)
    if m.s[-1] < L - gap:
        raise DataError(f"{m.source}: s ends at {plain(m.s[-1])}, short of the towed end s = L "
                        f"= {plain(L)}: the data are not a string of length L (is --length "
                        "right?)")
    if not inextensible:
        return
    err = length_error(m, L)
    i = int(np.argmax(np.abs(err)))
    if abs(err[i]) > LENGTH_TOLERANCE:
        got = float(np.sum(np.hypot(np.diff(m.x[i]), np.diff(m.y[i]))))
        raise DataError(
            f"{m.source}: at t = {plain(m.t[i])} the string from s = {plain(m.s[0])} to "
            f"{plain(m.s[-1])} "
            f"is {got:.6g} long, not {m.s[-1] - m.s[0]:.6g} (tolerance "
            f"{LENGTH_TOLERANCE:g} L): the data are not an inextensible string of length L")


def length_error(m: Motion, length: float) -> FloatArray:
    """(sum_j |X_{j+1} - X_j| - (s[-1] - s[0])) / L at each frame (nt,): how much longer
    (or, if negative, shorter) the polygon through the data is than the arc it spans."""
    chords = np.sum(np.hypot(np.diff(m.x, axis=1), np.diff(m.y, axis=1)), axis=1)
    return (chords - (m.s[-1] - m.s[0])) / length


def second_difference(t: FloatArray, x: FloatArray) -> FloatArray:
    """Three-point d^2x/dt^2 at t[1:-1] on any increasing t (exact for quadratics):
    2 [(x_{i+1} - x_i)/h_i - (x_i - x_{i-1})/h_{i-1}] / (h_{i-1} + h_i)."""
    h = np.diff(t)
    dx = np.diff(x, axis=0) / h.reshape((-1,) + (1,) * (x.ndim - 1))
    return 2.0 * np.diff(dx, axis=0) / (h[:-1] + h[1:]).reshape((-1,) + (1,) * (x.ndim - 1))


def acceleration_frames(t: FloatArray) -> NDArray[np.intp]:
    """Indices i of the frames where the free end's acceleration is compared: interior
    frames whose stencil t[i-1], t[i], t[i+1] does not straddle t = 0."""
    i = np.arange(1, t.size - 1)
    return i[~((t[i - 1] < 0) & (t[i + 1] > 0))]


@dataclass(frozen=True)
class Comparison:
    """A motion against the pseudosolution on its own points.

    Attributes
    ----------
    kink, E, length : the pseudosolution's kink (rad), relative error E (eq. properr), L.
    motion : the data compared.
    pseudo_x, pseudo_y : the pseudosolution at the data's points (nt, ns).
    deviation : max over s of |X - X_ps| / L at each frame (nt,).
    free_end_distance : |X(0, t) - X_ps(0, t)| (nt,), or None if s[0] != 0.
    acceleration_t : the frames where the free end's acceleration is compared (m,).
    free_end_acceleration, pseudo_free_end_acceleration : the second differences in t of
        X(0, t) and X_ps(0, t) there (m, 2); free_end_acceleration_error : |a - a_ps| /
        |a_ps| (m,). Empty (m = 0) unless the data hold s = 0 and 3 frames or more.
    pseudo_sigma : the pseudosolution's stress at the data's sigma points, or None.
    tension_error : max_s |sigma - sigma_ps| / max_s sigma_ps at each frame, or None.
    length_error : (polygon length - arc span) / L at each frame (nt,).
    towed_end : tracked data only (``tracked.compare_track``): each frame's last point (its
        largest projected s), its distance from the curve there / L (nt,); else None.
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    kink: float
    E: float
    length: float
    motion: Motion
    pseudo_x: FloatArray
    pseudo_y: FloatArray
    deviation: FloatArray
    free_end_distance: FloatArray | None
    acceleration_t: FloatArray
    free_end_acceleration: FloatArray
    pseudo_free_end_acceleration: FloatArray
    free_end_acceleration_error: FloatArray
    pseudo_sigma: FloatArray | None
    tension_error: FloatArray | None
    length_error: FloatArray
    towed_end: FloatArray | None = None

    @property
    def t(self) -> FloatArray:
        return self.motion.t

    @property
    def max_deviation(self) -> float:
        return float(np.max(self.deviation))

    @property
    def final_deviation(self) -> float:
        return float(self.deviation[-1])

    @property
    def max_free_end_distance(self) -> float | None:
        d = self.free_end_distance
        return None if d is None else float(np.max(d))

    @property
    def max_free_end_acceleration_error(self) -> float | None:
        e = self.free_end_acceleration_error
        return float(np.max(e)) if e.size else None

    @property
    def max_tension_error(self) -> float | None:
        e = self.tension_error
        return None if e is None else float(np.max(e))


def _free_end(m: Motion, px: FloatArray, py: FloatArray) -> tuple[FloatArray, ...]:
    """(acceleration_t, a, a_ps, |a - a_ps| / |a_ps|) at the free end (module docstring)."""
    if m.s[0] != 0 or m.t.size < 3:
        empty = np.empty((0, 2))
        return np.empty(0), empty, empty, np.empty(0)
    keep = acceleration_frames(m.t) - 1  # rows of the second differences
    a = second_difference(m.t, np.stack([m.x[:, 0], m.y[:, 0]], axis=-1))[keep]
    a_ps = second_difference(m.t, np.stack([px[:, 0], py[:, 0]], axis=-1))[keep]
    norm = np.hypot(a_ps[:, 0], a_ps[:, 1])
    err = np.full(norm.shape, np.inf)
    diff = np.hypot(a[:, 0] - a_ps[:, 0], a[:, 1] - a_ps[:, 1])
    np.divide(diff, norm, out=err, where=norm > 0)
    err[(norm == 0) & (diff == 0)] = 0.0
    return m.t[keep + 1], a, a_ps, err


def compare_motion(model: Pseudosolution, m: Motion, inextensible: bool = True
                   ) -> Comparison:
    """``m`` against ``model`` on m's points (module docstring). Raises DataError for data
    outside the model's domain (``check_domain``; without its polygon check unless
    ``inextensible``: tracked data, whose noise lengthens the polygon)."""
    check_domain(m, model, inextensible)
    L = model.params.length
    f = model.fields(m.s, m.t, ("x", "y"))
    px, py = f.values["x"], f.values["y"]
    deviation = np.max(np.hypot(m.x - px, m.y - py), axis=1) / L
    free = np.hypot(m.x[:, 0] - px[:, 0], m.y[:, 0] - py[:, 0]) if m.s[0] == 0 else None
    ta, a, a_ps, a_err = _free_end(m, px, py)
    sig = ten = None
    if m.sigma is not None:
        s_sigma = m.s if m.s_sigma is None else m.s_sigma
        sig = model.fields(s_sigma, m.t, ("sigma",)).values["sigma"]
        top = np.max(np.abs(sig), axis=1)
        ten = np.max(np.abs(m.sigma - sig), axis=1) / np.where(top > 0, top, 1.0)
    return Comparison(
        kink=float(model.splice.kink), E=float(model.splice.E),
        length=L, motion=m, pseudo_x=px, pseudo_y=py, deviation=deviation,
        free_end_distance=free, acceleration_t=ta, free_end_acceleration=a,
        pseudo_free_end_acceleration=a_ps, free_end_acceleration_error=a_err,
        pseudo_sigma=sig, tension_error=ten, length_error=length_error(m, L),
    )


def check_even_frames(t: FloatArray, half_window: float) -> None:
    """Raise DataError unless t is numpy.linspace(t[0], t[-1], len(t)) to
    EVEN_FRAMES_TOLERANCE T: the frames a chain simulation records."""
    if t.size < 2:
        raise DataError("a chain simulation needs at least 2 frames")
    off = float(np.max(np.abs(t - np.linspace(t[0], t[-1], t.size))))
    if off > EVEN_FRAMES_TOLERANCE * half_window:
        raise DataError(f"the chain is recorded on evenly spaced frames, and these are "
                        f"{off:.3g} away from that: resample the data or leave out --chain")


@dataclass(frozen=True)
class ChainComparison:
    """Our chain (N links, on the data's frames) beside the data and the pseudosolution.

    x, y : the chain interpolated linearly in s onto the data's s (nt, ns).
    deviation : the chain against the pseudosolution, max over the chain's nodes of
        |X_chain - X_ps| / L (nt,), as ``Simulation.deviation``.
    data_deviation : the data against the chain on the data's s, max_s |X - X_chain| / L.
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    n: int
    x: FloatArray
    y: FloatArray
    deviation: FloatArray
    data_deviation: FloatArray


def compare_chain(m: Motion, chain_s: FloatArray, chain_x: FloatArray, chain_y: FloatArray,
                  chain_deviation: FloatArray, length: float) -> ChainComparison:
    """The data against a chain run on the same frames (nodes ``chain_s``, positions
    (nt, N+1)), the chain interpolated linearly in s to the data's s (error O(h^2 kappa))."""
    if chain_x.shape[0] != m.t.size:
        raise DataError(f"the chain has {chain_x.shape[0]} frames, the data {m.t.size}")
    x = np.stack([np.interp(m.s, chain_s, row) for row in chain_x])
    y = np.stack([np.interp(m.s, chain_s, row) for row in chain_y])
    dev = np.max(np.hypot(m.x - x, m.y - y), axis=1) / length
    return ChainComparison(n=int(chain_s.size - 1), x=x, y=y,
                           deviation=np.asarray(chain_deviation, dtype=np.float64),
                           data_deviation=dev)
