"""stringsplice.gci: Roache's grid-convergence index on hand-computed level sequences
(every expected number below is worked out in the comment beside it)."""

from __future__ import annotations

import math

import pytest

from stringsplice.gci import (
    FORMAL_ORDER,
    ORDER_FLOOR,
    SAFETY,
    SAFETY_LOW,
    SANE_ORDERS,
    convergence,
    observed_order,
)


def test_a_monotone_first_order_series_takes_roache_s_factor() -> None:
    # v_N = 1 + 1/N at N = 1, 2, 4: 2, 1.5, 1.25; e21 = -0.5, e32 = -0.25, R = 1/2, p = 1,
    # the formal order: GCI = 1.25 * 0.25 / (2^1 - 1) = 0.3125 >= the true error 0.25;
    # Richardson 1.25 - 0.25 / 1 = 1 exactly
    c = convergence([2.0, 1.5, 1.25])
    assert c.converged and c.kind == "monotone" and SANE_ORDERS == (0.9, 1.1)
    assert c.order == pytest.approx(1.0, abs=1e-14) and c.safety == SAFETY == 1.25
    assert c.uncertainty == pytest.approx(0.3125, rel=1e-14)
    assert c.richardson == pytest.approx(1.0, abs=1e-14)
    assert abs(c.value - 1.0) <= c.uncertainty
    assert c.brief() == "± 0.31 (order 1.00)"


def test_a_monotone_second_order_series_is_held_to_the_formal_order() -> None:
    # v_N = 1 + 1/N^2 at N = 1, 2, 4: 2, 1.25, 1.0625; e32 = -0.1875, p = 2 > 1.1: Fs = 3
    # with p' = FORMAL_ORDER = 1: 3 * 0.1875 / 1 = 0.5625; Richardson at the observed 2: 1
    c = convergence([2.0, 1.25, 1.0625])
    assert FORMAL_ORDER == 1.0
    assert c.converged and c.order == pytest.approx(2.0, abs=1e-14)
    assert c.safety == SAFETY_LOW == 3.0
    assert c.uncertainty == pytest.approx(0.5625, rel=1e-14)
    assert c.richardson == pytest.approx(1.0, abs=1e-14)
    assert "clipped to 1" in c.reason


def test_a_monotone_half_order_series_covers_its_error() -> None:
    # v_N = 1 + N^(-1/2) at N = 1, 2, 4: 2, 1 + 2^(-1/2), 1.5; p = 0.5 (the floor, still
    # converged, outside 0.9..1.1): 3 e32 / (2^0.5 - 1) = 3 * 0.20711 / 0.41421 = 1.5,
    # against the true error 0.5
    v = [1 + n**-0.5 for n in (1, 2, 4)]
    c = convergence(v)
    assert c.converged and c.order == pytest.approx(0.5, abs=1e-12)
    e32 = abs(v[2] - v[1])
    assert c.uncertainty == pytest.approx(3 * e32 / (math.sqrt(2) - 1), rel=1e-12)
    assert c.uncertainty == pytest.approx(1.5, rel=1e-12)
    assert abs(c.value - 1.0) < c.uncertainty


def test_an_order_below_the_floor_is_not_converged() -> None:
    # e21 = 0.1, e32 = 0.1 * 2^-0.2: p = 0.2 < ORDER_FLOOR = 0.5: no bar
    v = [1.0, 1.1, 1.1 + 0.1 * 2**-0.2]
    c = convergence(v)
    assert ORDER_FLOOR == 0.5
    assert not c.converged and math.isnan(c.uncertainty) and math.isnan(c.richardson)
    assert c.order == pytest.approx(0.2, abs=1e-12)
    assert c.reason == "not converged (order 0.20)"
    assert c.brief() == "not converged (order 0.20)"


def test_an_oscillating_series_that_shrinks_takes_the_formal_order() -> None:
    # 1.0, 1.1, 1.05: e21 = 0.1, e32 = -0.05, R = -1/2: the last change taken as at least
    # half the one before, max(0.05, 0.1 / 2) = 0.05, at order 1 with Fs = 3: 0.15
    c = convergence([1.0, 1.1, 1.05])
    assert c.converged and c.kind == "oscillatory" and c.safety == SAFETY_LOW == 3.0
    assert c.uncertainty == pytest.approx(0.15, rel=1e-12)
    assert math.isnan(c.richardson)  # no asymptotic order to extrapolate with
    # a last change much smaller than the one before: 1.0, 1.2, 1.19: max(0.01, 0.1) * 3
    assert convergence([1.0, 1.2, 1.19]).uncertainty == pytest.approx(0.3, rel=1e-12)
    # a geometric oscillation e_k = (-1/2)^k: levels 1, -0.5, 0.25 about the limit 0;
    # 0.25 <= 3 * max(0.75, 0.75)
    g = convergence([1.0, -0.5, 0.25])
    assert g.converged and abs(g.value) <= g.uncertainty


def test_an_oscillation_that_does_not_shrink_is_not_converged() -> None:
    # e21 = 0.1, e32 = -0.15: the change grew 1.5-fold
    c = convergence([1.0, 1.1, 0.95])
    assert not c.converged and c.kind == "oscillatory"
    assert c.reason == "not converged (oscillating: the change grew 1.5-fold)"


def test_a_diverging_series_is_not_converged() -> None:
    # e21 = 0.1, e32 = 0.2: R = 2
    c = convergence([1.0, 1.1, 1.3])
    assert not c.converged and c.kind == "divergent" and math.isnan(c.uncertainty)
    assert c.reason == "not converged (diverging: the change grew 2-fold)"


def test_an_order_above_the_sane_range_takes_the_low_safety_factor_at_the_formal_order(
) -> None:
    # v_N = 1 + N^-3 at N = 1, 2, 4: 2, 1.125, 1.015625; p = 3: Fs = 3 with p' = 1,
    # GCI = 3 * 0.109375 / 1 = 0.328125
    c = convergence([2.0, 1.125, 1.015625])
    assert c.converged and c.order == pytest.approx(3.0, abs=1e-12) and c.safety == 3.0
    assert c.uncertainty == pytest.approx(0.328125, rel=1e-12)
    assert "clipped to 1" in c.reason


def test_two_levels_assume_first_order_with_the_low_safety_factor() -> None:
    # |e21| = 0.1: 3 * 0.1 / (2^1 - 1) = 0.3
    c = convergence([1.0, 1.1])
    assert c.converged and c.kind == "two levels" and math.isnan(c.order)
    assert c.uncertainty == pytest.approx(0.3, rel=1e-12)
    assert c.brief() == "± 0.3"


def test_exact_and_undefined_levels() -> None:
    c = convergence([0.5, 0.5, 0.5])
    assert c.converged and c.kind == "exact" and c.uncertainty == 0.0
    # the last change exactly 0 but not the one before: taken as e21 / 2 at p' = 1 with
    # Fs = 3: 3 * (0.1 / 2) / 1 = 0.15, not a bar of 0
    z = convergence([1.0, 1.1, 1.1])
    assert z.converged and z.uncertainty == pytest.approx(0.15, rel=1e-12)
    n = convergence([1.0, math.nan, 1.0])
    assert not n.converged and n.kind == "undefined"
    with pytest.raises(ValueError):
        convergence([1.0])


def test_more_levels_use_the_last_three() -> None:
    v = [5.0, 2.0, 1.5, 1.25]
    assert convergence(v).uncertainty == convergence(v[1:]).uncertainty
    assert observed_order(v) == pytest.approx(1.0, abs=1e-14)
