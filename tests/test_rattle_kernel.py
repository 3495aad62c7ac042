"""The compiled RATTLE step (stringsplice.rattle_step) against independent references: its
two-ended tridiagonal elimination against a dense LU solve, and whole steps against the
numpy/LAPACK step of tests/rattle_reference.py on random chains, uniform and graded."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from bounds import close, shake, within
from rattle_reference import step as reference_step

from stringsplice import rattle_step as kernel
from stringsplice.chain import Chain
from stringsplice.rattle import CONSTRAINT_TOL, Geometry, State, Stepper, cfl_step


def _tridiagonal(n: int, rng: np.random.Generator, dominance: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a, c = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    a[0], c[-1] = 0.0, 0.0
    b = (np.abs(a) + np.abs(c) + dominance) * rng.choice([-1.0, 1.0], n)
    return a, b, c, rng.normal(size=n)


def _dense(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return np.diag(b) + np.diag(a[1:], -1) + np.diag(c[:-1], 1)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 8, 33, 1599, 1600])
def test_two_ended_elimination_solves_the_system(n: int) -> None:
    """Every size, odd and even (the middle row, and the empty halves of n = 1, 2), against
    numpy's dense LU; diagonally dominant by 0.1, the weakest the chain's matrices get
    away from the Laplacian: residual and error at rounding (1e-12 relative)."""
    rng = np.random.default_rng(n)
    a, b, c, r = _tridiagonal(n, rng, 0.1)
    x, cf, rf = np.empty(n), np.empty(n), np.empty(n)
    assert kernel.solve_tridiagonal(a, b, c, r, x, cf, rf)
    A = _dense(a, b, c)
    exact = np.linalg.solve(A, r)
    assert np.max(np.abs(x - exact)) <= 1e-12 * np.max(np.abs(exact))
    assert np.max(np.abs(A @ x - r)) <= 1e-12 * np.max(np.abs(r))


def test_the_laplacian_of_a_hanging_chain() -> None:
    """The straight chain's tension matrix, tridiag(-1, 2, -1) with a free first row
    (diagonal 1, the half end mass): only weakly dominant, pivots (k+1)/k; its solution of
    A x = e_0 is x_k = N - k (exactly, in exact arithmetic)."""
    n = 1600
    a, c, b = np.full(n, -1.0), np.full(n, -1.0), np.full(n, 2.0)
    b[0] = 1.0
    r = np.zeros(n)
    r[0] = 1.0
    x = np.empty(n)
    assert kernel.solve_tridiagonal(a, b, c, r, x, np.empty(n), np.empty(n))
    # rounding only, in 3N operations on a matrix of condition ~N^2: measured 2.5e-13 of x_k
    close(x, n - np.arange(n), rtol=1e-11, observed=2.5e-13, why="rounding of the solve")


def test_a_zero_pivot_is_a_failed_solve_not_an_exception() -> None:
    # rows 0, 1 of [[1, 1], [1, 1]] x = r: the second pivot is 0
    a, b, c = np.array([0.0, 1.0, 0.0]), np.array([1.0, 1.0, 1.0]), np.array([1.0, 0.0, 0.0])
    x = np.empty(3)
    assert not kernel.solve_tridiagonal(a, b, c, np.array([1.0, 2.0, 3.0]), x,
                                        np.empty(3), np.empty(3))
    b = np.array([1.0, np.nan, 1.0])
    assert not kernel.solve_tridiagonal(a, b, c, np.ones(3), x, np.empty(3), np.empty(3))


def _random_state(chain: Chain, rng: np.random.Generator
                  ) -> tuple[State, np.ndarray, np.ndarray]:
    """A smooth random chain shape and spin, its tensions, and a tow (3, 2) at t + dt."""
    n = chain.n
    s = chain.s_link / chain.length
    theta = 0.6 * np.sin(3 * s + rng.uniform(0, 6)) + rng.uniform(-np.pi, np.pi)
    omega = 2.0 * np.cos(2 * s + rng.uniform(0, 6)) + rng.uniform(-1, 1)
    tow = np.array([rng.normal(size=2), rng.normal(size=2), [0.0, 0.0]])
    x, y = chain.positions(theta, tow[0])
    vx, vy = chain.velocities(theta, omega, tow[1])
    T = chain.tensions(theta, omega, tow[2]) + 1.0
    assert n == T.size
    st = State(x + 1j * y, vx + 1j * vy, T.copy(), T.copy())
    return st, tow, T


@pytest.mark.numeric
@pytest.mark.parametrize(("n", "grading", "end_mass", "gravity"), [
    (7, 0.0, "half", 0.0), (200, 0.0, "half", 0.0), (200, 0.5, "half", 0.0),
    (201, 1.0, "full", 0.0), (200, 0.0, "half", 9.81), (200, 0.5, "half", 1.0)])
def test_one_step_agrees_with_the_numpy_reference(n: int, grading: float, end_mass: str,
                                                   gravity: float) -> None:
    """Positions, velocities and both stages' tensions of one compiled step against the
    numpy/LAPACK step, from the same state, with the same tolerance. Positions to 1e-12 of
    their size M (both solve the same equations to rounding); the tensions are second
    differences of positions, impulses over dt^2, so they agree only to about
    units of eps M mu h / dt^2 (3e-8 where dt = 1.4e-5 on a graded chain): measured up to
    6.4 units, and 42 from starts shaken by ulps (.ci/run): the bound is 512 units. The
    kernel's summary against the same
    quantities computed with numpy from the new state."""
    rng = np.random.default_rng(n)
    chain = Chain(n, grading=grading, end_mass=end_mass)  # type: ignore[arg-type]
    im = 1.0 / chain.node_mass[:-1]
    geo = Geometry(chain.links, im, chain.mu, gravity)
    st, tow, _ = _random_state(chain, rng)
    st = State(shake(st.z), shake(st.v), st.lam, st.nu)
    dt = cfl_step(geo, st, 0.5, 0.1)
    tow_new = tow.copy()
    tow_new[0] = tow[0] + dt * tow[1]
    z_tow, v_tow = complex(*tow_new[0]), complex(*tow_new[1])
    new = State.empty(n)
    stepper = Stepper(geo)
    solves = stepper(st, dt, tow_new, complex(*tow[1]), new)
    assert solves >= 2
    big = max(abs(z_tow.real), abs(z_tow.imag)) + chain.length
    tol = CONSTRAINT_TOL * chain.links**2 + 8 * kernel.EPS * big * chain.links
    q, vel, lam, nu, _ = reference_step(chain.links, im, st.z, st.v, st.lam, dt, z_tow, v_tow,
                                        tol, gravity)
    np.testing.assert_allclose(new.z, q, rtol=0, atol=1e-12 * big)
    np.testing.assert_allclose(new.v, vel, rtol=0, atol=1e-10 * np.max(np.abs(vel)))
    unit = kernel.EPS * big * chain.mu * float(np.max(chain.links)) / dt**2
    for got, want in ((new.lam, lam), (new.nu, nu)):
        within(np.abs(got - want) / unit, 512, observed=42, why="tensions: rounding over dt^2")
    # the constraints the step promises: lengths to tolerance, no link stretching
    D = np.diff(new.z)
    assert np.all(np.abs(np.abs(D) ** 2 - chain.links**2) <= tol)
    stretch = (D.conj() * np.diff(new.v)).real
    # (plus the rounding of the velocities (q - z)/dt, eps M / dt: gravity's tension makes
    # dt shorter, and that term the larger)
    assert np.max(np.abs(stretch)) <= (1e-12 * np.max(np.abs(D) * np.abs(np.diff(new.v)))
                                       + 8 * kernel.EPS * big / dt * np.max(np.abs(D)))
    out, lam, nu, vel = stepper.out, new.lam, new.nu, new.v  # the summary of this state
    assert out[kernel.WAVE] == pytest.approx(float(np.max(np.maximum(lam, nu)
                                                          / chain.links**2)), rel=1e-12)
    hmin = np.maximum(chain.links, 0.25 * np.mean(chain.links))
    assert out[kernel.RATE2] == pytest.approx(float(np.max(np.abs(np.diff(vel)) ** 2
                                                           / hmin**2)), rel=1e-12)
    assert (out[kernel.LAM_MIN], out[kernel.LAM_ARGMIN]) == (lam.min(), int(np.argmin(lam)))
    d0, D0 = st.z[1] - st.z[0], D[0]
    assert out[kernel.TURN0] == pytest.approx(math.atan2((D0 * d0.conjugate()).imag,
                                                         (D0 * d0.conjugate()).real))
    e_old, e_new = np.diff(st.z)[-1] / chain.links[-1], D[-1] / chain.links[-1]
    assert out[kernel.POWER_OLD] == pytest.approx(
        lam[-1] * (e_old * complex(*tow[1]).conjugate()).real, rel=1e-12)
    assert out[kernel.POWER_NEW] == pytest.approx(
        nu[-1] * (e_new * v_tow.conjugate()).real, rel=1e-12)
    assert out[kernel.TIP_SPEED] == pytest.approx(abs(vel[0]), rel=1e-15)


def test_a_step_whose_newton_cannot_converge_reports_failure() -> None:
    """A step far beyond the CFL limit: -1 (the driver halves it), never an exception."""
    chain = Chain(50)
    geo = Geometry(chain.links, 1.0 / chain.node_mass[:-1], chain.mu)
    st, tow, _ = _random_state(chain, np.random.default_rng(3))
    new = State.empty(50)
    assert Stepper(geo)(st, 1e3, tow, 0j, new) == -1


def _python(code: str, env: dict[str, str], cwd: Path) -> str:
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.slow  # compiles the step afresh in a subprocess (5-8 s); .ci/run runs it
def test_the_compiled_step_is_cached_outside_the_package(tmp_path: Path) -> None:
    """Not in the package's __pycache__, whose files pip does not know: after an uninstall
    that folder stays and shadows an editable install as an empty namespace package (it did
    in CI). In $XDG_CACHE_HOME/stringsplice/numba instead, or NUMBA_CACHE_DIR if set, or the
    temporary directory if the first cannot be made."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "xdg")
    package = Path(kernel.__file__).parent / "__pycache__"
    before = set(package.glob("rattle_step*.nb*")) if package.exists() else set()
    run = ("from stringsplice.simulate import simulate\n"
           "print(simulate(0.0, n=8, frames=3).run.nsteps)")
    assert int(_python(run, env, tmp_path)) > 0
    cached = list((tmp_path / "xdg" / "stringsplice" / "numba").rglob("rattle_step.step-*.nbi"))
    assert len(cached) == 1, cached
    after = set(package.glob("rattle_step*.nb*")) if package.exists() else set()
    assert after == before
    # a cache directory that cannot be made: the temporary directory, still not the package
    env["XDG_CACHE_HOME"] = "/dev/null/cache"
    env["TMPDIR"] = str(tmp_path / "tmp")
    (tmp_path / "tmp").mkdir()
    assert int(_python(run, env, tmp_path)) > 0
    assert len(list((tmp_path / "tmp").glob("stringsplice-numba-*/*/rattle_step.step-*.nbi"))) == 1
    after = set(package.glob("rattle_step*.nb*")) if package.exists() else set()
    assert after == before
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    where = "from stringsplice.rattle_step import cache_dir\nprint(cache_dir())"
    assert _python(where, env, tmp_path) == str(tmp_path / "mine")


