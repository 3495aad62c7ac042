"""Can the boundary's effects be localized near the end? The true error's place, the real
splice point, the compression at the tip, and the start window (docs/simulation.md, "Where
the error lives"; docs/kinks.md).

    python -m studies.localization            # about 3 minutes here, 2 worker processes
    python -m studies.localization --quick    # N = 100 and 200 only, for a smoke test

Chains of N = 200, 400, 800 uniform links (RATTLE, mass start; N <= 800 to keep the shared
machine usable, and 1600 for the compression table), 201 frames over the default window.
Every number is the N = 800 value with the bar of the grid-convergence index of the three
(``stringsplice.gci``, as ``simulate --refine 3`` gives it; NaN where not converged); the
extents are taken between the nodes, as ``stringsplice.measures`` takes them. Writes
studies/localization.json, docs/img/localization-error-map-*.png (drawn by
``stringsplice plot``'s renderer from a simulate file) and docs/img/localization-front.png.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import stringsplice as ss  # noqa: E402
from stringsplice.bestkink import locate  # noqa: E402
from stringsplice.localization import distance_map, influence_extent, splice_front  # noqa: E402
from stringsplice.measures import (  # noqa: E402
    MEASURES,
    compression_at_tip,
    of_simulation,
    refined,
)
from stringsplice.simulate import simulate_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "studies" / "localization.json"
IMG = ROOT / "docs" / "img"
#: Kinks 0 and 4/9 (Figure 2) and the least-error kink (sweep --simulate --refine's best
#: deviation at t = 0 lies at 0.05 to 0.07 rad: docs/kinks.md).
KINKS = {"0": 0.0, "4/9": 4 / 9, "0.07": 0.07}
LEVELS = (200, 400, 800)
FRAMES = 201
#: Instants (t / T_half) at which the extents are tabulated.
AT = (-0.75, -0.5, -0.25, 0.0, 0.25, 0.5)
DELTAS = (0.01, 0.03, 0.1)
#: Start windows: s_m(t0) = 0.4, 0.6, 0.8 L; kinks for the start-window table.
STARTS = (0.4, 0.6, 0.8)
GRID = [round(0.05 * i, 10) for i in range(13)]  # 0 to 0.6 rad
E_KINK = 0.35  # the grid kink nearest E's minimum, 0.328 rad


def _frame(t: np.ndarray, T: float, x: float) -> int:
    return int(np.argmin(np.abs(t / T - x)))


def localization_run(kink: float, n: int) -> dict[str, Any]:
    """One chain: the extents, the corner and the deviation's peak at every frame."""
    model = ss.Pseudosolution.from_kink(kink)
    sim = simulate_model(model, n=n, frames=FRAMES)
    d = distance_map(sim)
    s, T = sim.run.chain.s, model.half_window
    out: dict[str, Any] = {"t": (sim.t / T).tolist(), "s_m": sim.splice_point.tolist(),
                           "peak": d.max(axis=1).tolist(),
                           "peak_s": s[np.argmax(d, axis=1)].tolist(),
                           "extent_10": influence_extent(d, s, 0.1, True).tolist(),
                           "extent_1": influence_extent(d, s, 0.01, True).tolist(),
                           "crack_t": sim.run.tip_max_time / T}
    s_link = sim.run.chain.s_link
    for delta in DELTAS:
        out[f"front_{delta:g}"] = splice_front(sim.run.theta, s_link, delta).tolist()
    # the chain's own tension at its corner (the link there), for its local wave speed
    sc = np.asarray(out["front_0.03"])
    k = np.searchsorted(s_link, np.where(np.isfinite(sc), sc, s_link[0]))
    out["front_tension"] = np.where(np.isfinite(sc), sim.run.tension[
        np.arange(sc.size), np.minimum(k, s_link.size - 1)], np.nan).tolist()
    out["end_piece_fraction"] = _end_fraction(d, s, sim.splice_point).tolist()
    return out


def _end_fraction(d: np.ndarray, s: np.ndarray, sm: np.ndarray) -> np.ndarray:
    """The share of int |dX| ds that lies in the end piece s < s_m(t), at each frame."""
    w = np.gradient(s)
    total = np.sum(d * w, axis=1)
    inner = np.sum(np.where(s[None, :] < sm[:, None], d, 0.0) * w, axis=1)
    return np.where(total > 0, inner / np.where(total > 0, total, 1.0), np.nan)


def error_map_file(kink: float, n: int, path: Path) -> None:
    from stringsplice.io.simulate import write_simulation

    model = ss.Pseudosolution.from_kink(kink)
    write_simulation(path, simulate_model(model, n=n, frames=FRAMES), model, force=True)


