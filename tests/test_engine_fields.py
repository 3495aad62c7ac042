"""Bulk and pseudosolution fields: the reference table, symmetries, extremes, field checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
import stencils  # tests/stencils.py: what a finite difference can reach
from hypothesis import example, given
from hypothesis import strategies as st

import stringsplice as ss
from stringsplice import bulk, residuals
from stringsplice.params import StringParams

FIELD_TOL = 1e-13  # relative (absolute near zero), float64 fields vs the 40-digit table


def _params(block) -> StringParams:
    mt = block["mu_tilde"]
    if "/" in mt:
        n, d = mt.split("/")
        mt_val = float(n) / float(d)
    else:
        mt_val = float(mt)
    return StringParams(mu=float(block["mu"]), mu_tilde=mt_val)


def test_bulk_fields_against_reference(reference):
    for block in reference["bulk"]:
        p = _params(block)
        for pt in block["points"]:
            s, t = float(pt["s"]), float(pt["t"])
            w = bulk.root(s, t, p.mu_tilde)
            phi = bulk.angle(t, w)
            x, y = bulk.position(s, phi)
            vx, vy = bulk.velocity(s, phi, p)
            got = {
                "phi": phi, "X": x, "Y": y, "sigma": bulk.stress(s, p),
                "kappa": bulk.curvature(s, t, w), "vx": vx, "vy": vy,
            }
            for key, g in got.items():
                want = float(pt[key])
                scale = max(abs(want), 1e-300)
                # absolute tolerance for values that vanish at t = 0 or are tiny at t = 1e-12
                tol = FIELD_TOL * max(scale, abs(float(pt["X"])) if key in "XY" else scale)
                assert abs(float(g) - want) <= tol, (key, s, t, float(g), want)


def test_bulk_solves_the_string_equation_in_the_reference(reference):
    """The table's mpmath residual of eq. vectorwave is ~0: the paper's bulk solution and
    the relation sigma^b = (16 mu/(9 mu_tilde)) s^(1/2) are consistent."""
    for block in reference["bulk"]:
        for pt in block["points"]:
            assert abs(float(pt["string_residual_x"])) < 1e-30
            assert abs(float(pt["string_residual_y"])) < 1e-30


def test_paper_claim_about_the_t0_velocity_is_off_by_a_factor_s(reference):
    """The paper: dY^b/dt ≈ -8/(3 sqrt(mu~ s^(3/2))) as t -> 0. The derivative is that times s
    (they agree only at s = 1): see docs/paper-audit.md."""
    block = reference["bulk"][0]
    p = _params(block)
    for pt in block["points"]:
        if pt["t_label"] != "0":
            continue
        s = float(pt["s"])
        claim = -8 / (3 * math.sqrt(p.mu_tilde * s**1.5))
        assert float(pt["vy"]) == pytest.approx(claim * s, rel=1e-14)
        _, vy = bulk.velocity(s, 0.0, p)
        assert float(vy) == pytest.approx(claim * s, rel=1e-14)


def test_bulk_outside_its_domain_raises():
    with pytest.raises(ss.DomainError):
        bulk.root(0.1, 1.0, 16 / 9)


KINKS = [0.0, 1e-12, 4 / 9, math.pi / 2 - 1, 1.5, math.pi / 2 - 1e-6]


@pytest.mark.parametrize("kink", KINKS)
@pytest.mark.parametrize("scene", ["sym", "pull", "none"])
def test_fields_finite_at_the_extremes(kink, scene):
    ps = ss.Pseudosolution.from_kink(kink, scene=scene)
    T = ps.half_window
    t = np.array([-T, -T / 5, -1e-12 * T, 0.0, 1e-12 * T, T / 5, T])
    sm = ps.splice_point(t)
    sc = bulk.critical_s(t, ps.params.mu_tilde)
    s = np.unique(np.concatenate([np.linspace(0, 1, 101), sm[sm <= 1], sc[sc <= 1]]))
    f = ps.fields(s, t, ss.FIELD_NAMES)
    for name in ("x", "y", "phi", "sigma", "vx", "vy"):
        assert np.all(np.isfinite(f.values[name])), name
    # infinities only where the mathematics has them
    kinf = ~np.isfinite(f.kappa)
    if kink == 0.0:  # continuous tangents: kappa diverges at the splice for t != 0
        S, Tt = np.meshgrid(s, t)
        assert np.all(np.isclose(S[kinf], ps.splice_point(Tt[kinf]), rtol=0, atol=0))
    else:
        assert not kinf.any()
    ainf = ~np.isfinite(f.ax) | ~np.isfinite(f.ay)
    S, Tt = np.meshgrid(s, t)
    ok = ((S == 0) & (Tt == 0)) | ((kink == 0.0) & (S == ps.splice_point(Tt)))
    assert np.all(ok[ainf])
    assert not np.isnan(f.ax).any() and not np.isnan(f.ay).any()


@pytest.mark.parametrize("kink", [0.0, 4 / 9, 1.2])
def test_mirror_symmetry(kink):
    """t -> -t reflects the pseudosolution (scene none) in the x axis."""
    ps = ss.Pseudosolution.from_kink(kink, scene="none")
    T = ps.half_window
    s = np.linspace(0, 1, 57)
    t = np.linspace(0.01, 1, 9) * T
    a = ps.fields(s, t, ("x", "y", "phi", "sigma", "kappa", "vx", "vy"))
    b = ps.fields(s, -t, ("x", "y", "phi", "sigma", "kappa", "vx", "vy"))
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.y, -b.y)
    np.testing.assert_array_equal(a.phi, -b.phi)
    np.testing.assert_array_equal(a.sigma, b.sigma)
    np.testing.assert_array_equal(a.kappa, -b.kappa)
    np.testing.assert_array_equal(a.vx, -b.vx)
    np.testing.assert_array_equal(a.vy, b.vy)


@given(kink=st.floats(0, 1.55), frac=st.floats(-0.9, 0.9).filter(lambda f: abs(f) > 1e-9))
@example(kink=0.3123269969643607, frac=1e-06)  # continuity 4.2e-14 broke a bound of 1e-14
@example(kink=0.5, frac=1.0000001e-09)  # the end piece's rounding is largest at tiny |t|
def test_splice_checks(kink, frac):
    ps = ss.Pseudosolution.from_kink(kink)
    t = frac * ps.half_window
    sm = float(ps.splice_point(t))
    # position is continuous at the splice, to rounding: of the position itself, |X| + s_m
    # (the scene's V t is much larger than s_m ~ |t|^(4/3) at small |t|), relative to s_m
    p = ps.evaluate(sm, t, ("x", "y"), piece="bulk")
    rounding = stencils.EPS * (math.hypot(float(p["x"]), float(p["y"])) + sm) / sm
    assert residuals.continuity(ps, t) <= 8 * rounding
    # the unsubtracted end solution satisfies eq. jump to rounding (jumpx, jumpy hold)
    assert residuals.jump_residual(ps, t, end="end-exact").relative <= 1e-12
    # the end piece's string residual is E: that is what E measures (eq. properr), to the
    # stencils' own error (tests/stencils.py; rounding dominates at small |t|, as |t|^(-1/3))
    er = residuals.string_residual(ps, sm / 2, t, "end")
    error = stencils.string_residual_error(ps, sm / 2, t, "end", residuals.FD_STEP)
    assert abs(float(er.relative) - float(ps.splice.E)) <= float(error)
    # |dX/ds| - 1 on the straight end piece: rounding only, at h = step s_m/2
    p = ps.evaluate(sm / 2, t, ("x", "y"), piece="end")
    dx = stencils.ULPS * stencils.EPS * (math.hypot(float(p["x"]), float(p["y"])) + sm / 2)
    assert abs(residuals.stretch_residual(ps, sm / 2, t, "end")) <= float(
        stencils.first_difference_rounding(dx, residuals.FD_STEP * sm / 2))


def test_pseudosolution_violates_the_jump_condition():
    """With X^err subtracted the jump condition no longer holds. For kink 0, [v] = 0 and the
    residual is (sigma^b - sigma^e)(s_m) relative to sigma^b: 1 - (9/16)(4/9) d^2 = 1 - d^2/4
    = 2/5 at d^2 = 12/5 (docs/paper-audit.md)."""
    ps = ss.Pseudosolution.from_kink(0.0)
    t = np.array([-0.9, -0.1, 0.3, 0.8]) * ps.half_window
    np.testing.assert_allclose(residuals.jump_residual(ps, t).relative, 0.4, rtol=1e-13)


def _bulk_steps(ps, s, t, step):
    """The steps residuals.string_residual takes in the bulk (its docstring): step times the
    distance to the splice point in s, and to the instant it passes s or the window's edge."""
    hs = step * (s - ps.splice_point(t))
    ht = step * np.minimum(np.abs(ps.splice_time(s) - np.abs(t)), ps.half_window - np.abs(t))
    return hs, ht


