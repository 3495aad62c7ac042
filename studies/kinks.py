"""Which kink is really best? The true error of the pseudosolution against the kink.

    python -m studies.kinks                      # N = 100, 200, 400, 25 kinks, both starts
    python -m studies.kinks --n 400 --workers 2  # N = 400, 800, 1600 (about 10 min here)
    python -m studies.kinks --start mass         # one start model only

For every kink of the grid (0 to 1.2 rad) and every start model (``start="mass"``, the
mass-metric projection, and ``"links"``, per-link normal projection), the chain is
simulated at N, 2N and 4N links with the RATTLE integrator (``stringsplice.kinksweep``, the
same as ``stringsplice sweep --simulate``) and the three true errors are recorded beside E
(eq. properr); :func:`compare` measures how the kinks' ranking changes between the starts.
Each value is 4N's, its bar the grid-convergence index of the three (``stringsplice.gci``,
as ``--refine 3`` gives it; calibrated in docs/simulation.md, "Their uncertainty"; none, and
unresolved against every other kink, where not converged). Writes studies/kinks.json,
docs/img/kinks-true-error.png and docs/kinks.md (generated from the JSON by :func:`render`;
tests/test_kinks_study.py checks that the page is the JSON's).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # the processes are the parallelism

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import stringsplice as ss  # noqa: E402
from stringsplice.grid import kink_grid  # noqa: E402
from stringsplice.integrators import DEFAULT_INTEGRATOR, Rattle  # noqa: E402
from stringsplice.kinksweep import (  # noqa: E402
    SIMULATED_COLUMNS,
    KinkTask,
    SimulateOptions,
    sweep_kinks,
)
from stringsplice.measure_table import BY_NAME, HEADLINE  # noqa: E402
from stringsplice.rattle import DEFAULT_COURANT, DEFAULT_MAX_TURN  # noqa: E402
from stringsplice.simulate import DEFAULT_GRADING  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "studies" / "kinks.json"
DOC = ROOT / "docs" / "kinks.md"
FIG = ROOT / "docs" / "img" / "kinks-true-error.png"
#: The measures the study reports, and how it names them: the headline measures'
#: declarations (stringsplice.measure_table).
MEASURES = HEADLINE
#: The factor on the bars in every verdict: 1, the bars being the grid-convergence index
#: (stringsplice.gci), which holds the observed order and a safety factor already.
CONSERVATIVE = 1.0
INTEGRATOR = DEFAULT_INTEGRATOR.name  # "rattle"
STARTS = ("mass", "links")


def run(n: int, kinks: list[float], workers: int,
        extra: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """One resolution: every kink's KinkResult as a dict, in grid order."""
    p = ss.StringParams()
    opts = SimulateOptions(n=n, **(extra or {}))
    tasks = [KinkTask(i, k, p, "sym", opts) for i, k in enumerate(kinks)]
    out: dict[int, dict[str, Any]] = {}
    with ProcessPoolExecutor(workers) as ex:
        for r in sweep_kinks(tasks, ex, in_flight=2 * workers):
            if hasattr(r, "error"):
                sys.exit(f"kink {r.kink}: {r.error}")
            out[r.index] = {**r.row(), "kink": r.kink, "E": r.E, "nsteps": r.nsteps,
                            "max_deviation_time": r.max_deviation_time}
            print(f"N = {n}: {len(out)}/{len(kinks)} kink {r.kink:.3f}", file=sys.stderr)
    return [out[i] for i in range(len(kinks))]


def study(n: int, num: int, workers: int, starts: list[str]) -> dict[str, Any]:
    """Every start model at N, 2N and 4N, with the (default) RATTLE integrator, named
    outright so the JSON records it."""
    kinks = kink_grid(0.0, 1.2, num).tolist()  # sweep's grid (the library's), not linspace
    t = time.perf_counter()
    runs = {}
    for s in starts:
        extra = _extra(s)
        runs[s] = {"coarse": run(n, kinks, workers, extra),
                   "fine": run(2 * n, kinks, workers, extra),
                   "finest": run(4 * n, kinks, workers, extra)}
    best = ss.error_minimum()
    return {
        "n": [n, 2 * n, 4 * n], "kinks": kinks, "workers": workers, "scene": "sym",
        "integrator": INTEGRATOR, "starts": list(starts),
        "options": SimulateOptions(n=4 * n, **_extra(starts[0])).described(),
        "columns": list(SIMULATED_COLUMNS), "runs": runs,
        "E_minimum": {"kink": best.kink, "E": best.E},
        "wall_time": time.perf_counter() - t,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                   f"{platform.python_version()}, numpy {np.__version__}, "
                   f"{time.strftime('%Y-%m-%d')}",
    }


