"""The splice constants against the paper's numbers and an independent 40-digit reference.

Reference: tests/reference/splice_reference.json, computed by tests/reference/make_reference.py
by mpmath root-finding on the paper's own jump conditions (not on our closed forms).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import stringsplice as ss
from stringsplice.splice import conditions

RTOL = 1e-12  # issue 2: c, d^2, phi_e and E within 1e-12 relative of the reference
KEYS = ("c", "d2", "phi_e", "phi_b", "E", "phase_shift")
kinks_in_domain = st.floats(min_value=0.0, max_value=math.pi / 2, exclude_max=True)


def rel_err(got: float, want: float) -> float:
    return abs(got - want) / abs(want) if want != 0 else abs(got)


def test_continuous_tangents_paper_values():
    sol = ss.solve(0.0)
    assert sol.c == 0.0
    assert abs(sol.d2 - 12 / 5) <= 1e-14 * 2.4
    assert abs(sol.E - 1 / 6) <= 1e-14 / 6
    assert sol.phi_e == sol.phi_b  # continuous tangents: no kink
    assert abs(sol.phase_shift + 2 * math.pi / 3) <= 1e-14  # "≈ -2π/3"


def test_kinked_figure_values():
    """Figure captions: a kink of 4/9 rad gives c = 0.714, d^2 = 1.76, E ≈ 1/6."""
    sol = ss.solve(4 / 9)
    assert round(float(sol.c), 3) == 0.714
    assert round(float(sol.d2), 2) == 1.76
    assert abs(sol.E - 1 / 6) < 1e-4
    assert abs(sol.phase_shift + 2 * math.pi / 3) < 0.07  # "≈ -2π/3" in both figures


@pytest.mark.parametrize("precision", ["double", "high"])
def test_against_reference_table(reference, precision):
    rows = reference["kinks"]
    kinks = np.array([float(r["kink"]) for r in rows])
    sol = ss.solve(kinks, precision=precision, digits=40)
    with mpmath.workdps(50):  # compare mpf values at 50 digits
        tol = RTOL if precision == "double" else mpmath.mpf("1e-35")
        _compare(rows, sol, precision, tol)


def _compare(rows, sol, precision, tol):
    for key in KEYS:
        got = np.asarray(getattr(sol, key))
        for i, r in enumerate(rows):
            want = mpmath.mpf(r[key])
            g = got[i] if precision == "high" else float(got[i])
            err = abs(g - want) / abs(want) if want != 0 else abs(g)
            assert err <= tol, (key, r["label"], g, r[key])


def test_reference_covers_the_extremes(reference):
    labels = {r["label"] for r in reference["kinks"]}
    for need in ("0", "1e-12", "pi/2-1e-6", "pi/2-1e-9"):
        assert any(need in lab for lab in labels), need


def test_vectorized_shapes_and_scalars():
    k = np.linspace(0, 1.5, 12).reshape(3, 4)
    sol = ss.solve(k)
    for key in KEYS:
        assert np.shape(getattr(sol, key)) == (3, 4)
    one = ss.solve(0.3)
    assert np.ndim(one.c) == 0
    assert float(sol[1, 2].c) == float(ss.solve(k[1, 2]).c)


def test_input_not_modified():
    k = np.array([0.1, 0.2])
    ss.solve(k)
    assert k.tolist() == [0.1, 0.2]


@pytest.mark.parametrize("bad", [-1e-300, -0.1, math.pi / 2, 2.0, math.nan, math.inf, -math.inf])
def test_out_of_range_kinks(bad):
    with pytest.raises(ss.KinkOutOfRange) as info:
        ss.solve(bad)
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    assert "0 <= kink < pi/2" in msg and "\n" not in msg
    with pytest.raises(ss.KinkOutOfRange):
        ss.solve([0.1, bad, 0.2])


@pytest.mark.parametrize("bad,reason", [(-0.1, "negative"), (-1e-300, "negative"),
                                        (math.pi / 2, "too large"), (2.0, "too large"),
                                        (math.nan, "not finite"), (-math.inf, "not finite")])
def test_out_of_range_kink_carries_its_data(bad, reason):
    # what a caller (the CLI) formats its own message from: value, bounds, reason
    with pytest.raises(ss.KinkOutOfRange) as info:
        ss.solve([0.1, bad])
    e = info.value
    assert e.reason == reason
    assert (e.low, e.high) == (0.0, math.pi / 2) and e.high == ss.KINK_MAX
    assert e.kink == bad or (math.isnan(bad) and math.isnan(e.kink))
    assert str(e) == e.message() and e.message("4/9 (typed)").startswith("kink 4/9 (typed) is ")
    assert e.message("x") == str(e).replace(f"kink {bad!r} ", "kink x ", 1)


@given(
    c=st.floats(1e-3, 1e3),
    d2=st.floats(0.01, 5),
    pe=st.floats(-math.pi, math.pi),
    sign=st.sampled_from([1, -1]),
)
def test_rewritten_conditions_equal_the_papers_literal_forms(c, d2, pe, sign):
    """Our cancellation-free rewrite of the (c^2+1)/c [...] terms equals the printed
    eqs. jumpx, jumpy, bracketx, brackety, evaluated literally at 40 digits."""
    import mp_paper

    got = conditions(c, d2, pe, sign=sign)
    with mpmath.workdps(40):
        want = {
            "jump_x": mp_paper.jump_x(c, d2, pe),  # printed without sgn(t)
            "jump_y": mp_paper.jump_y(c, d2, pe, sgn=sign),
            "x_err": mp_paper.bracket_x(c, d2, pe),
            "y_err": mp_paper.bracket_y(c, d2, pe, sgn=sign),
        }
        # the common scale of each condition's terms, for an absolute tolerance
        scale = 1.25 * d2 * (c * c + 1) + 3 + 2 / math.sin(math.atan(1 / c))
        for key, w in want.items():
            assert abs(float(getattr(got, key)) - float(w)) <= 1e-14 * scale, key


@given(kinks_in_domain)
@example(0.0)
@example(1e-12)
@example(5e-324)
@example(math.pi / 2 - 1e-6)
@example(np.nextafter(math.pi / 2, 0))
def test_solution_satisfies_the_jump_conditions(kink):
    sol = ss.solve(kink)
    for v in (sol.c, sol.d2, sol.phi_e, sol.E, sol.accel_prefactor, sol.half_window):
        assert np.isfinite(v)
    assert sol.c >= 0 and sol.d2 > 0
    cond = conditions(sol.c, sol.d2, sol.phi_e)
    scale = 1.25 * sol.d2 * (1 + sol.c**2) + 3  # the largest term of either condition
    assert abs(cond.jump_x) <= 1e-14 * scale
    assert abs(cond.jump_y) <= 1e-14 * scale
    # eq. properr from the brackets equals the cancellation-free E
    assert math.hypot(cond.x_err, cond.y_err) / sol.d2 == pytest.approx(sol.E, rel=1e-12,
                                                                        abs=1e-14)


@given(st.floats(min_value=1e-6, max_value=math.pi / 2 - 1e-6))
@pytest.mark.slow  # mpmath live; the 40-digit reference table stays
def test_live_mpmath_agrees(kink):
    """A few kinks at random, solved live by the independent mpmath reference."""
    import mp_paper

    ref = mp_paper.solve_conditions(kink, dps=30)
    sol = ss.solve(kink)
    for key in ("c", "d2", "phi_e", "E"):
        assert rel_err(float(getattr(sol, key)), float(ref[key])) <= RTOL




def test_error_minimum(reference):
    ref = reference["error_minimum"]
    m = ss.error_minimum()
    assert m.converged
    assert abs(m.kink - float(ref["kink"])) <= 1e-10  # issue 2: locate it to 1e-10
    assert rel_err(float(m.E), float(ref["E"])) <= RTOL
    assert abs(m.kink - 1 / 3) < 0.01  # "a tangent discontinuity of about 1/3 radian"
    # it is a minimum: neighbours on both sides are higher
    assert ss.solve(m.kink - 1e-4).E > m.E < ss.solve(m.kink + 1e-4).E
    h = ss.error_minimum(precision="high", digits=40)
    with mpmath.workdps(50):
        assert abs(h.kink - mpmath.mpf(ref["kink"])) < mpmath.mpf("1e-35")
        assert abs(h.E - mpmath.mpf(ref["E"])) < mpmath.mpf("1e-35")
    assert h.converged


def test_root_finder_reports_not_converging():
    # converged is the root finder's own verdict: cut off early, it says so (and still
    # keeps the root bracketed), instead of claiming convergence
    from stringsplice.optimum import _illinois

    f = lambda x: x**3 - 2.0  # noqa: E731  root 2^(1/3), independent of the engine's h
    root, iterations, calls, converged = _illinois(f, 0.0, 2.0, 4e-16, maxiter=3)
    assert (iterations, converged) == (3, False)
    assert 0.0 < root < 2.0
    root, _, _, converged = _illinois(f, 0.0, 2.0, 4e-16)
    assert converged and root == pytest.approx(2.0 ** (1 / 3), rel=1e-15)


def test_error_minimum_tolerance_is_checked():
    with pytest.raises(ss.ParameterError):
        ss.error_minimum(rtol=1e-17)
    loose = ss.error_minimum(rtol=1e-6)
    assert abs(loose.kink - ss.error_minimum().kink) < 1e-5
    assert loose.iterations <= ss.error_minimum().iterations


def test_paper_claims_about_E():
    """'E hovers at a bit more than fifteen percent for kinks less than about pi/2 - 1 ...
    growing large outside it': true up to ~0.45 rad; at pi/2 - 1 itself E is already 0.23."""
    k = np.linspace(0, 0.45, 451)
    E = ss.solve(k).E
    assert E.min() > 0.15 and E.max() < 0.17
    assert 0.23 < ss.solve(math.pi / 2 - 1).E < 0.24
    far = ss.solve(np.array([1.0, 1.2, 1.5])).E
    assert np.all(np.diff(far) > 0) and far[-1] > 10


