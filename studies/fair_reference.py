"""A fair reference for the work-precision comparison (docs/simulation.md, "Speed against
accuracy"): both integrators measured against references neither of them is alone.

    python -m studies.fair_reference          # about a minute here, serial

docs/simulation.md measures RATTLE and DOP853 against a RATTLE chain of N = 6400, which may
favour RATTLE after the crack, where the motion depends on the time step. Here, on chains
of N = 200, 400, 800 (N <= 800 on the shared machine), each integrator's error at N = 200
and 400 is measured against four references on the nodes s_j = j L / 400:

* ``rattle``: RATTLE at N = 800 (the documented kind of reference, one level up);
* ``dop853``: DOP853 at N = 800;
* ``richardson_rattle``, ``richardson_dop853``: 2 X_800 - X_400 from each integrator (first
  order in space, docs/simulation.md "Convergence");

at t = 0 and over the window (max over frames and s of |X - X_ref| / L). Writes
studies/fair_reference.json; the ratio error(RATTLE) / error(DOP853) at equal N is what
the speed-up at equal accuracy rests on.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import stringsplice as ss  # noqa: E402
from stringsplice.simulate import simulate_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "studies" / "fair_reference.json"
LEVELS = (200, 400, 800)
BASE = 400  # the references live on this chain's nodes
KINKS = {"0": 0.0, "4/9": 4 / 9}


def positions(kink: float, n: int, integrator: str) -> tuple[np.ndarray, float, int]:
    """(X at the nodes of N = BASE, (nt, BASE+1) complex), the wall time, and where t = 0."""
    sim = simulate_model(ss.Pseudosolution.from_kink(kink), n=n, integrator=integrator)
    s = sim.run.chain.s
    base = np.linspace(0.0, sim.params.length, BASE + 1)
    x = np.array([np.interp(base, s, row) for row in sim.run.x])
    y = np.array([np.interp(base, s, row) for row in sim.run.y])
    return x + 1j * y, sim.run.wall_time, int(np.argmin(np.abs(sim.t)))


def errors(x: np.ndarray, ref: np.ndarray, i0: int) -> dict[str, float]:
    d = np.abs(x - ref)
    return {"t0": float(np.max(d[i0])), "window": float(np.max(d))}


def study() -> dict[str, Any]:
    out: dict[str, Any] = {"levels": list(LEVELS), "base": BASE}
    for name, kink in KINKS.items():
        runs = {(g, n): positions(kink, n, g) for g in ("rattle", "dop853") for n in LEVELS}
        i0 = runs[("rattle", BASE)][2]
        refs = {"rattle": runs[("rattle", 800)][0], "dop853": runs[("dop853", 800)][0]}
        for g in ("rattle", "dop853"):
            refs[f"richardson_{g}"] = 2 * runs[(g, 800)][0] - runs[(g, 400)][0]
        res: dict[str, Any] = {"wall_time": {f"{g}_{n}": runs[(g, n)][1] for g, n in runs}}
        for rname, ref in refs.items():
            res[rname] = {f"{g}_{n}": errors(runs[(g, n)][0], ref, i0)
                          for g in ("rattle", "dop853") for n in (200, 400)}
            res[rname]["ratio"] = {
                f"{n}_{m}": res[rname][f"rattle_{n}"][m] / res[rname][f"dop853_{n}"][m]
                for n in (200, 400) for m in ("t0", "window")}
        res["references_apart"] = errors(refs["richardson_rattle"], refs["richardson_dop853"],
                                         i0)
        out[name] = res
    return out


def main() -> None:
    start = time.perf_counter()
    d = study()
    d["seconds"] = time.perf_counter() - start
    JSON_OUT.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
    for name in KINKS:
        for r in ("rattle", "dop853", "richardson_rattle", "richardson_dop853"):
            print(name, r, {k: round(v, 3) for k, v in d[name][r]["ratio"].items()})
        print(name, "references apart", d[name]["references_apart"])
    print(f"wrote {JSON_OUT} in {d['seconds']:.0f} s")


if __name__ == "__main__":
    main()