#: The kink nudge of the rounding check: far below anything physical, but it moves the
#: splice point (a chain node at t0 for every N that is a multiple of 5) across that node.
NUDGE = 1e-9


def nudge(d: dict[str, Any], workers: int) -> None:
    """Add to ``d``, per start model, the coarse chain at every kink -/+ NUDGE ("minus",
    "plus"): how much the result depends on which side of the velocity's jump at the
    kink the splice node's velocity is taken from."""
    for s in d["starts"]:
        for name, sign in (("minus", -1.0), ("plus", 1.0)):
            kinks = [max(k + sign * NUDGE, 0.0) for k in d["kinks"]]  # kink 0: no minus
            d["runs"][s][name] = run(d["n"][0], kinks, workers, _extra(s))
    d["nudge"] = NUDGE


def sensitivity(d: dict[str, Any], start: str, m: str) -> np.ndarray | None:
    """max over -/+ NUDGE of |v(kink +- NUDGE) - v(kink)| on the coarse chain, per kink."""
    r = d["runs"][start]
    if "minus" not in r:
        return None
    v = np.array([x[m] for x in r["coarse"]])
    return np.maximum(*(np.abs(np.array([x[m] for x in r[k]]) - v) for k in ("minus", "plus")))


def _extra(start: str) -> dict[str, Any]:
    """Every setting named outright (the defaults as they are now), and the start model."""
    return {"integrator": Rattle(DEFAULT_COURANT, DEFAULT_MAX_TURN),
            "grading": DEFAULT_GRADING, "start": start}


def analyse(d: dict[str, Any], start: str) -> dict[str, Any]:
    """One start model's run, from the JSON: per measure the least kink (fine chain, with its
    bar) and the value at the grid kink nearest E's minimum, and whether the two differ
    beyond the bars."""
    k = np.array(d["kinks"])
    run_ = d["runs"][start]
    E = np.array([r["E"] for r in run_["finest"]])
    near = int(np.argmin(np.abs(k - d["E_minimum"]["kink"])))
    out: dict[str, Any] = {"near": near, "E_least": int(np.argmin(E)),
                           "E_spread": float(E[0] - d["E_minimum"]["E"])}
    for m in MEASURES:
        v, bar = values(d, start, m)
        i = int(np.argmin(v))
        gap = float(v[near] - v[i])
        tie = np.isfinite(bar) & np.isfinite(bar[i]) & (
            (v - CONSERVATIVE * bar) <= v[i] + CONSERVATIVE * bar[i])  # with bars only
        change = _changes(d, start, m)
        out[m] = {"least": i, "kink": float(k[i]), "value": float(v[i]),
                  "bar": float(bar[i]), "at_E_min": float(v[near]),
                  "bar_at_E_min": float(bar[near]), "gap": gap,
                  "resolved": bool(gap > CONSERVATIVE * (bar[i] + bar[near])),
                  "no_bar": [float(k[j]) for j in (i, near) if not math.isfinite(bar[j])],
                  "change": float(max(change[i], change[near])),
                  "ties": [float(x) for x in k[tie]],
                  "rank": [int(j) for j in np.argsort(v, kind="stable")]}
        sens = sensitivity(d, start, m)
        if sens is not None:  # the rounding check's changes added to the bars
            out[m]["rounding"] = [float(sens[i]), float(sens[near])]
            out[m]["robust"] = bool(gap > CONSERVATIVE * (bar[i] + bar[near])
                                    + sens[i] + sens[near])
    out["E_rank"] = [int(j) for j in np.argsort(E, kind="stable")]
    return out


def _changes(d: dict[str, Any], start: str, m: str) -> np.ndarray:
    """The largest change between successive levels of a measure, at every kink."""
    r = d["runs"][start]
    v = np.array([[x[m] for x in r[key]] for key in ("coarse", "fine", "finest")])
    return np.asarray(np.max(np.abs(np.diff(v, axis=0)), axis=0))


