"""Print the sanity checks of the mpmath reference against the paper's claims.

    cd /work/main && .venv/bin/python tests/reference/sanity_report.py

Informational only (prints numbers; asserts nothing).  mpmath only.
"""

import os
import sys

import mpmath
from mpmath import mp, mpf, nstr, pi, sqrt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mp_paper as M  # noqa: E402

mp.dps = 50


def P(x, n=16):
    return nstr(x, n)


def splice_table():
    print("== splice constants (t > 0) ==")
    cases = (
        ("0", 0.0),
        ("1e-12", 1e-12),
        ("1/3", 1 / 3),
        ("4/9", 4 / 9),
        ("0.5", 0.5),
        ("pi/2-1", float(mp.pi / 2 - 1)),
        ("1.0", 1.0),
        ("1.2", 1.2),
        ("1.5", 1.5),
    )
    for label, k in cases:
        r = M.solve_conditions(k)
        ratio = r["phase_shift"] / (-2 * pi / 3)
        print(
            f"kink {label:7s} c={P(r['c'])} d2={P(r['d2'])} phi_e={P(r['phi_e'])} "
            f"E={P(r['E'])} phase={P(r['phase_shift'])} (phase/(-2pi/3)={P(ratio, 8)}) "
            f"res=({nstr(r['jump_residual_x'], 3)}, {nstr(r['jump_residual_y'], 3)})"
        )
    r0 = M.solve_conditions(0.0)
    print(
        f"kink 0: d2-12/5 = {nstr(r0['d2'] - mpf(12) / 5, 3)}  "
        f"E-1/6 = {nstr(r0['E'] - mpf(1) / 6, 3)}  H(c->0+) = {nstr(r0['H_limit'], 3)}"
    )


def e_scan():
    print("\n== E(kink) on [0, pi/2-1] and beyond ==")
    for i in range(32):
        k = i * 0.05
        if k >= float(mp.pi / 2):
            break
        print(f"  kink {k:.2f}  E={float(M.solve_conditions(k, dps=20)['E']):.6f}")
    m = M.error_minimum()
    print(
        f"\n== E minimum == kink={P(m['kink'], 20)} E={P(m['E'], 20)} c={P(m['c'], 20)} "
        f"d2={P(m['d2'], 20)} E''={P(m['d2E'], 8)}"
    )


def uniqueness_and_limits():
    print("\n== uniqueness / sign of the compatibility function H(c) ==")
    with mp.workdps(120):
        print("kink=0  :", [nstr(M._H(mpf(10) ** e, 0), 3) for e in range(-30, 13, 6)])
    for k in ("-0.1", "-0.5"):
        print(f"kink={k}:", [nstr(M._H(mpf(10) ** e, mpf(k)), 3) for e in range(-12, 13, 4)])

    print("\n== observed closed form (NOT used by the reference): c = (3/2) tan(kink) ==")
    for k in (1e-6, 0.1, 4 / 9, 1.0, 1.5):
        r = M.solve_conditions(k)
        dev = r["c"] / (mpf(3) / 2 * mpmath.tan(mpf(k))) - 1
        print(f"  kink {k!r:20s} c/(1.5 tan k) - 1 = {nstr(dev, 3)}")

    print("\n== paper's limit 'phi_e->0, c->inf, d->0 satisfies all equations' ==")
    for c in (mpf(10), mpf(100), mpf(10) ** 4):
        pe = M._phi_b(c)  # continuous tangents
        a = M.jump_x(c, 1, pe) - M.jump_x(c, 0, pe)
        d2 = -M.jump_x(c, 0, pe) / a  # make jumpx vanish
        print(
            f"  c={nstr(c, 3)} phi_e={nstr(pe, 4)} d2={nstr(d2, 4)} : "
            f"jumpx={nstr(M.jump_x(c, d2, pe), 2)} jumpy={nstr(M.jump_y(c, d2, pe), 8)} "
            f"bracketx={nstr(M.bracket_x(c, d2, pe), 4)} "
            f"brackety={nstr(M.bracket_y(c, d2, pe), 4)}"
        )