def test_high_precision_digits_validated():
    with pytest.raises(ss.ParameterError):
        ss.solve(0.1, precision="high", digits=3)
    with pytest.raises(ss.ParameterError):
        ss.solve(0.1, precision="quad")  # type: ignore[arg-type]


def test_high_precision_takes_decimal_kinks():
    """Near pi/2, c = 1.5 tan(kink) amplifies the kink's float64 rounding; a decimal kink in
    high precision keeps the digits: pi/2 - 1e-9 gives c = 1.5e9 (1 - O(1e-18))."""
    with mpmath.workdps(60):
        k = mpmath.pi / 2 - mpmath.mpf("1e-9")
        sol = ss.solve(mpmath.nstr(k, 50), precision="high", digits=40)
        import mp_paper

        want = mp_paper.solve_conditions(k, dps=60)["c"]  # independent findroot, 60 digits
        assert abs(sol.c / want - 1) < mpmath.mpf("1e-38")
        f64 = ss.solve(float(k), precision="high", digits=40)  # the float64 kink, exactly
        assert abs(f64.c / want - 1) > mpmath.mpf("1e-8")  # its rounding, not the solver's
    with pytest.raises(ss.KinkOutOfRange, match="not a number"):
        ss.solve("abc", precision="high")
    with pytest.raises(ss.KinkOutOfRange):
        ss.solve("1.6", precision="high")