def _times(x: float) -> str:
    return f"{x:,.0f}" if x >= 100 else f"{x:.2g}"


def _resolution(r: dict[str, Any]) -> str:
    """How the least and the value at E's minimum compare: beyond or within the bars, or
    without a bar where the levels do not converge (the gap against their changes)."""
    if r["resolved"]:
        return "beyond the bars"
    if r["no_bar"]:
        return (f"no bar where the levels do not converge (kink "
                f"{', '.join(f'{x:.3g}' for x in r['no_bar'])}), the gap "
                f"{_times(r['gap'] / r['change'])} times their largest change")
    return "within the bars"


def values(d: dict[str, Any], start: str, m: str) -> tuple[np.ndarray, np.ndarray]:
    """A measure's finest values over the grid and their bars (``stringsplice.gci`` of
    N, 2N, 4N; inf where not converged, so that no verdict rests on them)."""
    from stringsplice.gci import convergence

    run_ = d["runs"][start]
    cs = [convergence([a[m], b[m], c[m]])
          for a, b, c in zip(run_["coarse"], run_["fine"], run_["finest"], strict=True)]
    return (np.array([c.value for c in cs]),
            np.array([c.uncertainty if c.converged else math.inf for c in cs]))


def compare(d: dict[str, Any], a: str, b: str) -> dict[str, Any]:
    """How the ranking of the kinks changes from start model ``a`` to ``b``, per measure:
    Spearman's rank correlation of the fine values, and the pairs of kinks whose order is
    resolved (beyond the bars) under both and opposite (swaps)."""
    out: dict[str, Any] = {}
    for m in MEASURES:
        (va, ba), (vb, bb) = values(d, a, m), values(d, b, m)
        ra, rb = _ranks(va), _ranks(vb)
        below_a = (va + CONSERVATIVE * ba)[:, None] < (va - CONSERVATIVE * ba)[None, :]
        below_b = (vb + CONSERVATIVE * bb)[:, None] < (vb - CONSERVATIVE * bb)[None, :]
        swaps = np.argwhere(below_a & below_b.T)  # i below j under a, j below i under b
        sa, sb = sensitivity(d, a, m), sensitivity(d, b, m)
        if sa is not None and sb is not None:  # the rounding check's changes on the bars
            wa, wb = CONSERVATIVE * ba + sa, CONSERVATIVE * bb + sb
            both = ((va + wa)[:, None] < (va - wa)[None, :]) & \
                ((vb + wb)[:, None] < (vb - wb)[None, :]).T
            robust: list[list[int]] | None = [[int(i), int(j)] for i, j in np.argwhere(both)]
        else:
            robust = None
        out[m] = {"spearman": float(np.corrcoef(ra, rb)[0, 1]),
                  "drops_a": drops(va, ba), "drops_b": drops(vb, bb), "robust": robust,
                  "swaps": [[int(i), int(j)] for i, j in swaps],
                  "rank_a": ra.astype(int).tolist(), "rank_b": rb.astype(int).tolist()}
    return out


def drops(v: np.ndarray, bar: np.ndarray) -> list[int]:
    """The grid steps i -> i + 1 where the error falls by more than the bars:
    where it is not monotone in the kink (the indices i)."""
    fall = (v[:-1] - CONSERVATIVE * bar[:-1]) > (v[1:] + CONSERVATIVE * bar[1:])
    return [int(i) for i in np.flatnonzero(fall)]


def _ranks(v: np.ndarray) -> np.ndarray:
    """0 for the least; the grid has no exact ties among measured floats (stable order)."""
    r = np.empty(v.size)
    r[np.argsort(v, kind="stable")] = np.arange(v.size)
    return r


def _pm3(x: dict[str, Any]) -> str:
    """An extent's median with its bar, as docs/simulation.md prints it."""
    bar = x["bar"]
    return (f"{x['median']:.3f} L ± {bar:.1g}" if bar is not None and math.isfinite(bar)
            else f"{x['median']:.3f} L (not converged)")


def _wide(u: Any) -> float:
    """A bar for a verdict: a not-converged one (NaN, None) is infinitely wide."""
    return math.inf if u is None or not math.isfinite(float(u)) else float(u)