@pytest.mark.parametrize("kink", [0.0, 4 / 9, 1.2])
def test_bulk_string_equation_and_stretch(kink):
    """Eq. vectorwave and |dX/ds| = 1 hold in the bulk, to the stencils' own error at the step
    used (tests/stencils.py): truncation 8 step^4, plus the rounding of mu d^2X/dt^2 and of
    d/ds(sigma dX/ds), relative to the stress force; and of |dX/ds| for the stretch."""
    ps = ss.Pseudosolution.from_kink(kink)
    T, mt, step = ps.half_window, ps.params.mu_tilde, residuals.FD_STEP
    t = np.array([-0.8, -0.3, -1e-6, 0.0, 0.2, 0.7]) * T
    sm = ps.splice_point(t)
    for s in (sm + 0.3 * (1 - sm), sm + 0.9 * (1 - sm)):
        hs, ht = _bulk_steps(ps, s, t, step)
        r = residuals.string_residual(ps, s, t, "bulk")
        sigma = ps.params.stress_coefficient * np.sqrt(s)
        dx = stencils.ULPS * stencils.EPS * stencils.bulk_position_rounding(s, t, mt)
        dflux = stencils.ULPS * stencils.EPS * sigma * (1 + stencils.bulk_angle_rounding(s, t, mt))
        rounding = (ps.params.mu * stencils.second_difference_rounding(dx, ht)
                    + stencils.first_difference_rounding(dflux, hs)) / r.scale
        assert np.all(r.relative <= stencils.truncation(step) + rounding)
        stretch = residuals.stretch_residual(ps, s, t, "bulk")
        assert np.all(np.abs(stretch) <= stencils.truncation(step)
                      + stencils.first_difference_rounding(dx, hs))


