"""Print every number quoted in docs/paper-audit.md.

    python studies/paper_audit.py

Uses the package (float64 and its mpmath mode) and the independent reference module
tests/reference/mp_paper.py (mpmath root-finding on the paper's printed equations).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import mpmath
import numpy as np

import stringsplice as ss
from stringsplice import checks

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "reference"))
import mp_paper  # noqa: E402


def line(label: str, value: object) -> None:
    print(f"{label:<58} {value}")


def main() -> None:
    print("## Splice constants (t > 0)")
    print("| kink | c | d^2 | phi_e | phi_b | E | phase shift |")
    print("|---|---|---|---|---|---|---|")
    for label, k in [("0", 0.0), ("1e-12", 1e-12), ("0.1", 0.1), ("1/3", 1 / 3),
                     ("4/9", 4 / 9), ("0.45", 0.45), ("0.5", 0.5), ("pi/2-1", math.pi / 2 - 1),
                     ("0.7", 0.7), ("1.0", 1.0), ("1.2", 1.2), ("1.5", 1.5),
                     ("pi/2-1e-6", math.pi / 2 - 1e-6)]:
        s = ss.solve(k)
        print(f"| {label} | {float(s.c):.6g} | {float(s.d2):.6g} | {float(s.phi_e):.6f} | "
              f"{float(s.phi_b):.6f} | {float(s.E):.6f} | {float(s.phase_shift):.6f} |")

    print("\n## E minimum")
    m = ss.error_minimum()
    line("kink at the minimum (float64)", repr(m.kink))
    line("E at the minimum (float64)", repr(float(m.E)))
    h = ss.error_minimum(precision="high", digits=30)
    with mpmath.workdps(30):
        line("kink at the minimum (mpmath, 30 digits)", mpmath.nstr(h.kink, 30))
        line("E at the minimum (mpmath, 30 digits)", mpmath.nstr(h.E, 30))
    k = np.linspace(0, 0.45, 4501)
    E = ss.solve(k).E
    line("E range over kink in [0, 0.45]", f"[{E.min():.6f}, {E.max():.6f}]")
    kk = np.linspace(0, 1.5, 150001)
    EE = ss.solve(kk).E
    line("largest kink with E <= 0.17", f"{kk[EE <= 0.17].max():.4f}")
    line("largest kink with E <= 0.20", f"{kk[EE <= 0.20].max():.4f}")
    line("E(pi/2 - 1)", f"{float(ss.solve(math.pi / 2 - 1).E):.6f}")

    print("\n## Independent check: closed forms vs mpmath findroot on eqs. jumpx, jumpy")
    worst = 0.0
    for kv in np.linspace(0, math.pi / 2, 41)[:-1]:
        ref = mp_paper.solve_conditions(float(kv), dps=40)
        sol = ss.solve(float(kv), precision="high", digits=40)
        with mpmath.workdps(40):
            for key in ("c", "d2", "phi_e", "E"):
                want = ref[key]
                got = getattr(sol, key)
                err = abs(got - want) / abs(want) if want != 0 else abs(got)
                worst = max(worst, float(err))
    line("max relative difference, 40 kinks, 40 digits", f"{worst:.2e}")

    print("\n## Bulk velocity at t = 0: the paper's -8/(3 sqrt(mu~ s^(3/2))) vs the derivative")
    p = ss.StringParams()
    for s in (0.01, 0.3, 1.0, 2.0):
        claim = -8 / (3 * math.sqrt(p.mu_tilde * s**1.5))
        true = -p.speed_coefficient * s**0.25
        line(f"s = {s}: paper, true, ratio true/paper",
             f"{claim:.6f}, {true:.6f}, {true / claim:.4f}")

    print("\n## Jump condition (eq. jump) from the fields, relative to its largest term")
    for k in (0.0, 4 / 9, 1.2):
        ps = ss.Pseudosolution.from_kink(k)
        t = np.array([-0.9, -0.3, 0.01, 0.5, 0.9]) * ps.half_window
        pseudo = checks.jump_residual(ps, t).relative
        exact = checks.jump_residual(ps, t, end="end-exact").relative
        line(f"kink {k:.4f}: pseudosolution (X^e - X^err), min..max",
             f"{pseudo.min():.6f}..{pseudo.max():.6f}")
        line(f"kink {k:.4f}: end solution X^e before subtraction, max", f"{exact.max():.1e}")

    print("\n## Stress jump at the splice, sigma^e(s_m)/sigma^b(s_m) = d^2 (c^2+1)/4")
    for k in (0.0, 4 / 9):
        ps = ss.Pseudosolution.from_kink(k)
        t = 0.4 * ps.half_window
        sm = ps.splice_point(t)
        b = ps.evaluate(sm, t, ("sigma",), piece="bulk")["sigma"]
        e = ps.evaluate(sm, t, ("sigma",), piece="end")["sigma"]
        sol = ps.splice
        line(f"kink {k:.4f}: fields, formula", f"{float(e / b):.6f}, "
             f"{float(sol.d2 * (1 + sol.c**2) / 4):.6f}")

    print("\n## The paper's limit phi_e -> 0, c -> infinity, d -> 0 (eqs. jumpx, jumpy)")
    for c in (1e1, 1e2, 1e3, 1e4):
        a = math.atan(1 / c)
        # d^2 from jumpx at phi_e = 0; then jumpy as printed, and divided by (c^2 + 1)
        g = (c * c + 1) / c
        d2 = (math.cos(2 * a / 3) - g * (math.sin(2 * a / 3) - math.sin(4 * a / 3))) / (
            1.25 * (c * c + 1))
        jy = math.sin(2 * a / 3) + g * (math.cos(2 * a / 3) + math.cos(4 * a / 3))
        line(f"c = {c:g}: d^2, jumpy, jumpy/(c^2+1)", f"{d2:.3e}, {jy:.4g}, {jy / (c*c+1):.3e}")


if __name__ == "__main__":
    main()
