"""Independent high-precision (mpmath) reference for Hanna & Santangelo,
"At the end of a moving string" (sections "A Solution for Time-Independent
Stress" and "A Splice Job").

This module is written ONLY from the paper's equations as printed; it does not
import (and was not written by looking at) anything in the ``stringsplice``
package.  It uses only mpmath and the standard library.

Conventions
-----------
* t > 0 branch, sgn(t) = +1 unless stated otherwise.
* theta = arctan(1/c).  At the splice point s_m, with s_m^{3/2} = (c^2+1) t^2/mu~
  (eq. sm), the bulk argument t/[mu~ s_m^{3/2} - t^2]^{1/2} equals 1/c, so the
  bulk tangent angle there is phi_b = -(2/3) arctan(1/c) = -(2/3) theta.
* kink = phi_b - phi_e >= 0, i.e. phi_e = phi_b - kink (|phi_e| > |phi_b|: the
  end piece bends further away from the bulk's straight t=0 configuration).
* The two jump conditions (eqs. jumpx, jumpy) are both linear in d^2:
      J_x = a d^2 + p ,   J_y = b d^2 + q .
  a, b, p, q are obtained by evaluating the paper's expressions at d^2 = 0 and
  d^2 = 1 (no rearranged closed form is used).  d^2 is eliminated with
      d^2 = -(a p + b q)/(a^2 + b^2)
  and c is found with mpmath.findroot on the compatibility condition
      H(c) = (b p - a q)/sqrt(a^2 + b^2) = 0
  (H = 0 <=> the two paper equations have a common d^2).  findroot works in
  u = ln c (so its absolute tolerance is a relative tolerance on c), after a
  sign-change scan in u that brackets the root.
* kink = 0 exactly: the root is c = 0 where (c^2+1)/c [...] is 0/0.  It is
  handled by its limit c -> 0+ (mpmath.limit, Richardson extrapolation along
  c = 1/n, cross-checked against a direct evaluation at c = 10^-(dps+10) with
  3x working precision).  See ``solve_conditions``.
"""

from fractions import Fraction

import mpmath
from mpmath import mp, mpf

__all__ = [
    "jump_x",
    "jump_y",
    "bracket_x",
    "bracket_y",
    "solve_conditions",
    "error_minimum",
    "E_of_kink",
    "bulk_B",
    "bulk_fields",
    "string_residual",
    "splice_check",
]


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def _num(x):
    """Convert to mpf EXACTLY where possible (floats are taken bit-exactly).

    Accepts mpf, int, float, Fraction, or strings "p/q" / decimal strings
    (strings are rounded at the current working precision)."""
    if isinstance(x, mpmath.mpf):
        return x
    if isinstance(x, bool):
        raise TypeError("bool is not a number here")
    if isinstance(x, int):
        return mpf(x)
    if isinstance(x, float):
        return mpf(x)  # exact binary value
    if isinstance(x, Fraction):
        return mpf(x.numerator) / x.denominator
    if isinstance(x, str):
        if "/" in x:
            n, d = x.split("/")
            return mpf(n.strip()) / mpf(d.strip())
        return mpf(x)
    return mpf(x)


def _default_mu_tilde(mu_tilde):
    return mpf(16) / 9 if mu_tilde is None else _num(mu_tilde)


def _theta(c):
    """theta = arctan(1/c); for c == 0 its limit pi/2."""
    if c == 0:
        return mp.pi / 2
    return mpmath.atan(1 / c)


# ---------------------------------------------------------------------------
# the paper's splice expressions, literally
# ---------------------------------------------------------------------------
def jump_x(c, d2, phi_e):
    """eq. (jumpx)."""
    th = _theta(c)
    r = (c**2 + 1) / c
    return (
        mpf(5) / 4 * d2 * (c**2 + 1) * mpmath.cos(phi_e)
        - mpmath.cos(2 * th / 3)
        + r * (mpmath.sin(2 * th / 3) - mpmath.sin(4 * th / 3))
    )


def jump_y(c, d2, phi_e, sgn=1):
    """eq. (jumpy)."""
    th = _theta(c)
    r = (c**2 + 1) / c
    return mpf(5) / 4 * d2 * (c**2 + 1) * mpmath.sin(phi_e) + sgn * (
        mpmath.sin(2 * th / 3) + r * (mpmath.cos(2 * th / 3) + mpmath.cos(4 * th / 3))
    )


