"""The simulated window of a pseudosolution: where a chain run may start and end.

The pseudosolution exists for |t| <= T, T = sqrt(mu_tilde L^(3/2) / (c^2+1)); at
|t| = T the splice point reaches s = L and the whole string is the straight end piece. For
continuous tangents (c = 0) T is also the instant at which s = L is the bulk's critical point
s_c, where w = (mu_tilde L^(3/2) - t^2)^(1/2) = 0 and the towed end's angular velocity and
acceleration (both ~ 1/w) diverge. A simulation therefore needs -T < t0 < t1 < T. The default
is the same fraction of the window for every kink, (t0, t1) = (-f T, f T) with
f = 0.8^(3/4) = 0.846: the instants at which the splice point is at s_m = 0.8 L. There the
towed end's acceleration is at most 1/sqrt(1 - f^2) = 1.9 times its t = 0 value (c = 0; less
for c > 0, where w >= c |t| > 0), the run covers the splice point's trip to the free end and
back, and s_m(t0) is a node of every chain whose N is a multiple of 5, so that a kinked start
is projected onto the chain the same way for every such N (see ``Chain.project``: the link
that straddles a kink stretches at a rate set by where the kink falls inside it).
"""

from __future__ import annotations

import math

from .errors import DomainError, plain
from .pseudosolution import Pseudosolution

#: The default window starts and ends when the splice point is at s_m = 0.8 L ...
DEFAULT_START_SPLICE = 0.8
#: ... that is, (t0, t1) = (-f T, f T), f = 0.8^(3/4) (s_m = L |t/T|^(4/3), eq. sm).
DEFAULT_WINDOW_FRACTION = DEFAULT_START_SPLICE**0.75
__all__ = ["DEFAULT_START_SPLICE", "DEFAULT_WINDOW_FRACTION", "check_time", "check_window",
           "default_window"]


def default_window(model: Pseudosolution) -> tuple[float, float]:
    """(t0, t1) = (-f T, f T), f = 0.8^(3/4): s_m = 0.8 L at both ends (module docstring)."""
    T = model.half_window
    return -DEFAULT_WINDOW_FRACTION * T, DEFAULT_WINDOW_FRACTION * T


def check_time(model: Pseudosolution, name: str, value: float) -> float:
    """Return ``value`` as a float, or raise DomainError unless -T < value < T."""
    T = model.half_window
    v = float(value)
    if not math.isfinite(v):
        raise DomainError(f"{name} must be a finite number, got {v!r}")
    if abs(v) >= T:
        raise DomainError(
            f"{name} = {v!r} is outside the open window (-T, T) = ({-T:.6g}, {T:.6g}): "
            "at |t| >= T the splice point has reached the towed end s = L, where the "
            "towed end's motion is singular (kink 0) or no longer the bulk's"
        )
    return v


def check_window(model: Pseudosolution, t0: float, t1: float) -> tuple[float, float]:
    """Return (t0, t1) as floats, or raise DomainError unless -T < t0 < t1 < T."""
    t0, t1 = check_time(model, "t0", t0), check_time(model, "t1", t1)
    if t1 <= t0:
        raise DomainError(f"t1 must be later than t0, got t0 = {plain(t0)}, t1 = {plain(t1)}")
    return t0, t1