@pytest.mark.parametrize("kink", [0.0, 4 / 9])
def test_velocity_and_acceleration_fields_match_differences_of_position(kink):
    """dX/dt and d^2X/dt^2 at fixed s against 4th-order differences of position at h = 1e-4 T,
    to the stencils' own error (tests/stencils.py): the rounding of positions (ULPS ulps of
    |X| + s) over h and h^2, plus truncation 8 (h/d)^4 relative, d the distance in t to the
    instant the splice point passes s (the fields are analytic elsewhere)."""
    ps = ss.Pseudosolution.from_kink(kink, scene="pull")
    T = ps.half_window
    s = np.array([0.05, 0.3, 0.7, 1.0])
    t = np.array([-0.6, -0.25, 0.15, 0.5]) * T
    h = 1e-4 * T
    names = ("x", "y", "vx", "vy", "ax", "ay")
    at = {d: ps.evaluate(s, t + d * h, names) for d in (-2, -1, 0, 1, 2)}
    d = np.abs(ps.splice_time(s) - np.abs(t))
    for p, v, a in (("x", "vx", "ax"), ("y", "vy", "ay")):
        dx = stencils.ULPS * stencils.EPS * (np.hypot(at[0]["x"], at[0]["y"]) + s)
        dv = (at[-2][p] - 8 * at[-1][p] + 8 * at[1][p] - at[2][p]) / (12 * h)
        da = (-at[-2][p] + 16 * at[-1][p] - 30 * at[0][p] + 16 * at[1][p] - at[2][p]) / (
            12 * h * h)
        trunc = stencils.truncation(float(np.max(h / d)))
        assert np.all(np.abs(at[0][v] - dv) <= stencils.first_difference_rounding(dx, h)
                      + trunc * np.abs(dv))
        assert np.all(np.abs(at[0][a] - da) <= stencils.second_difference_rounding(dx, h)
                      + trunc * np.abs(da))


