"""The true-error measures of the pseudosolution, defined once (docs/simulation.md, "The
measures"), and their uncertainty from refinement.

From a motion's deviation d(t) = max_s |X - X_ps| / L on frames t and the free end's relative
acceleration error e(t) = |a - a_ps| / |a_ps| at s = 0 (NaN where not compared):

* ``deviation_at_zero`` = d at the frame t = 0 (|t| <= ZERO_TOL T), when the splice point
  reaches the free end; NaN if no frame is there;
* ``max_deviation`` = max_t d; ``final_deviation`` = d at the last frame;
* ``free_end_acceleration_error``, the analogue of E (eq. properr, a ratio of the end
  piece's accelerations that the self-similar pseudosolution holds constant in time): the
  median of e over the frames t_c <= t < 0. Before t_c the free end still feels the start:
  the projection at t0 is an impulse concentrated at the splice point s_m(t0) (the velocity
  jump), which the inextensible string's tension carries to the free end at once (in the
  straight end piece the tension is linear in s, so an excess at s_m sets the free end's
  acceleration). It stops being concentrated once the waves it launches, at the chain's
  wave speed sqrt(sigma / mu), have crossed the bulk to the towed end:

      t_c = t0 + int_{s_m(t0)}^{L} sqrt(mu / sigma_b(s)) ds,

  sigma_b the bulk's stress (:func:`transient_end`). After t = 0 the free end has whipped
  round (the crack, docs/simulation.md) and the end piece is another one: not counted.

:func:`refined` turns the measures of runs at N, 2N (, 4N) links into the finest values with
``<measure>_uncertainty`` = |v_2N - v_N| (of the two finest), and, with three levels, the
observed order p = log2(|v_2N - v_N| / |v_4N - v_2N|) and the Richardson estimate
v_4N + (v_4N - v_2N) / (2^p - 1) where the order is sane (ORDER_RANGE).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

#: The measures, in order: their names are the same in simulate, compare, sweep --simulate.
MEASURES = ("deviation_at_zero", "max_deviation", "final_deviation",
            "free_end_acceleration_error")
#: A frame within this fraction of T of t = 0 is the t = 0 frame (given frames may round).
ZERO_TOL = 1e-9
#: Observed orders outside this range are not used for a Richardson estimate.
ORDER_RANGE = (0.25, 4.0)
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
    """The measures of one motion (module docstring). ``transient_end`` is t_c and
    ``acceleration_frames`` how many frames the acceleration error's median took."""

    deviation_at_zero: float
    max_deviation: float
    final_deviation: float
    free_end_acceleration_error: float
    transient_end: float
    acceleration_frames: int

    def values(self) -> dict[str, float]:
        """The measures by name (MEASURES)."""
        return {n: float(getattr(self, n)) for n in MEASURES}


def measures(model: Pseudosolution, t: FloatArray, deviation: FloatArray,
             acceleration_t: FloatArray, acceleration_error: FloatArray) -> Measures:
    """The measures from the deviation on frames t (nt,) and the acceleration error on
    the frames acceleration_t (m,) (module docstring)."""
    t = np.asarray(t, dtype=np.float64)
    dev = np.asarray(deviation, dtype=np.float64)
    at = np.asarray(acceleration_t, dtype=np.float64)
    err = np.asarray(acceleration_error, dtype=np.float64)
    T = float(model.half_window)
    zero = np.nonzero(np.abs(t) <= ZERO_TOL * T)[0]
    tc = transient_end(model, float(t[0]))
    keep = (at >= tc) & (at < -ZERO_TOL * T) & np.isfinite(err)
    return Measures(
        deviation_at_zero=float(dev[zero[0]]) if zero.size else math.nan,
        max_deviation=float(np.max(dev)), final_deviation=float(dev[-1]),
        free_end_acceleration_error=float(np.median(err[keep])) if keep.any() else math.nan,
        transient_end=tc, acceleration_frames=int(np.count_nonzero(keep)))


def of_simulation(model: Pseudosolution, sim: object) -> Measures:
    """The measures of a ``simulate.Simulation`` (its chain against ``model``)."""
    t = sim.t  # type: ignore[attr-defined]
    return measures(model, t, sim.deviation, t,  # type: ignore[attr-defined]
                    sim.free_end_acceleration_error)  # type: ignore[attr-defined]


def of_comparison(model: Pseudosolution, cmp: object) -> Measures:
    """The measures of a ``compare.Comparison`` (anyone's motion against ``model``; its
    acceleration error is from second differences in t)."""
    return measures(model, cmp.t, cmp.deviation,  # type: ignore[attr-defined]
                    cmp.acceleration_t, cmp.free_end_acceleration_error)  # type: ignore[attr-defined]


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


@dataclass(frozen=True)
class Refined:
    """One measure refined: ``value`` at the finest level, ``uncertainty`` |v_2N - v_N| of
    the two finest, with three levels or more ``order`` and ``richardson`` (NaN where the
    order is not in ORDER_RANGE), ``levels`` the values from the coarsest."""

    value: float
    uncertainty: float
    order: float
    richardson: float
    levels: tuple[float, ...]


def refine_values(levels: Sequence[float]) -> Refined:
    """Refined of one measure's values at N, 2N, 4N, ... (at least two)."""
    v = [float(x) for x in levels]
    if len(v) < 2:
        raise ValueError("refinement needs at least two levels")
    unc = abs(v[-1] - v[-2])
    order = rich = math.nan
    if len(v) >= 3:
        d1, d2 = abs(v[-2] - v[-3]), abs(v[-1] - v[-2])
        if d1 > 0 and d2 > 0 and math.isfinite(d1 / d2):
            order = math.log2(d1 / d2)
        if ORDER_RANGE[0] <= order <= ORDER_RANGE[1] and \
                (v[-1] - v[-2]) * (v[-2] - v[-3]) > 0:  # monotone: the order is asymptotic
            rich = v[-1] + (v[-1] - v[-2]) / (2.0**order - 1.0)
    return Refined(v[-1], unc, order, rich, tuple(v))


def refined(levels: Sequence[Mapping[str, float]], names: Sequence[str] = MEASURES
            ) -> dict[str, float]:
    """Each measure of ``levels`` (dicts of values at N, 2N, ...) at the finest level, with
    ``<name>_uncertainty``, and with three levels ``<name>_order`` and
    ``<name>_richardson`` (module docstring)."""
    out: dict[str, float] = {}
    for n in names:
        r = refine_values([lv[n] for lv in levels])
        out[n] = r.value
        out[f"{n}_uncertainty"] = r.uncertainty
        if len(levels) >= 3:
            out[f"{n}_order"] = r.order
            out[f"{n}_richardson"] = r.richardson
    return out


__all__ = ["MEASURES", "ORDER_RANGE", "TIP_LINKS", "TIP_REACH", "ZERO_TOL", "Measures",
           "Refined", "bulk_crossing_time", "compression_at_tip", "measures", "of_comparison",
           "of_simulation", "refine_values", "refined", "transient_end"]
