"""Are the bars of --refine bets one can win? The calibration of the uncertainty against
fine-grid references (docs/simulation.md, "Their uncertainty: calibrated").

    nice -n 10 python -m studies.calibration --run     # the chains, cached (26 minutes on
                                                       # 2 busy cores here; resumable)
    python -m studies.calibration                      # the tables, from the cache alone

Every kink of KINKS runs over its default window (RATTLE, uniform, mass start, 101 frames:
simulate's defaults) at N = 25, 50, ..., 12800 links; the measures and influence extents of
each run (``stringsplice.measures``), its wall time and steps are cached in
studies/calibration-runs.json, so that the tables are made again without a single run.

The reference of each kink and measure is the finest level's value extrapolated from the
three finest (3200, 6400, 12800) at their observed order (clipped to [0.5, 2]), with the
whole extrapolation, |ref - v_12800|, as its uncertainty (plus the change 6400 -> 12800 where
the levels oscillate). A bar of the levels N, 2N (, 4N) ``covers`` where
|v - ref| + U_ref <= bar, ``misses`` where |v - ref| - U_ref > bar, and is undecided between
(the reference too coarse to tell); its sharpness is bar / |v - ref| where the error is
resolved, |v - ref| > 2 U_ref. Two rules are tabled, each with two levels and with three:
"before", the bar |v_2N - v_N| of the finest pair that --refine gave, and "gci", module
``stringsplice.gci`` as --refine now gives it; the measures and the extents apart. The
table of --accuracy (:func:`accuracy_table`) replays it on the cache. The GCI's constants
were chosen on the TUNING kinks at base N in TUNING_N and are checked on the rest (held out:
other kinks, and base N 25 and 400).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor, as_completed  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / "studies" / "calibration-runs.json"
JSON_OUT = ROOT / "studies" / "calibration.json"
#: Kinks (by name as the docs write them): tuned on the first three, the rest held out.
KINKS = {"0": 0.0, "0.3": 0.3, "4/9": 4 / 9, "0.15": 0.15, "0.6": 0.6, "0.8": 0.8}
TUNING = ("0", "0.3", "4/9")
LEVELS = (25, 50, 100, 200, 400, 800, 1600, 3200, 6400, 12800)
#: Base N of the bars tested (N, 2N, 4N); the GCI's constants were chosen on TUNING_N.
BASES = (25, 50, 100, 200, 400)
TUNING_N = (50, 100, 200)
#: The last instantaneous definition of the E analogue, kept to show why it was replaced.
OLD_ACCELERATION = "free_end_acceleration_error_instantaneous"


def run_one(kink: float, n: int) -> dict[str, Any]:
    """One chain at simulate's defaults: its measures, extents, wall time and steps."""
    import stringsplice as ss
    from stringsplice.measures import measures, of_simulation
    from stringsplice.simulate import simulate_model

    model = ss.Pseudosolution.from_kink(kink)
    t = time.perf_counter()
    sim = simulate_model(model, n=n)
    wall = time.perf_counter() - t
    m = of_simulation(model, sim)
    old = measures(model, sim.t, sim.deviation, sim.t, sim.free_end_acceleration_error,
                   t0=sim.t0)
    return {**m.values(), OLD_ACCELERATION: old.free_end_acceleration_error,
            "acceleration_frames": m.acceleration_frames, "wall_time": wall,
            "integration_time": sim.run.wall_time, "nsteps": int(sim.run.nsteps)}


def collect(workers: int, levels: tuple[int, ...] = LEVELS) -> None:
    """Run every (kink, N) not in the cache yet, largest first, saving after each."""
    cache = json.loads(CACHE.read_text()) if CACHE.exists() else {}
    todo = [(name, n) for n in sorted(levels, reverse=True) for name in KINKS
            if f"{name}@{n}" not in cache]
    with ProcessPoolExecutor(workers) as ex:
        futs = {ex.submit(run_one, KINKS[name], n): (name, n) for name, n in todo}
        for f in as_completed(futs):
            name, n = futs[f]
            cache[f"{name}@{n}"] = f.result()
            CACHE.write_text(json.dumps(cache, indent=0, sort_keys=True) + "\n")
            print(f"kink {name}, N = {n}: {cache[f'{name}@{n}']['wall_time']:.1f} s",
                  file=sys.stderr)


def levels_of(cache: dict[str, Any], kink: str, name: str) -> dict[int, float]:
    """One kink's values of ``name`` by N, from the cache."""
    return {n: cache[f"{kink}@{n}"][name] for n in LEVELS if f"{kink}@{n}" in cache}


