"""The fields: bulk fields at the extremes against the independent mpmath bulk, their
cost against points x frames, and the field-based checks against resolution."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mpmath
import numpy as np

import stringsplice as ss
from stringsplice import residuals

from .baseline import EPS
from .reference import mp_paper
from .timing import best_time, peak_bytes

NAMES = ("phi", "x", "y", "sigma", "kappa", "vx", "vy")
#: The reference module's names for NAMES.
REF_NAMES = ("phi", "X", "Y", "sigma", "kappa", "vx", "vy")


@dataclass(frozen=True)
class FieldError:
    """Largest relative error of the bulk ``fields`` at (s, t) against mp_paper.bulk_fields."""

    kink: float
    t: str
    s: str
    s_value: float
    max_error: float
    fields: tuple[str, ...]


@dataclass(frozen=True)
class GridCost:
    """Pseudosolution.fields (solve -o's default fields) on points x frames."""

    points: int
    frames: int
    seconds: float
    ns_per_point: float
    peak_bytes_per_point: float


@dataclass(frozen=True)
class CurveLength:
    """Polyline length through ``points`` positions at t = T/5, minus L = 1."""

    points: int
    kink_0: float
    kink_4_9: float


@dataclass(frozen=True)
class ResidualStep:
    """String-equation residuals at a relative finite-difference step (kink 4/9)."""

    step: float
    bulk: float
    end_minus_E: float


def _bulk_positions(s: Any, t: float) -> dict[str, Any]:
    """phi, X, Y, sigma of the bulk where w = 0 (the reference's t-derivative is undefined)."""
    mp = mp_paper()
    with mpmath.workdps(50):
        s, t = mpmath.mpf(s), mpmath.mpf(t)
        w = mpmath.sqrt(max(mpmath.mpf(16) / 9 * s ** mpmath.mpf(1.5) - t**2, 0))
        phi = -mpmath.mpf(2) / 3 * mpmath.atan2(t, w)
        return {"phi": phi, "X": s * (2 * mpmath.cos(phi) - mpmath.cos(2 * phi)),
                "Y": s * (2 * mpmath.sin(phi) + mpmath.sin(2 * phi)),
                "sigma": mpmath.sqrt(2 * mp.bulk_B() ** 3 * s / 3)}


def _max_error(got: dict[str, Any], ref: dict[str, Any], use: list[tuple[str, str]]) -> float:
    worst = 0.0
    with mpmath.workdps(50):
        for n, rk in use:
            want, g = ref[rk], mpmath.mpf(float(got[n]))
            e = abs(g - want) / abs(want) if abs(want) > 1e-300 else abs(g - want)
            worst = max(worst, float(e))
    return worst


def field_errors() -> list[FieldError]:
    """At t = +-T and +-1e-12 T, at s = s_m(t) (exactly, in the reference) and s = L."""
    out = []
    for kink in (0.0, 4 / 9):
        ps = ss.Pseudosolution.from_kink(kink, scene="none")
        T = ps.half_window
        c_ref = mp_paper().solve_conditions(kink, dps=50)["c"]
        for tl, t in (("-T", -T), ("-1e-12 T", -1e-12 * T), ("1e-12 T", 1e-12 * T), ("T", T)):
            sm = float(ps.splice_point(t))
            with mpmath.workdps(50):
                sm_exact = ((c_ref**2 + 1) * mpmath.mpf(t) ** 2 / (mpmath.mpf(16) / 9)) ** (
                    mpmath.mpf(2) / 3)
            for sl, s_f, s_ref in (("s_m", sm, sm_exact), ("L", 1.0, mpmath.mpf(1))):
                if sl == "L" and sm >= 1.0:
                    continue  # at +-T the towed end is the splice point itself
                use = list(zip(NAMES, REF_NAMES, strict=True))
                if kink == 0.0 and sl == "s_m":
                    # w = 0: kappa is infinite and the t-derivative would straddle the branch
                    use = use[:4]
                    ref = _bulk_positions(s_ref, t)
                else:
                    ref = mp_paper().bulk_fields(s_ref, t, dps=50)
                got = ps.evaluate(s_f, t, NAMES, piece="bulk")
                out.append(FieldError(kink, tl, sl, s_f, _max_error(got, ref, use),
                                      tuple(u[0] for u in use)))
    return out


def critical_phi_shift() -> float:
    """|phi(s_c (1 + 2 eps)) - phi(s_c)| at kink 0, t = T/2, where phi ~ (s - s_c)^(1/2)."""
    ps = ss.Pseudosolution.from_kink(0.0, scene="none")
    t = 0.5 * ps.half_window
    sc = float(ps.splice_point(t))
    a = float(ps.evaluate(sc * (1 + 2 * EPS), t, ("phi",), piece="bulk")["phi"])
    return abs(a - float(ps.evaluate(sc, t, ("phi",))["phi"]))


def grid_costs() -> list[GridCost]:
    """Time and peak memory of the default fields on growing grids (kink 0.44)."""
    ps = ss.Pseudosolution.from_kink(0.44)
    out = []
    for n, m in ((100, 11), (1000, 11), (1000, 101), (10000, 101), (10000, 1001)):
        s, t = np.linspace(0, 1, n), ps.snapshot_times(m)
        tt = best_time(lambda s=s, t=t: ps.fields(s, t))
        peak = peak_bytes(lambda s=s, t=t: ps.fields(s, t))
        out.append(GridCost(n, m, tt, tt / (n * m) * 1e9, peak / (n * m)))
    return out


def curve_lengths() -> list[CurveLength]:
    """The polyline's length error against points, for continuous tangents and kink 4/9."""
    out = []
    for n in (51, 101, 201, 401, 801, 1601, 3201, 6401):
        row = []
        for kink in (0.0, 4 / 9):
            ps = ss.Pseudosolution.from_kink(kink)
            f = ps.fields(np.linspace(0, 1, n), [ps.half_window / 5], ("x", "y"))
            row.append(float(np.hypot(np.diff(f.x[0]), np.diff(f.y[0])).sum() - 1.0))
        out.append(CurveLength(n, *row))
    return out


def residual_steps() -> list[ResidualStep]:
    """Bulk residual at s = (s_m + L)/2 and end residual minus E at s_m/2, t = 0.4 T."""
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t = 0.4 * ps.half_window
    sm = float(ps.splice_point(t))
    E = float(ps.splice.E)
    out = []
    for step in (1e-1, 3e-2, 1e-2, 3e-3, 2e-3, 1e-3, 1e-4, 1e-5):
        rb = residuals.string_residual(ps, (sm + 1) / 2, t, "bulk", step=step).relative
        re = residuals.string_residual(ps, sm / 2, t, "end", step=step).relative
        out.append(ResidualStep(step, float(rb), float(re) - E))
    return out
