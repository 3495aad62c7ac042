"""The naive baseline: what a user writes from the paper, brentq per kink on the printed
jump conditions (eqs. jumpx, jumpy) with d^2 eliminated (it enters both linearly)."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .reference import KEYS

EPS = float(np.finfo(float).eps)


def _parts(c: float, kink: float) -> tuple[float, float, float, float, float, float]:
    """jumpx = a d^2 + p, jumpy = b d^2 + q at c, and phi_e, theta = atan(1/c)."""
    th = math.atan(1 / c)
    r = (c * c + 1) / c
    pe = -2 * th / 3 - kink
    a = 1.25 * (c * c + 1) * math.cos(pe)
    p = -math.cos(2 * th / 3) + r * (math.sin(2 * th / 3) - math.sin(4 * th / 3))
    b = 1.25 * (c * c + 1) * math.sin(pe)
    q = math.sin(2 * th / 3) + r * (math.cos(2 * th / 3) + math.cos(4 * th / 3))
    return a, b, p, q, pe, th


def naive_solve(kink: float) -> tuple[float, float, float, float]:
    """(c, d2, phi_e, E) by brentq on the compatibility of jumpx and jumpy, rtol 4 eps (the
    tightest brentq takes); NaNs where the bracket has no sign change (small kinks)."""

    def compatibility(c: float) -> float:
        a, b, p, q, _, _ = _parts(c, kink)
        return (b * p - a * q) / math.hypot(a, b)

    try:
        c = brentq(compatibility, 1e-13, 1e17, xtol=1e-300, rtol=4 * EPS)
    except ValueError:  # no sign change in the bracket: the baseline fails here
        return (math.nan,) * 4
    a, b, p, q, pe, th = _parts(c, kink)
    d2 = -(a * p + b * q) / (a * a + b * b)
    xe = (d2 + 1) * math.cos(pe) - 2 * math.cos(2 * th / 3) + math.cos(4 * th / 3)
    ye = (d2 + 1) * math.sin(pe) + 2 * math.sin(2 * th / 3) + math.sin(4 * th / 3)
    return c, d2, pe, math.hypot(xe, ye) / d2


def naive_sweep(kinks: np.ndarray) -> dict[str, np.ndarray]:
    """naive_solve at each kink, as arrays keyed by KEYS."""
    out = np.array([naive_solve(float(k)) for k in kinks])
    return {k: out[:, i] for i, k in enumerate(KEYS)}