def reference(v: dict[int, float]) -> dict[str, Any] | None:
    """The fine reference of one kink and quantity (module docstring), from its three
    finest levels: the value, its uncertainty and how it was made; None where the finest
    levels diverge or oscillate without shrinking (no limit to measure against)."""
    n = sorted(v)[-3:]
    v1, v2, v3 = (v[k] for k in n)
    e21, e32 = v2 - v1, v3 - v2
    if not all(math.isfinite(x) for x in (v1, v2, v3)):
        return None
    if e21 == 0 and e32 == 0:
        return {"value": v3, "uncertainty": 0.0, "kind": "exact", "levels": n}
    if abs(e32) >= abs(e21):
        return None
    if e21 * e32 < 0:  # shrinking oscillation: the limit between the last two
        return {"value": 0.5 * (v2 + v3), "uncertainty": 0.5 * abs(e32),
                "kind": "oscillatory", "levels": n}
    p = min(max(math.log2(e21 / e32), 0.5), 2.0) if e32 != 0 else 2.0
    ref = v3 + e32 / (2.0**p - 1.0)
    return {"value": ref, "uncertainty": max(abs(ref - v3), abs(e32)), "kind": "monotone",
            "order": p, "levels": n}


#: The quantities calibrated: the measures and extents (stringsplice.measures.REFINED),
#: and the instantaneous E analogue the measure replaced (for the "before" table only).
NAMES = ("deviation_at_zero", "max_deviation", "final_deviation",
         "free_end_acceleration_error", "extent_10_at_zero", "extent_1_at_zero",
         "extent_10_median", "extent_1_median")


#: The measures (the calibration's subject) and the extents, tabled apart.
GROUPS = {"measures": NAMES[:4], "extents": NAMES[4:]}


def bar(rule: str, vals: list[float]) -> tuple[float, float, str]:
    """(value reported, its bar, "converged" or the reason not) of one rule on the levels
    N, 2N (, 4N): "before", |v_last - v_previous|; "gci", ``stringsplice.gci``."""
    if rule == "before":
        return vals[-1], abs(vals[-1] - vals[-2]), "converged"
    from stringsplice.gci import convergence

    c = convergence(vals)
    return c.value, c.uncertainty, "converged" if c.converged else c.reason


def cases(cache: dict[str, Any], names: tuple[str, ...] = NAMES) -> list[dict[str, Any]]:
    """Every (kink, quantity, base N, levels, rule) against its reference."""
    out = []
    for kink in KINKS:
        for name in names:
            v = levels_of(cache, kink, name)
            ref = reference(v) if len(v) == len(LEVELS) else None
            for base in BASES:
                for count in (2, 3):
                    ns = [base * 2**k for k in range(count)]
                    for rule in ("before", "gci"):
                        value, u, status = bar(rule, [v[k] for k in ns])
                        out.append(_judged(kink, name, base, count, rule, value, u, status,
                                           ref))
    return out


def _judged(kink: str, name: str, base: int, count: int, rule: str, value: float, u: float,
            status: str, ref: dict[str, Any] | None) -> dict[str, Any]:
    """One case: covered, missed or undecided against the reference (module docstring)."""
    row: dict[str, Any] = {"kink": kink, "name": name, "base": base, "levels": count,
                           "rule": rule, "value": value, "bar": u, "status": status,
                           "held_out": kink not in TUNING or base not in TUNING_N}
    if ref is None:
        row["verdict"] = "no reference"
        return row
    err, ur = abs(value - ref["value"]), ref["uncertainty"]
    row.update(error=err, reference=ref["value"], reference_uncertainty=ur)
    if status != "converged":
        row["verdict"] = "not converged"
    elif err + ur <= u:
        row["verdict"] = "covered"
    elif err - ur > u:
        row["verdict"] = "missed"
    else:
        row["verdict"] = "undecided"
    row["sharpness"] = u / err if err > 2 * ur and err > 0 else None
    return row