def compression_run(kink: float, grading: float, n: int) -> dict[str, Any]:
    sim = simulate_model(ss.Pseudosolution.from_kink(kink), n=n, grading=grading)
    r = sim.run
    return {"kink": kink, "grading": grading, "n": n, "min_tension": r.min_tension,
            "t": r.min_tension_time, "s": r.min_tension_s, "tip_link": float(r.chain.links[0]),
            "at_tip": compression_at_tip(r), "crack_t": r.tip_max_time}


def window_run(kink: float, start: float, n: int) -> dict[str, float]:
    """The measures over the window whose splice point starts (and ends) at s_m = start L."""
    model = ss.Pseudosolution.from_kink(kink)
    f = start**0.75 * model.half_window
    sim = simulate_model(model, n=n, t0=-f, t1=f, frames=101)
    return of_simulation(model, sim).values()


def _bars(levels: list[list[float]]) -> tuple[list[float], list[float]]:
    """N = 800's values and their grid-convergence index over the levels at each frame
    (NaN where not converged)."""
    from stringsplice.gci import convergence

    cs = [convergence(list(v)) for v in zip(*levels, strict=True)]
    return [c.value for c in cs], [c.uncertainty for c in cs]


def localization(pool: ProcessPoolExecutor, levels: tuple[int, ...]) -> dict[str, Any]:
    futs = {(name, n): pool.submit(localization_run, k, n)
            for name, k in KINKS.items() for n in levels}
    out: dict[str, Any] = {}
    for name in KINKS:
        runs = [futs[(name, n)].result() for n in levels]
        t = np.asarray(runs[-1]["t"])
        res: dict[str, Any] = {"t": runs[-1]["t"], "s_m": runs[-1]["s_m"],
                               "crack_t": [r["crack_t"] for r in runs]}
        for key in ("peak", "peak_s", "extent_10", "extent_1", "end_piece_fraction",
                    *(f"front_{d:g}" for d in DELTAS)):
            res[key], res[f"{key}_bar"] = _bars([r[key] for r in runs])
        for key in SUMMARY_KEYS:  # each level's median over the frames, for its bar
            res[f"{key}_medians"] = [_median_before(r[key], r["t"]) for r in runs]
        res["front_tension"] = runs[-1]["front_tension"]
        res["table"] = {f"{x:g}": _row(res, _frame(t, 1.0, x)) for x in AT}
        res["front_arrival"] = _arrival(runs, levels)
        out[name] = res
    return out


#: The series whose median over the frames before t = 0 the summary gives, with a bar.
SUMMARY_KEYS = ("extent_10", "extent_1", "peak_s", "end_piece_fraction")


def _median_before(v: list[float], t: list[float]) -> float:
    """The median over the frames t0 < t < 0 (as the extents' medians in ``measures``; t in
    units of T)."""
    x, tt = np.asarray(v), np.asarray(t)
    ok = (tt > tt[0]) & (tt < 0) & np.isfinite(x)
    return float(np.median(x[ok]))


def _row(res: dict[str, Any], i: int) -> dict[str, float]:
    keys = ("peak", "peak_s", "extent_10", "extent_1", "end_piece_fraction", "front_0.03")
    return {"t": res["t"][i], "s_m": res["s_m"][i],
            **{k: res[k][i] for k in keys}, **{f"{k}_bar": res[f"{k}_bar"][i] for k in keys},
            "front_delta_spread": float(np.nanmax([res[f"front_{d:g}"][i] for d in DELTAS])
                                        - np.nanmin([res[f"front_{d:g}"][i] for d in DELTAS]))}


def _arrival(runs: list[dict[str, Any]], levels: tuple[int, ...]) -> dict[str, Any]:
    """When the corner reaches the free end (s_c falls to 2 L / N): t / T_half per N and
    delta, interpolated linearly between the frame before and the first frame there."""
    out: dict[str, Any] = {}
    for delta in DELTAS:
        ts = []
        for r, n in zip(runs, levels, strict=True):
            sc, t = np.asarray(r[f"front_{delta:g}"]), np.asarray(r["t"])
            hit = np.nonzero(sc <= 2.0 / n)[0]
            if not hit.size or hit[0] == 0 or not np.isfinite(sc[hit[0] - 1]):
                ts.append(math.nan)
                continue
            j = int(hit[0])
            w = (sc[j - 1] - 2.0 / n) / (sc[j - 1] - sc[j])
            ts.append(float(t[j - 1] + w * (t[j] - t[j - 1])))
        out[f"{delta:g}"] = ts
    return out


