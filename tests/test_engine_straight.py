"""Appendix B: the two-straight-segment splice is exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
import stencils  # tests/stencils.py: what a finite difference can reach

import stringsplice as ss
from stringsplice import residuals


def _stencil_error(m, s, t, piece):
    """What string_residual's stencils reach at (s, t) (tests/stencils.py): the rounding of
    positions and of sigma (ULPS ulps of |X| + s and of sigma) over its steps, plus the
    truncation 8 (h_t/d)^4, d the distance in t to the nearest singularity, here including
    t = 0, where A ~ |t|^(-3/2); relative to the stress force."""
    step, T = residuals.FD_STEP, m.half_window
    sm = m.splice_point(t)
    hs = step * (s - sm) if piece == "bulk" else step * np.minimum(s, sm - s)
    d = np.minimum(np.abs(m.splice_time(s) - np.abs(t)), T - np.abs(t))
    p = m.evaluate(s, t, ("x", "y", "sigma"), piece=piece)
    dx = stencils.ULPS * stencils.EPS * (np.hypot(p["x"], p["y"]) + s)
    dsigma = stencils.ULPS * stencils.EPS * p["sigma"]
    r = residuals.string_residual(m, s, t, piece)
    rounding = (m.params.mu * stencils.second_difference_rounding(dx, step * d)
                + stencils.first_difference_rounding(dsigma, hs)) / r.scale
    truncation = 8 * (step * d / np.minimum(d, np.abs(t))) ** 4
    return r.relative, rounding + truncation


@pytest.mark.parametrize("kink", [0.0, 0.7, 2.5, -1.0])
def test_exact(kink):
    m = ss.StraightSplice(c2=0.6, phi_b=0.2, kink=kink)
    T = m.half_window
    t = np.array([-0.9, -0.2, 0.05, 0.6]) * T
    sm = m.splice_point(t)
    assert np.all(residuals.jump_residual(m, t).relative < 1e-14)
    for piece, s in (("end", sm / 2), ("bulk", (sm + 1) / 2)):
        residual, error = _stencil_error(m, s, t, piece)
        assert np.all(residual <= error), piece
    # |dX/ds| - 1 on a straight piece: rounding only (X is linear in s), at h = step s_m/2
    p = m.evaluate(sm / 2, t, ("x", "y"), piece="end")
    dx = stencils.ULPS * stencils.EPS * (np.hypot(p["x"], p["y"]) + sm / 2)
    assert np.all(np.abs(residuals.stretch_residual(m, sm / 2, t, "end"))
                  <= stencils.first_difference_rounding(dx, residuals.FD_STEP * sm / 2))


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


@pytest.mark.parametrize("c2,mu,phi_b,kink", [(1.0, 1.0, 0.0, 0.5), (0.6, 2.5, 0.3, -1.2)])
def test_fields_are_the_appendix_formulas(c2, mu, phi_b, kink):
    """Every field against Appendix B written out independently, to 1e-12:
    s_m = c^2 |t|^(1/2)/mu (eq. sm2), A = (c^2/4)|t|^(-3/2) (eq. slope2), sigma = A s on both
    pieces (sigma^b_0 = 0), X = (s + D) e(phi) with D = int int A/mu = -s_m, so that
    dX/dt = -ds_m/dt e and d^2X/dt^2 = (A/mu) e; phi = phi_b on the bulk and
    phi_b - sgn(t) kink on the end."""
    m = ss.StraightSplice(c2=c2, phi_b=phi_b, kink=kink, params=ss.StringParams(mu=mu))
    T = m.half_window
    assert T == pytest.approx((mu * 1.0 / c2) ** 2, rel=1e-15)
    t = m.snapshot_times(11)[:, None]
    s = np.linspace(0.0, 1.0, 41)[None, :]
    f = m.evaluate(s, t, ss.FIELD_NAMES)
    at = np.abs(t)
    sm = c2 * np.sqrt(at) / mu
    A = 0.25 * c2 * at**-1.5
    end = s < sm
    phi = np.where(end, phi_b - np.sign(t) * kink, phi_b)
    dsm = 0.5 * c2 / mu * np.sign(t) / np.sqrt(at)
    want = {
        "sigma": A * s, "kappa": 0 * s + 0 * t, "phi": phi,
        "x": (s - sm) * np.cos(phi), "y": (s - sm) * np.sin(phi),
        "vx": -dsm * np.cos(phi), "vy": -dsm * np.sin(phi),
        "ax": A / mu * np.cos(phi), "ay": A / mu * np.sin(phi),
    }
    for name, w in want.items():
        scale = np.max(np.abs(w)) or 1.0
        assert np.max(np.abs(f[name] - w)) <= 1e-12 * scale, name
    np.testing.assert_allclose(m.splice_point(t[:, 0]), sm[:, 0], rtol=1e-12)


def test_snapshot_times_leave_out_t0():
    """t = 0 is singular: 11 frames give the 10 instants other than 0; 10 frames as usual."""
    m = ss.StraightSplice(c2=1.0, kink=0.5)
    t = m.snapshot_times(11)
    assert t.size == 10 and not np.any(t == 0)
    np.testing.assert_allclose(t, np.delete(np.linspace(-1, 1, 11), 5), atol=1e-15)
    assert m.snapshot_times(10).size == 10
    with pytest.raises(ss.ParameterError, match="t = 0"):
        m.snapshot_times(1)
    m.fields([0.5], t)  # every instant evaluates
    with pytest.raises(ss.DomainError, match="t = 0"):
        m.times_at([-0.5, 0.0])
    np.testing.assert_allclose(m.times_at([-1, -0.5, 0.2]), [-1.0, -0.5, 0.2])


def test_simulate_refuses_the_straight_splice():
    """simulate_model tows by a pseudosolution's bulk: a clear refusal, not AttributeError."""
    from stringsplice.simulate import simulate_model

    with pytest.raises(ss.ParameterError, match="StraightSplice"):
        simulate_model(ss.StraightSplice(c2=1, kink=0.5), n=100)
