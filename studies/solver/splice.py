"""The splice solver: kinks per second against the naive loop, accuracy against the
40-digit reference over the domain and at its ends, high precision, and the E minimum."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath
import numpy as np

import stringsplice as ss

from .baseline import EPS, naive_sweep
from .reference import (
    EXTREMES,
    KEYS,
    mp_paper,
    reference_kinks,
    reference_table,
    relative_errors,
    worst,
)
from .timing import best_time, once, peak_bytes


@dataclass(frozen=True)
class SweepSpeed:
    """Kinks evenly spaced on [0, pi/2): the vectorized solve against the naive loop."""

    kinks: int
    vectorized_seconds: float
    naive_seconds: float
    vectorized_kinks_per_second: float
    naive_kinks_per_second: float
    speedup: float
    peak_bytes_per_kink: float


@dataclass(frozen=True)
class Accuracy:
    """Largest relative error of each constant over the reference table's kinks."""

    method: str
    c: float
    d2: float
    phi_e: float
    E: float
    failures: int


@dataclass(frozen=True)
class Extreme:
    """Largest relative error over c, d2, phi_e, E at one extreme kink (inf: failed)."""

    kink: str
    vectorized: float
    naive: float
    high: float


@dataclass(frozen=True)
class Representation:
    """Near pi/2 the float64 kink itself is the error: the float64 nearest pi/2 - 1e-9 is
    off by ``kink_offset`` and its c differs by ``c_relative_change`` from the decimal's."""

    kink_offset: float
    c_relative_change: float
    c: float


@dataclass(frozen=True)
class HighPrecision:
    """precision="high" at ``digits``: time per kink and its error against the
    independent module at 60 digits (errors below 1e-60 are reported as 1e-60)."""

    digits: int
    seconds_per_kink: float
    max_error: float


@dataclass(frozen=True)
class Minimum:
    """error_minimum at a tolerance: iterations, time per call, error of the kink."""

    rtol: str
    iterations: int | None
    seconds: float
    kink_error: float


def sweep_speeds(sizes: list[int]) -> list[SweepSpeed]:
    """Kinks per second of ss.solve and of the naive loop, and the solve's peak memory."""
    out = []
    for n in sizes:
        k = np.linspace(0, math.pi / 2, n, endpoint=False)
        tv = best_time(lambda k=k: ss.solve(k))
        peak = peak_bytes(lambda k=k: ss.solve(k))
        tn = once(lambda k=k: naive_sweep(k))
        out.append(SweepSpeed(n, tv, tn, n / tv, n / tn, tn / tv, peak / n))
        print(f"sweep {n}: vectorized {tv:.4f} s, naive {tn:.2f} s", flush=True)
    return out


def accuracy() -> tuple[list[Accuracy], list[Extreme]]:
    """Errors over the reference table, per method, and at each of EXTREMES."""
    rows, kr = reference_kinks()
    vec = ss.solve(kr)
    errors = {
        "vectorized double": relative_errors({k: np.asarray(getattr(vec, k)) for k in KEYS},
                                             rows),
        "naive brentq": relative_errors(naive_sweep(kr), rows),
    }
    hi = ss.solve(kr, precision="high", digits=40)
    high = relative_errors({k: np.asarray(getattr(hi, k)) for k in KEYS}, rows)
    table = [Accuracy(name, *(worst({k: e[k]}) for k in KEYS),
                      failures=int(np.sum(~np.isfinite(e["c"]))))
             for name, e in errors.items()]
    extremes = []
    for label, kv in EXTREMES:
        i = int(np.argmin(np.abs(kr - kv)))
        assert kr[i] == kv, label  # each extreme is a row of the table
        extremes.append(Extreme(label, worst(errors["vectorized double"], i),
                                worst(errors["naive brentq"], i), worst(high, i)))
    return table, extremes


def representation() -> Representation:
    """How far the float64 kink nearest pi/2 - 1e-9 moves c = 1.5 tan(kink), at 50 digits."""
    with mpmath.workdps(50):
        exact = mpmath.pi / 2 - mpmath.mpf("1e-9")
        flt = mpmath.mpf(float(exact))
        c_exact, c_flt = 1.5 * mpmath.tan(exact), 1.5 * mpmath.tan(flt)
        return Representation(float(abs(flt - exact)), float(abs(c_flt / c_exact - 1)),
                              float(c_exact))


def high_precision(digit_counts: tuple[int, ...] = (20, 30, 40, 100)) -> list[HighPrecision]:
    """Time per kink over the table's kinks; error at its first 20 kinks against the
    independent module run at 60 digits."""
    _, kr = reference_kinks()
    with mpmath.workdps(60):
        ref = [mp_paper().solve_conditions(float(k), dps=60) for k in kr[:20]]
    out = []
    for digits in digit_counts:
        t = best_time(lambda d=digits: ss.solve(kr, precision="high", digits=d), repeat=2)
        sol = ss.solve(kr[:20], precision="high", digits=digits)
        err = 0.0
        with mpmath.workdps(70):
            for key in KEYS:
                for i in range(20):
                    want, got = ref[i][key], np.asarray(getattr(sol, key))[i]
                    err = max(err, float(abs(got - want) / abs(want) if want != 0
                                         else abs(got)))
        out.append(HighPrecision(digits, t / len(kr), max(err, 1e-60)))
        print(f"high {digits}: {t / len(kr) * 1e6:.0f} us/kink, error {err:.1e}", flush=True)
    return out


def minimum() -> list[Minimum]:
    """error_minimum at a few tolerances and in high precision, against the table's kink."""
    with mpmath.workdps(50):
        kref = mpmath.mpf(reference_table()["error_minimum"]["kink"])
    out = []
    for label, rtol in (("4 eps (default)", 4 * EPS), ("1e-13", 1e-13), ("1e-10", 1e-10),
                        ("1e-6", 1e-6), ("1e-3", 1e-3)):
        m = ss.error_minimum(rtol=rtol)
        t = best_time(lambda r=rtol: ss.error_minimum(rtol=r), repeat=20)
        with mpmath.workdps(50):
            out.append(Minimum(label, m.iterations, t, float(abs(mpmath.mpf(m.kink) - kref))))
    t = best_time(lambda: ss.error_minimum(precision="high", digits=40), repeat=2)
    h = ss.error_minimum(precision="high", digits=40)
    with mpmath.workdps(50):
        out.append(Minimum("high, 40 digits", None, t, float(abs(h.kink - kref))))
    return out