def splice_algebra():
    print("\n== splice algebra from the raw pieces (eq. jump, errorx/y, slope) ==")
    for c, d2, pe, t, mu, mt in (
        (0.7, 1.3, -0.9, 0.37, 1, None),
        (2.1, 0.4, 0.6, -0.8, 1, None),
        (0.3, 2.2, -1.2, 1.1, 2.5, 3),
    ):
        r = M.splice_check(c, d2, pe, t, mu=mu, mu_tilde=mt, dps=30)
        print(
            f"  c={c} d2={d2} phi_e={pe} t={t} mu={mu}: "
            f"J/(-sig_b*jump)=({P(r['Jx'] / r['minus_sigb_jumpx'], 12)}, "
            f"{P(r['Jy'] / r['minus_sigb_jumpy'], 12)}) "
            f"pos/(s_m*bracket)=({P(r['posx'] / r['sm_bracketx'], 12)}, "
            f"{P(r['posy'] / r['sm_brackety'], 12)}) A/A_stated={P(r['A'] / r['A_stated'], 12)}"
        )
    s49 = M.solve_conditions(4 / 9)
    r = M.splice_check(s49["c"], s49["d2"], s49["phi_e"], 0.5, dps=40)
    print(f"  at the kink-4/9 solution, t=0.5: J = ({nstr(r['Jx'], 3)}, {nstr(r['Jy'], 3)})")


def bulk():
    print("\n== bulk solution ==")
    for mu, mt in ((1, None), (2.5, 3)):
        mtv = mpf(16) / 9 if mt is None else mpf(mt)
        print(f" mu={mu} mu_tilde={nstr(mtv, 6)} B={P(M.bulk_B(mu, mtv))}")
        for s in (0.01, 0.3, 1.0, 2.0):
            tc = sqrt(mtv) * mpf(s) ** (mpf(3) / 4)
            worst = 0
            for fr in (0, 0.5, -0.5, 0.9, -0.9):
                rr = M.string_residual(s, fr * tc, mu, mtv)
                scale = abs(rr["acc_x"]) + abs(rr["flux_x"]) + abs(rr["acc_y"]) + abs(rr["flux_y"])
                worst = max(worst, (abs(rr["rx"]) + abs(rr["ry"])) / scale)
            f = M.bulk_fields(s, 0, mu, mtv)
            claim = -8 / (3 * sqrt(mtv * mpf(s) ** (mpf(3) / 2)))
            alt = -mpf(8) / 3 * mpf(s) ** (mpf(1) / 4) / sqrt(mtv)
            print(
                f"  s={s:<5} max rel string residual={nstr(worst, 3)} | "
                f"vy(t=0)={P(f['vy'], 12)} paper={P(claim, 12)} "
                f"ratio={P(f['vy'] / claim, 12)} "
                f"vs -8 s^(1/4)/(3 sqrt mu~): {nstr(f['vy'] / alt - 1, 3)}"
            )


def intermediate():
    # eq. relate / kappasq / tangproj with the stated e^{2f} = 4 mu/(B^6 t^2)
    print("\n== intermediate equations (mu=1, mu~=16/9) ==")
    mu, mtv = mpf(1), mpf(16) / 9
    B = M.bulk_B(mu, mtv)

    def sig(ss):
        return sqrt(2 * B**3 * ss / 3)

    for s, t in ((mpf("0.7"), mpf("0.3")), (mpf("1.5"), mpf("-0.9"))):
        kap = M._kappa_bulk(s, t, mtv)
        sss = mpmath.diff(sig, s, 2)
        ef = 2 * sqrt(mu) / (B**3 * t)
        lhs = sqrt(sig(s) * kap**2 - sss) / (sig(s) ** 2 * kap)
        kap2 = sss / (sig(s) * (1 - sig(s) ** 3 * ef**2))
        dtphi = mpmath.diff(lambda tt, s=s: M._phi_bulk(s, tt, mtv), t)
        tang = (sig(s) * kap**2 - sss) / (mu * dtphi**2)
        print(
            f"  s={s} t={t}: relate LHS/e^f={P(lhs / ef, 12)}  "
            f"kappasq/kappa^2={P(kap2 / kap**2, 12)}  "
            f"tangproj (sig k^2-sig'')/(mu phi_t^2)={P(tang, 12)}"
        )


if __name__ == "__main__":
    splice_table()
    e_scan()
    uniqueness_and_limits()
    splice_algebra()
    bulk()
    intermediate()
