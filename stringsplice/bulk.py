"""The exact bulk solution for time-independent stress (section "A Splice Job").

sigma^b = k s^(1/2) with k = 16 mu/(9 mu_tilde); with w = (mu_tilde s^(3/2) - t^2)^(1/2),

    kappa^b = t / (2 s w),   phi^b = -(2/3) atan2(t, w),
    X^b = s (2 cos phi - cos 2phi),   Y^b = s (2 sin phi + sin 2phi),

and, at fixed material point s (derived in docs/paper-audit.md),

    dX^b/dt = -(8/(3 sqrt(mu_tilde))) s^(1/4) (sin(phi/2), cos(phi/2)),
    d^2X^b/dt^2 = (8/(9 sqrt(mu_tilde))) s^(1/4) (cos(phi/2), -sin(phi/2)) / w.

The speed is independent of t. X = 0 at s = 0 when t = 0; the bulk is horizontal at large s
and straight (phi = 0) at t = 0. It exists only where w is real: s >= s_c(t) =
(t^2/mu_tilde)^(2/3). All functions broadcast s against t and take a precomputed
w = ``root(s, t)`` so that callers with a better-conditioned w (the splice) can supply it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DomainError
from .params import StringParams

FloatArray = NDArray[np.float64]


def critical_s(t: ArrayLike, mu_tilde: float) -> FloatArray:
    """s_c(t) = (t^2/mu_tilde)^(2/3): below it the bulk curvature is imaginary."""
    t = np.asarray(t, dtype=np.float64)
    return np.cbrt(t * t / mu_tilde) ** 2


def root(s: ArrayLike, t: ArrayLike, mu_tilde: float) -> FloatArray:
    """w = (mu_tilde s^(3/2) - t^2)^(1/2), as sqrt((r - |t|)(r + |t|)), r = sqrt(mu_tilde) s^(3/4).

    Raises DomainError where s < s_c(t) (the bulk does not exist there).
    """
    s = np.asarray(s, dtype=np.float64)
    at = np.abs(np.asarray(t, dtype=np.float64))
    r = np.sqrt(mu_tilde) * s**0.75
    # a few ulps of slack, so that s = critical_s(t) (itself rounded) is accepted as w = 0
    slack = 4 * np.finfo(np.float64).eps * (r + at)
    if np.any(r - at < -slack) or np.any(s < 0):
        raise DomainError(
            "the bulk solution exists only for s^(3/2) >= t^2/mu_tilde (and s >= 0); "
            "some (s, t) lie outside it"
        )
    return np.sqrt(np.maximum(r - at, 0.0)) * np.sqrt(r + at)


def angle(t: ArrayLike, w: ArrayLike) -> FloatArray:
    """phi^b = -(2/3) atan2(t, w), in [-pi/3, pi/3]."""
    return -(2.0 / 3.0) * np.arctan2(t, w)


def position(s: ArrayLike, phi: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """(X^b, Y^b) = s (2 cos phi - cos 2phi, 2 sin phi + sin 2phi)."""
    s = np.asarray(s, dtype=np.float64)
    phi = np.asarray(phi, dtype=np.float64)
    return s * (2 * np.cos(phi) - np.cos(2 * phi)), s * (2 * np.sin(phi) + np.sin(2 * phi))


def stress(s: ArrayLike, params: StringParams) -> FloatArray:
    """sigma^b = (2 B^3 s / 3)^(1/2) = (16 mu/(9 mu_tilde)) s^(1/2)."""
    return params.stress_coefficient * np.sqrt(np.asarray(s, dtype=np.float64))


def curvature(s: ArrayLike, t: ArrayLike, w: ArrayLike, length: float = 1.0) -> FloatArray:
    """kappa^b = (t/w)/(2 s); 0 where t = 0; +-inf where w = 0 with t != 0 (s = s_c).

    t/w = tan(theta) is formed first, so nothing underflows for tiny t and s. kappa L =
    (t/w)/(2 s/L) is formed next, its overflow ignored (beside the singularity, a tiny kink:
    inf, as at it); the division by L that follows overflows only when the string's scale
    1/L does not fit float64, and that overflow is the caller's to see (the CLI refuses it).
    """
    s, t, w = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (s, t, w)))
    out = np.where(t == 0, 0.0, np.copysign(np.inf, t))
    ok = (w > 0) & (s > 0) & (t != 0)
    with np.errstate(over="ignore"):
        scaled = (t[ok] / w[ok]) / (2 * (s[ok] / length))
    out[ok] = scaled / length
    return out


def velocity(s: ArrayLike, phi: ArrayLike, params: StringParams) -> tuple[FloatArray, FloatArray]:
    """dX^b/dt at fixed s: -(8/(3 sqrt(mu_tilde))) s^(1/4) (sin(phi/2), cos(phi/2))."""
    v = -params.speed_coefficient * np.asarray(s, dtype=np.float64) ** 0.25
    return v * np.sin(np.multiply(phi, 0.5)), v * np.cos(np.multiply(phi, 0.5))


def acceleration(
    s: ArrayLike, phi: ArrayLike, w: ArrayLike, params: StringParams
) -> tuple[FloatArray, FloatArray]:
    """d^2X^b/dt^2 = (8/(9 sqrt(mu_tilde))) s^(1/4) (cos(phi/2), -sin(phi/2)) / w.

    Infinite (with its direction's signs) where w = 0; at s = w = 0 (the free end at t = 0),
    where it grows like s^(-1/2), also infinite.
    """
    s, phi, w = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (s, phi, w)))
    mag = np.full(s.shape, np.inf)
    with np.errstate(over="ignore"):  # beside the singularity (a tiny kink): inf, as at it
        np.divide(params.speed_coefficient / 3.0 * s**0.25, w, out=mag, where=w > 0)
    ax, ay = np.cos(phi / 2), -np.sin(phi / 2)
    # inf * 0 would be NaN: a zero direction component stays zero.
    out_x, out_y = np.zeros(s.shape), np.zeros(s.shape)
    np.multiply(mag, ax, out=out_x, where=ax != 0)
    np.multiply(mag, ay, out=out_y, where=ay != 0)
    return out_x, out_y