@given(st.floats(0.05, 1.0))
def test_derivative_identity_of_the_minimum(sa):
    """dE^2/d(sa) = 5 h(sa)/(2 sa^3 R^5) (optimum.py) against mpmath's numerical derivative of
    the closed-form E^2(sa), which in turn equals E^2 from the solver (checked here too)."""
    from stringsplice.optimum import _h

    with mpmath.workdps(40):
        def e2(x):
            r = mpmath.sqrt(4 + 5 * x * x)
            return (100 + 93 * x**2 - 40 * x**4 - 5 * x * r * (19 - 10 * x**2)) / (
                8 * x**2 * r**4)

        x = mpmath.mpf(sa)
        r = mpmath.sqrt(4 + 5 * x * x)
        num = mpmath.diff(e2, x)
        assert abs(num - 5 * _h(x, mpmath.sqrt) / (2 * x**3 * r**5)) <= 1e-30 * (1 + abs(num))
        kink = float(mpmath.atan(2 * mpmath.sqrt(1 - x * x) / (3 * x)))
        assert float(ss.solve(kink).E) ** 2 == pytest.approx(float(e2(x)), rel=1e-12)


def test_high_precision_exact_parameters():
    """With mu_tilde given as the fraction 16/9, T = sqrt(mu~/(c^2+1)) is 4/3 to all digits
    for continuous tangents; from the float64 16/9 it is only good to ~1e-16."""
    with mpmath.workdps(50):
        exact = ss.solve(0.0, precision="high", digits=40, exact_params={"mu_tilde": "16/9"})
        assert abs(exact.half_window - mpmath.mpf(4) / 3) < mpmath.mpf("1e-45")
        f64 = ss.solve(0.0, precision="high", digits=40)
        assert abs(f64.half_window - mpmath.mpf(4) / 3) > mpmath.mpf("1e-18")
    with pytest.raises(ss.ParameterError, match="does not round"):
        ss.solve(0.1, precision="high", exact_params={"mu_tilde": "2"})
    with pytest.raises(ss.ParameterError, match="only with precision='high'"):
        ss.solve(0.1, exact_params={"mu": "1"})


@pytest.mark.parametrize(("name", "value"), [("length", 1e-300), ("length", 1e300),
                                             ("mu_tilde", 1e-300), ("mu_tilde", 1e300)])
def test_extreme_parameters_stay_finite(name, value):
    sol = ss.solve([0.0, 1.0], ss.StringParams(**{name: value}))
    assert np.all(np.isfinite(sol.half_window)) and np.all(sol.half_window > 0)
    assert np.all(np.isfinite(sol.accel_prefactor))
    ps = ss.Pseudosolution(sol[1])
    assert float(ps.splice_time(ps.params.length)) == ps.half_window


def test_unrepresentable_parameters_are_refused():
    with pytest.raises(ss.ParameterError, match="too extreme"):
        ss.solve(0.3, ss.StringParams(length=1e308, mu_tilde=1e308))  # T = 1e385
