"""Where a RATTLE run's time goes, and the compiled step against the numpy step, in one run.

    python benchmarks/bench_rattle_step.py            # N = 1600, both Figure-2 scenes
    python benchmarks/bench_rattle_step.py --n 400 --repeat 3

For each scene it runs ``simulate`` (the default RATTLE run) ``--repeat`` times and keeps
the fastest. Each call of the compiled step is timed, and the rest of the run is the
driver's (the tow, the frames, the bookkeeping). Then it takes the state in the middle of
the run and times one step from it two ways: the compiled step (``stringsplice.rattle``)
and the numpy/LAPACK step it replaced (tests/rattle_reference.py). Last, one tridiagonal
solve of size N: the kernel's two-ended elimination against LAPACK's dgtsv. The ratios,
measured in the same process a few milliseconds apart, are the numbers to read; the
absolute times move with the machine's load. Quoted in docs/simulation.md ("Step limits
and where the time goes").
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
import timeit
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.linalg.lapack import dgtsv  # noqa: E402

from stringsplice import rattle, rattle_step  # noqa: E402
from stringsplice.simulate import simulate  # noqa: E402

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "rattle_reference.py"


def reference_step() -> Any:
    spec = importlib.util.spec_from_file_location("rattle_reference", REFERENCE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.step


class Spy:
    """Times every call of the compiled step and keeps the state of call ``keep``."""

    def __init__(self, keep: int) -> None:
        self.seconds, self.calls, self.keep, self.kept = 0.0, 0, keep, None
        self.original = rattle.Stepper.__call__

    def __call__(self, stepper: Any, st: Any, dt: float, tow: Any, v_old: complex,
                 new: Any) -> int:
        if self.calls == self.keep:
            self.kept = (stepper, rattle.State(st.z.copy(), st.v.copy(), st.lam.copy(),
                                               st.nu.copy()), dt, tow.copy(), v_old)
        start = time.perf_counter()
        solves = self.original(stepper, st, dt, tow, v_old, new)
        self.seconds += time.perf_counter() - start
        self.calls += 1
        return solves


def scene(kink: float, n: int, repeat: int, ref: Any) -> None:
    best: tuple[float, Spy, Any] | None = None
    for _ in range(repeat):
        spy = Spy(keep=3000 * n // 1600)
        rattle.Stepper.__call__ = lambda self, *a, _s=spy: _s(self, *a)  # type: ignore[method-assign]
        try:
            sim = simulate(kink, n=n)
        finally:
            rattle.Stepper.__call__ = spy.original  # type: ignore[method-assign]
        if best is None or sim.run.wall_time < best[0]:
            best = (sim.run.wall_time, spy, sim.run)
    assert best is not None
    wall, spy, run = best
    steps = run.nsteps
    print(f"kink {kink:.4g}, N = {n}: {wall:.3f} s integrating, {steps} steps, "
          f"{run.nsolves / steps:.2f} tridiagonal solves a step; per step "
          f"{wall / steps * 1e6:.1f} us = compiled step {spy.seconds / spy.calls * 1e6:.1f} us"
          f" + driver {(wall - spy.seconds) / steps * 1e6:.1f} us")
    if spy.kept is None:
        return
    stepper, st, dt, tow, v_old = spy.kept
    new = rattle.State.empty(n)
    hk, im = stepper.geo.hk, stepper.geo.inv_mass
    z_tow, v_tow = complex(tow[0, 0], tow[0, 1]), complex(tow[1, 0], tow[1, 1])
    big = max(abs(z_tow.real), abs(z_tow.imag)) + float(np.sum(hk))
    tol = rattle.CONSTRAINT_TOL * hk**2 + 8 * rattle.EPS * big * hk
    number = max(20, 200_000 // n)
    compiled = min(timeit.repeat(lambda: stepper(st, dt, tow, v_old, new), number=number,
                                 repeat=5)) / number
    numpy_step = min(timeit.repeat(lambda: ref(hk, im, st.z, st.v, st.lam, dt, z_tow, v_tow,
                                               tol), number=number, repeat=5)) / number
    print(f"  one step from the state of step {spy.keep}: compiled {compiled * 1e6:.1f} us, "
          f"numpy/LAPACK {numpy_step * 1e6:.1f} us: {numpy_step / compiled:.1f}x")


def solves(n: int) -> None:
    """One diagonally dominant tridiagonal system of size n, solved both ways."""
    rng = np.random.default_rng(0)
    a, c = -rng.random(n), -rng.random(n)
    b, r = 2.5 + rng.random(n), rng.random(n)
    x, cf, rf = np.empty(n), np.empty(n), np.empty(n)
    number = max(200, 2_000_000 // n)

    def best(f: Any) -> float:
        return min(timeit.repeat(f, number=number, repeat=5)) / number

    two_ended = best(lambda: rattle_step.solve_tridiagonal(a, b, c, r, x, cf, rf))
    lapack = best(lambda: dgtsv(a[1:], b, c[:-1], r))
    print(f"one tridiagonal solve, N = {n}: two-ended {two_ended * 1e6:.1f} us, LAPACK "
          f"dgtsv {lapack * 1e6:.1f} us: {lapack / two_ended:.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1600)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}; python {sys.version.split()[0]}")
    simulate(0.0, n=20)  # numba's cached step loaded once, outside every timing
    ref = reference_step()
    for kink in (0.0, 4 / 9):
        scene(kink, args.n, args.repeat, ref)
    solves(args.n)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