def test_no_usable_cache_directory_means_no_cache(monkeypatch: pytest.MonkeyPatch,
                                                  tmp_path: Path) -> None:
    """Given a directory it cannot make, numba falls back to the module's own __pycache__
    (the site-packages folder pip leaves behind): ``compiled`` must not cache at all then."""
    import importlib.util
    import tempfile

    monkeypatch.setenv("XDG_CACHE_HOME", "/dev/null/cache")  # cannot be made, even by root
    monkeypatch.setattr(tempfile, "tempdir", "/dev/null/tmp")
    monkeypatch.setattr(kernel.config, "CACHE_DIR", "")
    assert kernel.cache_dir() == ""
    src = tmp_path / "twice.py"
    src.write_text("from stringsplice.rattle_step import compiled\n\n"
                   "@compiled\ndef twice(x):\n    return 2.0 * x\n")
    spec = importlib.util.spec_from_file_location("twice", src)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.twice(1.5) == 3.0
    assert not list(tmp_path.rglob("*.nb[ic]"))
    assert kernel.config.CACHE_DIR == ""  # restored


def test_the_temporary_cache_must_be_private(monkeypatch: pytest.MonkeyPatch,
                                             tmp_path: Path) -> None:
    """Its name is guessable in a shared directory, and numba loads pickles from it: one
    that others can write, or a symbolic link, is not used."""
    import tempfile

    monkeypatch.setenv("XDG_CACHE_HOME", "/dev/null/cache")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(kernel.config, "CACHE_DIR", "")
    mine = tmp_path / f"stringsplice-numba-{os.getuid()}"
    assert kernel.cache_dir() == str(mine) and mine.stat().st_mode & 0o777 == 0o700
    mine.chmod(0o777)
    assert kernel.cache_dir() == ""
    mine.rmdir()
    (tmp_path / "elsewhere").mkdir(mode=0o700)
    mine.symlink_to(tmp_path / "elsewhere")
    assert kernel.cache_dir() == ""