def bracket_x(c, d2, phi_e):
    """X^err / s_m, eq. (bracketx)."""
    th = _theta(c)
    return (d2 + 1) * mpmath.cos(phi_e) - 2 * mpmath.cos(2 * th / 3) + mpmath.cos(4 * th / 3)


def bracket_y(c, d2, phi_e, sgn=1):
    """Y^err / s_m, eq. (brackety)."""
    th = _theta(c)
    return (d2 + 1) * mpmath.sin(phi_e) + sgn * (
        2 * mpmath.sin(2 * th / 3) + mpmath.sin(4 * th / 3)
    )


def _phi_b(c):
    return -mpf(2) / 3 * _theta(c)


def _linear_parts(c, kink):
    """a, b, p, q with J_x = a d2 + p, J_y = b d2 + q (paper expressions)."""
    phi_e = _phi_b(c) - kink
    p = jump_x(c, 0, phi_e)
    q = jump_y(c, 0, phi_e)
    a = jump_x(c, 1, phi_e) - p
    b = jump_y(c, 1, phi_e) - q
    return a, b, p, q, phi_e


def _H(c, kink):
    a, b, p, q, _ = _linear_parts(c, kink)
    return (b * p - a * q) / mpmath.sqrt(a**2 + b**2)


def _d2_of(c, kink):
    a, b, p, q, _ = _linear_parts(c, kink)
    return -(a * p + b * q) / (a**2 + b**2)


def _extra_digits(kink):
    """Extra working digits: the (c^2+1)/c [..] terms lose ~log10(1/c) digits
    (c ~ kink for small kinks) and c is determined from an O(kink) quantity, so
    add 2*log10(1/kink); near pi/2 add log10(1/(pi/2-kink)) for safety."""
    ex = 15
    if kink > 0:
        ex += 2 * max(0, int(mpmath.ceil(-mpmath.log10(kink))))
    gap = mp.pi / 2 - kink
    if gap > 0:
        ex += max(0, int(mpmath.ceil(-mpmath.log10(gap))))
    return ex


def _pack(kink, c, d2, phi_e):
    phi_b = _phi_b(c)
    xe = bracket_x(c, d2, phi_e)
    ye = bracket_y(c, d2, phi_e)
    E = mpmath.sqrt(xe**2 + ye**2) / d2  # eq. (properr)
    return dict(
        kink=kink,
        c=c,
        d2=d2,
        phi_e=phi_e,
        phi_b=phi_b,
        E=E,
        phase_shift=2 * phi_e,
        xerr_over_sm=xe,
        yerr_over_sm=ye,
    )


def _solve_here(kink):
    """Solve at the CURRENT mp precision (plus internal guard digits).

    Used directly by error_minimum (inside mpmath.diff, which raises the
    precision itself)."""
    kink = _num(kink)
    if kink < 0 or kink >= mp.pi / 2:
        raise ValueError("kink must be in [0, pi/2)")
    with mp.extradps(_extra_digits(kink)):
        if kink == 0:
            out = _solve_kink0()
            return {k: +v for k, v in out.items()}
        # --- bracket the root of H in u = ln c by a sign-change scan --------
        nsmall = int(mpmath.ceil(-mpmath.log10(kink))) if kink < 1 else 0
        gap = mp.pi / 2 - kink
        nlarge = int(mpmath.ceil(-mpmath.log10(gap))) if gap < 1 else 0
        ln10 = mpmath.log(10)
        grid = [e * ln10 for e in range(-(max(nsmall, 0) + 6), max(nlarge, 0) + 7)]
        vals = [_H(mpmath.exp(u), kink) for u in grid]
        brackets = [
            (grid[i], grid[i + 1]) for i in range(len(grid) - 1) if vals[i] * vals[i + 1] <= 0
        ]
        if len(brackets) != 1:
            raise RuntimeError(
                f"expected exactly one sign change of H for kink="
                f"{mpmath.nstr(kink, 20)}, found {len(brackets)}"
            )

        def Hu(u):
            return _H(mpmath.exp(u), kink)

        # bracketing Anderson-Bjorck solver; findroot verifies |H(u)|^2 < tol
        u = mpmath.findroot(Hu, brackets[0], solver="anderson")
        if not brackets[0][0] <= u <= brackets[0][1]:
            raise RuntimeError(f"root left its bracket for kink={kink}")
        c = mpmath.exp(u)
        d2 = _d2_of(c, kink)
        phi_e = _phi_b(c) - kink
        out = _pack(kink, c, d2, phi_e)
        out["jump_residual_x"] = jump_x(c, d2, phi_e)
        out["jump_residual_y"] = jump_y(c, d2, phi_e)
    return {k: +v for k, v in out.items()}