def _pm(v: float, bar: float) -> str:
    if not math.isfinite(bar):
        return f"{v:.4f} (not converged)"
    return f"{v:.4f} ± {bar:.1g}"


NAMES = {m: BY_NAME[m].label for m in MEASURES}
#: The two the start-window table shows (studies/localization.json holds them).
WINDOW_MEASURES = ("deviation_at_zero", "free_end_acceleration_error")
START_TEXT = {"mass": "the mass-metric projection: impulsive tensions, the default",
              "links": "each link's own normal projection"}


#: The start-window and localization study (python -m studies.localization), if run.
LOCALIZATION = ROOT / "studies" / "localization.json"


def render(d: dict[str, Any]) -> str:
    """docs/kinks.md, from the study's JSON alone (and studies/localization.json's start
    windows and extents, where that file is there). The answer comes first."""
    lines = ["# Which kink is really best?", "",
             "*Generated by `python -m studies.kinks` from studies/kinks.json (and "
             "studies/localization.json); do not edit by hand.*", "",
             "## The answer", "", *_headline(d), *_windows(), "", *_where()]
    lines += ["", *_intro(d)]
    for s in d["starts"]:
        lines += ["", f"## start = \"{s}\" ({START_TEXT[s]})", "", *_answers(d, s)]
    lines += ["", *_rounding_once(d), "", *_ranking(d)]
    for s in d["starts"]:
        lines += ["", f"### All kinks, start = \"{s}\"", "", *_table(d, s)]
    return "\n".join(lines) + "\n"


def _headline(d: dict[str, Any]) -> list[str]:
    """The verdict for the default start in a few lines (details below)."""
    a, k = analyse(d, d["starts"][0]), d["kinks"]
    em = d["E_minimum"]
    least = "; ".join(
        f"{NAMES[m]} {_pm(a[m]['value'], a[m]['bar'])} at kink {a[m]['kink']:.3g} (at "
        f"{k[a['near']]:.3g} rad: {a[m]['gap']:+.4f}, {_resolution(a[m])})"
        for m in MEASURES)
    return [
        f"**No: E's minimum ({em['E']:.4f} at kink {em['kink']:.3f} rad, the paper's "
        "\"about 1/3 radian\") is not where the real string agrees best with the "
        "pseudosolution.** By each true error the least real error is at small kinks, below "
        f"E's minimum: {least} (start \"{d['starts'][0]}\", the default; N = "
        f"{d['n'][-1]}, the bar the grid-convergence index of N = "
        f"{', '.join(map(str, d['n']))}: docs/simulation.md, \"Their uncertainty\"). While "
        f"E falls by only "
        f"{a['E_spread']:.4f} from kink 0 to its minimum, the real errors grow with the kink "
        "(`stringsplice sweep --simulate --refine` locates each least between grid points, "
        "with its uncertainty: below).",
    ]


def _windows() -> list[str]:
    """The start-window table, from studies/localization.json."""
    if not LOCALIZATION.exists():
        return []
    w = json.loads(LOCALIZATION.read_text())
    lv = w["levels"]
    rows = ["", f"Does it hold for other start windows? The runs start (and end) when the "
            f"splice point is at s_m(t0) = 0.4, 0.6 or 0.8 L (the default); chains of N = "
            f"{lv[-1]} (bars: the grid-convergence index of N = {', '.join(map(str, lv))}), "
            "kinks 0 to 0.6 rad every 0.05, each least "
            "located between grid points (`stringsplice.bestkink`, one round at spacing "
            "0.0125 rad); \"at 0.35\" is the grid kink nearest E's minimum:", "",
            "| s_m(t0) | " + " | ".join(f"least {NAMES[m]} (kink: value)" for m in
                                        WINDOW_MEASURES)
            + " | at 0.35 (deviation at t = 0; acceleration error) | the least below E's "
            "minimum? |", "|---|---|---|---|---|"]
    for start, r in w["start_windows"].items():
        cells, said = [], []
        e = r["at_E_minimum"]
        for m in WINDOW_MEASURES:
            b = r["best"].get(m)
            if b is None:
                cells.append("undefined: the start's wave has not crossed the bulk by t = 0")
                continue
            cells.append(f"{b['kink']:.3g} (in [{b['interval'][0]:.3g}, "
                         f"{b['interval'][1]:.3g}]): {_pm(b['value'], b['uncertainty'])}")
            u = _wide(e[f"{m}_uncertainty"]) + _wide(b["uncertainty"])
            said.append((NAMES[m], "no bar" if math.isinf(u) else
                         "beyond the bars" if e[m] - b["value"] > CONSERVATIVE * u else
                         "within the bars"))
        at = "; ".join(_pm(e[m], e[f"{m}_uncertainty"]) if math.isfinite(e[m]) else "n/a"
                       for m in WINDOW_MEASURES)
        rows.append(f"| {float(start):g} L | {cells[0]} | {cells[1]} | {at} | "
                    + "; ".join(f"{w}: {name}" for name, w in said) + " |")
    return rows + ["", "\"no bar\": the levels do not converge at the least kink or at 0.35 "
                   "(not converged), so the bars decide nothing there. Where there are bars, "
                   "the least real error lies at small kinks, well below E's minimum, and at "
                   "0.35 rad the errors exceed it by more than the bars. The max and final "
                   "deviations, in studies/localization.json, tell the same."]


