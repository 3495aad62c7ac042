"""The true-error measures of the pseudosolution, defined once (docs/simulation.md, "The
measures"), the influence extents, and their uncertainty from refinement.

Each is declared in ``stringsplice.measure_table`` (name, unit, meanings, where it shows)
and computed here by the function registered under its name (``@computes("name")``, from
a :class:`Motion`); :func:`measures` runs them all, in the table's order.

From a motion's deviation d(t) = max_s |X - X_ps| / L on frames t and the free end's
positions X(0, t), X_ps(0, t) on the same frames:

* ``deviation_at_zero`` = d at the frame t = 0 (|t| <= ZERO_TOL T), when the splice point
  reaches the free end; NaN if no frame is there;
* ``max_deviation`` = max_t d; ``final_deviation`` = d at the last frame;
* ``free_end_acceleration_error``, the analogue of E (eq. properr, a ratio of the end
  piece's accelerations that the self-similar pseudosolution holds constant in time): the
  median over the frames t_c <= t_i < 0 of e_i = |D2 X - D2 X_ps| / |D2 X_ps|, D2 the
  three-point second difference in t on the frames (``compare.second_difference``; stencils
  that straddle t = 0 left out, ``compare.acceleration_frames``): the free end's acceleration
  averaged over the frames t_(i-1) .. t_(i+1), for the chain as for anyone's data (module
  ``compare``). Not the chain's instantaneous T_0 e_0 / m_0: that carries a ringing of the
  corner at the grid's scale, which the time step sets (Courant number 0.5 against 0.25
  moves its median by 10% at kink 0.3, N = 400) and which does not fade as N grows (its
  median drifts by 0.01 per doubling up to N = 3200); its average over a frame interval,
  long against a link's crossing time, converges (docs/simulation.md, "The measures").
  Before t_c the free end still feels the start: the projection at t0 is an impulse
  concentrated at the splice point s_m(t0) (the velocity jump), which the inextensible
  string's tension carries to the free end at once (in the straight end piece the tension
  is linear in s, so an excess at s_m sets the free end's acceleration). It stops being
  concentrated once the waves it launches, at the chain's wave speed sqrt(sigma / mu), have
  crossed the bulk to the towed end:

      t_c = t0 + int_{s_m(t0)}^{L} sqrt(mu / sigma_b(s)) ds,

  sigma_b the bulk's stress (:func:`transient_end`), t0 the run's start (not its first
  recorded frame). After t = 0 the free end has whipped round (the crack,
  docs/simulation.md) and the end piece is another one: not counted.

The influence extents (EXTENTS; module ``localization``): at each frame the largest s where
|X - X_ps|(s, t) exceeds 10% (1%) of its maximum over s, between the nodes, at t = 0
(``extent_10_at_zero``, ``extent_1_at_zero``) and their median over the frames t0 < t < 0
(``extent_10_median``, ``extent_1_median``).

:func:`refined` turns the values of runs at N, 2N (, 4N, ...) links into the finest values
with ``<name>_uncertainty``, the bar of that value, ``<name>_converged`` and
``<name>_convergence`` (module ``gci``: Roache's grid-convergence index), and with three
levels the observed order ``<name>_order`` and the Richardson estimate ``<name>_richardson``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .compare import acceleration_frames, second_difference
from .gci import convergence
from .localization import distance_map, influence_extent
from .measure_table import BY_NAME, EXTENTS, MEASURES, REFINED, TABLE
from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

#: The fractions of the extents, by name.
EXTENT_FRACTIONS = {"extent_10": 0.1, "extent_1": 0.01}
#: A frame within this fraction of T of t = 0 is the t = 0 frame (given frames may round).
ZERO_TOL = 1e-9
#: Gauss-Legendre points for the bulk crossing time (the bulk's stress is smooth there).
_ORDER = 32


def bulk_crossing_time(model: Pseudosolution, t: float, s_from: float) -> float:
    """int_{s_from}^{L} sqrt(mu / sigma_b(s, t)) ds: a wave's time across the bulk from
    s_from to the towed end (the bulk's stress sigma_b, positive there)."""
    L, mu = model.params.length, model.params.mu
    if s_from >= L:
        return 0.0
    u, w = np.polynomial.legendre.leggauss(_ORDER)
    s = s_from + (L - s_from) * 0.5 * (u + 1.0)
    sig = model.evaluate(s, t, ("sigma",), piece="bulk")["sigma"]
    return float(0.5 * (L - s_from) * np.sum(w * np.sqrt(mu / sig)))


def transient_end(model: Pseudosolution, t0: float) -> float:
    """t_c: when the start's impulse at s_m(t0) has crossed the bulk (module docstring)."""
    return float(t0) + bulk_crossing_time(model, float(t0), float(model.splice_point(t0)))


@dataclass(frozen=True)
class Measures:
    """The measures of one motion (module docstring), each by name in the order of
    ``measure_table.TABLE`` (``values()``; also as attributes: ``m.max_deviation``).
    ``transient_end`` is t_c and ``acceleration_frames`` how many frames the acceleration
    error's median took; the extents are NaN where no distance map was given."""

    by_name: tuple[tuple[str, float], ...]
    transient_end: float
    acceleration_frames: int

    def values(self) -> dict[str, float]:
        """The measures and the extents by name (REFINED)."""
        return dict(self.by_name)

    def __getattr__(self, name: str) -> float:
        for key, value in self.__dict__.get("by_name", ()):
            if key == name:
                return value
        raise AttributeError(f"{type(self).__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class Motion:
    """What a measure is computed from: the deviation d(t) on frames t, the free end's
    acceleration error on its frames, the run's start t0, and (for the extents) the
    distance map |X - X_ps|(s, t) at arc lengths s."""

    model: Pseudosolution
    t: FloatArray
    deviation: FloatArray
    acceleration_t: FloatArray
    acceleration_error: FloatArray
    t0: float
    distance: FloatArray | None = None
    s: FloatArray | None = None
    _extents: dict[float, FloatArray] = field(default_factory=dict, repr=False,
                                              compare=False)

    @cached_property
    def zero(self) -> Any:
        """The index of the frame at t = 0 (empty if none)."""
        return np.nonzero(np.abs(self.t) <= ZERO_TOL * float(self.model.half_window))[0]

    @cached_property
    def transient_end(self) -> float:
        return transient_end(self.model, self.t0)

    @cached_property
    def kept(self) -> Any:
        """The acceleration frames of the median: t_c <= t < 0, finite."""
        T = float(self.model.half_window)
        return ((self.acceleration_t >= self.transient_end)
                & (self.acceleration_t < -ZERO_TOL * T) & np.isfinite(self.acceleration_error))

    def extent(self, fraction: float) -> FloatArray | None:
        """The influence extent at each frame (``localization.influence_extent``)."""
        if self.distance is None or self.s is None:
            return None
        if fraction not in self._extents:
            self._extents[fraction] = influence_extent(self.distance, self.s, fraction,
                                                       between_nodes=True)
        return self._extents[fraction]


#: Each measure's function by name (``computes``).
COMPUTE: dict[str, Callable[[Motion], float]] = {}


def computes(name: str) -> Callable[[Callable[[Motion], float]], Callable[[Motion], float]]:
    """Register the function that computes measure ``name`` (declared in
    ``measure_table``) from a :class:`Motion`."""
    if name not in BY_NAME:
        raise KeyError(f"{name!r} is not declared in stringsplice.measure_table")

    def register(f: Callable[[Motion], float]) -> Callable[[Motion], float]:
        COMPUTE[name] = f
        return f

    return register


@computes("deviation_at_zero")
def deviation_at_zero(m: Motion) -> float:
    """d at the frame t = 0 (NaN if no frame is there)."""
    return float(m.deviation[m.zero[0]]) if m.zero.size else math.nan


@computes("max_deviation")
def max_deviation(m: Motion) -> float:
    return float(np.max(m.deviation))


@computes("final_deviation")
def final_deviation(m: Motion) -> float:
    return float(m.deviation[-1])


@computes("free_end_acceleration_error")
def median_acceleration_error(m: Motion) -> float:
    """The median of e_i over the frames t_c <= t_i < 0 (module docstring)."""
    keep = m.kept
    return float(np.median(m.acceleration_error[keep])) if keep.any() else math.nan


def _extent_at_zero(fraction: float) -> Callable[[Motion], float]:
    def at_zero(m: Motion) -> float:
        e = m.extent(fraction)
        return float(e[m.zero[0]]) if e is not None and m.zero.size else math.nan

    return at_zero


def _extent_median(fraction: float) -> Callable[[Motion], float]:
    def median(m: Motion) -> float:
        e = m.extent(fraction)
        if e is None:
            return math.nan
        T = float(m.model.half_window)
        ok = (m.t > m.t0) & (m.t < -ZERO_TOL * T) & np.isfinite(e)
        return float(np.median(e[ok])) if ok.any() else math.nan

    return median


for _key, _fraction in EXTENT_FRACTIONS.items():
    computes(f"{_key}_at_zero")(_extent_at_zero(_fraction))
    computes(f"{_key}_median")(_extent_median(_fraction))


def free_end_acceleration_error(t: FloatArray, free_end: FloatArray,
                                pseudo_free_end: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(t_i, e_i) at the frames whose three-point stencil does not straddle t = 0: e_i =
    |D2 X - D2 X_ps| / |D2 X_ps| of the free end's positions (nt, 2) on frames t (nt,)
    (module docstring; inf where D2 X_ps = 0 and the chain's is not, 0 where both are)."""
    t = np.asarray(t, dtype=np.float64)
    if t.size < 3:
        return np.empty(0), np.empty(0)
    keep = acceleration_frames(t) - 1
    a = second_difference(t, np.asarray(free_end, dtype=np.float64))[keep]
    ap = second_difference(t, np.asarray(pseudo_free_end, dtype=np.float64))[keep]
    norm, diff = np.hypot(ap[:, 0], ap[:, 1]), np.hypot(*(a - ap).T)
    err = np.full(norm.shape, np.inf)
    np.divide(diff, norm, out=err, where=norm > 0)
    err[(norm == 0) & (diff == 0)] = 0.0
    return t[keep + 1], err


def measures(model: Pseudosolution, t: FloatArray, deviation: FloatArray,
             acceleration_t: FloatArray, acceleration_error: FloatArray, *,
             t0: float | None = None, distance: FloatArray | None = None,
             s: FloatArray | None = None) -> Measures:
    """Every declared measure (``measure_table.TABLE``, each by its registered function)
    from the deviation on frames t (nt,) and the acceleration error on the frames
    acceleration_t (m,) (module docstring) of a run that started at ``t0`` (default
    t[0]); the extents from ``distance`` (nt, ns) at arc lengths ``s``, if given."""
    t = np.asarray(t, dtype=np.float64)
    m = Motion(model, t, np.asarray(deviation, dtype=np.float64),
               np.asarray(acceleration_t, dtype=np.float64),
               np.asarray(acceleration_error, dtype=np.float64),
               float(t[0]) if t0 is None else float(t0), distance, s)
    return Measures(tuple((d.name, COMPUTE[d.name](m)) for d in TABLE), m.transient_end,
                    int(np.count_nonzero(m.kept)))


def of_simulation(model: Pseudosolution, sim: object) -> Measures:
    """The measures and extents of a ``simulate.Simulation`` (its chain against ``model``),
    t_c from the run's start ``sim.t0``."""
    t = sim.t  # type: ignore[attr-defined]
    at, err = free_end_acceleration_error(t, sim.free_end,  # type: ignore[attr-defined]
                                          sim.pseudo_free_end)  # type: ignore[attr-defined]
    return measures(model, t, sim.deviation, at, err,  # type: ignore[attr-defined]
                    t0=float(sim.t0),  # type: ignore[attr-defined]
                    distance=distance_map(sim), s=sim.run.chain.s)  # type: ignore[attr-defined]


#: Compression in one of the free end's first TIP_LINKS links, or within TIP_REACH L of it,
#: is the chain's tip at the crack (docs/simulation.md, "Compression"): at kinks 0 and 4/9,
#: uniform N = 200 to 1600 and graded 0.5 N = 100 to 800, the least tension sat there, at
#: s <= 0.0075 L, from -0.002 to -0.59 and at times from 0.06 to 0.6, converging in neither.
TIP_LINKS = 4
TIP_REACH = 0.01


def compression_at_tip(run: object) -> bool:
    """True if a ``chain.ChainRun``'s least tension is at the free end's links (TIP_LINKS,
    TIP_REACH): the chain's discretization of the crack, not a property of the string."""
    chain = run.chain  # type: ignore[attr-defined]
    s = float(run.min_tension_s)  # type: ignore[attr-defined]
    k = int(np.argmin(np.abs(chain.s_link - s)))
    return k < TIP_LINKS or s <= TIP_REACH * chain.length


def refined(levels: Sequence[Mapping[str, float]], names: Sequence[str] = REFINED
            ) -> dict[str, Any]:
    """Each of ``names`` from ``levels`` (dicts of values at N, 2N, ...) at the finest
    level with ``<name>_uncertainty`` (NaN when not converged), ``<name>_converged``,
    ``<name>_convergence``, and with three levels ``<name>_order`` and
    ``<name>_richardson`` (module ``gci``)."""
    out: dict[str, Any] = {}
    for n in names:
        c = convergence([lv[n] for lv in levels])
        out[n] = c.value
        out[f"{n}_uncertainty"] = c.uncertainty
        out[f"{n}_converged"] = c.converged
        out[f"{n}_convergence"] = c.reason
        if len(levels) >= 3:
            out[f"{n}_order"] = c.order
            out[f"{n}_richardson"] = c.richardson
    return out


__all__ = ["COMPUTE", "EXTENTS", "EXTENT_FRACTIONS", "MEASURES", "REFINED", "TIP_LINKS",
           "TIP_REACH", "ZERO_TOL", "Measures", "Motion", "bulk_crossing_time",
           "compression_at_tip", "computes", "free_end_acceleration_error", "measures",
           "of_simulation", "refined", "transient_end"]