def compression(pool: ProcessPoolExecutor, quick: bool) -> list[dict[str, Any]]:
    cases = [(k, g, n) for k in (0.0, 4 / 9)
             for g, ns in ((0.0, (200, 400, 800) if quick else (200, 400, 800, 1600)),
                           (0.5, (100, 200, 400)))
             for n in ns]
    return [f.result() for f in [pool.submit(compression_run, *c) for c in cases]]


def start_windows(pool: ProcessPoolExecutor, levels: tuple[int, ...]) -> dict[str, Any]:
    """The kink study at s_m(t0) = 0.4, 0.6, 0.8 L: every level on GRID (the bars: the
    grid-convergence index), the least kink of every measure located between grid points
    (stringsplice.bestkink, one round)."""
    out: dict[str, Any] = {}
    for start in STARTS:
        def evaluate(kinks: list[float], start: float = start) -> dict[float, Any]:
            fut = {(k, n): pool.submit(window_run, k, start, n) for k in kinks for n in levels}
            return {k: {**refined([fut[(k, n)].result() for n in levels], MEASURES),
                        "kink": k} for k in kinks}

        rows = evaluate(GRID)
        best = {m: locate(GRID, rows, m, evaluate, rounds=1) for m in MEASURES}
        out[f"{start:g}"] = {
            "rows": [rows[k] for k in GRID],
            "best": {m: b.as_dict() for m, b in best.items() if b is not None},
            "at_E_minimum": rows[E_KINK],
        }
    return out


def figures(levels: tuple[int, ...], data: dict[str, Any]) -> None:
    error_maps(levels[-1])
    _front_figure(data)


def error_maps(n: int) -> None:
    """docs/img/localization-error-map-*.png: the chain of n links against the kink 0 and
    4/9 pseudosolutions, drawn by ``plot``'s renderer."""
    from stringsplice.io import read
    from stringsplice.plot.simulate import error_map_figure

    with tempfile.TemporaryDirectory() as tmp:
        for name, k in (("0", 0.0), ("4-9", 4 / 9)):
            path = Path(tmp) / f"{name}.h5"
            error_map_file(k, n, path)
            error_map_figure(read(path)).savefig(IMG / f"localization-error-map-{name}.png",
                                                 dpi=110)


def _front_figure(data: dict[str, Any]) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    for j, name in enumerate(("0", "4/9")):
        r = data["localization"][name]
        t = np.asarray(r["t"])
        neg = t <= 0.1
        ax.plot(t[neg], np.asarray(r["s_m"])[neg], color=f"C{j}", ls="--",
                label=f"kink {name}: $s_m(t)$")
        ax.errorbar(t[neg], np.asarray(r["front_0.03"])[neg],
                    yerr=np.asarray(r["front_0.03_bar"])[neg], color=f"C{j}", lw=1.2,
                    label=f"kink {name}: $s_c(t)$, chain N = {LEVELS[-1]}")
        ax.axvline(r["crack_t"][-1], color=f"C{j}", ls=":", lw=0.8)
    t0 = -0.8**0.75
    tt = np.linspace(t0, 0.1, 50)
    for j, (name, k) in enumerate((("0", 0.0), ("4/9", 4 / 9))):
        T = ss.Pseudosolution.from_kink(k).half_window
        # the bulk's characteristic from s = 0.8 L at t0: ds/dt = -sqrt(sigma_b / mu),
        # sigma_b = sqrt(s / L) here (mu = L = 1), so s^(3/4) falls by (3/4) (t - t0)
        s_char = np.maximum(0.8**0.75 - 0.75 * (tt - t0) * T, 0.0) ** (4 / 3)
        ax.plot(tt, s_char, color=f"C{j}", ls="-.", lw=0.8,
                label=f"kink {name}: bulk characteristic from 0.8 L"
                      + (" (it is s_m(t))" if k == 0 else ""))
    ax.set_xlabel("t / T_half (dotted: the crack)")
    ax.set_ylabel("s / L")
    ax.set_ylim(0, 0.85)
    ax.legend(fontsize="small", frameon=False)
    ax.set_title("Where the real splice point goes")
    fig.savefig(IMG / "localization-front.png", dpi=110)


