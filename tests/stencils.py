"""What a 4th-order central difference can reach: its truncation plus its rounding.

The finite-difference checks (tests/test_engine_fields.py, test_engine_straight.py) compare
a stencil's value with an exact field, so their tolerance must be the stencil's own error at
the step used, not a number one machine happened to pass: numpy's transcendental functions
round differently on other CPUs (docs/testing.md, "Another CPU"), and the
stencils divide that rounding by h or h^2.

* Rounding. Values each wrong by at most delta give at most (sum |w_i|) delta / (12 h) for
  the first derivative (-1, 8, -8, 1)/(12 h), and 64 delta / (12 h^2) for the second
  (-1, 16, -30, 16, -1)/(12 h^2).
* Truncation. A field analytic within a distance d of the point (the nearest singularity:
  here the instant the splice point passes s, or s = s_m) has |f^(n)| <= M n!/d^n (Cauchy);
  at h = step * d the leading error terms, h^4 f^(5)/30 and h^4 f^(6)/90, are then at most
  4 step^4 and 8 step^4 times the derivative's own scale M/d and M/d^2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

EPS = float(np.finfo(np.float64).eps)
#: Each field value is taken to be wrong by at most this many ulps of its scale: the bulk's
#: rounding, amplified by its condition (see ``bulk_position_rounding``), measured at most
#: 0.4 of that on AVX-512, AVX2 and SSE4 paths (x86-64), so 4 leaves a margin of 10.
ULPS = 4.0


def first_difference_rounding(delta: ArrayLike, h: ArrayLike) -> NDArray[np.float64]:
    """The rounding of (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / (12 h), values wrong by delta."""
    return np.asarray(18.0 / 12.0 * np.asarray(delta) / np.asarray(h), dtype=np.float64)


def second_difference_rounding(delta: ArrayLike, h: ArrayLike) -> NDArray[np.float64]:
    """The rounding of (-f(-2h) + 16 f(-h) - 30 f(0) + 16 f(h) - f(2h)) / (12 h^2)."""
    return np.asarray(64.0 / 12.0 * np.asarray(delta) / np.asarray(h) ** 2, dtype=np.float64)


def truncation(step: float) -> float:
    """The relative truncation of either stencil at h = step * d (module docstring)."""
    return 8.0 * step**4


def bulk_angle_rounding(s: ArrayLike, t: ArrayLike, mu_tilde: float) -> NDArray[np.float64]:
    """The error of phi^b = -(2/3) atan2(t, w), in units of eps: through w = sqrt((r - |t|)
    (r + |t|)), r = sqrt(mu_tilde) s^(3/4), whose relative error is r (r + |t|) / (2 w^2)
    eps and which enters with d phi / d w = (2/3) t / r^2: |t| (r + |t|) / (3 w r)."""
    s, at = np.asarray(s, dtype=np.float64), np.abs(np.asarray(t, dtype=np.float64))
    r = np.sqrt(mu_tilde) * s**0.75
    w = np.sqrt((r - at) * (r + at))
    return np.asarray(at * (r + at) / (3.0 * w * r), dtype=np.float64)


def bulk_position_rounding(s: ArrayLike, t: ArrayLike, mu_tilde: float) -> NDArray[np.float64]:
    """The rounding of X^b(s, t) = s (2 cos phi - cos 2phi, 2 sin phi + sin 2phi), in units
    of eps: 3 s directly (|X^b| <= 3 s), plus |dX^b/dphi| <= 4 s times the angle's error."""
    s = np.asarray(s, dtype=np.float64)
    return np.asarray(s * (3.0 + 4.0 * bulk_angle_rounding(s, t, mu_tilde)), dtype=np.float64)


def string_residual_error(model, s, t, piece: str, step: float) -> NDArray[np.float64]:
    """What ``residuals.string_residual(model, s, t, piece, step).relative`` can be off by on
    a piece whose fields are well conditioned (a straight piece): truncation, plus the
    rounding of its positions (ULPS ulps of |X| + s) through the second difference in t and
    of sigma through the first difference in s, relative to the stress force. The steps are
    the residual's own (its docstring): step times the distance to the splice (and s = 0),
    and to the instant the splice passes s or the window's edge."""
    from stringsplice import residuals

    s, t = np.broadcast_arrays(np.asarray(s, np.float64), np.asarray(t, np.float64))
    sm = model.splice_point(t)
    hs = step * (s - sm) if piece == "bulk" else step * np.minimum(s, sm - s)
    ht = step * np.minimum(np.abs(model.splice_time(s) - np.abs(t)),
                           model.half_window - np.abs(t))
    p = model.evaluate(s, t, ("x", "y", "sigma"), piece=piece)
    dx = ULPS * EPS * (np.hypot(p["x"], p["y"]) + s)
    dsigma = ULPS * EPS * np.abs(p["sigma"])
    scale = residuals.string_residual(model, s, t, piece, step).scale
    return truncation(step) + (model.params.mu * second_difference_rounding(dx, ht)
                               + first_difference_rounding(dsigma, hs)) / scale
