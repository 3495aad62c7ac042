"""Write tests/reference/splice_reference.json (40-significant-digit strings).

Run from the repository root:

    .venv/bin/python tests/reference/make_reference.py

Independent of the stringsplice package: uses tests/reference/mp_paper.py
(mpmath only).  numpy is used ONLY to draw the 60 random kinks.
"""

import json
import math
import os
import platform
import sys
import time

import mpmath
from mpmath import mp, mpf

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mp_paper as M  # noqa: E402

OUT_DIGITS = 40  # significant digits written
SOLVE_DPS = 50  # working precision of the reference
CHECK_DPS = 75  # independent re-solve used to certify the digits
SEED = 20261214
OUTFILE = os.path.join(HERE, "splice_reference.json")


def S(x):
    return mpmath.nstr(x, OUT_DIGITS)


def fixed_kinks():
    h = math.pi / 2
    return [
        ("0", 0.0),
        ("1e-12", 1e-12),
        ("1e-9", 1e-9),
        ("1e-6", 1e-6),
        ("1e-3", 1e-3),
        ("0.1", 0.1),
        ("1/3", 1 / 3),
        ("4/9", 4 / 9),
        ("0.5", 0.5),
        ("pi/2-1", h - 1),
        ("1.0", 1.0),
        ("1.2", 1.2),
        ("1.5", 1.5),
        ("pi/2-1e-3", h - 1e-3),
        ("pi/2-1e-6", h - 1e-6),
        ("pi/2-1e-9", h - 1e-9),
    ]


def random_kinks():
    import numpy  # only for drawing the kinks

    rng = numpy.random.default_rng(SEED)
    return [(f"rng[{i}]", float(k)) for i, k in enumerate(rng.uniform(0, math.pi / 2, 60))]


KEYS = [
    "c",
    "d2",
    "phi_e",
    "phi_b",
    "E",
    "phase_shift",
    "jump_residual_x",
    "jump_residual_y",
    "xerr_over_sm",
    "yerr_over_sm",
]
CERT_KEYS = ["c", "d2", "phi_e", "phi_b", "E", "phase_shift"]


def agree_digits(a, b):
    if a == b:
        return 99
    return float(-mpmath.log10(abs(a - b) / max(abs(a), abs(b))))


def kink_entry(label, kf):
    r = M.solve_conditions(kf, dps=SOLVE_DPS)
    r2 = M.solve_conditions(kf, dps=CHECK_DPS)
    worst = min(agree_digits(r[k], r2[k]) for k in CERT_KEYS if r2[k] != 0 or r[k] != 0)
    if worst < OUT_DIGITS + 3:
        raise RuntimeError(f"kink {label}: only {worst:.1f} digits agree")
    for k in ("jump_residual_x", "jump_residual_y"):
        if abs(r[k]) > mpf(10) ** (-(SOLVE_DPS - 5)):
            raise RuntimeError(f"kink {label}: residual {k} = {r[k]}")
    e = {"label": label, "kink": repr(kf), "kink_exact": S(mpf(kf))}
    e.update({k: S(r[k]) for k in KEYS})
    return e, worst


def bulk_cases():
    cases = []
    for mu_s, mt_s, mu, mt in (("1", "16/9", mpf(1), None), ("2.5", "3", mpf("2.5"), mpf(3))):
        with mp.workdps(SOLVE_DPS):
            mtv = mpf(16) / 9 if mt is None else mt
            B = M.bulk_B(mu, mtv)
        pts = []
        for s_f in (0.01, 0.3, 1.0, 2.0):
            s = mpf(s_f)
            with mp.workdps(SOLVE_DPS):
                tc = mpmath.sqrt(mtv) * s ** (mpf(3) / 4)
            tlist = [("0", 0.0), ("1e-12", 1e-12)]
            for fr in (0.5, -0.5, 0.9, -0.9):
                tlist.append((f"{fr:+.1f}*t_crit", float(mpf(fr) * tc)))
            for tlabel, t_f in tlist:
                f = M.bulk_fields(s_f, t_f, mu, mtv, dps=SOLVE_DPS)
                f2 = M.bulk_fields(s_f, t_f, mu, mtv, dps=CHECK_DPS)
                for k in ("phi", "X", "Y", "sigma", "kappa", "vx", "vy"):
                    if f[k] != 0 and agree_digits(f[k], f2[k]) < OUT_DIGITS + 3:
                        raise RuntimeError(f"bulk {s_f} {t_f} {k}: digits")
                    if f[k] == 0 and abs(f2[k]) > mpf(10) ** -60:
                        raise RuntimeError("bulk zero mismatch")
                res = M.string_residual(s_f, t_f, mu, mtv, dps=SOLVE_DPS)
                p = {"s": repr(s_f), "t": repr(t_f), "t_label": tlabel}
                p.update({k: S(f[k]) for k in ("phi", "X", "Y", "sigma", "kappa", "vx", "vy")})
                p["string_residual_x"] = S(res["rx"])
                p["string_residual_y"] = S(res["ry"])
                if t_f == 0.0:
                    with mp.workdps(SOLVE_DPS):
                        p["vy_paper_claim"] = S(-8 / (3 * mpmath.sqrt(mtv * s ** (mpf(3) / 2))))
                pts.append(p)
        cases.append(
            {"mu": mu_s, "mu_tilde": mt_s, "mu_tilde_value": S(mtv), "B": S(B), "points": pts}
        )
    return cases


