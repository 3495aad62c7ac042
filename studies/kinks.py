"""Which kink is really best? The true error of the pseudosolution against the kink.

    python -m studies.kinks                      # N = 100 and 200, 25 kinks, 2 workers
    python -m studies.kinks --n 400 --workers 8  # N = 400 and 800

For every kink of the grid (0 to 1.2 rad), the chain is simulated at N and 2N links
(``stringsplice.kinksweep``, the same as ``stringsplice sweep --simulate``) and the three
true errors are recorded beside E (eq. properr). The chain converges at about first order
(docs/simulation.md), so |v_2N - v_N| estimates the error of v_2N: the bars. Writes
studies/kinks.json, docs/img/kinks-true-error.png and docs/kinks.md (generated from the
JSON by :func:`render`; tests/test_kinks_study.py checks that the page is the JSON's).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # the processes are the parallelism

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import stringsplice as ss  # noqa: E402
from stringsplice.kinksweep import (  # noqa: E402
    SIMULATED_COLUMNS,
    KinkTask,
    SimulateOptions,
    sweep_kinks,
)

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "studies" / "kinks.json"
DOC = ROOT / "docs" / "kinks.md"
FIG = ROOT / "docs" / "img" / "kinks-true-error.png"
MEASURES = ("deviation_at_zero", "max_deviation", "free_end_acceleration_error")
#: 1 / (2^p - 1) for p = 0.5, the smallest convergence order docs/simulation.md observed:
#: a bar |v_2N - v_N| times this bounds v_2N's error even at that order.
CONSERVATIVE = 1.0 / (2.0**0.5 - 1.0)


def run(n: int, kinks: list[float], workers: int,
        extra: tuple[tuple[str, Any], ...] = ()) -> list[dict[str, Any]]:
    """One resolution: every kink's KinkResult as a dict, in grid order."""
    p = ss.StringParams()
    opts = SimulateOptions(n=n, extra=extra)
    tasks = [KinkTask(i, k, p, "sym", opts) for i, k in enumerate(kinks)]
    out: dict[int, dict[str, Any]] = {}
    with ProcessPoolExecutor(workers) as ex:
        for r in sweep_kinks(tasks, ex, in_flight=2 * workers):
            if hasattr(r, "error"):
                sys.exit(f"kink {r.kink}: {r.error}")
            out[r.index] = {**r.row(), "kink": r.kink, "E": r.E, "nsteps": r.nsteps}
            print(f"N = {n}: {len(out)}/{len(kinks)} kink {r.kink:.3f}", file=sys.stderr)
    return [out[i] for i in range(len(kinks))]


def study(n: int, num: int, workers: int,
          extra: tuple[tuple[str, Any], ...] = ()) -> dict[str, Any]:
    kinks = np.linspace(0.0, 1.2, num).tolist()
    start = time.perf_counter()
    coarse, fine = run(n, kinks, workers, extra), run(2 * n, kinks, workers, extra)
    best = ss.error_minimum()
    return {
        "n": [n, 2 * n], "kinks": kinks, "workers": workers, "scene": "sym",
        "options": SimulateOptions(n=2 * n, extra=extra).kwargs(),
        "columns": list(SIMULATED_COLUMNS),
        "coarse": coarse, "fine": fine, "E_minimum": {"kink": best.kink, "E": best.E},
        "wall_time": time.perf_counter() - start,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                   f"{platform.python_version()}, numpy {np.__version__}, "
                   f"{time.strftime('%Y-%m-%d')}",
    }


def analyse(d: dict[str, Any]) -> dict[str, Any]:
    """From the JSON: per measure the least kink (fine chain, with its bar) and the value
    at the grid kink nearest E's minimum, and whether the two differ beyond the bars."""
    k = np.array(d["kinks"])
    E = np.array([r["E"] for r in d["fine"]])
    near = int(np.argmin(np.abs(k - d["E_minimum"]["kink"])))
    out: dict[str, Any] = {"near": near, "E_least": int(np.argmin(E)),
                           "E_spread": float(E[0] - d["E_minimum"]["E"])}
    for m in MEASURES:
        v = np.array([r[m] for r in d["fine"]])
        bar = np.abs(v - np.array([r[m] for r in d["coarse"]]))
        i = int(np.argmin(v))
        gap = float(v[near] - v[i])
        tie = (v - CONSERVATIVE * bar) <= v[i] + CONSERVATIVE * bar[i]
        out[m] = {"least": i, "kink": float(k[i]), "value": float(v[i]),
                  "bar": float(bar[i]), "at_E_min": float(v[near]),
                  "bar_at_E_min": float(bar[near]), "gap": gap,
                  "resolved": bool(gap > CONSERVATIVE * (bar[i] + bar[near])),
                  "ties": [float(x) for x in k[tie]],
                  "rank": [int(j) for j in np.argsort(v, kind="stable")]}
    out["E_rank"] = [int(j) for j in np.argsort(E, kind="stable")]
    return out