def test_scenes():
    for kink in (0.0, 4 / 9):
        sym = ss.Pseudosolution.from_kink(kink, scene="sym")
        # sym: the towed end s = L is at rest at t = 0
        f = sym.evaluate(1.0, 0.0, ("vx", "vy"))
        assert abs(f["vx"]) < 1e-15 and abs(f["vy"]) < 1e-15
        pull = ss.Pseudosolution.from_kink(kink, scene="pull")
        # pull: as t -> 0- the end segment moves along itself; the transverse part of its
        # velocity is ds_m/dt (b - e) ~ |t|^(1/3)
        off = []
        for t in (-1e-6 * pull.half_window, -1e-9 * pull.half_window):
            sm = float(pull.splice_point(t))
            e = pull.evaluate(sm / 2, t, ("phi", "vx", "vy"))
            cross = math.cos(e["phi"]) * e["vy"] - math.sin(e["phi"]) * e["vx"]
            off.append(abs(cross) / math.hypot(e["vx"], e["vy"]))
        if kink == 0.0:  # b = 3 e: the end piece always moves along itself
            assert max(off) < 1e-15
        else:
            # |t|^(1/3) over a factor 1000 in t, to the next term's relative O(|t|^(1/3)):
            # 1e-2 at |t| = 1e-6 T (measured 7.4e-3)
            assert off[1] < 1e-3 and off[0] / off[1] == pytest.approx(10.0, rel=2e-2)
    custom = ss.Pseudosolution.from_kink(0.2, scene=(0.5, -1.0))
    assert (custom.scene.vx, custom.scene.vy) == (0.5, -1.0)
    with pytest.raises(ss.ParameterError, match="unknown scene"):
        ss.Pseudosolution.from_kink(0.2, scene="spin")


def test_only_requested_fields_are_computed():
    ps = ss.Pseudosolution.from_kink(0.3)
    f = ps.fields([0.0, 0.5, 1.0], ps.snapshot_times(3), ["y", "x"])
    assert f.names == ("x", "y")
    assert f.x.shape == (3, 3)
    with pytest.raises(AttributeError, match="not computed"):
        _ = f.sigma
    with pytest.raises(ss.ParameterError, match="unknown field"):
        ps.fields([0.5], [0.0], ["tension"])


def test_domain_errors():
    ps = ss.Pseudosolution.from_kink(0.3)
    T = ps.half_window
    with pytest.raises(ss.DomainError, match="window"):
        ps.fields([0.5], [1.01 * T])
    with pytest.raises(ss.DomainError, match=r"\[0, L\]"):
        ps.fields([1.5], [0.0])
    with pytest.raises(ss.ParameterError):
        ps.fields([math.nan], [0.0])


def test_window_and_figure_times():
    """Figure 2: eleven frames on t = ±sqrt(mu~/(c^2+1)) (L = 1); s_m reaches L at T."""
    for kink in (0.0, 4 / 9):
        ps = ss.Pseudosolution.from_kink(kink)
        sol = ps.splice
        assert ps.half_window == pytest.approx(math.sqrt((16 / 9) / (1 + sol.c**2)), rel=1e-15)
        assert float(ps.splice_point(ps.half_window)) == pytest.approx(1.0, rel=1e-15)
        t = ps.snapshot_times(11)
        assert t[0] == -ps.half_window and t[-1] == ps.half_window and len(t) == 11


