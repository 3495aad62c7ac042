"""What limits the order of convergence? (docs/simulation.md, "What limits the order").

    nice -n 10 python -m studies.orders        # about 5 CPU minutes here; writes
                                                # studies/orders.json

At kink 0.3 (and 4/9), chains of N = 100 ... 3200 at simulate's defaults and with one thing
changed at a time: the time step (Courant number 0.25), the start model ("links"), graded
links (0.5), N not a multiple of 5 (the kink between nodes at t0: N + 1), and the kinked
start smoothed over a width EPS in s (the corner rounded off; a different problem, whose
limit differs by O(EPS), run only to see whether the corner is what limits the order). Each
run's measures (``stringsplice.measures``) and the chain's instantaneous E analogue are
kept; the observed orders log2(|v_2N - v_N| / |v_4N - v_2N|) say what changes them.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "studies" / "orders.json"
LEVELS = (100, 200, 400, 800, 1600, 3200)
#: The variants: (name, kink, settings); "smooth" rounds the start's corner over EPS L.
VARIANTS = (("default", 0.3, {}), ("courant 0.25", 0.3, {"courant": 0.25}),
            ("start links", 0.3, {"start": "links"}), ("graded 0.5", 0.3, {"grading": 0.5}),
            ("N + 1", 0.3, {"plus_one": True}), ("smooth 0.02", 0.3, {"eps": 0.02}),
            ("default", 4 / 9, {}), ("smooth 0.02", 4 / 9, {"eps": 0.02}))
NAMES = ("deviation_at_zero", "max_deviation", "free_end_acceleration_error",
         "free_end_acceleration_error_instantaneous")


def smoothed_start(model: Any, s: np.ndarray, t0: float, eps: float) -> dict[str, np.ndarray]:
    """The pseudosolution's x, y, vx, vy at t0 on the nodes s with its tangent angle and
    velocity averaged over a Gaussian of width eps in s (flat beyond the ends), the
    positions rebuilt from the towed end by integrating the tangent: the corner rounded."""
    L = model.params.length
    sf = np.linspace(0.0, L, 20001)
    f = model.evaluate(sf, t0, ("phi", "vx", "vy", "x", "y"))
    ds = sf[1] - sf[0]
    k = np.arange(-int(4 * eps / ds), int(4 * eps / ds) + 1) * ds
    w = np.exp(-0.5 * (k / eps) ** 2)
    w /= w.sum()

    def smooth(g: np.ndarray) -> np.ndarray:
        pad = np.concatenate([np.full(k.size // 2, g[0]), g, np.full(k.size // 2, g[-1])])
        return np.convolve(pad, w, mode="valid")

    phi = smooth(np.unwrap(f["phi"]))
    cx = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(sf) * (np.cos(phi[1:])
                                                               + np.cos(phi[:-1])))])
    cy = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(sf) * (np.sin(phi[1:])
                                                               + np.sin(phi[:-1])))])
    x, y = f["x"][-1] - (cx[-1] - cx), f["y"][-1] - (cy[-1] - cy)
    return {k_: np.interp(s, sf, v) for k_, v in (("x", x), ("y", y), ("vx", smooth(f["vx"])),
                                                  ("vy", smooth(f["vy"])))}


def run(kink: float, n: int, settings: dict[str, Any]) -> dict[str, float]:
    """One chain of a variant: its measures and the instantaneous E analogue."""
    import stringsplice as ss
    from stringsplice.chain import Chain
    from stringsplice.integrators import Rattle, run_chain
    from stringsplice.measures import measures, of_simulation
    from stringsplice.model import evenly_spaced
    from stringsplice.simulate import PseudosolutionTow, compared, default_window, simulate_model

    model = ss.Pseudosolution.from_kink(kink)
    n = n + 1 if settings.get("plus_one") else n
    integ = Rattle(settings.get("courant", 0.5), 0.1)
    if "eps" in settings:
        t0, t1 = default_window(model)
        chain = Chain(n, model.params.mu, model.params.length, "half", 0.0)
        times = evenly_spaced(t0, t1, 101)
        f0 = smoothed_start(model, chain.s, t0, settings["eps"])
        th, om, removed = chain.project(f0["x"], f0["y"], f0["vx"], f0["vy"], "mass")
        r = run_chain(chain, PseudosolutionTow(model), th, om, t0, t1, t_eval=times,
                      integrator=integ)
        sim = compared(model, r, times, removed, "mass")
    else:
        sim = simulate_model(model, n=n, integrator=integ,
                             grading=settings.get("grading", 0.0),
                             start=settings.get("start", "mass"))
    old = measures(model, sim.t, sim.deviation, sim.t, sim.free_end_acceleration_error,
                   t0=sim.t0)
    return {**of_simulation(model, sim).values(),
            "free_end_acceleration_error_instantaneous": old.free_end_acceleration_error}


def orders(v: list[float]) -> list[float | None]:
    """Observed orders of every triple of successive levels."""
    from stringsplice.gci import observed_order

    out: list[float | None] = []
    for i in range(len(v) - 2):
        p = observed_order(v[i:i + 3])
        out.append(p if math.isfinite(p) else None)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.parse_args()
    with ProcessPoolExecutor(2) as ex:
        futs = {(i, n): ex.submit(run, k, n, st) for i, (_, k, st) in enumerate(VARIANTS)
                for n in LEVELS}
        out = []
        for i, (name, k, st) in enumerate(VARIANTS):
            vals = [futs[(i, n)].result() for n in LEVELS]
            out.append({"variant": name, "kink": k, "settings": st, "levels": list(LEVELS),
                        "values": {m: [v[m] for v in vals] for m in NAMES},
                        "orders": {m: orders([v[m] for v in vals]) for m in NAMES}})
    JSON_OUT.write_text(json.dumps({"variants": out}, indent=1, sort_keys=True) + "\n")
    for r in out:
        print(r["variant"], f"{r['kink']:.3f}", {m: [None if p is None else round(p, 2)
                                                     for p in r["orders"][m]] for m in NAMES})


if __name__ == "__main__":
    main()