def _where() -> list[str]:
    """Where the error lives, from studies/localization.json's summary."""
    if not LOCALIZATION.exists():
        return []
    sm = json.loads(LOCALIZATION.read_text())["summary"]
    parts = [f"kink {k}: out to {_pm3(v['extent_10'])} at 10% and "
             f"{_pm3(v['extent_1'])} at 1%" for k, v in sm.items()]
    return ["**Can the boundary's effects be localized near the end? No.** Before t = 0 the "
            "deviation |X_chain - X_pseudo| exceeds 10% of its largest value at that instant "
            "out to nearly the towed end (median over the frames, " + "; ".join(parts)
            + "), its largest value lies in the bulk, and the real splice point reaches the "
            "free end not at t = 0 but at the crack: docs/simulation.md, \"Where the error "
            "lives\"."]


def _intro(d: dict[str, Any]) -> list[str]:
    n1, n2 = d["n"][0], d["n"][-1]
    k, em, o = d["kinks"], d["E_minimum"], d["options"]
    starts = " and ".join(f'`start="{s}"`' for s in d["starts"])
    return [
        "## How it is measured",
        "",
        "E (eq. properr) measures how wrong the pseudosolution's end piece is, and is least, "
        f"{em['E']:.6f}, at kink {em['kink']:.6f} rad (the paper's \"about 1/3 radian\"). "
        "Is the real error least there too, and does the answer depend on how the chain is "
        "started? For every kink of an evenly spaced grid the chain (the real string, "
        "`stringsplice simulate`) runs over that kink's default window at three resolutions, "
        f"from each of the start models {starts} (docs/simulation.md, \"The start\"), and "
        "three true errors are recorded (`stringsplice sweep --simulate`, module "
        "`stringsplice.kinksweep`):",
        "",
        "* `deviation_at_zero`: max_s |X_chain - X_pseudo| / L at t = 0, when the splice "
        "point reaches the free end;",
        "* `max_deviation`: the same, maximized over the window;",
        "* `free_end_acceleration_error`: the median of |a_chain - a_pseudo| / |a_pseudo| "
        "at s = 0 over the frames t_c <= t < 0, a from second differences in t over the "
        "frames, the measured counterpart of E (both are relative errors of the end's "
        "acceleration). t_c = t0 + int sqrt(mu / sigma_b) ds "
        "from s_m(t0) to L is when the start's impulse has crossed the bulk at the wave "
        "speed; the whip after t = 0 is left out too (`stringsplice.measures`, "
        "docs/simulation.md, \"The measures\").",
        "",
        f"Chains of N = {', '.join(map(str, d['n']))} uniform links (grading "
        f"{o['grading']:g}), integrator "
        f"{d['integrator']} (courant {o['courant']:g}, max_turn {o['max_turn']:g}), "
        f"{o['frames']} frames, scene {d['scene']}, mu = 1, mu_tilde = 16/9, L = 1; "
        f"{len(k)} kinks from {k[0]:g} to {k[-1]:g} rad. Values are N = {n2}'s; the bars "
        "are the grid-convergence index of the three (`stringsplice.gci`, as `--refine 3` "
        "gives them: the observed order with a safety factor, calibrated in "
        "docs/simulation.md, \"Their uncertainty\"); a measure whose levels do not "
        "converge there has no bar and no verdict rests on it. "
        f"{d['workers']} worker processes, {d['wall_time']:.0f} s for all "
        f"{len(d['n']) * len(d['starts']) * len(k)} runs"
        + (f", and {d['nudge_wall_time']:.0f} s for the rounding check's "
           f"{4 * len(d['starts']) * len(k) // 2} (every kink -/+ {d['nudge']:g} rad at "
           f"N = {n1})" if "nudge" in d else "") + f"; {d['machine']}.",
        "",
        f"Reproduce: `python -m studies.kinks --n {n1} --start {','.join(d['starts'])}`"
        + (" then `python -m studies.kinks --nudge`" if "nudge" in d else "") + " "
        "(or, for one resolution and the default start, `stringsplice sweep --simulate "
        f"--from 0 --to 1.2 --num {len(k)} --n {n1} --refine 3 -o true-error.h5 && "
        "stringsplice plot "
        "true-error.h5`).",
        "",
        "![true error against the kink, both start models](img/kinks-true-error.png)",
    ]


