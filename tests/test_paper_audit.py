"""The numbers docs/paper-audit.md quotes, each checked against an independent reference.

The references are never stringsplice's own output: the paper's printed values, the module
tests/reference/mp_paper.py (mpmath root-finding on the paper's printed equations, written
without looking at stringsplice), its checked-in 40-digit table tests/reference/
splice_reference.json (the ``reference`` fixture), and closed forms evaluated here in mpmath
from the paper's formulas. Each test checks two things: the number the document quotes
equals the reference to the digits it quotes, and the code agrees with the reference to a
stated tolerance.
"""

from __future__ import annotations

import math

import mp_paper
import mpmath
import numpy as np
import pytest
from bounds import close

import stringsplice as ss
from stringsplice import residuals

#: The code against the 30-digit references: float64 closed forms, a few ulps.
RTOL = 1e-14


def quoted(value: float, text: str) -> bool:
    """Whether ``text``, a number as the document prints it, is ``value`` rounded to the
    digits ``text`` shows."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return f"{value:.{decimals}f}" == text


def row(reference: dict, kink: float) -> dict[str, mpmath.mpf]:
    """The 40-digit reference table's row for the float64 ``kink``, as mpf."""
    (r,) = [r for r in reference["kinks"] if float(r["kink"]) == kink]
    with mpmath.workdps(40):
        return {k: mpmath.mpf(v) for k, v in r.items() if k not in ("label", "kink_exact")}


def ref_E(kink: float | mpmath.mpf) -> mpmath.mpf:
    """E(kink) from the independent module, 30 digits."""
    with mpmath.workdps(30):
        return mp_paper.E_of_kink(mpmath.mpf(kink))


def crossing(level: float, bracket: tuple[float, float]) -> float:
    """The kink in ``bracket`` where the reference E(kink) rises through ``level`` (to
    about 1e-12: 18 digits carry it)."""
    with mpmath.workdps(18):
        return float(mpmath.findroot(lambda k: mp_paper.E_of_kink(k) - level, bracket,
                                     solver="anderson", tol=1e-24))


GRID = np.linspace(0, 1.5, 150001)  # spacing 1e-5, as studies/paper_audit.py reports


@pytest.mark.parametrize(("level", "text"), [(0.17, "0.4559"), (0.20, "0.5238")])
def test_where_E_stays_near_fifteen_percent(level, text):
    # §3: "E <= 0.17 only up to 0.4559, <= 0.20 up to 0.5238"
    k = crossing(level, (float(text) - 1e-4, float(text) + 1e-4))
    assert quoted(k, text)
    # the code's grid sees the same crossing, to the grid's spacing
    last = float(GRID[ss.solve(GRID).E <= level].max())
    assert k - 1e-5 <= last <= k


def test_E_range_below_045_and_at_pi_2_minus_1(reference):
    # §3: "E in [0.1535, 0.1682] on [0, 0.45]" (table: 0.153545, 0.168247) and E(pi/2-1)
    least = mpmath.mpf(reference["error_minimum"]["E"])
    E0 = row(reference, 0.0)["E"]
    most = max(E0, ref_E(0.45))  # E has one minimum in between (§4)
    assert E0 == pytest.approx(1 / 6, rel=1e-25)  # the paper's "about 1/6", exactly
    assert quoted(float(least), "0.153545") and quoted(float(least), "0.1535")
    assert quoted(float(most), "0.168247") and quoted(float(most), "0.1682")
    E = ss.solve(np.linspace(0, 0.45, 4501)).E
    # a grid of step h = 1e-4 finds the least E to within E'' (h/2)^2 / 2 above it
    k = float(reference["error_minimum"]["kink"])
    d2E = float(np.diff(ss.solve(k + np.array([-1e-3, 0.0, 1e-3])).E, 2)[0]) / 1e-6  # 1.25
    close(E.min(), float(least), atol=d2E * (1e-4 / 2) ** 2 / 2, why="the grid's least E")
    assert float(E.max()) == pytest.approx(float(most), rel=RTOL)
    far = row(reference, math.pi / 2 - 1)["E"]
    assert quoted(float(far), "0.232459") and quoted(float(far), "0.2325")
    assert float(ss.solve(math.pi / 2 - 1).E) == pytest.approx(float(far), rel=RTOL)


def test_figure_constants_and_phase_shift(reference):
    # the paper prints c = 0.714, d^2 = 1.76 for the kink 4/9 (Figures 1, 2)
    ref = row(reference, 4 / 9)
    assert quoted(float(ref["c"]), "0.714") and quoted(float(ref["d2"]), "1.76")
    assert quoted(float(ref["c"]), "0.7143321") and quoted(float(ref["d2"]), "1.7601152")
    sol = ss.solve(4 / 9)
    for key in ("c", "d2", "phi_e", "E"):
        assert float(getattr(sol, key)) == pytest.approx(float(ref[key]), rel=RTOL)
    # §5: phase shift 2 phi_e, "-2.156244, 2.95% more than 2 pi/3"
    shift = 2 * ref["phi_e"]
    assert quoted(float(shift), "-2.156244")
    assert quoted(float(shift / (-2 * mpmath.pi / 3) - 1), "0.0295")
    assert float(sol.phase_shift) == pytest.approx(float(shift), rel=RTOL)
    # continuous tangents: "c = 0, d^2 = 2.4", and the phase shift is exactly -2 pi/3
    flat = ss.solve(0.0)
    assert (float(flat.c), float(flat.d2)) == (0.0, pytest.approx(2.4, rel=RTOL))
    assert float(flat.phase_shift) == pytest.approx(-2 * math.pi / 3, rel=RTOL)


