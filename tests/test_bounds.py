"""The bounds helper (tests/bounds.py): its checks fail where they should and record what
they saw, shaking moves only what it says, and the derived energy bound rests on a
gradient checked against finite differences. These tests fail checks on purpose, so
tests/conftest.py keeps their records out of the margins report."""

from __future__ import annotations

import math

import bounds
import numpy as np
import pytest
from bounds import between, close, energy_gradient, shake, shake_tol, within

from stringsplice.chain import Chain
from stringsplice.integrators import DOP853, run_chain


def test_within_fails_above_the_bound_and_on_nan() -> None:
    assert within(np.array([-3.0, 1.0]), 3.0, why="t") == 3.0
    assert bounds.records[-1]["ratio"] == 1.0 and bounds.records[-1]["kind"] == "derived"
    for bad in (3.0000001, math.nan, math.inf):
        with pytest.raises(AssertionError, match="t"):
            within(bad, 3.0, why="t")


def test_a_measured_bound_needs_ten_times_its_observation() -> None:
    within(1e-9, 1e-6, why="t", observed=1e-7)
    assert bounds.records[-1]["kind"] == "measured" and bounds.records[-1]["observed"] == 1e-7
    with pytest.raises(AssertionError, match="less than 10x"):
        within(1e-9, 1e-6, why="t", observed=2e-7)
    with pytest.raises(AssertionError, match="less than 10x"):
        close(1.0, 1.0, rtol=1e-6, why="t", observed=2e-7)


def test_close_is_assert_allclose() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        d = rng.normal(size=(3, 4))
        a = d + rng.normal(size=(3, 4)) * 10.0 ** rng.uniform(-12, -6)
        rtol, atol = 10.0 ** rng.uniform(-10, -6), 10.0 ** rng.uniform(-10, -6)
        try:
            np.testing.assert_allclose(a, d, rtol=rtol, atol=atol)
            ok = True
        except AssertionError:
            ok = False
        try:
            close(a, d, rtol=rtol, atol=atol, why="t")
            mine = True
        except AssertionError:
            mine = False
        assert mine == ok
    close(np.zeros(3), 0.0, why="exact")  # broadcasts; equal values need no tolerance
    with pytest.raises(AssertionError):
        close([1.0, math.nan], [1.0, 1.0], atol=1.0, why="t")


def test_between_records_the_nearer_edge() -> None:
    between(3.6, 3.0, 5.0, why="t")
    assert bounds.records[-1]["ratio"] == pytest.approx(3.0 / 3.6)
    with pytest.raises(AssertionError):
        between(5.0, 3.0, 5.0, why="t")


def test_shaking_moves_nonzero_values_by_a_few_ulps_and_only_when_on(
        monkeypatch: pytest.MonkeyPatch) -> None:
    x = np.array([0.0, 1.0, -2.5, 1e-300])
    assert shake(x) is x and shake_tol(1e-10) == 1e-10  # off: unchanged
    monkeypatch.setenv(bounds.SHAKE_ENV, "7")
    bounds.start_test("t", numeric=False)
    assert shake(x) is x  # on, but the test is not marked numeric
    bounds.start_test("t", numeric=True)
    y = shake(x)
    assert y[0] == 0.0
    assert np.all(np.abs(y - x) <= bounds.SHAKE_ULPS * np.spacing(np.abs(x)))
    assert np.any(y != x)
    assert abs(shake_tol(1e-10) / 1e-10 - 1) <= bounds.TOL_SHAKE
    bounds.start_test("t", numeric=True)
    assert np.array_equal(shake(x), y)  # the seed and the test's name give the same draw
    bounds.start_test("t", numeric=False)


def test_the_energy_gradient_is_the_energys_derivative() -> None:
    """energy_gradient against central differences of KE + PE in (theta, omega) on a
    graded chain under gravity; the difference's truncation is O(h^2) ~ 1e-12 here."""
    chain = Chain(7, gravity=1.3, mu=1.2, length=1.5, grading=0.5)
    rng = np.random.default_rng(1)
    th, om = rng.uniform(-2, 2, 7), rng.normal(size=7)
    xt, vt = rng.normal(size=2), rng.normal(size=2)

    def energy(th: np.ndarray, om: np.ndarray) -> float:
        _, y = chain.positions(th, xt)
        vx, vy = chain.velocities(th, om, vt)
        return float(chain.kinetic_energy(vx, vy) + chain.potential_energy(y))

    class Frame:  # the ChainRun fields energy_gradient reads, at one instant
        pass

    run = Frame()
    run.chain, run.theta, run.omega = chain, th[None], om[None]  # type: ignore[attr-defined]
    run.vx, run.vy = (v[None] for v in chain.velocities(th, om, vt))  # type: ignore
    d_theta, d_omega = energy_gradient(run)
    h, eye = 1e-6, np.eye(7)
    fd_theta = [(energy(th + h * e, om) - energy(th - h * e, om)) / (2 * h) for e in eye]
    fd_omega = [(energy(th, om + h * e) - energy(th, om - h * e)) / (2 * h) for e in eye]
    # rounding of the difference: 1e-16 * |E| / h ~ 1e-10
    close(d_theta[0], fd_theta, atol=1e-8, why="rounding of the central difference")
    close(d_omega[0], fd_omega, atol=1e-8, why="rounding of the central difference")


def test_the_dop853_energy_bound_follows_the_tolerance() -> None:
    """A spinning chain towed in a circle: the bound scales with the tolerance (and the
    steps), and the residual stays below it at either tolerance."""
    chain = Chain(10)

    def tow(t: float) -> np.ndarray:
        c, s = math.cos(3 * t), math.sin(3 * t)
        return np.array([[0.2 * c, 0.2 * s], [-0.6 * s, 0.6 * c], [-1.8 * c, -1.8 * s]])

    got = []
    for tol in (1e-6, 1e-8):
        run = run_chain(chain, tow, np.zeros(10), np.ones(10), 0.0, 1.0,
                        integrator=DOP853(tol, tol))
        got.append(bounds.dop853_energy_bound(run))
        within(run.energy_residual, got[-1], why="DOP853's error control over its steps")
    between(got[0] / got[1], 10.0, 100.0, why="tol / 100 with more steps (x tol^(-1/8))")
