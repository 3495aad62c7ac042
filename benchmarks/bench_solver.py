"""Speed against accuracy for the splice solver, the fields and the command line.

    python benchmarks/bench_solver.py          # writes docs/performance.md and
                                               # docs/img/work-precision.png
    python benchmarks/bench_solver.py --quick    # smaller sweeps, prints only

Everything is measured in one run on this machine, and speeds are compared as ratios within
the run. Errors are against the independent 40-digit mpmath module tests/reference/mp_paper.py
(root-finding on the paper's printed jump conditions) and its checked-in table.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import mpmath
import numpy as np
from scipy.optimize import brentq

import stringsplice as ss
from stringsplice import residuals

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "reference"))
import mp_paper  # noqa: E402

EPS = float(np.finfo(float).eps)
KEYS = ("c", "d2", "phi_e", "E")
EXTREMES = [("0", 0.0), ("1e-12", 1e-12), ("1e-6", 1e-6), ("pi/2-1", math.pi / 2 - 1),
            ("pi/2-1e-6", math.pi / 2 - 1e-6), ("pi/2-1e-9", math.pi / 2 - 1e-9)]


# --- the naive baseline: what a user writes from the paper ------------------------------
def naive_solve(kink: float) -> tuple[float, float, float, float]:
    """brentq per kink on the printed jumpx/jumpy (d^2 eliminated, it is linear), rtol 4 eps."""

    def parts(c: float):
        th = math.atan(1 / c)
        r = (c * c + 1) / c
        pe = -2 * th / 3 - kink
        a = 1.25 * (c * c + 1) * math.cos(pe)
        p = -math.cos(2 * th / 3) + r * (math.sin(2 * th / 3) - math.sin(4 * th / 3))
        b = 1.25 * (c * c + 1) * math.sin(pe)
        q = math.sin(2 * th / 3) + r * (math.cos(2 * th / 3) + math.cos(4 * th / 3))
        return a, b, p, q, pe, th

    def H(c: float) -> float:
        a, b, p, q, _, _ = parts(c)
        return (b * p - a * q) / math.hypot(a, b)

    try:
        c = brentq(H, 1e-13, 1e17, xtol=1e-300, rtol=4 * EPS)
    except ValueError:  # no sign change in the bracket: the baseline fails here
        return (math.nan,) * 4
    a, b, p, q, pe, th = parts(c)
    d2 = -(a * p + b * q) / (a * a + b * b)
    xe = (d2 + 1) * math.cos(pe) - 2 * math.cos(2 * th / 3) + math.cos(4 * th / 3)
    ye = (d2 + 1) * math.sin(pe) + 2 * math.sin(2 * th / 3) + math.sin(4 * th / 3)
    return c, d2, pe, math.hypot(xe, ye) / d2


def naive_sweep(kinks: np.ndarray) -> dict[str, np.ndarray]:
    out = np.array([naive_solve(float(k)) for k in kinks])
    return {k: out[:, i] for i, k in enumerate(KEYS)}


# --- references -----------------------------------------------------------------------
def reference_rows() -> list[dict]:
    with open(ROOT / "tests" / "reference" / "splice_reference.json") as f:
        return json.load(f)["kinks"]


def rel_errors(got: dict, rows: list[dict]) -> dict[str, np.ndarray]:
    """Relative error of each key at each reference row (absolute where the reference is 0);
    NaN (a failure) becomes inf."""
    out = {}
    with mpmath.workdps(50):
        for key in KEYS:
            errs = []
            for i, r in enumerate(rows):
                want = mpmath.mpf(r[key])
                g = got[key][i]
                if isinstance(g, float | np.floating) and not math.isfinite(g):
                    errs.append(math.inf)
                    continue
                g = mpmath.mpf(g) if not isinstance(g, mpmath.mpf) else g
                e = abs(g - want) / abs(want) if want != 0 else abs(g)
                errs.append(float(e))
            out[key] = np.array(errs)
    return out


def timeit(fn, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def fmt_err(e: float) -> str:
    return "fails" if not math.isfinite(e) else f"{e:.1e}"


# --- sections -------------------------------------------------------------------------
def section_sweeps(sizes: list[int], md: list[str], wp: dict) -> dict:
    rows = reference_rows()
    kr = np.array([float(r["kink"]) for r in rows])
    vec = ss.solve(kr)
    vec_err = rel_errors({k: np.asarray(getattr(vec, k)) for k in KEYS}, rows)
    nai = naive_sweep(kr)
    nai_err = rel_errors(nai, rows)
    md += ["## Splice solver: kinks per second and accuracy", "",
           "Kinks evenly spaced on [0, pi/2). The vectorized solver evaluates the closed forms "
           "(docs/paper-audit.md §3): no iteration, so no tolerance to set. The naive baseline "
           "is a Python loop of `scipy.optimize.brentq` (rtol = 4 eps, the tightest it takes) "
           "on the paper's printed jumpx/jumpy with d^2 eliminated. Speed-up = ratio of "
           "kinks per second in this run.", "",
           "| kinks | vectorized (kinks/s) | naive brentq loop (kinks/s) | speed-up | "
           "vectorized peak memory (bytes/kink) |",
           "|---|---|---|---|---|"]
    result = {}
    for n in sizes:
        k = np.linspace(0, math.pi / 2, n, endpoint=False)
        tv = timeit(lambda k=k: ss.solve(k))
        tracemalloc.start()
        ss.solve(k)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        t0 = time.perf_counter()
        naive_sweep(k)
        tn = time.perf_counter() - t0
        result[n] = (tv, tn)
        md.append(f"| {n:,} | {n / tv:.3g} | {n / tn:.3g} | {tn / tv:.0f}x | {peak / n:.0f} |")
        print(f"sweep {n}: vectorized {tv:.4f}s naive {tn:.2f}s peak {peak / n:.0f} B/kink",
              flush=True)
    md += ["", "Memory: the vectorized solve holds a few float64 arrays of the sweep's length "
           "(the bytes per kink stay constant from 10^3 to 10^6: linear, no Python object per "
           "kink).", ""]
    n_last = sizes[-1]
    wp["vectorized double"] = (result[n_last][0] / n_last,
                               max(vec_err[k].max() for k in KEYS))
    fails = int(np.sum(~np.isfinite(nai_err["c"])))
    wp[f"naive brentq ({fails} of {len(rows)} kinks fail)"] = (
        result[n_last][1] / n_last,
        max(e[np.isfinite(e)].max() for e in nai_err.values()))

    # accuracy table over the domain and at the extremes
    md += ["### Maximum relative error against the 40-digit reference", "",
           f"Over all {len(rows)} reference kinks (16 fixed ones from 0 to pi/2 - 1e-9, 60 "
           "random), and at each extreme. 'fails' = no root found (brentq's bracket has no "
           "sign change: the printed (c^2+1)/c [...] terms lose all digits as c -> 0).", ""]
    md += ["| method | " + " | ".join(KEYS) + " | failures |", "|---|---|---|---|---|---|"]
    for name, err in (("vectorized double", vec_err), ("naive brentq", nai_err)):
        fails = int(np.sum(~np.isfinite(err["c"])))
        md.append(f"| {name} | " + " | ".join(
            f"{err[k][np.isfinite(err[k])].max():.1e}" for k in KEYS) + f" | {fails} |")
    md += ["", "| kink | vectorized: max over c, d2, phi_e, E | naive brentq | high (40 digits) |",
           "|---|---|---|---|"]
    hi = ss.solve(kr, precision="high", digits=40)
    hi_err = rel_errors({k: np.asarray(getattr(hi, k)) for k in KEYS}, rows)
    for label, kv in EXTREMES:
        i = int(np.argmin(np.abs(kr - kv)))
        assert kr[i] == kv, label
        md.append(f"| {label} | {fmt_err(max(vec_err[k][i] for k in KEYS))} | "
                  f"{fmt_err(max(nai_err[k][i] for k in KEYS))} | "
                  f"{fmt_err(max(hi_err[k][i] for k in KEYS))} |")
    md += ["", "float64 reaches the 1e-13 target everywhere in the domain, π/2 − 1e-9 included "
           "(c ≈ 1.5e9): `tan` is evaluated on the exact float64 kink, so nothing cancels. "
           "What float64 cannot lift is the kink's own representation: near π/2, "
           "c = 1.5 tan(kink) has condition number ≈ 1/(π/2 − kink), so the float64 nearest "
           "to π/2 − 1e-9 (off by 1.2e-16) gives a c that differs by 7.8e-8 relative from "
           "that of the decimal kink π/2 − 1e-9. `--precision high` evaluates the closed "
           "forms in mpmath and accepts the kink as a decimal string, which removes that "
           "error (`test_high_precision_takes_decimal_kinks`).", ""]
    return result


def section_high(md: list[str], wp: dict) -> None:
    rows = reference_rows()
    kr = np.array([float(r["kink"]) for r in rows])
    md += ["## High precision (`precision=\"high\"`, `--precision high --digits N`)", "",
           "| digits | time per kink | max relative error vs the reference |", "|---|---|---|"]
    with mpmath.workdps(60):
        ref120 = [mp_paper.solve_conditions(float(k), dps=60) for k in kr[:20]]
    for digits in (20, 30, 40, 100):
        t = timeit(lambda d=digits: ss.solve(kr, precision="high", digits=d), repeat=2)
        sol = ss.solve(kr[:20], precision="high", digits=digits)
        with mpmath.workdps(70):
            worst = 0.0
            for key in KEYS:
                for i in range(20):
                    want = ref120[i][key]
                    got = np.asarray(getattr(sol, key))[i]
                    e = abs(got - want) / abs(want) if want != 0 else abs(got)
                    worst = max(worst, float(e))
        per = t / len(kr)
        md.append(f"| {digits} | {per * 1e6:.0f} µs | {worst:.1e} |")
        floor = " (the reference's floor)" if worst < 1e-59 else ""
        wp[f"high, {digits} digits{floor}"] = (per, max(worst, 1e-60))
        print(f"high {digits}: {per * 1e6:.0f} us/kink, err {worst:.1e}", flush=True)
    md += ["", "(errors at 20 kinks against the independent module run at 60 digits; below "
           "its own 1e-60 floor the error is reported as 1e-60.)", ""]


def section_minimum(md: list[str]) -> None:
    with open(ROOT / "tests" / "reference" / "splice_reference.json") as f:
        ref = json.load(f)["error_minimum"]
    with mpmath.workdps(50):
        kref = mpmath.mpf(ref["kink"])
    md += ["## The E minimum: tolerance against cost", "",
           "`error_minimum(rtol=...)`, `stringsplice sweep --rtol`: the Illinois method "
           "(bracketing regula falsi) on the derivative's numerator (docs/paper-audit.md §4), "
           "in pure Python floats. rtol is relative, on sin(alpha), in units of machine "
           "epsilon; the default is 4 eps.", "",
           "| rtol | iterations | time per call | error in kink |", "|---|---|---|---|"]
    for label, rtol in (("4 eps (default)", 4 * EPS), ("1e-13", 1e-13), ("1e-10", 1e-10),
                        ("1e-6", 1e-6), ("1e-3", 1e-3)):
        m = ss.error_minimum(rtol=rtol)
        t = timeit(lambda r=rtol: ss.error_minimum(rtol=r), repeat=20)
        with mpmath.workdps(50):
            err = float(abs(mpmath.mpf(m.kink) - kref))
        md.append(f"| {label} | {m.iterations} | {t * 1e6:.0f} µs | {err:.1e} |")
    t = timeit(lambda: ss.error_minimum(precision="high", digits=40), repeat=2)
    h = ss.error_minimum(precision="high", digits=40)
    with mpmath.workdps(50):
        err = float(abs(h.kink - kref))
    md += [f"| high, 40 digits | — | {t * 1e3:.0f} ms | {err:.1e} |", ""]


def section_fields(md: list[str]) -> None:
    md += ["## Fields at the extremes", "",
           "Bulk fields (phi, X, Y, sigma, kappa, vx, vy) of the pseudosolution against the "
           "independent mpmath bulk (velocities there by numerical differentiation at 50 "
           "digits); maximum relative error (absolute where the reference is below 1e-300). "
           "'s_m' is the splice point s_m(t) of the float64 t, evaluated exactly in the "
           "reference; for kink 0 it is also the bulk's critical s, where w = 0.", "",
           "| kink | t | s | max rel. error | fields compared |", "|---|---|---|---|---|"]
    names = ("phi", "x", "y", "sigma", "kappa", "vx", "vy")
    ref_keys = ("phi", "X", "Y", "sigma", "kappa", "vx", "vy")
    for kink in (0.0, 4 / 9):
        ps = ss.Pseudosolution.from_kink(kink, scene="none")
        T = ps.half_window
        c_ref = mp_paper.solve_conditions(kink, dps=50)["c"]
        for tl, t in (("-T", -T), ("-1e-12 T", -1e-12 * T), ("1e-12 T", 1e-12 * T), ("T", T)):
            sm = float(ps.splice_point(t))
            with mpmath.workdps(50):
                sm_exact = ((c_ref**2 + 1) * mpmath.mpf(t) ** 2 / (mpmath.mpf(16) / 9)) ** (
                    mpmath.mpf(2) / 3)
            for sl, s_f, s_ref in (("s_m", sm, sm_exact), ("L", 1.0, mpmath.mpf(1))):
                if sl == "L" and sm >= 1.0:
                    continue  # at ±T the towed end is the splice point itself
                f = ps.evaluate(s_f, t, names, piece="bulk")
                use = list(zip(names, ref_keys, strict=True))
                if kink == 0.0 and sl == "s_m":
                    # w = 0: kappa is infinite (the reference divides by zero) and its
                    # numerical t-derivative would straddle the branch point
                    use = [u for u in use if u[0] in ("phi", "x", "y", "sigma")]
                ref = mp_paper.bulk_fields(s_ref, t, dps=50) if kink or sl != "s_m" else \
                    _bulk_positions(s_ref, t)
                worst = 0.0
                with mpmath.workdps(50):
                    for n, rk in use:
                        want = ref[rk]
                        g = mpmath.mpf(float(f[n]))
                        e = abs(g - want) / abs(want) if abs(want) > 1e-300 else abs(g - want)
                        worst = max(worst, float(e))
                md.append(f"| {kink:.4g} | {tl} | {sl} = {s_f:.4g} | {worst:.1e} | "
                          f"{', '.join(u[0] for u in use)} |")
    ps = ss.Pseudosolution.from_kink(0.0, scene="none")
    T = ps.half_window
    s = float(ps.splice_point(0.5 * T)) * (1 + 2 * EPS)
    a = float(ps.evaluate(s, 0.5 * T, ("phi",), piece="bulk")["phi"])
    b = float(ps.evaluate(float(ps.splice_point(0.5 * T)), 0.5 * T, ("phi",))["phi"])
    md += ["", "Conditioning at the critical s: there φ^b ∝ (s − s_c)^(1/2), so moving s by "
           f"2 ulps from s_m = s_c (kink 0, t = T/2) moves φ by {abs(a - b):.1e}. That is the "
           "problem's, not the code's: a float64 s that is meant to be the critical s is "
           "uncertain by an ulp. The fields are anchored at the float64 s_m(t) the model "
           "itself computes (w = c|t| there exactly), so snapshots that include the splice "
           "point are exact to rounding.", ""]


def _bulk_positions(s, t) -> dict:
    """phi, X, Y, sigma of the bulk where w = 0 (the reference's t-derivative is undefined)."""
    with mpmath.workdps(50):
        mt = mpmath.mpf(16) / 9
        s, t = mpmath.mpf(s), mpmath.mpf(t)
        w2 = mt * s ** mpmath.mpf(1.5) - t**2
        w = mpmath.sqrt(max(w2, 0))
        phi = -mpmath.mpf(2) / 3 * mpmath.atan2(t, w)
        B = mp_paper.bulk_B()
        return {"phi": phi, "X": s * (2 * mpmath.cos(phi) - mpmath.cos(2 * phi)),
                "Y": s * (2 * mpmath.sin(phi) + mpmath.sin(2 * phi)),
                "sigma": mpmath.sqrt(2 * B**3 * s / 3)}


def section_grid_cost(md: list[str]) -> None:
    ps = ss.Pseudosolution.from_kink(0.44)
    md += ["## Cost of the fields against points × frames", "",
           "`Pseudosolution.fields` with the default fields of `solve -o` "
           "(x, y, phi, sigma, kappa).", "",
           "| points × frames | time | ns per point | peak memory (bytes/point) |",
           "|---|---|---|---|"]
    for n, m in ((100, 11), (1000, 11), (1000, 101), (10000, 101), (10000, 1001)):
        s = np.linspace(0, 1, n)
        t = ps.snapshot_times(m)
        tt = timeit(lambda s=s, t=t: ps.fields(s, t), repeat=3)
        tracemalloc.start()
        ps.fields(s, t)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        md.append(f"| {n:,} × {m:,} | {tt * 1e3:.1f} ms | {tt / (n * m) * 1e9:.0f} | "
                  f"{peak / (n * m):.0f} |")
    md += ["", "Linear in points × frames (constant cost and memory per point past the "
           "fixed overhead).", ""]


def section_check_resolution(md: list[str]) -> None:
    md += ["## Field-based checks against resolution", ""]
    md += ["Length of the curve: the polyline through `points` positions (evenly spaced in "
           "s) at t = T/5, against L = 1. The polyline is shorter than the curve; with a kink "
           "the chord that spans s_m (in general between two grid points) cuts the corner, "
           "which makes the error first order in the spacing (kink 4/9); for continuous "
           "tangents the curvature singularity at s_m, κ ~ (s − s_m)^(-1/2), leaves it "
           "between first and second order.", "",
           "| points | kink 0: length − L | kink 4/9: length − L |",
           "|---|---|---|"]
    for n in (51, 101, 201, 401, 801, 1601, 3201, 6401):
        row = []
        for kink in (0.0, 4 / 9):
            ps = ss.Pseudosolution.from_kink(kink)
            s = np.linspace(0, 1, n)
            f = ps.fields(s, [ps.half_window / 5], ("x", "y"))
            row.append(np.hypot(np.diff(f.x[0]), np.diff(f.y[0])).sum() - 1.0)
        md.append(f"| {n} | {row[0]:.2e} | {row[1]:.2e} |")
    md += ["", "String-equation residual on the bulk (relative; exact solution, so this is "
           "the finite-difference error) against the relative step, at s = (s_m + L)/2, "
           "t = 0.4 T, kink 4/9; and the end piece, where the residual is E = "
           f"{float(ss.solve(4 / 9).E):.6f}:", "",
           "| step | bulk residual | end residual − E |", "|---|---|---|"]
    ps = ss.Pseudosolution.from_kink(4 / 9)
    t = 0.4 * ps.half_window
    sm = float(ps.splice_point(t))
    for step in (1e-1, 3e-2, 1e-2, 3e-3, 2e-3, 1e-3, 1e-4, 1e-5):
        rb = residuals.string_residual(ps, (sm + 1) / 2, t, "bulk", step=step).relative
        re = residuals.string_residual(ps, sm / 2, t, "end", step=step).relative
        md.append(f"| {step:g} | {float(rb):.1e} | {float(re) - float(ps.splice.E):.1e} |")
    md += ["", "The default step 2e-3 sits near the optimum of the 4th-order stencils. The "
           "jump condition needs no resolution: from the fields it is 6e-16 for the end "
           "solution X^e and 0.443 for the pseudosolution (docs/paper-audit.md §6).", ""]


def section_cli(md: list[str], quick: bool) -> None:
    beside = Path(sys.executable).parent / "stringsplice"  # the venv running this script
    exe = str(beside) if beside.exists() else shutil.which("stringsplice")
    md += ["## The command line, end to end", ""]
    if exe is None:
        md += ["(the `stringsplice` executable is not on PATH: skipped)", ""]
        return

    def run(args: list[str]) -> float:
        t0 = time.perf_counter()
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return time.perf_counter() - t0

    py = sys.executable

    def paired(args: list[str], n: int = 15) -> tuple[float, float]:
        """Median time of ``args`` and median of its ratio to the baseline, run in
        alternation with it so that both see the same machine."""
        times, ratios = [], []
        for _ in range(n):
            tb, tc = run([py, "-c", "import numpy, click"]), run(args)
            times.append(tc)
            ratios.append(tc / tb)
        return float(np.median(times)), float(np.median(ratios))

    base = float(np.median([run([py, "-c", "import numpy, click"]) for _ in range(15)]))
    solve, solve_ratio = paired([exe, "solve", "--kink", "0.44", "--json"])
    helpt, help_ratio = paired([exe, "--help"])
    md += ["| command | median of 15 | median ratio to `python -c \"import numpy, click\"`, "
           "run alternately |",
           "|---|---|---|",
           f"| `python -c \"import numpy, click\"` | {base * 1e3:.0f} ms | 1.00 |",
           f"| `stringsplice --help` | {helpt * 1e3:.0f} ms | {help_ratio:.2f} |",
           f"| `stringsplice solve --kink 0.44 --json` | {solve * 1e3:.0f} ms | "
           f"{solve_ratio:.2f} |", ""]
    n = 100_000 if quick else 1_000_000
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "f.h5")
        ts = run([exe, "sweep", "--num", str(n), "-o", out])
    k = np.linspace(0, math.pi / 2, 20_000, endpoint=False)
    t0 = time.perf_counter()
    naive_sweep(k)
    per = (time.perf_counter() - t0) / k.size
    md += [f"`stringsplice sweep --num {n:,} -o f.h5`, end to end (process start, solve, "
           f"E minimum, HDF5 write): {ts:.2f} s. The naive loop for the same kinks, at its "
           f"rate measured here on 20,000 kinks ({per * 1e6:.1f} µs per kink): "
           f"{per * n:.1f} s, {per * n / ts:.0f}x slower.", ""]
    md += ["`stringsplice solve --kink 0.44 -o f.h5` end to end (default fields: snapshots, "
           "splice trajectory, stress, curvature) against points × frames:", "",
           "| points × frames | wall time | file size | bytes per grid point |",
           "|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "g.h5")
        for pts, frm in ((201, 11), (2001, 11), (2001, 101), (10001, 101), (10001, 1001)):
            tw = min(run([exe, "solve", "--kink", "0.44", "--points", str(pts), "--frames",
                          str(frm), "-o", out, "--force"]) for _ in range(2))
            size = os.path.getsize(out)
            md.append(f"| {pts:,} × {frm:,} | {tw:.2f} s | {size / 1e6:.2f} MB | "
                      f"{size / (pts * frm):.1f} |")
    md += ["", "Past the fixed start-up (imports, the dense splice trajectory) time and size "
           "grow linearly with points × frames; four (t, s) fields of float64, compressed.",
           ""]
    print(f"cli: solve {solve_ratio:.2f}x base, sweep {n}: {ts:.2f}s vs naive {per * n:.1f}s",
          flush=True)


def plot_work_precision(wp: dict, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for name, (t, e) in wp.items():
        ax.loglog(t, max(e, 1e-60), "o", ms=8, label=name)
        ax.annotate(name, (t, max(e, 1e-60)), textcoords="offset points", xytext=(6, 4),
                    fontsize=8)
    times = [t for t, _ in wp.values()]
    ax.set_xlim(min(times) / 3, max(times) * 300)  # room for the labels on the right
    ax.axhline(EPS, color="0.6", lw=0.8, ls="--")
    ax.text(ax.get_xlim()[1] / 1.5, EPS * 30, "machine epsilon", fontsize=8, color="0.4",
            ha="right")
    ax.set_xlabel("time per kink (s)")
    ax.set_ylabel("max relative error in c, d², φe, E")
    ax.set_title("Work-precision: splice solver", fontsize=10)
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sweeps up to 10^4 only; print only")
    args = ap.parse_args()
    sizes = [10**3, 10**4] if args.quick else [10**3, 10**4, 10**5, 10**6]
    md = ["# Performance: speed against accuracy", "",
          "Made by `python benchmarks/bench_solver.py` (about 2 minutes) on "
          f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, {time.strftime('%Y-%m-%d')}. Timings are noisy; compare "
          "ratios within one run.", "",
          "![work-precision](img/work-precision.png)", "",
          "## Which setting buys what", "",
          "* **Kink sweeps**: float64 is exact to ~1e-15 everywhere in [0, π/2); the number "
          "of kinks costs ~linear time and ~linear memory. `--precision high --digits N` "
          "buys digits beyond float64 at ~0.1–1 ms per kink.",
          "* **`--rtol`** (the E minimum): a looser tolerance saves root-finder iterations "
          "(table below), but the default 4 eps already costs only tens of microseconds, so "
          "there is little reason to loosen it.",
          "* **`--points`, `--frames`** (`solve -o`): cost and file size ∝ points × frames. "
          "Shapes drawn as polylines converge at first order near a kinked splice (the "
          "length table below): 201 points give a curve length within 1e-5 (kink 0) to "
          "1.2e-4 (kink 4/9) of L. The splice point "
          "moves like t^(4/3) near t = 0, so more frames near t = 0 show the whip; the splice "
          "trajectory is stored densely regardless.", ""]
    wp: dict = {}
    section_sweeps(sizes, md, wp)
    section_high(md, wp)
    section_minimum(md)
    section_fields(md)
    section_grid_cost(md)
    section_check_resolution(md)
    section_cli(md, args.quick)
    text = "\n".join(md) + "\n"
    if args.quick:
        print(text)
        return
    (ROOT / "docs" / "performance.md").write_text(text)
    plot_work_precision(wp, ROOT / "docs" / "img" / "work-precision.png")
    print("wrote docs/performance.md and docs/img/work-precision.png")


if __name__ == "__main__":
    main()