def tally(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Counts and rates of a set of cases: covered among those decided, and the median
    bar / error where the error is resolved."""
    by = {k: sum(r["verdict"] == k for r in rows) for k in
          ("covered", "missed", "undecided", "not converged", "no reference")}
    decided = by["covered"] + by["missed"]
    sharp = [r["sharpness"] for r in rows if r.get("sharpness") is not None
             and r["verdict"] in ("covered", "missed", "undecided")]
    return {**by, "cases": len(rows), "decided": decided,
            "coverage": by["covered"] / decided if decided else math.nan,
            "coverage_worst": by["covered"] / (decided + by["undecided"])
            if decided + by["undecided"] else math.nan,
            "median_sharpness": float(np.median(sharp)) if sharp else math.nan,
            "sharpness_cases": len(sharp)}


def calibration(cache: dict[str, Any]) -> dict[str, Any]:
    """The tables: per rule and number of levels, tuned and held out; the references; the
    held-out cases by quantity; the observed orders of every triple."""
    rows = cases(cache)
    out: dict[str, Any] = {"tables": {}, "by_quantity": {}, "references": {},
                           "orders": {}, "misses": []}
    for group, names in GROUPS.items():
        for rule in ("before", "gci"):
            for count in (2, 3):
                sel = [r for r in rows if r["rule"] == rule and r["levels"] == count
                       and r["name"] in names]
                out["tables"][f"{group}/{rule}/{count}"] = {
                    "tuned": tally([r for r in sel if not r["held_out"]]),
                    "held_out": tally([r for r in sel if r["held_out"]]),
                    "all": tally(sel)}
    for name in NAMES:
        for rule in ("before", "gci"):
            sel = [r for r in rows if r["rule"] == rule and r["name"] == name]
            out["by_quantity"][f"{name}/{rule}"] = tally(sel)
    for kink in KINKS:
        for name in (*NAMES, OLD_ACCELERATION):
            v = levels_of(cache, kink, name)
            out["references"][f"{kink}/{name}"] = reference(v) if len(v) == len(
                LEVELS) else None
            out["orders"][f"{kink}/{name}"] = [_order(v, n) for n in LEVELS[:-2]]
    out["misses"] = [r for r in rows if r["rule"] == "gci" and r["verdict"] == "missed"]
    out["accuracy"] = accuracy_table(cache)
    return out


#: --accuracy's table: kinks, tolerances, and the start N (simulate's default --n).
ACCURACY_KINKS = ("0", "0.3")
TOLERANCES = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4)
ACCURACY_N = (100, 400)


def accuracy_table(cache: dict[str, Any]) -> list[dict[str, Any]]:
    """What ``simulate --kink K --n N --accuracy TOL`` does, replayed on the cached runs
    (``stringsplice.accuracy.refine_until`` with the cache for the chain): the N it stops
    at, whether it met TOL, the seconds of its levels (the cached runs' wall time, start-up
    and comparison included) and their steps, and each judged measure's true error
    against the reference."""
    from stringsplice.accuracy import Accuracy, refine_until

    out = []
    for kink in ACCURACY_KINKS:
        refs = {m: reference(levels_of(cache, kink, m)) for m in NAMES[:4]}
        for n0 in ACCURACY_N:
            for tol in TOLERANCES:
                def run(n: int, kink: str = kink) -> tuple[dict[str, float], float]:
                    r = cache[f"{kink}@{n}"]
                    return {m: r[m] for m in NAMES}, r["wall_time"]

                o = refine_until(run, n0, Accuracy(tol), NAMES[:4])
                last = cache[f"{kink}@{o.links[-1]}"]
                errs = {m: abs(last[m] - refs[m]["value"]) for m in o.judged
                        if refs[m] is not None}
                out.append({"kink": kink, "n0": n0, "tolerance": tol, "n": o.links[-1],
                            "levels": list(o.links), "met": o.met, "seconds": o.seconds,
                            "nsteps": sum(cache[f"{kink}@{k}"]["nsteps"] for k in o.links),
                            "judged": list(o.judged),
                            "bars": {m: o.bars[m].uncertainty for m in o.judged},
                            "errors": errs, "message": o.message})
    return out


def _order(v: dict[int, float], n: int) -> float | None:
    """The observed order of the triple N, 2N, 4N (None where undefined)."""
    from stringsplice.gci import observed_order

    if not all(k in v for k in (n, 2 * n, 4 * n)):
        return None
    p = observed_order([v[n], v[2 * n], v[4 * n]])
    return p if math.isfinite(p) else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="run the chains not cached yet")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-n", type=int, default=LEVELS[-1])
    a = ap.parse_args()
    if a.run:
        collect(a.workers, tuple(n for n in LEVELS if n <= a.max_n))
        return
    d = calibration(json.loads(CACHE.read_text()))
    JSON_OUT.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
    for k, t in d["tables"].items():
        for part in ("tuned", "held_out"):
            x = t[part]
            print(f"{k:20s} {part:8s} cases {x['cases']:3d} decided {x['decided']:3d} "
                  f"covered {x['covered']:3d} missed {x['missed']:3d} undecided "
                  f"{x['undecided']:3d} not conv {x['not converged']:3d} no ref "
                  f"{x['no reference']:3d} coverage {x['coverage']:.3f} median bar/err "
                  f"{x['median_sharpness']:.2f}")


if __name__ == "__main__":
    main()