def pseudo_jump(ref: dict[str, mpmath.mpf], t: float) -> float:
    """|eq. jump| / its largest term for the pseudosolution at s_m(t), t > 0, in mpmath.

    From the paper: s_m (eq. sm), sigma^b = (2 B^3 s/3)^(1/2), sigma^e = A s with
    A = (4/9) mu d^2 s_m / t^2 (eq. slope), and the end piece X^b(s_m) + (s - s_m) e(phi_e)
    (X^e minus X^err), whose velocity at s_m differs from the bulk's by -s_m' (e_b - e).
    So J = sigma^b e_b - sigma^e e - mu s_m'^2 (e_b - e) with mu = 1. ``ref``: the
    reference table's c, d2, phi_e, phi_b for the kink.
    """
    with mpmath.workdps(30):
        c, d2 = ref["c"], ref["d2"]
        mt = mpmath.mpf(16) / 9

        def sm(tt: mpmath.mpf) -> mpmath.mpf:
            return ((c**2 + 1) * tt**2 / mt) ** (mpmath.mpf(2) / 3)

        t = mpmath.mpf(t)
        s0, sdot = sm(t), mpmath.diff(sm, t)
        sig_b = mpmath.sqrt(2 * mp_paper.bulk_B() ** 3 * s0 / 3)
        sig_e = mpmath.mpf(4) / 9 * d2 * s0 / t**2 * s0
        eb = mpmath.matrix([mpmath.cos(ref["phi_b"]), mpmath.sin(ref["phi_b"])])
        e = mpmath.matrix([mpmath.cos(ref["phi_e"]), mpmath.sin(ref["phi_e"])])
        terms = [sig_b * eb, -sig_e * e, -(sdot**2) * (eb - e)]
        J = terms[0] + terms[1] + terms[2]
        return float(mpmath.norm(J) / max(mpmath.norm(v) for v in terms))


@pytest.mark.parametrize(("kink", "text"), [(0.0, "0.400000"), (4 / 9, "0.443133"),
                                            (1.2, "0.916906")])
def test_pseudosolution_jump_residual(reference, kink, text):
    # §6: "0.400000 / 0.443133 / 0.916906 at every t"
    ps = ss.Pseudosolution.from_kink(kink)
    T = ps.half_window
    want = [pseudo_jump(row(reference, kink), f * T) for f in (0.01, 0.5, 0.9)]
    assert all(quoted(w, text) for w in want)  # the same at every t, to the digits quoted
    got = residuals.jump_residual(ps, np.array([-0.9, -0.3, 0.01, 0.5, 0.9]) * T).relative
    np.testing.assert_allclose(got, want[0], rtol=1e-12)


@pytest.mark.parametrize(("kink", "text"), [(0.0, "0.6"), (4 / 9, "0.664562")])
def test_stress_jump(reference, kink, text):
    # §6: sigma^e(s_m)/sigma^b(s_m) = d^2 (c^2 + 1)/4, from eqs. sm and slope and sigma^b
    ref = row(reference, kink)
    with mpmath.workdps(30):
        want = float(ref["d2"] * (ref["c"] ** 2 + 1) / 4)
    assert quoted(want, text)
    ps = ss.Pseudosolution.from_kink(kink)
    t = 0.4 * ps.half_window
    sm = ps.splice_point(t)
    b = ps.evaluate(sm, t, ("sigma",), piece="bulk")["sigma"]
    e = ps.evaluate(sm, t, ("sigma",), piece="end")["sigma"]
    assert float(e / b) == pytest.approx(want, rel=1e-13)


@pytest.mark.parametrize(("c", "jumpy"), [(10.0, 20.16), (100.0, 200.0), (1000.0, 2000.0)])
def test_the_papers_large_c_limit_fails_jumpy(c, jumpy):
    """phi_e = 0 and d^2 from jumpx = 0: the printed jumpy grows like 2c (independent module)."""
    with mpmath.workdps(30):
        c = mpmath.mpf(c)
        d2 = -mp_paper.jump_x(c, 0, 0) / (mp_paper.jump_x(c, 1, 0) - mp_paper.jump_x(c, 0, 0))
        jy = mp_paper.jump_y(c, d2, 0)
        assert float(mp_paper.jump_x(c, d2, 0)) == pytest.approx(0, abs=1e-25)
        # the printed value's rounding: half a unit in its 4th digit, at most 5e-4 of it
        # (20.16 is 20.1551)
        close(float(jy), jumpy, rtol=5e-4, why="the paper's printed digits")
        # the limit's next term is relative O(1/c^2) (-0.22/c^2)
        assert float(jy / (c**2 + 1)) == pytest.approx(2 / float(c), rel=1 / float(c) ** 2)
