"""The force seam's cost (issue 29): the default run before and after it, and a step with
forces against the plain step, each a ratio measured in one run.

    python benchmarks/bench_force_seam.py                  # N = 1600, baseline 0058b54
    python benchmarks/bench_force_seam.py --n 400 --repeat 5 --baseline REV

1. **Before and after.** The baseline revision's tree is exported (``git archive``) to a
   temporary directory; ``simulate(kink, n=N)`` then runs in fresh subprocesses,
   alternating baseline and current tree ``--repeat`` times each (numba's cached step
   loaded before the timing in both), and the fastest integration time per step
   (``run.wall_time / run.nsteps``, the integrator's own seconds) of each is kept. The
   ratio current / baseline is the seam's cost to a run without forces (issue: within 5%),
   and the runs' tip speeds and step counts must agree exactly (bit for bit).
2. **A step with forces.** In this process, the plain compiled step against the forced
   step with gravity alone (the same arithmetic: ``tests/test_bending.py`` checks the
   bits) and with bending (EI = 1e-4), from one mid-run state of the kink-0 scene: what
   the two stages, the model call between them and the bending forces cost per step.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
CHILD = """
import json, sys
from stringsplice.simulate import simulate
simulate(float(sys.argv[1]), n=20)  # the cached step loaded once
sim = simulate(float(sys.argv[1]), n=int(sys.argv[2]))
r = sim.run
print(json.dumps({"per_step": r.wall_time / r.nsteps, "cpu_per_step": r.cpu_time / r.nsteps,
                  "nsteps": r.nsteps, "tip": r.tip_max_speed, "x": float(r.x[-1].sum())}))
"""


def child(tree: Path, kink: float, n: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", CHILD, str(kink), str(n)], cwd=tree, env=env,
                         capture_output=True, text=True, check=True)
    return dict(json.loads(out.stdout.splitlines()[-1]))


def before_after(baseline: Path, kink: float, n: int, repeat: int) -> None:
    runs: dict[str, list[dict[str, float]]] = {"baseline": [], "current": []}
    for _ in range(repeat):
        runs["baseline"].append(child(baseline, kink, n))
        runs["current"].append(child(ROOT, kink, n))
    best = {k: min(v, key=lambda r: r["per_step"]) for k, v in runs.items()}
    cpu = {k: min(r["cpu_per_step"] for r in v) for k, v in runs.items()}
    same = all(best["baseline"][k] == best["current"][k] for k in ("nsteps", "tip", "x"))
    print(f"kink {kink:.4g}, N = {n}: per step baseline {best['baseline']['per_step'] * 1e6:.2f} "
          f"us, current {best['current']['per_step'] * 1e6:.2f} us: ratio "
          f"{best['current']['per_step'] / best['baseline']['per_step']:.3f} (CPU "
          f"{cpu['current'] / cpu['baseline']:.3f}); same steps, tip speed and positions: "
          f"{same}")


def forced_steps(n: int) -> None:
    import numpy as np

    from stringsplice import rattle
    from stringsplice import rattle_step as kernel
    from stringsplice.chain import Chain
    from stringsplice.forces import ElasticForces
    from stringsplice.integrators import Rattle, run_chain
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    ps = Pseudosolution.from_kink(0.0)
    tow = PseudosolutionTow(ps)
    t0, t1 = default_window(ps)
    flexible, bent = Chain(n), Chain(n, bending=1e-4)
    f0 = start_data(ps, flexible.s, t0)
    st = flexible.start(f0["x"], f0["y"], f0["vx"], f0["vy"], "mass", tow(t0)[1])
    mid = 0.5 * (t0 + t1)
    run = run_chain(flexible, tow, st.theta, st.omega, t0, mid, t_eval=[t0, mid],
                    integrator=Rattle())
    z = run.x[-1] + 1j * run.y[-1]
    v = run.vx[-1] + 1j * run.vy[-1]
    lam = run.tension[-1].copy()
    geo = rattle.Geometry(flexible.links, 1.0 / flexible.node_mass[:-1], 1.0)
    state, new = rattle.State(z, v, lam, lam.copy()), rattle.State.empty(n)
    dt = 0.5 * rattle.cfl_step(geo, state, 0.5, 0.1)
    tw, v_old = tow(mid + dt), complex(*tow(mid)[1])

    class GravityOnly:
        constrained = True

        def evaluate(self, t, tow, z, v, forces, acc):  # type: ignore[no-untyped-def]
            forces[:] = 0.0
            kernel.accelerations(forces, geo.inv_mass, 0.0, 0.0, acc)
            return rattle.Evaluation(0.0)

    buf = [np.zeros(n + 1, np.complex128) for _ in range(3)]
    plain = rattle.Stepper(geo)
    number = max(20, 200_000 // n)

    def best(f) -> float:  # type: ignore[no-untyped-def]
        f()
        return min(timeit.repeat(f, number=number, repeat=7)) / number

    t_plain = best(lambda: plain(state, dt, tw, v_old, new))
    timings = {}
    for name, model in (("gravity alone", GravityOnly()), ("bending 1e-4", ElasticForces(bent))):
        stepper = rattle.ForcedStepper(geo, model)
        model.evaluate(mid, tow(mid), z, v, buf[0], buf[1])
        timings[name] = best(lambda s=stepper: s.forced(state, dt, mid + dt, tw, v_old, new,
                                                         buf[1], buf[0], buf[2]))
    ef = ElasticForces(bent)
    t_model = best(lambda: ef.evaluate(mid, tw, z, v, buf[0], buf[1]))
    print(f"one step at N = {n} from the kink-0 scene's mid-run state: plain "
          f"{t_plain * 1e6:.1f} us; forced with " + ", ".join(
              f"{k} {t * 1e6:.1f} us ({t / t_plain:.2f}x)" for k, t in timings.items())
          + f"; the bending model alone {t_model * 1e6:.1f} us")
    if not math.isfinite(t_plain):  # pragma: no cover
        raise SystemExit(1)


def model_costs(n: int, repeat: int) -> None:
    """Steps per tau and CPU per step of the kink-0 scene's first 0.1 tau, rigid and
    flexible, with bending 1e-4, with stretch 1e4 and with both, at N links: alternated,
    the fastest of ``repeat`` kept (docs/performance.md)."""
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import default_window, simulate_model

    ps = Pseudosolution.from_kink(0.0)
    t0, _ = default_window(ps)
    cases = {"rigid, flexible": {}, "bending 1e-4": {"bending": 1e-4},
             "stretch 1e4": {"stretch": 1e4}, "both": {"bending": 1e-4, "stretch": 1e4}}
    best: dict[str, tuple[float, int]] = {}
    for _ in range(repeat):
        for name, kw in cases.items():
            r = simulate_model(ps, n=n, t1=t0 + 0.1, frames=11, **kw).run  # type: ignore[arg-type]
            cost = r.cpu_time / r.nsteps
            if name not in best or cost < best[name][0]:
                best[name] = (cost, r.nsteps)
    base = best["rigid, flexible"][0]
    print(f"N = {n}, kink 0 over t0 .. t0 + 0.1: " + "; ".join(
        f"{k}: {steps / 0.1:.0f} steps per tau, {c * 1e6:.1f} us CPU a step ({c / base:.2f}x)"
        for k, (c, steps) in best.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1600)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", default="0058b54", help="git revision before the seam")
    args = ap.parse_args()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.baseline],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        for kink in (0.0, 4 / 9):
            before_after(Path(tmp), kink, args.n, args.repeat)
    forced_steps(args.n)
    for n in (200, args.n):
        model_costs(n, args.repeat)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