def _answers(d: dict[str, Any], start: str) -> list[str]:
    a = analyse(d, start)
    k = d["kinks"]
    lines = []
    for m in MEASURES:
        r = a[m]
        verdict = ("more than the bars" if r["resolved"] else
                   _resolution(r) + ": not resolved by the bars at these N")
        ties = ("kinks " + ", ".join(f"{x:.3g}" for x in r["ties"]) if r["ties"] else
                "none can be: the least has no bar")
        lines.append(
            f"* **{NAMES[m]}** is least at kink {r['kink']:.3g} rad: "
            f"{_pm(r['value'], r['bar'])} (indistinguishable from it within the "
            f"bars: {ties}). At the grid kink nearest E's minimum "
            f"({k[a['near']]:.3g} rad) it is {_pm(r['at_E_min'], r['bar_at_E_min'])}, "
            f"{r['gap']:+.4f} from the least, {verdict}" + _robust(r) + ".")
    return lines + ["", _verdict(a, k, d["E_minimum"]["kink"])]


def _rounding_once(d: dict[str, Any]) -> list[str]:
    """The rounding check, both start models in one paragraph."""
    if sensitivity(d, d["starts"][0], MEASURES[0]) is None:
        return []
    k, parts = d["kinks"], []
    for s in d["starts"]:
        for m in MEASURES:
            sens = sensitivity(d, s, m)
            assert sens is not None
            i, bad = int(np.argmax(sens)), sensitive(d, s, m)
            parts.append(f"{NAMES[m]} under \"{s}\" by up to {sens[i]:.2g} (kink "
                         f"{k[i]:.3g}; beyond the bar at {len(bad)} kinks)")
    return ["## Rounding check", "",
            f"Nudging every kink by -/+ {d['nudge']:g} rad (N = {d['n'][0]}) moves the "
            + "; the ".join(parts) + ". The bars cannot see such changes. "
            + _after_zero(d, d["starts"][0])]


def sensitive(d: dict[str, Any], start: str, m: str) -> list[int]:
    """The kinks whose value moves by more than the bar when nudged."""
    sens = sensitivity(d, start, m)
    if sens is None:
        return []
    return [int(i) for i in np.flatnonzero(sens > CONSERVATIVE * values(d, start, m)[1])]


def _after_zero(d: dict[str, Any], start: str) -> str:
    """Why the max over the window still moves: where it is reached, from the JSON."""
    times = [x["max_deviation_time"] for r in d["runs"][start].values() for x in r]
    at_zero = sensitivity(d, start, MEASURES[0])
    assert at_zero is not None
    span = f"t/T from {min(times):.2f} to {max(times):.2f}"
    why = (f"The max over the window is reached after t = 0 in every run here ({span}), "
           "after the free end has whipped round, where the chain's motion magnifies "
           "rounding (docs/simulation.md, the crack); before that, at t = 0, the nudge "
           f"moves the deviation by at most {float(np.max(at_zero)):.2g}." if min(times) > 0
           else f"The max over the window is reached at {span}, not always after the "
           "crack: what moves it is not explained here.")
    return why


