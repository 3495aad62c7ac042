"""Error bars from grid refinement as verification practice gives them: Roache's
grid-convergence index (GCI; Roache, Verification and Validation in Computational Science
and Engineering, 1998; ASME V&V 20-2009, section 2-4), in the robust form of Oberkampf and
Roy (Verification and Validation in Scientific Computing, 2010, section 8.6.3), for one
quantity computed on chains of N, 2N, 4N links (refinement ratio 2).

From the values v1, v2, v3 (coarsest first) and their changes e21 = v2 - v1, e32 = v3 - v2,
the ratio R = e32 / e21 says how they converge:

* 0 < R < 1, **monotone**: the observed order p = log2(1 / R), and the bar of the reported
  value v3 (the finest level's) is

      U = Fs |e32| / (2^p' - 1),

  with Fs = SAFETY (1.25) and p' = p where p is within 10% of FORMAL_ORDER (SANE_ORDERS),
  else Fs = SAFETY_LOW (3) and p' = p clipped into [ORDER_FLOOR, FORMAL_ORDER]. The formal
  order is 1: the chain's positions converge at first order or slower where the data are
  not smooth (the kink, the free end), though a scheme of second order (docs/simulation.md,
  "What limits the order"). Below ORDER_FLOOR (0.5) the levels are **not converged**: the
  changes shrink so slowly that three levels say nothing of the limit (a bar would be more
  than 7 |e32| and rest on an order that the next level moves: successive triples of
  ``deviation_at_zero`` at kink 4/9, N = 50 ... 12800, show observed orders from 0.29 to
  1.73, studies/calibration.json).
* -1 < R < 0, **oscillatory** and shrinking: no order is observed; the bar is that of the
  formal order with SAFETY_LOW, taking the last change as at least half the one before
  (a first-order sequence's): U = SAFETY_LOW max(|e32|, |e21| / 2) / (2 - 1).
* R <= -1 (oscillating at least as much as before) or R >= 1 (diverging): **not converged**,
  no bar.
* e21 = e32 = 0: exact agreement, bar 0.

With two levels no order is observed: U = SAFETY_LOW |e21| / (2^FORMAL_ORDER - 1), which
covers any order down to 0.42. The constants were chosen on three kinks and base N = 50 to
200, and checked on three more kinks and N = 25, 400 (python -m studies.calibration,
docs/simulation.md, "Their uncertainty"). Every number here is a pure function of the
levels: no I/O, no simulation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

#: Roache's safety factor for three levels whose observed order is in SANE_ORDERS ...
SAFETY = 1.25
#: ... and for two levels, an oscillation, or an order outside that range.
SAFETY_LOW = 3.0
#: The order the bars assume where they cannot take the observed one (module docstring).
FORMAL_ORDER = 1.0
#: Observed orders for which SAFETY applies: within 10% of the formal order.
SANE_ORDERS = (0.9 * FORMAL_ORDER, 1.1 * FORMAL_ORDER)
#: Observed orders below this are not converged (module docstring).
ORDER_FLOOR = 0.5
#: The order assumed with two levels (none observed).
ASSUMED_ORDER = FORMAL_ORDER
#: The refinement ratio: each level has twice the links of the one before.
RATIO = 2.0


@dataclass(frozen=True)
class Convergence:
    """One quantity's refinement: ``value`` (the finest level's) with ``uncertainty``, its
    bar (NaN when not ``converged``), ``kind`` ("monotone", "oscillatory", "divergent",
    "exact", "two levels", "undefined"), the observed ``order`` (NaN unless three levels
    or more with nonzero changes), the safety factor used (NaN without a bar), the
    ``richardson`` estimate v3 + e32 / (2^p - 1) (monotone and converged only, else NaN),
    ``reason`` in words, and ``levels`` from the coarsest."""

    value: float
    uncertainty: float
    converged: bool
    kind: str
    order: float
    safety: float
    richardson: float
    reason: str
    levels: tuple[float, ...]

    def brief(self) -> str:
        """What a table shows after the value: "± 0.0008 (order 0.58)", or "not converged
        (order 0.21)"."""
        if not self.converged:
            return "not converged (" + self.reason.removeprefix("not converged (")
        if self.kind in ("monotone", "oscillatory") and math.isfinite(self.order):
            return f"± {self.uncertainty:.2g} (order {self.order:.2f})"
        return f"± {self.uncertainty:.2g}"