def test_an_odd_number_of_snapshots_has_t_equals_0_exactly():
    """linspace(-T, T, 11) puts the middle instant at 2.2e-16 for kink 0.075 (s_m = 9e-22
    there; s_m = 0 only at t = 0); every other instant is linspace's."""
    ps = ss.Pseudosolution.from_kink(0.075)
    T = ps.half_window
    assert np.linspace(-T, T, 11)[5] != 0.0
    t = ps.snapshot_times(11)
    assert t[5] == 0.0 and float(ps.splice_point(t[5])) == 0.0
    np.testing.assert_array_equal(np.delete(t, 5), np.delete(np.linspace(-T, T, 11), 5))


def test_evenly_spaced_snaps_only_inner_instants_to_0():
    from stringsplice.model import evenly_spaced

    t = evenly_spaced(-1e-18, 1.0, 3)  # an end within the tolerance stays where it was
    assert t[0] == -1e-18 and t[1] == 0.5 and t[2] == 1.0
    raw = np.linspace(0.21, -0.21, 11)  # decreasing: the tolerance is |t1 - t0|
    assert raw[5] != 0.0
    t = evenly_spaced(0.21, -0.21, 11)
    assert t[5] == 0.0 and np.array_equal(np.delete(t, 5), np.delete(raw, 5))


def test_acceleration_prefactor():
    """|mu d^2X^e/dt^2| = A(t) = (4/9) mu d^2 (c^2+1)^(2/3) (mu~ t)^(-2/3)."""
    p = StringParams(mu=2.0, mu_tilde=3.0, length=1.5)
    sol = ss.solve(0.4, p)
    ps = ss.Pseudosolution(sol, scene="none")
    t = 0.37 * ps.half_window
    sm = float(ps.splice_point(t))
    f = ps.evaluate(sm / 2, t, ("ax", "ay", "sigma"), piece="end-exact")
    A = p.mu * math.hypot(f["ax"], f["ay"])
    paper = (4 / 9) * p.mu * sol.d2 * (sol.c**2 + 1) ** (2 / 3) * (p.mu_tilde * t) ** (-2 / 3)
    assert A == pytest.approx(paper, rel=1e-14)
    assert A == pytest.approx(sol.accel_prefactor * t ** (-2 / 3), rel=1e-14)
    assert f["sigma"] == pytest.approx(A * sm / 2, rel=1e-14)  # sigma^e = A s


def test_params_validation_and_B():
    with pytest.raises(ss.ParameterError):
        StringParams(mu=0)
    with pytest.raises(ss.ParameterError):
        StringParams(length=math.inf)
    p = StringParams(mu=2.0, mu_tilde=5.0)
    # mu~ = 4 mu (2/(3B))^(3/2) and sigma^2 = (2 B^3/3) s
    assert 4 * p.mu * (2 / (3 * p.B)) ** 1.5 == pytest.approx(p.mu_tilde, rel=1e-15)
    assert math.sqrt(2 * p.B**3 / 3) == pytest.approx(p.stress_coefficient, rel=1e-15)


@pytest.mark.parametrize("frac,kink", [  # kink 0 solves mpmath live, 1.5 s each
    *[(f, 4 / 9) for f in (-1.0, -1e-12, 1e-12, 1.0)],
    *[pytest.param(f, 0.0, marks=pytest.mark.slow) for f in (-1.0, -1e-12, 1e-12, 1.0)]])
