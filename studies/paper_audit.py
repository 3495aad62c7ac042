"""Print every number quoted in docs/paper-audit.md.

    python studies/paper_audit.py

Uses the package (float64 and its mpmath mode) and the independent reference module
tests/reference/mp_paper.py (mpmath root-finding on the paper's printed equations).
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path
from types import ModuleType

import mpmath
import numpy as np

import stringsplice as ss
from stringsplice import residuals


def _reference() -> ModuleType:
    """tests/reference/mp_paper.py, loaded from its path: it is not installed, and no
    sys.path entry is added for it."""
    path = Path(__file__).resolve().parents[1] / "tests" / "reference" / "mp_paper.py"
    spec = importlib.util.spec_from_file_location("mp_paper", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


mp_paper = _reference()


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
    with mpmath.workdps(40):
        ref = mp_paper.error_minimum(dps=40)
        line("independent module's minimum (findroot on dE/dkink)", mpmath.nstr(ref["kink"], 30))
        line("  |difference| from ours (40 digits)",
             mpmath.nstr(abs(ss.error_minimum(precision="high", digits=40).kink - ref["kink"]),
                         3))
        line("  float64 kink's |error|", mpmath.nstr(abs(mpmath.mpf(m.kink) - ref["kink"]), 3))
    from stringsplice.optimum import _h

    line("h(0), h(1) (numerator of dE^2/dsin(alpha))",
         f"{_h(0.0, math.sqrt)}, {_h(1.0, math.sqrt)}")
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

    print("\n## Figure parameters at full precision")
    for k in (0.0, 4 / 9):
        sol = ss.solve(k)
        line(f"kink {k!r}: c, d^2, E, phase shift",
             f"{float(sol.c):.7f}, {float(sol.d2):.7f}, {float(sol.E):.7f}, "
             f"{float(sol.phase_shift):.7f}")

    print("\n## The splice rebuilt from the raw pieces (independent module, 40 digits)")
    worst = 0.0
    for c, d2, pe, t in ((0.7, 1.3, -1.0, 0.4), (2.0, 0.5, -1.3, -0.2), (0.3, 2.2, -1.1, 0.9)):
        r = mp_paper.splice_check(c, d2, pe, t, dps=40)
        with mpmath.workdps(40):
            for a, b in (("Jx", "minus_sigb_jumpx"), ("Jy", "minus_sigb_jumpy"),
                         ("posx", "sm_bracketx"), ("posy", "sm_brackety"), ("W", "d2_sm"),
                         ("A", "A_stated"), ("phi_b_at_sm", "phi_b_expected")):
                worst = max(worst, float(abs(r[a] - r[b]) / (1 + abs(r[b]))))
    line("max |paper's expression - rebuilt| / (1 + |value|)",
         "0 (all 40 digits agree)" if worst == 0 else f"{worst:.1e}")
    with open(Path(__file__).resolve().parents[1] / "tests" / "reference" /
              "splice_reference.json") as f:
        bulk_ref = json.load(f)["bulk"]
    res = max(abs(float(p[k])) for b in bulk_ref for p in b["points"]
              for k in ("string_residual_x", "string_residual_y"))
    line("max |string-equation residual| of the bulk, 48 points", f"{res:.1e}")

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
        pseudo = residuals.jump_residual(ps, t).relative
        exact = residuals.jump_residual(ps, t, end="end-exact").relative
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

    print("\n## Appendix B from the fields")
    m2 = ss.StraightSplice(c2=0.6, phi_b=0.2, kink=0.7)
    t = np.array([-0.9, -0.2, 0.05, 0.6]) * m2.half_window
    line("max relative jump residual", f"{residuals.jump_residual(m2, t).relative.max():.1e}")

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