def _pm(v: float, bar: float) -> str:
    return f"{v:.4f} ± {bar:.1g}"


def render(d: dict[str, Any]) -> str:
    """docs/kinks.md, from the study's JSON alone."""
    a = analyse(d)
    n1, n2 = d["n"]
    k = d["kinks"]
    em = d["E_minimum"]
    names = {"deviation_at_zero": "deviation at t = 0",
             "max_deviation": "deviation, max over the window",
             "free_end_acceleration_error": "free-end acceleration error"}
    lines = [
        "# Which kink is really best?",
        "",
        "*Generated by `python -m studies.kinks` from studies/kinks.json; do not edit by "
        "hand.*",
        "",
        "E (eq. properr) measures how wrong the pseudosolution's end piece is, and is least, "
        f"{em['E']:.6f}, at kink {em['kink']:.6f} rad (the paper's \"about 1/3 radian\"). "
        "Is the real error least there too? For every kink of an evenly spaced grid the "
        "chain (the real string, `stringsplice simulate`) runs over that kink's default "
        "window at two resolutions, and three true errors are recorded "
        "(`stringsplice sweep --simulate`, module `stringsplice.kinksweep`):",
        "",
        "* `deviation_at_zero`: max_s |X_chain - X_pseudo| / L at t = 0, when the splice "
        "point reaches the free end;",
        "* `max_deviation`: the same, maximized over the window;",
        "* `free_end_acceleration_error`: the median over t0 + 0.05 T <= t < 0 of "
        "|a_chain - a_pseudo| / |a_pseudo| at s = 0, the measured counterpart of E (both "
        "are relative errors of the end's acceleration; the start-up transient and the "
        "whip after t = 0 are left out, docs/simulation.md).",
        "",
        f"Chains of N = {n1} and {n2} links, rtol = atol = {d['options']['rtol']:g}, "
        f"{d['options']['frames']} frames, scene {d['scene']}, mu = 1, mu_tilde = 16/9, "
        f"L = 1; {len(k)} kinks from {k[0]:g} to {k[-1]:g} rad. Values are N = {n2}'s; "
        f"the bars are |v_{n2} - v_{n1}|, the error estimate of a first-order method "
        "(docs/simulation.md: the chain converges at about first order in these scenes; a "
        f"verdict below holds even with bars {CONSERVATIVE:.2f} times as large, the bound "
        "for order 0.5, the slowest seen there). "
        f"{d['workers']} worker processes, {d['wall_time']:.0f} s; {d['machine']}.",
        "",
        "Reproduce: `python -m studies.kinks --n " + str(n1) + "` (or, for one "
        "resolution, `stringsplice sweep --simulate --from 0 --to 1.2 --num "
        f"{len(k)} --n {n2} -o true-error.h5 && stringsplice plot true-error.h5`).",
        "",
        "![true error against the kink](img/kinks-true-error.png)",
        "",
        "## The answer",
        "",
    ]
    for m in MEASURES:
        r = a[m]
        verdict = ("more than the bars" if r["resolved"] else
                   "within the bars: not resolved at these N")
        ties = ", ".join(f"{x:.3g}" for x in r["ties"])
        lines.append(
            f"* **{names[m]}** is least at kink {r['kink']:.3g} rad: "
            f"{_pm(r['value'], r['bar'])} (indistinguishable from it within the "
            f"conservative bars: kinks {ties}). At the grid kink nearest E's minimum "
            f"({k[a['near']]:.3g} rad) it is {_pm(r['at_E_min'], r['bar_at_E_min'])}, "
            f"{r['gap']:+.4f} from the least, {verdict}.")
    lines += ["", _verdict(a, k, em["kink"])]
    lines += _ranking(a, k) + ["", *_table(d, a)]
    return "\n".join(lines) + "\n"


