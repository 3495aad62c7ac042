"""The numbers docs/paper-audit.md quotes, each asserted (to the digits it quotes)."""

from __future__ import annotations

import math

import mp_paper
import mpmath
import numpy as np
import pytest

import stringsplice as ss
from stringsplice import residuals


def test_where_E_stays_near_fifteen_percent():
    k = np.linspace(0, 1.5, 150001)
    E = ss.solve(k).E
    assert round(float(k[E <= 0.17].max()), 4) == 0.4559
    assert round(float(k[E <= 0.20].max()), 4) == 0.5238
    few = ss.solve(np.linspace(0, 0.45, 4501)).E
    assert (round(float(few.min()), 6), round(float(few.max()), 6)) == (0.153545, 0.168247)
    assert round(float(ss.solve(math.pi / 2 - 1).E), 6) == 0.232459


def test_figure_constants_and_phase_shift():
    sol = ss.solve(4 / 9)
    assert round(float(sol.c), 7) == 0.7143321
    assert round(float(sol.d2), 7) == 1.7601152
    assert round(float(sol.phase_shift), 6) == -2.156244
    assert round(float(sol.phase_shift) / (-2 * math.pi / 3) - 1, 4) == 0.0295


@pytest.mark.parametrize(("kink", "want"), [(0.0, 0.400000), (4 / 9, 0.443133),
                                            (1.2, 0.916906)])
def test_pseudosolution_jump_residual(kink, want):
    ps = ss.Pseudosolution.from_kink(kink)
    t = np.array([-0.9, -0.3, 0.01, 0.5, 0.9]) * ps.half_window
    r = residuals.jump_residual(ps, t).relative
    np.testing.assert_allclose(r, want, atol=5e-7)


@pytest.mark.parametrize(("kink", "want"), [(0.0, 0.6), (4 / 9, 0.664562)])
def test_stress_jump(kink, want):
    ps = ss.Pseudosolution.from_kink(kink)
    t = 0.4 * ps.half_window
    sm = ps.splice_point(t)
    b = ps.evaluate(sm, t, ("sigma",), piece="bulk")["sigma"]
    e = ps.evaluate(sm, t, ("sigma",), piece="end")["sigma"]
    assert round(float(e / b), 6) == want


@pytest.mark.parametrize(("c", "jumpy"), [(10.0, 20.16), (100.0, 200.0), (1000.0, 2000.0)])
def test_the_papers_large_c_limit_fails_jumpy(c, jumpy):
    """phi_e = 0 and d^2 from jumpx = 0: the printed jumpy grows like 2c (independent module)."""
    with mpmath.workdps(30):
        c = mpmath.mpf(c)
        d2 = -mp_paper.jump_x(c, 0, 0) / (mp_paper.jump_x(c, 1, 0) - mp_paper.jump_x(c, 0, 0))
        jy = mp_paper.jump_y(c, d2, 0)
        assert float(mp_paper.jump_x(c, d2, 0)) == pytest.approx(0, abs=1e-25)
        assert float(jy) == pytest.approx(jumpy, rel=5e-4)
        assert float(jy / (c**2 + 1)) == pytest.approx(2 / float(c), rel=1e-2)
