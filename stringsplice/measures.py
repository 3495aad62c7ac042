"""The true-error measures of the pseudosolution, defined once (docs/simulation.md, "The
measures"), the influence extents, and their uncertainty from refinement.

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .compare import acceleration_frames, second_difference
from .gci import convergence
from .localization import distance_map, influence_extent
from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

#: The measures, in order: their names are the same in simulate, compare, sweep --simulate.
MEASURES = ("deviation_at_zero", "max_deviation", "final_deviation",
            "free_end_acceleration_error")
#: The influence extents, in order (module docstring).
EXTENTS = ("extent_10_at_zero", "extent_1_at_zero", "extent_10_median", "extent_1_median")
#: Everything refinement gives a bar: the measures, then the extents.
REFINED = (*MEASURES, *EXTENTS)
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
    """The measures of one motion (module docstring). ``transient_end`` is t_c and
    ``acceleration_frames`` how many frames the acceleration error's median took; the
    extents are NaN where no distance map was given."""

    deviation_at_zero: float
    max_deviation: float
    final_deviation: float
    free_end_acceleration_error: float
    transient_end: float
    acceleration_frames: int
    extent_10_at_zero: float = math.nan
    extent_1_at_zero: float = math.nan
    extent_10_median: float = math.nan
    extent_1_median: float = math.nan

    def values(self) -> dict[str, float]:
        """The measures and the extents by name (REFINED)."""
        return {n: float(getattr(self, n)) for n in REFINED}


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


def extents(model: Pseudosolution, t: FloatArray, distance: FloatArray, s: FloatArray,
            t0: float) -> dict[str, float]:
    """The influence extents (EXTENTS) of |X - X_ps| (nt, ns) at arc lengths s (ns,) on
    frames t (nt,) of a run that started at t0 (module docstring)."""
    T = float(model.half_window)
    zero = np.nonzero(np.abs(t) <= ZERO_TOL * T)[0]
    before = (t > t0) & (t < -ZERO_TOL * T)
    out: dict[str, float] = {}
    for name, f in EXTENT_FRACTIONS.items():
        e = influence_extent(distance, s, f, between_nodes=True)
        out[f"{name}_at_zero"] = float(e[zero[0]]) if zero.size else math.nan
        ok = before & np.isfinite(e)
        out[f"{name}_median"] = float(np.median(e[ok])) if ok.any() else math.nan
    return out


def measures(model: Pseudosolution, t: FloatArray, deviation: FloatArray,
             acceleration_t: FloatArray, acceleration_error: FloatArray, *,
             t0: float | None = None, extent: Mapping[str, float] | None = None) -> Measures:
    """The measures from the deviation on frames t (nt,) and the acceleration error on
    the frames acceleration_t (m,) (module docstring) of a run that started at ``t0``
    (default t[0]); ``extent``: the extents (:func:`extents`), if known."""
    t = np.asarray(t, dtype=np.float64)
    dev = np.asarray(deviation, dtype=np.float64)
    at = np.asarray(acceleration_t, dtype=np.float64)
    err = np.asarray(acceleration_error, dtype=np.float64)
    T = float(model.half_window)
    zero = np.nonzero(np.abs(t) <= ZERO_TOL * T)[0]
    tc = transient_end(model, float(t[0]) if t0 is None else float(t0))
    keep = (at >= tc) & (at < -ZERO_TOL * T) & np.isfinite(err)
    return Measures(
        deviation_at_zero=float(dev[zero[0]]) if zero.size else math.nan,
        max_deviation=float(np.max(dev)), final_deviation=float(dev[-1]),
        free_end_acceleration_error=float(np.median(err[keep])) if keep.any() else math.nan,
        transient_end=tc, acceleration_frames=int(np.count_nonzero(keep)),
        **dict(extent or {}))


def of_simulation(model: Pseudosolution, sim: object) -> Measures:
    """The measures and extents of a ``simulate.Simulation`` (its chain against ``model``),
    t_c from the run's start ``sim.t0``."""
    t = sim.t  # type: ignore[attr-defined]
    at, err = free_end_acceleration_error(t, sim.free_end,  # type: ignore[attr-defined]
                                          sim.pseudo_free_end)  # type: ignore[attr-defined]
    t0 = float(sim.t0)  # type: ignore[attr-defined]
    ext = extents(model, t, distance_map(sim), sim.run.chain.s, t0)  # type: ignore[attr-defined]
    return measures(model, t, sim.deviation, at, err, t0=t0,  # type: ignore[attr-defined]
                    extent=ext)


def of_comparison(model: Pseudosolution, cmp: object) -> Measures:
    """The measures of a ``compare.Comparison`` (anyone's motion against ``model``; its
    acceleration error is from second differences in t, as the chain's)."""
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


__all__ = ["EXTENTS", "EXTENT_FRACTIONS", "MEASURES", "REFINED", "TIP_LINKS", "TIP_REACH",
           "ZERO_TOL", "Measures", "bulk_crossing_time", "compression_at_tip", "extents",
           "free_end_acceleration_error", "measures", "of_comparison", "of_simulation",
           "refined", "transient_end"]