def test_fields_at_the_splice_against_live_mpmath(kink, frac):
    """Issue 4's extremes: t = ±1e-12 T and ±T, s = s_m(t) (for kink 0 also the critical s),
    against the independent mpmath bulk evaluated at the exact s_m of the float64 t."""
    import mp_paper
    import mpmath

    ps = ss.Pseudosolution.from_kink(kink, scene="none")
    t = frac * ps.half_window
    sm = float(ps.splice_point(t))
    names = ("phi", "x", "y", "sigma") if kink == 0 else ("phi", "x", "y", "sigma", "kappa",
                                                          "vx", "vy")
    got = ps.evaluate(sm, t, names, piece="bulk")
    with mpmath.workdps(50):
        c = mp_paper.solve_conditions(kink, dps=50)["c"]
        s_exact = ((c**2 + 1) * mpmath.mpf(t) ** 2 * 9 / 16) ** (mpmath.mpf(2) / 3)
        if kink == 0:  # w = 0 exactly: the reference's own formulas, without derivatives
            phi = -mpmath.pi / 3 * mpmath.sign(t)
            ref = {"phi": phi, "X": s_exact * (2 * mpmath.cos(phi) - mpmath.cos(2 * phi)),
                   "Y": s_exact * (2 * mpmath.sin(phi) + mpmath.sin(2 * phi)),
                   "sigma": mpmath.sqrt(2 * mp_paper.bulk_B() ** 3 * s_exact / 3)}
        else:
            ref = mp_paper.bulk_fields(s_exact, t, dps=50)
        for n in names:
            want = ref[{"x": "X", "y": "Y"}.get(n, n)]
            assert abs(mpmath.mpf(float(got[n])) - want) <= 1e-14 * abs(want), n


@pytest.mark.parametrize("kink", [0.0, 4 / 9])
@pytest.mark.parametrize("t", [1e-130, -1e-300, 5e-324])
def test_tiny_absolute_times(kink, t):
    """Nothing underflows: the bulk near the splice, and s = 0 on the end piece, against the
    independent mpmath bulk (which has no range limits)."""
    import mp_paper
    import mpmath

    ps = ss.Pseudosolution.from_kink(kink, scene="none")
    sm = float(ps.splice_point(t))
    s = np.array([0.0, 2 * sm, 0.5]) if sm > 0 else np.array([0.0, 1e-300, 0.5])
    f = ps.evaluate(s, t, ss.FIELD_NAMES)
    # s = 0 is the end piece (angle phi_e, no curvature) even where s_m underflows to 0
    assert f["phi"][0] == pytest.approx(np.sign(t) * float(ps.splice.phi_e), rel=1e-15)
    assert f["kappa"][0] == 0.0
    for n in ss.FIELD_NAMES:
        assert not np.isnan(f[n]).any(), n
        assert np.all(np.isfinite(f[n])), n
    if sm > 0:
        with mpmath.workdps(50):
            ref = mp_paper.bulk_fields(2 * sm, t, dps=50)
            for n, rk in (("phi", "phi"), ("kappa", "kappa"), ("x", "X"), ("y", "Y")):
                want = ref[rk]
                assert abs(mpmath.mpf(float(f[n][1])) - want) <= 1e-13 * abs(want), n


def test_checks_refuse_the_end_piece_at_t0():
    ps = ss.Pseudosolution.from_kink(0.3)
    with pytest.raises(ss.DomainError, match="t = 0"):
        residuals.jump_residual(ps, 0.0)
    with pytest.raises(ss.DomainError, match="t = 0"):
        ps.evaluate(0.0, 0.0, ("sigma",), piece="end")


def test_critical_s_is_in_the_bulk_domain():
    t = np.linspace(0.01, 1.3, 2000)
    w = bulk.root(bulk.critical_s(t, 16 / 9), t, 16 / 9)
    assert np.all(w >= 0) and np.all(w < 1e-6)


def test_half_window_is_the_splice_time_of_L():
    rng = np.random.default_rng(5)
    for kink, length in zip(rng.uniform(0, 1.5, 300), rng.uniform(0.1, 3, 300), strict=True):
        ps = ss.Pseudosolution.from_kink(float(kink), StringParams(length=float(length)))
        assert float(ps.splice_time(length)) == ps.half_window == float(ps.splice.half_window)
        ps.evaluate(length, ps.half_window, ("x",))  # inside the window, not a DomainError