def _robust(r: dict[str, Any]) -> str:
    if "rounding" not in r or not r["resolved"]:
        return ""
    x, y = r["rounding"]
    return (f"; with the rounding check's changes ({x:.2g} there, {y:.2g} at E's) added to "
            "the bars, " + ("still more" if r["robust"] else "no longer resolved"))


def _verdict(a: dict[str, Any], k: list[float], e_kink: float) -> str:
    """Is E's minimum also the real one? One paragraph, from the analysis."""
    below = all(a[m]["kink"] < e_kink for m in MEASURES)
    barred = [m for m in MEASURES if a[m]["resolved"]]
    bare = [m for m in MEASURES if not a[m]["resolved"] and a[m]["no_bar"]]
    if not below or len(barred) + len(bare) < len(MEASURES) or not barred:
        return ("E's minimum and the real error's least kink are not told apart by every "
                "measure at these N (above).")
    least = ", ".join(f"{a[m]['kink']:.3g}" for m in MEASURES)
    zero = sum(k[0] in a[m]["ties"] for m in MEASURES)
    ties = ", ".join(f"{max(a[m]['ties']):.3g}" for m in barred if a[m]["ties"])
    weak = any(not a[m].get("robust", True) for m in barred)
    ties = ties or "none"
    head = "No within the bars; not by every measure with the rounding check" if weak else (
        "No" if not bare else "No, by every measure with a bar")
    without = "" if not bare else (
        " By " + " and ".join(NAMES[m] for m in bare) + " no bar decides it: "
        + "; ".join(_resolution(a[m]) for m in bare) + ".")
    return (f"**Is E's minimum near 1/3 rad also the real one? {head}.** By every measure the "
            f"real error is least at small kinks, below E's minimum (the least grid kinks: "
            f"{least}, in the order above; within the bars, kinks up to {ties} tie with "
            f"them by the measures with bars; continuous tangents, kink {k[0]:g}, are among "
            f"them for {zero} of the {len(MEASURES)}), and at the kink nearest E's minimum it "
            "is larger by more than the bars by "
            + ", ".join(NAMES[m] for m in barred) + "." + without + " While E falls by only "
            f"{a['E_spread']:.4f} from kink 0 to its minimum, the real errors grow with the "
            "kink: E's shallow minimum is not where the pseudosolution agrees best with the "
            "string." + _caveat(a))


def _caveat(a: dict[str, Any]) -> str:
    weak = [NAMES[m] for m in MEASURES if a[m]["resolved"] and not a[m].get("robust", True)]
    if not weak:
        return ""
    return (f" With the rounding check's changes added, though, the {' and the '.join(weak)}"
            f" no longer tell{'s' if len(weak) == 1 else ''} the kink nearest E's minimum "
            "from the least.")


def _ranking(d: dict[str, Any]) -> list[str]:
    k, starts = d["kinks"], d["starts"]

    def top(rank: list[int]) -> str:
        return ", ".join(f"{k[j]:.3g}" for j in rank[:5])

    first = analyse(d, starts[0])
    lines = ["## How the ranking changes between start models", "",
             "The five best kinks, best first:", "", f"* by E: {top(first['E_rank'])};"]
    for s in starts:
        a = analyse(d, s)
        lines.append(f"* start \"{s}\", by " + "; by ".join(
            f"{NAMES[m]}: {top(a[m]['rank'])}" for m in MEASURES) + ".")
    if len(starts) < 2:
        return lines + ["", "Only one start model was run: no comparison."]
    a, b = starts[0], starts[1]
    lines += ["", f"Spearman's rank correlation of the {len(k)} kinks' true errors between "
              f"start \"{a}\" and \"{b}\", and the pairs of kinks that swap places beyond "
              "the bars (the grid-convergence index of N = "
              f"{', '.join(map(str, d['n']))}: "
              f"kink x below kink y under \"{a}\", above it under \"{b}\", both resolved):",
              ""]
    for m, c in compare(d, a, b).items():
        sw = c["swaps"]
        shown = ", ".join(f"{k[i]:.3g} < {k[j]:.3g}" for i, j in sw[:8])
        more = f" and {len(sw) - 8} more" if len(sw) > 8 else ""
        bad = set(sensitive(d, a, m)) | set(sensitive(d, b, m))
        shaky = sum(i in bad or j in bad for i, j in sw)
        lines.append(f"* **{NAMES[m]}**: rho = {c['spearman']:.4f}; "
                     + (f"{len(sw)} swaps ({shown}{more})" if sw else
                        "no swap beyond the bars") + "; " + _drops(k, c, a, b)
                     + (f"; {shaky} of the swaps involve a kink that fails the rounding "
                        "check" + _robust_swaps(k, c["robust"]) if "nudge" in d else "")
                     + ".")
    return lines + ["", "Were both start models' errors increasing in the kink, their "
                    "rankings would be the same: a swap can only happen where one of them "
                    "falls from a grid kink to the next, and the falls beyond the bars are "
                    "counted above (those at the least kinks are the minimum itself)."]