def observed_order(levels: Sequence[float]) -> float:
    """log2(|e21| / |e32|) of the last three levels (NaN if a change is 0 or not finite)."""
    v1, v2, v3 = (float(x) for x in levels[-3:])
    d1, d2 = abs(v2 - v1), abs(v3 - v2)
    if not (d1 > 0 and d2 > 0 and math.isfinite(d1) and math.isfinite(d2)):
        return math.nan
    return math.log(d1 / d2) / math.log(RATIO)


def convergence(levels: Sequence[float]) -> Convergence:
    """The bar of the finest of ``levels`` (values at N, 2N, 4N, ...; at least two; the
    last three decide): module docstring."""
    v = tuple(float(x) for x in levels)
    if len(v) < 2:
        raise ValueError("refinement needs at least two levels")
    if not all(math.isfinite(x) for x in v):
        return _not(v, "undefined", math.nan, "not converged (not a number at every level)")
    if len(v) == 2:
        u = SAFETY_LOW * abs(v[1] - v[0]) / (RATIO**ASSUMED_ORDER - 1.0)
        return Convergence(v[-1], u, True, "two levels", math.nan, SAFETY_LOW, math.nan,
                           f"two levels: order {ASSUMED_ORDER:g} assumed, safety factor "
                           f"{SAFETY_LOW:g}", v)
    e21, e32 = v[-2] - v[-3], v[-1] - v[-2]
    if e21 == 0.0 and e32 == 0.0:
        return Convergence(v[-1], 0.0, True, "exact", math.nan, math.nan, v[-1],
                           "exact: the last three levels agree", v)
    if e21 == 0.0 or abs(e32) >= abs(e21):
        grew = math.inf if e21 == 0.0 else abs(e32 / e21)
        kind = "divergent" if e21 * e32 >= 0 else "oscillatory"
        what = "diverging" if kind == "divergent" else "oscillating"
        return _not(v, kind, observed_order(v),
                    f"not converged ({what}: the change grew {grew:.3g}-fold)")
    if e21 * e32 < 0:
        last = max(abs(e32), abs(e21) / RATIO**FORMAL_ORDER)
        u = SAFETY_LOW * last / (RATIO**FORMAL_ORDER - 1.0)
        return Convergence(v[-1], u, True, "oscillatory", observed_order(v), SAFETY_LOW,
                           math.nan, f"oscillatory, the change shrinking {abs(e21 / e32):.3g}"
                           f"-fold: order {FORMAL_ORDER:g} assumed, safety factor "
                           f"{SAFETY_LOW:g}", v)
    return _monotone(v, e21, e32)


def _monotone(v: tuple[float, ...], e21: float, e32: float) -> Convergence:
    """0 <= R < 1: the GCI with the observed order p (module docstring). The last change
    exactly 0 (R = 0, p infinite) is taken as e21 / 2^p' at the order used, not as a bar
    of 0: two levels that agree by chance do not make an exact answer."""
    p = observed_order(v) if e32 != 0.0 else math.inf
    if p < ORDER_FLOOR:
        return _not(v, "monotone", p, f"not converged (order {p:.2f})")
    lo, hi = SANE_ORDERS
    fs, used = ((SAFETY, p) if lo <= p <= hi else
                (SAFETY_LOW, min(max(p, ORDER_FLOOR), FORMAL_ORDER)))
    last = abs(e32) if e32 != 0.0 else abs(e21) / RATIO**used
    u = fs * last / (RATIO**used - 1.0)
    rich = v[-1] + e32 / (RATIO**p - 1.0) if math.isfinite(p) else v[-1]
    shown = "inf" if math.isinf(p) else f"{p:.2f}"
    note = "" if used == p else f" ({shown} clipped to {used:g})"
    return Convergence(v[-1], u, True, "monotone", p, fs, rich,
                       f"monotone, order {shown}{note}, safety factor {fs:g}", v)


def _not(v: tuple[float, ...], kind: str, p: float, reason: str) -> Convergence:
    return Convergence(v[-1], math.nan, False, kind, p, math.nan, math.nan, reason, v)


__all__ = ["ASSUMED_ORDER", "FORMAL_ORDER", "ORDER_FLOOR", "RATIO", "SAFETY", "SAFETY_LOW",
           "SANE_ORDERS",
           "Convergence", "convergence", "observed_order"]