def main():
    t0 = time.time()
    kinks, worst_all = [], 99
    for label, kf in fixed_kinks() + random_kinks():
        e, w = kink_entry(label, kf)
        kinks.append(e)
        worst_all = min(worst_all, w)
    m = M.error_minimum(dps=SOLVE_DPS)
    m2 = M.error_minimum(dps=CHECK_DPS)
    wm = min(agree_digits(m[k], m2[k]) for k in ("kink", "E", "c", "d2"))
    if wm < OUT_DIGITS + 3:
        raise RuntimeError(f"error minimum: only {wm:.1f} digits agree")
    emin = {k: S(m[k]) for k in ("kink", "E", "c", "d2", "phi_e", "d2E")}
    bulk = bulk_cases()
    header = {
        "paper": "Hanna & Santangelo, 'At the end of a moving string' "
        "(/work/shared/paper/at-the-end-of-a-moving-string.tex)",
        "generator": "tests/reference/make_reference.py (uses tests/reference/mp_paper.py,"
        " mpmath only; independent of the stringsplice package)",
        "command": "cd /work/main && .venv/bin/python tests/reference/make_reference.py",
        "mpmath_version": mpmath.__version__,
        "python_version": platform.python_version(),
        "output_significant_digits": OUT_DIGITS,
        "working_dps": SOLVE_DPS,
        "certification_dps": CHECK_DPS,
        "min_agreeing_digits_kinks": round(worst_all, 1),
        "min_agreeing_digits_error_minimum": round(wm, 1),
        "conventions": {
            "branch": "t > 0, sgn(t) = +1",
            "theta": "theta = atan(1/c); phi_b = -(2/3) theta (bulk tangent angle at s_m)",
            "kink": "kink = phi_b - phi_e >= 0 (end piece bends away from the straight "
            "t=0 bulk); stored as float64 repr, converted to mpf exactly",
            "d2": "the paper's d^2",
            "E": "eq. properr: sqrt((X^err/s_m)^2 + (Y^err/s_m)^2)/d^2, brackets from "
            "eqs. bracketx/brackety",
            "phase_shift": "2*phi_e",
            "xerr_over_sm": "X^err/s_m (eq. bracketx); yerr_over_sm likewise",
            "jump_residual": "eqs. jumpx/jumpy evaluated at the solution (~1e-65)",
            "kink0": "c = 0 exactly; d2 and residuals by mpmath.limit c->0+ "
            "(cross-checked by evaluation at tiny c with 3x precision)",
            "random_kinks": f"numpy.random.default_rng({SEED}).uniform(0, math.pi/2, 60)",
            "bulk": "sigma = (2 B^3 s/3)^(1/2), B = (2/3)(4 mu/mu_tilde)^(2/3) from "
            "mu_tilde = 4 mu (2/(3B))^(3/2); vx, vy = d/dt at fixed s via "
            "mpmath.diff; s, t stored as float64 repr (exact); mu_tilde = 16/9 "
            "is the exact rational; t_crit = sqrt(mu_tilde) s^(3/4); "
            "string_residual = mu d2X/dt2 - d/ds(sigma dX/ds); vy_paper_claim "
            "= -8/(3 sqrt(mu_tilde s^(3/2))) as printed in the paper (it "
            "does NOT match vy except at s = 1; vy(t=0) = -8 s^(1/4)/(3 sqrt(mu_tilde)))",
        },
    }
    data = {"header": header, "kinks": kinks, "error_minimum": emin, "bulk": bulk}
    with open(OUTFILE, "w") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    print(
        f"wrote {OUTFILE} ({len(kinks)} kinks) in {time.time() - t0:.1f} s; "
        f"min agreeing digits {worst_all:.1f} / {wm:.1f}"
    )


if __name__ == "__main__":
    main()