def _verdict(a: dict[str, Any], k: list[float], e_kink: float) -> str:
    """Is E's minimum also the real one? One paragraph, from the analysis."""
    below = all(a[m]["kink"] < e_kink and a[m]["resolved"] for m in MEASURES)
    if not below:
        return ("E's minimum and the real error's least kink are not told apart by every "
                "measure at these N (above).")
    least = ", ".join(f"{a[m]['kink']:.3g}" for m in MEASURES)
    zero = sum(k[0] in a[m]["ties"] for m in MEASURES)
    ties = ", ".join(f"{max(a[m]['ties']):.3g}" for m in MEASURES)
    return (f"**Is E's minimum near 1/3 rad also the real one? No.** By every measure the "
            f"real error is least at the smallest kinks (the least grid kinks: {least}, in "
            f"the order above; within the conservative bars, kinks up to {ties} tie with "
            f"them; continuous tangents, kink {k[0]:g}, are among them for {zero} of the "
            f"{len(MEASURES)}), and at the kink nearest E's "
            "minimum it is larger by more than the bars, even taken "
            f"{CONSERVATIVE:.2f} times as large (the bound for convergence of order 0.5, "
            "the slowest docs/simulation.md observed). While E falls by only "
            f"{a['E_spread']:.4f} from kink 0 to its minimum, the real errors grow with the "
            "kink: E's shallow minimum is not where the pseudosolution agrees best with the "
            "string.")


def _ranking(a: dict[str, Any], k: list[float]) -> list[str]:
    def top(rank: list[int]) -> str:
        return ", ".join(f"{k[j]:.3g}" for j in rank[:5])

    return [
        "",
        f"The five best kinks by E: {top(a['E_rank'])}; by the deviation at t = 0: "
        f"{top(a['deviation_at_zero']['rank'])}; by the free-end acceleration error: "
        f"{top(a['free_end_acceleration_error']['rank'])}.",
        "",
        "How the ranking changes between start models (`start=\"mass\"` against "
        "`start=\"links\"`, which arrive with the new integrator) is not measured here: "
        "once they are merged, `python -m studies.kinks --start mass` and `--start links` "
        "write studies/kinks-mass.json and kinks-links.json and print each one's five best "
        "kinks.",
    ]


def _table(d: dict[str, Any], a: dict[str, Any]) -> list[str]:
    head = ["| kink | E | " + " | ".join(MEASURES) + " |",
            "|---|---|" + "---|" * len(MEASURES)]
    rows = []
    for c, f in zip(d["coarse"], d["fine"], strict=True):
        vals = " | ".join(_pm(f[m], abs(f[m] - c[m])) for m in MEASURES)
        rows.append(f"| {f['kink']:.3f} | {f['E']:.4f} | {vals} |")
    return head + rows


def figure(d: dict[str, Any]) -> Any:
    from stringsplice.plot.kinks import true_error_figure

    k = np.array(d["kinks"])
    fine = {m: np.array([r[m] for r in d["fine"]]) for m in MEASURES}
    bars = {m: np.abs(fine[m] - np.array([r[m] for r in d["coarse"]])) for m in MEASURES}
    E = np.array([r["E"] for r in d["fine"]])
    n1, n2 = d["n"]
    return true_error_figure(k, E, fine, d["E_minimum"]["kink"], bars,
                             title=f"True error against the kink: N = {n2} (bars: "
                                   f"|N = {n2} - N = {n1}|)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="the coarse chain; the fine is 2N")
    ap.add_argument("--num", type=int, default=25, help="kinks from 0 to 1.2 rad")
    ap.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    ap.add_argument("--render", action="store_true",
                    help="only rewrite docs/kinks.md and the figure from the JSON")
    ap.add_argument("--start", choices=["mass", "links"], default=None,
                    help="simulate_model's start model (where it has one), into "
                         "studies/kinks-START.json only: compare the rankings by hand")
    args = ap.parse_args()
    if args.start is not None:  # a side run for the start-model question: JSON only
        d = study(args.n, args.num, args.workers, (("start", args.start),))
        out = JSON_OUT.with_name(f"kinks-{args.start}.json")
        out.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
        print(f"wrote {out}; best kinks by deviation at t = 0: "
              f"{[d['kinks'][j] for j in analyse(d)['deviation_at_zero']['rank'][:5]]}",
              file=sys.stderr)
        return
    if args.render:
        d = json.loads(JSON_OUT.read_text())
    else:
        d = study(args.n, args.num, args.workers)
        JSON_OUT.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")
    from stringsplice.plot import save

    save(figure(d), FIG, "png", force=True)
    DOC.write_text(render(d))
    print(f"wrote {JSON_OUT}, {FIG}, {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main()