def summarize(data: dict[str, Any]) -> dict[str, Any]:
    """The numbers docs/simulation.md quotes, from the rest of the JSON alone: each median
    over the frames t0 < t < 0 at N = 800 with the grid-convergence index of the three
    levels' medians (NaN: not converged), and the corner's summary."""
    from stringsplice.gci import convergence

    out: dict[str, Any] = {}
    for name, r in data["localization"].items():
        t = np.asarray(r["t"])
        before = (t > t[0]) & (t < 0)
        row: dict[str, Any] = {}
        for key in SUMMARY_KEYS:
            c = convergence(r[f"{key}_medians"])
            row[key] = {"median": c.value, "bar": _bar(c.uncertainty),
                        "converged": c.converged,
                        "convergence": c.reason,
                        "min": float(np.nanmin(np.asarray(r[key])[before]))}
        row["front"] = _front_summary(name, r, t)
        out[name] = row
    return out


def _bar(u: float) -> float | None:
    """A bar for the summary: None where not converged (NaN), so the JSON compares."""
    return float(u) if math.isfinite(u) else None


#: The corner's speed is tabled over these spans of t / T_half.
SPANS = ((-0.75, -0.4), (-0.4, -0.1), (-0.1, 0.0), (0.0, 0.03))


def _front_summary(name: str, r: dict[str, Any], t: np.ndarray) -> dict[str, Any]:
    """The corner s_c(t): at t = 0, when it reaches the free end against the crack, and its
    speed -ds_c/dt over the bulk's wave speed c_b = (sigma_b / mu)^(1/2) = s^(1/4) (mu = L
    = 1) and over the chain's own, (T_chain(s_c) / mu)^(1/2) at the link there, median over
    each of SPANS, beside the pseudosolution's ds_m/dt over c_b(s_m)."""
    from stringsplice.gci import convergence

    T = ss.Pseudosolution.from_kink(KINKS[name]).half_window
    sc, sm = np.asarray(r["front_0.03"]), np.asarray(r["s_m"])
    own = np.sqrt(np.maximum(np.asarray(r["front_tension"], dtype=float), 0.0))
    i0 = int(np.argmin(np.abs(t)))
    spread = max(abs(r[f"front_{d:g}"][i0] - sc[i0]) for d in DELTAS)
    speed = -np.gradient(sc, t * T)
    spans = []
    for lo, hi in SPANS:
        w = (t >= lo) & (t <= hi) & (sc > 0) & (own > 0)
        spans.append({"span": [lo, hi],
                      "over_bulk": float(np.median(speed[w] / sc[w] ** 0.25)),
                      "over_chain": float(np.median(speed[w] / own[w]))})
    w = (t >= -0.75) & (t <= -0.1)
    speed_m = -np.gradient(sm, t * T)[w] / sm[w] ** 0.25
    arrive = r["front_arrival"]["0.03"]
    return {"at_zero": float(sc[i0]), "at_zero_bar": _bar(r["front_0.03_bar"][i0]),
            "at_zero_delta_spread": float(spread),
            "arrival": arrive[-1], "arrival_bar": _bar(convergence(arrive).uncertainty),
            "frame_spacing": float(t[1] - t[0]), "crack": r["crack_t"][-1],
            "crack_bar": _bar(convergence(r["crack_t"]).uncertainty),
            "spans": spans, "splice_speed_over_wave": float(np.median(speed_m))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 100, 200 (smoke test)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--summarize", action="store_true",
                    help="only recompute the summary from studies/localization.json")
    ap.add_argument("--maps", action="store_true",
                    help=f"only redraw the two error maps (N = {LEVELS[-1]}, a minute or two)")
    a = ap.parse_args()
    if a.maps:
        error_maps(LEVELS[-1])
        return
    if a.summarize:  # the summary and the corner's figure again, from the JSON
        data = json.loads(JSON_OUT.read_text())
        data["summary"] = summarize(data)
        JSON_OUT.write_text(json.dumps(data, sort_keys=True, indent=1) + "\n")
        _front_figure(data)
        return
    levels = (50, 100, 200) if a.quick else LEVELS
    start = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        data = {"levels": list(levels), "frames": FRAMES, "kinks": KINKS,
                "localization": localization(pool, levels),
                "compression": compression(pool, a.quick),
                "start_windows": start_windows(pool, levels)}
    data["seconds"] = time.perf_counter() - start
    data["summary"] = summarize(data)
    if a.quick:
        print(json.dumps({k: data[k] for k in ("levels", "seconds")}))
        return
    JSON_OUT.write_text(json.dumps(data, sort_keys=True, indent=1, allow_nan=True) + "\n")
    figures(levels, data)
    print(f"wrote {JSON_OUT} and the figures in {data['seconds']:.0f} s")


if __name__ == "__main__":
    main()