def _solve_kink0():
    """kink = 0: c = 0 and everything with (c^2+1)/c by its c -> 0+ limit.

    Justification that c = 0 is THE solution: along the kink=0 curve
    H(c) -> 0 as c -> 0+ (checked here with mpmath.limit) and H(c) < 0 for all
    c > 0 (checked by the scan in the sanity checks), so no root with c > 0.
    """
    kink = mpf(0)
    d2_lim = mpmath.limit(lambda c: _d2_of(c, kink), 0)  # c -> 0+
    H_lim = mpmath.limit(lambda c: _H(c, kink), 0)
    # cross-check: direct evaluation at tiny c with triple precision
    with mp.workdps(3 * mp.dps):
        ctiny = mpf(10) ** (-(mp.dps // 3 + 10))
        d2_tiny = _d2_of(ctiny, kink)
    if abs(d2_lim - d2_tiny) > mpf(10) ** (-(mp.dps - 15)):
        raise RuntimeError(f"kink=0 limit and tiny-c evaluation disagree: {d2_lim} vs {d2_tiny}")
    c = mpf(0)
    phi_e = _phi_b(c)  # = -pi/3 exactly
    out = _pack(kink, c, d2_lim, phi_e)
    out["jump_residual_x"] = mpmath.limit(lambda cc: jump_x(cc, d2_lim, _phi_b(cc)), 0)
    out["jump_residual_y"] = mpmath.limit(lambda cc: jump_y(cc, d2_lim, _phi_b(cc)), 0)
    out["H_limit"] = H_lim
    return out


def solve_conditions(kink, dps=50):
    """Solve the jump conditions (jumpx, jumpy; t > 0) for c >= 0, d^2 > 0.

    kink: mpf, int, Fraction, or float (taken EXACTLY via mpf(float)).
    Returns a dict of mpf: kink, c, d2, phi_e, phi_b, E, phase_shift,
    jump_residual_x, jump_residual_y, xerr_over_sm, yerr_over_sm
    (plus H_limit for kink = 0).  Values are accurate to ~dps digits.
    """
    with mp.workdps(dps):
        k = _num(kink)
        out = _solve_here(k)
        if not out["d2"] > 0 or out["c"] < 0:
            raise RuntimeError(f"solution outside c>=0, d2>0: {out!r}")
    return out


def E_of_kink(kink):
    """E(kink) at the current precision (for differentiation)."""
    return _solve_here(kink)["E"]


def error_minimum(dps=50):
    """Kink in (0, pi/2-1) minimizing E; findroot on dE/dkink (mpmath.diff).

    Returns dict of mpf: kink, E, c, d2, phi_e, dE (derivative at the root),
    d2E (second derivative, > 0 for a minimum)."""
    with mp.workdps(dps + 10):

        def dE(k):
            return mpmath.diff(E_of_kink, k)

        kmin = mpmath.findroot(dE, mpf(1) / 3, solver="secant")
        if not (0 < kmin < mp.pi / 2 - 1):
            raise RuntimeError(f"minimum outside (0, pi/2-1): {kmin}")
        sol = _solve_here(kmin)
        d1 = dE(kmin)
        d2E = mpmath.diff(E_of_kink, kmin, 2)
        out = dict(
            kink=kmin, E=sol["E"], c=sol["c"], d2=sol["d2"], phi_e=sol["phi_e"], dE=d1, d2E=d2E
        )
    with mp.workdps(dps):
        return {k: +v for k, v in out.items()}


# ---------------------------------------------------------------------------
# bulk solution (eqs. sigma^b, kappa^b, phi^b, X^b, Y^b)
# ---------------------------------------------------------------------------
def bulk_B(mu=1, mu_tilde=None):
    """B from mu~ = 4 mu (2/(3B))^{3/2}  =>  B = (2/3) (4 mu / mu~)^{2/3}."""
    mu = _num(mu)
    mt = _default_mu_tilde(mu_tilde)
    return mpf(2) / 3 * (4 * mu / mt) ** (mpf(2) / 3)


def _root(s, t, mt):
    return mpmath.sqrt(mt * s ** (mpf(3) / 2) - t**2)


def _phi_bulk(s, t, mt):
    return -mpf(2) / 3 * mpmath.atan(t / _root(s, t, mt))


def _X_bulk(s, t, mt):
    ph = _phi_bulk(s, t, mt)
    return s * (2 * mpmath.cos(ph) - mpmath.cos(2 * ph))


def _Y_bulk(s, t, mt):
    ph = _phi_bulk(s, t, mt)
    return s * (2 * mpmath.sin(ph) + mpmath.sin(2 * ph))


def _sigma_bulk(s, B):
    return mpmath.sqrt(2 * B**3 * s / 3)


def _kappa_bulk(s, t, mt):
    return t / (2 * s) / _root(s, t, mt)


def bulk_fields(s, t, mu=1, mu_tilde=None, dps=50):
    """Bulk fields at (s, t).  Velocities are mpmath.diff of X^b, Y^b in t at
    fixed s.  Requires t^2 < mu~ s^{3/2}.  Returns dict of mpf:
    phi, X, Y, sigma, kappa, vx, vy, B, plus tangent checks
    (Xs, Ys = d/ds of X^b, Y^b; |X_s| should be 1 and its angle phi)."""
    with mp.workdps(dps):
        s, t, mu = _num(s), _num(t), _num(mu)
        mt = _default_mu_tilde(mu_tilde)
        if not t**2 < mt * s ** (mpf(3) / 2):
            raise ValueError("need t^2 < mu~ s^{3/2}")
        with mp.extradps(10):
            B = bulk_B(mu, mt)
            out = dict(
                phi=_phi_bulk(s, t, mt),
                X=_X_bulk(s, t, mt),
                Y=_Y_bulk(s, t, mt),
                sigma=_sigma_bulk(s, B),
                kappa=_kappa_bulk(s, t, mt),
                vx=mpmath.diff(lambda tt: _X_bulk(s, tt, mt), t),
                vy=mpmath.diff(lambda tt: _Y_bulk(s, tt, mt), t),
                Xs=mpmath.diff(lambda ss: _X_bulk(ss, t, mt), s),
                Ys=mpmath.diff(lambda ss: _Y_bulk(ss, t, mt), s),
                phis=mpmath.diff(lambda ss: _phi_bulk(ss, t, mt), s),
                B=B,
            )
        return {k: +v for k, v in out.items()}


def string_residual(s, t, mu=1, mu_tilde=None, dps=50):
    """(mu X_tt - d/ds(sigma X_s), mu Y_tt - d/ds(sigma Y_s)) for the bulk
    solution, all derivatives by mpmath.diff.  Also returns the scale
    |mu X_tt| + |d/ds(sigma X_s)| per component for judging 'small'."""
    with mp.workdps(dps):
        s, t, mu = _num(s), _num(t), _num(mu)
        mt = _default_mu_tilde(mu_tilde)
        res = {}
        with mp.extradps(10):
            B = bulk_B(mu, mt)
            for name, F in (("x", _X_bulk), ("y", _Y_bulk)):

                def pos_t(tt, F=F):
                    return F(s, tt, mt)

                def flux_of(ss, F=F):
                    return _sigma_bulk(ss, B) * mpmath.diff(lambda u: F(u, t, mt), ss)

                acc = mu * mpmath.diff(pos_t, t, 2)
                flux = mpmath.diff(flux_of, s)
                res["r" + name] = acc - flux
                res["acc_" + name] = acc
                res["flux_" + name] = flux
        return {k: +v for k, v in res.items()}


# ---------------------------------------------------------------------------
# direct check of the splice algebra (eqs. errorx/errory -> bracketx/y,
# eq. jump -> jumpx/jumpy, and the stated A(t) form), from the raw pieces
# ---------------------------------------------------------------------------
def splice_check(c, d2, phi_e, t, mu=1, mu_tilde=None, dps=40):
    """Build X^b and X^e = [s + int int A/mu] (cos, sin) phi_e with the paper's
    s_m (eq. sm) and A (eq. slope), the double time integral done by
    mpmath.quad (Cauchy form int_0^t (t-tau) A(tau)/mu dtau, tau = t x^3), all derivatives by
    mpmath.diff, and evaluate at s = s_m(t):
      * the jump vector J of eq. (jump); the paper says J = -sigma^b(s_m) *
        (jumpx, jumpy) after dividing out the common t^{2/3} factor,
      * the position mismatch X^e - X^b, expected = s_m * (bracketx, brackety),
      * A(t) versus the stated 4/9 mu d^2 (c^2+1)^{2/3} (mu~ t)^{-2/3}.
    sgn = sign(t).  c, d2, phi_e need not solve the jump conditions."""
    with mp.workdps(dps):
        c, d2, phi_e, t = _num(c), _num(d2), _num(phi_e), _num(t)
        mu, mt = _num(mu), _default_mu_tilde(mu_tilde)
        sgn = 1 if t > 0 else -1
        with mp.extradps(15):
            B = bulk_B(mu, mt)

            def sm(tt):  # eq. (sm)
                return ((c**2 + 1) * tt**2 / mt) ** (mpf(2) / 3)

            def A(tt):  # eq. (slope)
                return mpf(4) / 9 * mu * d2 * sm(tt) / tt**2

            def W(tt):
                # Cauchy form int_0^t (t - tau) A(tau)/mu dtau, with tau = t x^3
                # (removes the integrable tau^{-2/3} end-point singularity)
                return mpmath.quad(
                    lambda x: (tt - tt * x**3) * A(tt * x**3) / mu * 3 * tt * x**2, [0, 1]
                )

            def Xe(s, tt):
                return (s + W(tt)) * mpmath.cos(phi_e)

            def Ye(s, tt):
                return (s + W(tt)) * mpmath.sin(phi_e)

            s0 = sm(t)
            smdot = mpmath.diff(sm, t)
            # end-piece t-derivatives: W is smooth for t != 0; use diff of quad
            Wdot = mpmath.diff(W, t)
            J = []
            for Fb, trig in ((_X_bulk, mpmath.cos), (_Y_bulk, mpmath.sin)):

                def of_s(ss, Fb=Fb):
                    return Fb(ss, t, mt)

                def of_t(tt, Fb=Fb):
                    return Fb(s0, tt, mt)

                sb_dsXb = _sigma_bulk(s0, B) * mpmath.diff(of_s, s0)
                se_dsXe = A(t) * s0 * trig(phi_e)  # sigma^e = A s, d_s X^e = e_e
                dtXb = mpmath.diff(of_t, t)
                dtXe = Wdot * trig(phi_e)
                J.append(sb_dsXb - se_dsXe + mu * smdot * (dtXb - dtXe))
            sigb = _sigma_bulk(s0, B)
            jp = (jump_x(c, d2, phi_e), jump_y(c, d2, phi_e, sgn))
            pos = (Xe(s0, t) - _X_bulk(s0, t, mt), Ye(s0, t) - _Y_bulk(s0, t, mt))
            posp = (s0 * bracket_x(c, d2, phi_e), s0 * bracket_y(c, d2, phi_e, sgn))
            A_stated = (
                mpf(4) / 9 * mu * d2 * (c**2 + 1) ** (mpf(2) / 3) * (mt * abs(t)) ** (-mpf(2) / 3)
            )
            out = dict(
                Jx=J[0],
                Jy=J[1],
                sigma_b=sigb,
                minus_sigb_jumpx=-sigb * jp[0],
                minus_sigb_jumpy=-sigb * jp[1],
                posx=pos[0],
                posy=pos[1],
                sm_bracketx=posp[0],
                sm_brackety=posp[1],
                W=W(t),
                d2_sm=d2 * s0,
                Wdot=Wdot,
                d2_smdot=d2 * smdot,
                A=A(t),
                A_stated=A_stated,
                phi_b_at_sm=_phi_bulk(s0, t, mt),
                phi_b_expected=-sgn * mpf(2) / 3 * _theta(c),
            )
        return {k: +v for k, v in out.items()}
