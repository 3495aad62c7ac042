"""Appendix B: the two-straight-segment splice is exact."""

from __future__ import annotations

import math

import numpy as np
import pytest

import stringsplice as ss
from stringsplice import residuals


@pytest.mark.parametrize("kink", [0.0, 0.7, 2.5, -1.0])
def test_exact(kink):
    m = ss.StraightSplice(c2=0.6, phi_b=0.2, kink=kink)
    T = m.half_window
    t = np.array([-0.9, -0.2, 0.05, 0.6]) * T
    sm = m.splice_point(t)
    assert np.all(residuals.jump_residual(m, t).relative < 1e-14)
    assert np.all(residuals.string_residual(m, sm / 2, t, "end").relative < 1e-7)
    assert np.all(residuals.string_residual(m, (sm + 1) / 2, t, "bulk").relative < 1e-7)
    assert np.all(np.abs(residuals.stretch_residual(m, sm / 2, t, "end")) < 1e-10)


def test_scalings():
    """s_m = (c^2/mu) t^(1/2), A^e = (c^2/4) t^(-3/2) (eqs. sm2, slope2)."""
    m = ss.StraightSplice(c2=0.8, params=ss.StringParams(mu=2.0))
    t = 0.3 * m.half_window
    assert float(m.splice_point(t)) == pytest.approx(0.4 * math.sqrt(t), rel=1e-15)
    f = m.evaluate(0.01, t, ("sigma",))
    assert float(f["sigma"]) == pytest.approx(0.2 * t**-1.5 * 0.01, rel=1e-15)


def test_refuses_t0_and_bad_parameters():
    m = ss.StraightSplice()
    with pytest.raises(ss.DomainError, match="t = 0"):
        m.fields([0.5], [0.0])
    with pytest.raises(ss.ParameterError):
        ss.StraightSplice(c2=0.0)
    with pytest.raises(ss.ParameterError):
        ss.StraightSplice(kink=math.nan)


@pytest.mark.parametrize("t", [1e-250, 5e-324])
def test_tiny_times_stay_finite(t):
    m = ss.StraightSplice(c2=0.6, phi_b=0.2, kink=0.7)
    f = m.evaluate(np.array([0.0, 1e-300, 0.5]), t, ("sigma", "vx", "vy"))
    assert np.all(~np.isnan(f["sigma"])) and f["sigma"][0] == 0.0
    assert f["sigma"][1] == pytest.approx(0.15 * (1e-300 / t) / math.sqrt(t), rel=1e-14)