def _robust_swaps(k: list[float], robust: list[list[int]] | None) -> str:
    if robust is None:
        return ""
    shown = ", ".join(f"{k[i]:.3g} < {k[j]:.3g}" for i, j in robust)
    return (f", and {len(robust)} remain with its changes added to the bars"
            + (f" ({shown})" if robust else ""))


def _drops(k: list[float], c: dict[str, Any], a: str, b: str) -> str:
    def one(s: str, idx: list[int]) -> str:
        where = ", ".join(f"{k[i]:.3g} to {k[i + 1]:.3g}" for i in idx)
        return f"{len(idx)} under \"{s}\"" + (f" ({where})" if idx else "")

    return ("the error falls with the kink beyond the bars at "
            f"{one(a, c['drops_a'])} and {one(b, c['drops_b'])}")


def _table(d: dict[str, Any], start: str) -> list[str]:
    head = ["| kink | E | " + " | ".join(MEASURES) + " |",
            "|---|---|" + "---|" * len(MEASURES)]
    rows = []
    got = {m: values(d, start, m) for m in MEASURES}
    for i, f in enumerate(d["runs"][start]["finest"]):
        vals = " | ".join(_pm(got[m][0][i], got[m][1][i]) for m in MEASURES)
        rows.append(f"| {f['kink']:.3f} | {f['E']:.4f} | {vals} |")
    return head + rows


def figure(d: dict[str, Any]) -> Any:
    from stringsplice.plot.kinks import start_models_figure

    k = np.array(d["kinks"])
    def shown(u: np.ndarray) -> np.ndarray:  # a bar not converged: none drawn
        return np.where(np.isfinite(u), u, np.nan)

    runs = {s: ({m: values(d, s, m)[0] for m in MEASURES},
                {m: shown(values(d, s, m)[1]) for m in MEASURES}) for s in d["starts"]}
    E = np.array([r["E"] for r in d["runs"][d["starts"][0]]["finest"]])
    n = d["n"]
    return start_models_figure(k, E, runs, d["E_minimum"]["kink"],
                               title=f"True error against the kink: N = {n[-1]}, "
                                     f"{d['integrator']} (bars: grid-convergence index of "
                                     f"N = {', '.join(map(str, n))})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100,
                    help="the coarsest chain; the others are 2N and 4N")
    ap.add_argument("--num", type=int, default=25, help="kinks from 0 to 1.2 rad")
    ap.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    ap.add_argument("--render", action="store_true",
                    help="only rewrite docs/kinks.md and the figure from the JSON")
    ap.add_argument("--nudge", action="store_true",
                    help="add the rounding check (every kink -/+ 1e-9 at N) to the JSON")
    ap.add_argument("--start", default=",".join(STARTS),
                    help="simulate_model's start models, comma-separated (default: "
                         "mass,links)")
    args = ap.parse_args()
    starts = [x for x in args.start.split(",") if x]
    if not starts or set(starts) - set(STARTS):
        ap.error(f"--start: comma-separated among {', '.join(STARTS)}; got {args.start!r}")
    if args.render or args.nudge:
        d = json.loads(JSON_OUT.read_text())
        if args.nudge:
            t = time.perf_counter()
            nudge(d, args.workers)
            d["nudge_wall_time"] = time.perf_counter() - t
            JSON_OUT.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
    else:
        d = study(args.n, args.num, args.workers, starts)
        JSON_OUT.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
    from stringsplice.plot import save

    save(figure(d), FIG, "png", force=True)
    DOC.write_text(render(d))
    print(f"wrote {JSON_OUT}, {FIG}, {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main()
