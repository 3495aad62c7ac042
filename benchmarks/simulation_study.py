"""How far is the pseudosolution from the real string? A convergence study of the chain.

    .venv/bin/python benchmarks/simulation_study.py            # writes docs/simulation.md,
                                                              # docs/img/simulation-*.png and
                                                              # benchmarks/simulation_study.json
    .venv/bin/python benchmarks/simulation_study.py --quick    # N <= 200, two tolerances,
                                                              # prints only (a minute)

For the paper's Figure 2 scenes (sym, mu = 1, mu_tilde = 16/9, L = 1; continuous tangents,
kink 0, and the kinked 4/9), chains of N = 50 ... 1600 links (doubling) are integrated over the
default window at several tolerances, two at a time (one per core). Positions are compared at
the 51 nodes of the coarsest chain (s = j/50, a node of every chain) on the same frames.
"""

from __future__ import annotations

import os

# One BLAS thread per process, set before numpy loads: the pool's processes are the
# parallelism, and DOP853's (13, 2N) stage products run ~5x slower with OpenBLAS threads
# fighting for two cores (measured at N = 6400).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import timeit  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402

import stringsplice as ss  # noqa: E402
from stringsplice.chain import Chain, chain_rhs, run_chain  # noqa: E402
from stringsplice.simulate import (  # noqa: E402
    DEFAULT_START_SPLICE,
    PseudosolutionTow,
    simulate_model,
)

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "simulation.md"
IMG = ROOT / "docs" / "img"
JSON_OUT = ROOT / "benchmarks" / "simulation_study.json"
COMMAND = ".venv/bin/python benchmarks/simulation_study.py"

KINKS = {"continuous": 0.0, "kinked": 4 / 9}
NS = (50, 100, 200, 400, 800, 1600)
TOLS = (1e-5, 1e-7, 1e-9, 1e-11)
REF_TOL = 1e-11
FRAMES = 81
BASE = 50  # comparison nodes: s = j / BASE
SMOOTH = dict(amplitude=0.05, rate=2.0, spin=2.0, t_end=1.0)  # the end-mass problem
SMOOTH_NS = (25, 50, 100, 200, 400)


# ------------------------------------------------------------------------------ the jobs


def scene_job(kink: float, n: int, tol: float, t0_fraction: float | None = None,
              keep: bool = False) -> dict[str, Any]:
    """One chain run of a Figure 2 scene; positions kept at the BASE-chain nodes."""
    ps = ss.Pseudosolution.from_kink(kink)
    T = ps.half_window
    kw: dict[str, Any] = {}
    if t0_fraction is not None:
        kw = {"t0": -t0_fraction * T, "t1": t0_fraction * T}
    sim = simulate_model(ps, n=n, frames=FRAMES, rtol=tol, atol=tol, **kw)
    r = sim.run
    k = n // BASE
    tension = r.tension
    compressed = tension < 0
    out: dict[str, Any] = {
        "kink": kink, "n": n, "tol": tol, "t0_fraction": t0_fraction,
        "t": sim.t, "x": r.x[:, ::k].copy(), "y": r.y[:, ::k].copy(),
        "px": sim.pseudo_x[:, ::k].copy(), "py": sim.pseudo_y[:, ::k].copy(),
        "pvx0": float(sim.pseudo_vx[0, 0]), "pvy0": float(sim.pseudo_vy[0, 0]),
        "nsteps": r.nsteps, "nfev": r.nfev, "wall": r.wall_time,
        "min_tension": r.min_tension, "min_tension_t": r.min_tension_time,
        "min_tension_s": r.min_tension_s,
        "compressed_frames": int(np.count_nonzero(compressed.any(axis=1))),
        "compressed_links_max": int(np.max(np.count_nonzero(compressed, axis=1))),
        "compressed_s_max": float(r.chain.s_link[compressed.any(axis=0)].max())
        if compressed.any() else 0.0,
        "energy_residual": float(np.max(np.abs(sim.energy_residual))),
        "energy_scale": float(np.max(r.kinetic)),
        "projection_energy": sim.projection_energy,
        "E": sim.E, "T": T, "t0": sim.t0, "t1": sim.t1,
    }
    if keep:
        out.update(
            full_x=r.x, full_y=r.y, full_px=sim.pseudo_x, full_py=sim.pseudo_y,
            tension=tension, sigma=sim.pseudo_sigma, s_link=r.chain.s_link,
            kinetic=r.kinetic, work=r.work, pkinetic=sim.pseudo_kinetic,
            pwork=sim.pseudo_work, splice=sim.splice_point,
        )
    return out


def smooth_job(end_mass: str, n: int) -> dict[str, Any]:
    """A straight chain spinning about its towed end, which oscillates: a smooth motion."""
    a, w, spin, t_end = (SMOOTH[k] for k in ("amplitude", "rate", "spin", "t_end"))

    def tow(t: float) -> np.ndarray:
        s, c = math.sin(w * t), math.cos(w * t)
        return np.array([[a * s, 0.0], [a * w * c, 0.0], [-a * w * w * s, 0.0]])

    chain = Chain(n, end_mass=end_mass)  # type: ignore[arg-type]
    r = run_chain(chain, tow, np.zeros(n), np.full(n, spin), 0.0, t_end,
                  t_eval=np.linspace(0, t_end, 11), rtol=1e-12, atol=1e-12)
    k = n // SMOOTH_NS[0]
    return {"end_mass": end_mass, "n": n, "x": r.x[:, ::k], "y": r.y[:, ::k],
            "min_tension": r.min_tension}


def projection_table(kink: float, fractions: dict[str, float], ns: tuple[int, ...]) -> list:
    """What projecting the kinked start onto each chain changes, for aligned and not."""
    ps = ss.Pseudosolution.from_kink(kink)
    rows = []
    for label, frac in fractions.items():
        t0 = -frac * ps.half_window
        for n in ns:
            chain = Chain(n)
            f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
            th, om, removed = chain.project(f["x"], f["y"], f["vx"], f["vy"])
            vx, vy = chain.velocities(th, om, [f["vx"][-1], f["vy"][-1]])
            dv = np.hypot(vx - f["vx"], vy - f["vy"])
            rows.append({
                "start": label, "n": n, "removed": removed, "dv_max": float(dv.max()),
                "layer": int(np.count_nonzero(dv > 0.1 * dv.max())),
                "offset": float((ps.splice_point(t0) * n / ps.params.length) % 1.0),
                "ke": float(chain.kinetic_energy(f["vx"], f["vy"])),
            })
    return rows


def kink_start_profiles(kink: float, ns: tuple[int, ...]) -> dict[str, Any]:
    """Speeds and tensions at t0 near the kink, for the figure."""
    ps = ss.Pseudosolution.from_kink(kink)
    t0 = -(DEFAULT_START_SPLICE ** 0.75) * ps.half_window
    tow = PseudosolutionTow(ps)
    out: dict[str, Any] = {"sm": float(ps.splice_point(t0)), "chains": {}}
    for n in ns:
        chain = Chain(n)
        f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
        th, om, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
        vx, vy = chain.velocities(th, om, [f["vx"][-1], f["vy"][-1]])
        out["chains"][n] = {
            "s": chain.s, "speed": np.hypot(vx, vy), "pspeed": np.hypot(f["vx"], f["vy"]),
            "s_link": chain.s_link, "tension": chain.tensions(th, om, tow(t0)[2]),
        }
    out["sigma"] = ps.evaluate(out["chains"][ns[-1]]["s_link"], t0, ("sigma",))["sigma"]
    sm = out["sm"]
    out["sigma_end"] = float(ps.evaluate(sm, t0, ("sigma",), piece="end")["sigma"])
    out["sigma_bulk"] = float(ps.evaluate(sm, t0, ("sigma",), piece="bulk")["sigma"])
    out["mu_sdot2"] = float(ps.params.mu * ps.splice_speed(t0) ** 2)
    ch = out["chains"][ns[-1]]
    k = int(np.argmin(np.abs(ch["s_link"] - sm)))  # the links either side of the kink node
    below = ch["s_link"] < sm
    out["chain_below"] = float(ch["tension"][below][-1])
    out["chain_above"] = float(ch["tension"][~below][0])
    out["chain_slope"] = float(np.polyfit(ch["s_link"][below][: k // 2],
                                          ch["tension"][below][: k // 2], 1)[0])
    out["pseudo_slope"] = out["sigma_end"] / sm
    return out


def step_costs_serial(ns: tuple[int, ...], steps: int = 40) -> list[dict[str, float]]:
    """Milliseconds per accepted DOP853 step of the kinked scene (serial), after 10 steps'
    warm-up, with the right-hand-side evaluations per step."""
    from scipy.integrate import DOP853

    ps = ss.Pseudosolution.from_kink(4 / 9)
    tow = PseudosolutionTow(ps)
    t0 = -(DEFAULT_START_SPLICE ** 0.75) * ps.half_window
    rows = []
    for n in ns:
        chain = Chain(n)
        f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
        th, om, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
        solver = DOP853(chain_rhs(chain, tow), t0, np.concatenate([th, om, [0.0]]),
                        0.9 * ps.half_window, rtol=1e-9, atol=1e-9)
        for _ in range(10):
            solver.step()
        best, fev = math.inf, 0.0
        for _ in range(3):  # best of 3, in CPU time: other processes on the machine
            nfev0, start = solver.nfev, time.process_time()
            for _ in range(steps):
                solver.step()
            cpu = time.process_time() - start
            if cpu < best:
                best, fev = cpu, (solver.nfev - nfev0) / steps
        rows.append({"n": n, "ms": 1e3 * best / steps, "fev_per_step": fev})
    return rows


def rhs_costs(ns: tuple[int, ...]) -> list[dict[str, float]]:
    """Microseconds per right-hand side, per N (best of 7 repeats, CPU time, serial)."""
    ps = ss.Pseudosolution.from_kink(4 / 9)
    tow = PseudosolutionTow(ps)
    t0 = -0.5 * ps.half_window
    rows = []
    for n in ns:
        chain = Chain(n)
        f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
        th, om, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
        y = np.concatenate([th, om, [0.0]])
        rhs = chain_rhs(chain, tow)
        number = max(20, int(2e5 / n))
        best = min(timeit.repeat(lambda rhs=rhs, y=y: rhs(t0, y), number=number, repeat=7,
                                 timer=time.process_time))
        rows.append({"n": n, "us": best / number * 1e6})
    return rows


# ------------------------------------------------------------------------------ analysis


def stack(job: dict[str, Any]) -> np.ndarray:
    return np.stack([job["x"], job["y"]])  # (2, nt, BASE+1)


def sup(a: np.ndarray, axis: Any = None) -> Any:
    return np.max(np.hypot(a[0], a[1]), axis=axis)


def convergence(jobs: dict[tuple, dict], kink: float, tol: float, ns: tuple[int, ...]) -> dict:
    X = {n: stack(jobs[(kink, n, tol)]) for n in ns}
    t = jobs[(kink, ns[0], tol)]["t"]
    pre = t < 0
    rows = []
    for i, n in enumerate(ns[:-1]):
        d = sup(X[ns[i + 1]] - X[n], axis=-1)  # per frame
        fe = np.hypot(*(X[ns[i + 1]][:, :, 0] - X[n][:, :, 0]))
        rows.append({"n": n, "d": float(d.max()), "d_pre": float(d[pre].max()),
                     "d_post": float(d[~pre].max()), "free_end": float(fe.max())})
    for key in ("d", "d_pre", "d_post", "free_end"):
        for i in range(len(rows) - 1):
            rows[i + 1][f"p_{key}"] = math.log2(rows[i][key] / rows[i + 1][key])
    # Richardson: X_inf = X_N + (X_N - X_N/2) / (2^p - 1), p from the last two differences
    p = rows[-1].get("p_d", 1.0)
    p_used = min(max(p, 0.5), 2.0)
    fine, coarse = X[ns[-1]], X[ns[-2]]
    factor = 1.0 / (2.0**p_used - 1.0)
    x_inf = fine + (fine - coarse) * factor
    job = jobs[(kink, ns[-1], tol)]
    P = np.stack([job["px"], job["py"]])
    dev_inf = sup(x_inf - P, axis=-1)
    dev_fine = sup(fine - P, axis=-1)
    uncert = sup(fine - coarse, axis=-1) * factor
    # the free end's displacement since t0, minus its initial velocity's part, in both
    disp_ps = P[:, :, 0] - P[:, :1, 0] - np.array([job["pvx0"], job["pvy0"]])[:, None] * (
        t - t[0])[None, :]
    disp_sim = x_inf[:, :, 0] - x_inf[:, :1, 0] - np.array([job["pvx0"], job["pvy0"]])[
        :, None] * (t - t[0])[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.hypot(*(disp_sim - disp_ps)) / np.hypot(*disp_ps)
    return {"rows": rows, "p": p, "p_used": p_used, "x_inf": x_inf, "dev_inf": dev_inf,
            "dev_fine": dev_fine, "uncert": uncert, "t": t, "pre": pre, "rel_free": rel,
            "E": job["E"], "T": job["T"]}


def fit_linear(ns: list[float], cost: list[float]) -> tuple[float, float, float]:
    """cost = a + b N by least squares; returns a, b and the largest relative residual."""
    A = np.vstack([np.ones(len(ns)), ns]).T
    (a, b), *_ = np.linalg.lstsq(A, np.array(cost), rcond=None)
    resid = np.max(np.abs(A @ [a, b] - cost) / np.array(cost))
    return float(a), float(b), float(resid)


# ------------------------------------------------------------------------------ figures


def figures(jobs: dict, conv: dict, costs: list, serial_steps: list, smooth: dict,
            profiles: dict, wp: dict) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    IMG.mkdir(parents=True, exist_ok=True)
    names = []

    def save(fig: Figure, name: str) -> None:
        fig.savefig(IMG / name, dpi=110)
        names.append(name)

    # 1. shapes and free-end trajectories, simulated (finest chain) against the pseudosolution
    fig = Figure(figsize=(11, 9.5), layout="constrained")
    axs = fig.subplots(2, 2, width_ratios=[1.25, 1])
    cmap = matplotlib.colormaps["viridis"]
    for row, (label, kink) in enumerate(KINKS.items()):
        job = jobs[(kink, NS[-1], REF_TOL)]
        idx = np.linspace(0, FRAMES - 1, 11).round().astype(int)
        ax = axs[row, 0]
        for j, i in enumerate(idx):
            col = cmap(j / (len(idx) - 1))
            ax.plot(job["full_px"][i], job["full_py"][i], color=col, lw=0.9, ls="--")
            ax.plot(job["full_x"][i], job["full_y"][i], color=col, lw=1.3)
        ax.plot([], [], "k-", lw=1.3, label=f"chain, N = {NS[-1]}")
        ax.plot([], [], "k--", lw=0.9, label="pseudosolution")
        ax.set_aspect("equal")
        ax.set_title(f"{label} (kink {kink:.4g}): 11 frames, t = {job['t0']:.3f} (purple) "
                     f"... {job['t1']:.3f} (yellow)")
        ax.legend(loc="lower left", fontsize=8)
        ax = axs[row, 1]
        ax.plot(job["full_px"][:, 0], job["full_py"][:, 0], "k--", lw=1.2,
                label="pseudosolution free end")
        for n in NS[:-1]:
            j2 = jobs[(kink, n, REF_TOL)]
            ax.plot(j2["x"][:, 0], j2["y"][:, 0], lw=0.6, alpha=0.7, label=f"N = {n}")
        ax.plot(job["full_x"][:, 0], job["full_y"][:, 0], color="C3", lw=1.4,
                label=f"N = {NS[-1]}")
        ax.plot(job["full_x"][:, -1], job["full_y"][:, -1], color="0.5", lw=0.8,
                label="towed end (both)")
        ax.plot(job["full_px"][0, 0], job["full_py"][0, 0], "ko", ms=4)
        ax.set_aspect("equal")
        ax.set_title(f"{label}: free-end trajectories (dot: start)")
        ax.legend(loc="best", fontsize=7)
    save(fig, "simulation-shapes.png")

    # 2. deviation from the pseudosolution against time, per N and extrapolated, with E
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, (label, kink) in zip(axs, KINKS.items(), strict=True):
        c = conv[kink]
        t = c["t"] / c["T"]
        for n in NS:
            X = stack(jobs[(kink, n, REF_TOL)])
            P = np.stack([jobs[(kink, n, REF_TOL)]["px"], jobs[(kink, n, REF_TOL)]["py"]])
            ax.plot(t, sup(X - P, axis=-1), lw=0.7, label=f"N = {n}")
        ax.plot(t, c["dev_inf"], "k", lw=1.6, label="extrapolated")
        ax.fill_between(t, c["dev_inf"] - c["uncert"], c["dev_inf"] + c["uncert"],
                        color="k", alpha=0.2)
        ax.axhline(c["E"], color="C3", ls=":", label=f"E = {c['E']:.4f}")
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel("t / T")
        ax.set_title(f"{label}: max over s of |X_sim - X_pseudo| / L")
        ax.legend(fontsize=7)
    save(fig, "simulation-deviation.png")

    # 3. convergence in N
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    ax = axs[0]
    for (label, kink), col in zip(KINKS.items(), ("C0", "C3"), strict=True):
        rows = conv[kink]["rows"]
        n = [r["n"] for r in rows]
        ax.loglog(n, [r["d"] for r in rows], "o-", color=col, label=f"{label}, whole window")
        ax.loglog(n, [r["d_pre"] for r in rows], "s--", color=col, label=f"{label}, t < 0")
    n = np.array(NS[:-1], dtype=float)
    ax.loglog(n, 2e-2 * (n / n[0]) ** -1, "k:", lw=0.8, label="slope -1")
    ax.loglog(n, 2e-3 * (n / n[0]) ** -2, "k-.", lw=0.8, label="slope -2")
    ax.set_xticks(n, [str(int(v)) for v in n])
    ax.minorticks_off()
    ax.set_xlabel("N")
    ax.set_ylabel("max |X_2N - X_N| / L")
    ax.set_title(f"Figure 2 scenes (tol {REF_TOL:g})")
    ax.legend(fontsize=7)
    ax = axs[1]
    for em, rows in smooth.items():
        ax.loglog([r["n"] for r in rows], [r["d"] for r in rows], "o-",
                  label=f"{em} end masses")
    n = np.array(SMOOTH_NS[:-1], dtype=float)
    ax.loglog(n, 3e-4 * (n / n[0]) ** -1, "k:", lw=0.8, label="slope -1")
    ax.loglog(n, 3e-5 * (n / n[0]) ** -2, "k-.", lw=0.8, label="slope -2")
    ax.set_xticks(n, [str(int(v)) for v in n])
    ax.minorticks_off()
    ax.set_xlabel("N")
    ax.set_title("a smooth motion: spinning chain, oscillating tow")
    ax.legend(fontsize=7)
    save(fig, "simulation-convergence.png")

    # 4. cost against N
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    ax = axs[0]
    n = np.array([r["n"] for r in costs], dtype=float)
    us = np.array([r["us"] for r in costs])
    a, b, _ = fit_linear(list(n), list(us))
    ax.plot(n, us, "o", label="measured")
    ax.plot(n, a + b * n, "k-", lw=0.8, label=f"{a:.1f} + {b * 1e3:.2f}e-3 N us")
    ax.set_xlabel("N")
    ax.set_ylabel("us per right-hand side")
    ax.set_title("one right-hand side (serial, CPU time, best of 7)")
    ax.legend(fontsize=8)
    ax = axs[1]
    n = np.array([r["n"] for r in serial_steps], dtype=float)
    ms = np.array([r["ms"] for r in serial_steps])
    a2, b2, _ = fit_linear(list(n), list(ms))
    ax.plot(n, ms, "o", label="measured")
    ax.plot(n, a2 + b2 * n, "k-", lw=0.8, label=f"{a2:.2f} + {b2 * 1e3:.3f}e-3 N ms")
    ax.set_xlabel("N")
    ax.set_ylabel("ms per accepted step")
    ax.set_title("one DOP853 step, kinked scene (serial, CPU time, best of 3)")
    ax.legend(fontsize=8)
    save(fig, "simulation-cost.png")

    # 5. work-precision
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, (label, kink) in zip(axs, KINKS.items(), strict=True):
        for n in NS:
            pts = [(wp[(kink, n, tol)]["wall"], wp[(kink, n, tol)]["err"]) for tol in TOLS]
            ax.loglog(*zip(*pts, strict=True), "o-", label=f"N = {n}")
            for (wall, err), tol in zip(pts, TOLS, strict=True):
                if n == NS[-1]:
                    ax.annotate(f"{tol:g}", (wall, err), fontsize=6)
        ax.set_xlabel("wall time of the run (s)")
        ax.set_title(f"{label}: error vs extrapolated motion")
        ax.legend(fontsize=7)
    axs[0].set_ylabel("max |X - X_inf| / L")
    save(fig, "simulation-work-precision.png")

    # 6. the kinked start, projected onto chains of growing N
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    sm = profiles["sm"]
    for n, ch in profiles["chains"].items():
        m = np.abs(ch["s"] - sm) < 0.06
        axs[0].plot(ch["s"][m], ch["speed"][m], ".-", ms=3, lw=0.7, label=f"chain N = {n}")
        axs[1].plot(ch["s_link"], ch["tension"], lw=0.8, label=f"chain N = {n}")
    ch = profiles["chains"][max(profiles["chains"])]
    m = np.abs(ch["s"] - sm) < 0.06
    axs[0].plot(ch["s"][m], ch["pspeed"][m], "k-", lw=1.2, label="pseudosolution")
    axs[0].axvline(sm, color="0.6", lw=0.6)
    axs[0].set_xlabel("s")
    axs[0].set_title("speed at t0 near the kink (s_m = 0.8): after projection")
    axs[0].legend(fontsize=7)
    axs[1].plot(ch["s_link"], profiles["sigma"], "k-", lw=1.2, label="pseudosolution sigma")
    axs[1].set_xlabel("s")
    axs[1].set_title("tension at t0")
    axs[1].legend(fontsize=7)
    save(fig, "simulation-kink-start.png")

    # 7. tensions side by side, and 8. energy
    fig = Figure(figsize=(11, 8), layout="constrained")
    axs = fig.subplots(2, 2)
    for col, (label, kink) in enumerate(KINKS.items()):
        job = jobs[(kink, NS[-1], REF_TOL)]
        ax = axs[0, col]
        for i in np.linspace(0, FRAMES - 1, 5).round().astype(int):
            ln, = ax.plot(job["s_link"], job["tension"][i], lw=0.8,
                          label=f"t/T = {job['t'][i] / job['T']:.2f}")
            ax.plot(job["s_link"], job["sigma"][i], "--", color=ln.get_color(), lw=0.8)
        ax.set_xlabel("s")
        ax.set_title(f"{label}: tension, chain (solid) and pseudosolution (dashed)")
        ax.legend(fontsize=7)
        ax = axs[1, col]
        t = job["t"] / job["T"]
        ax.plot(t, job["kinetic"], "C3", label="chain KE")
        ax.plot(t, job["kinetic"][0] + job["work"], "C3--", label="chain KE(t0) + tow work")
        ax.plot(t, job["pkinetic"], "k", label="pseudosolution KE")
        ax.plot(t, job["pkinetic"][0] + job["pwork"], "k--",
                label="pseudosolution KE(t0) + tow work")
        ax.set_xlabel("t / T")
        ax.set_title(f"{label}: energy balance")
        ax.legend(fontsize=7)
    save(fig, "simulation-tension-energy.png")
    return names


# ------------------------------------------------------------------------------ report


def g(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}e}" if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e4) else f"{x:.4g}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="N <= 200, two tolerances; writes files only with --out")
    ap.add_argument("--out", type=Path, default=None,
                    help="write simulation.md, img/ and the JSON here instead of docs/")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args()
    global NS, TOLS, DOC, IMG, JSON_OUT
    if args.out is not None:
        DOC, IMG, JSON_OUT = (args.out / "simulation.md", args.out / "img",
                              args.out / "simulation_study.json")
        args.out.mkdir(parents=True, exist_ok=True)
    if args.quick:
        NS, TOLS = (50, 100, 200), (1e-7, 1e-11)
    start = time.perf_counter()
    # serial timings first, while this study has the machine to itself
    costs = rhs_costs((50, 100, 200, 400, 800, 1600, 3200, 6400, 12800))
    serial_steps = step_costs_serial((50, 100, 200, 400, 800, 1600, 3200, 6400, 12800))

    specs: list[tuple] = []
    for kink in KINKS.values():
        for n in NS:
            for tol in TOLS:
                specs.append((kink, n, tol, None, n == NS[-1] and tol == REF_TOL))
    unaligned = {"aligned (s_m = 0.8 L, default)": DEFAULT_START_SPLICE ** 0.75,
                 "unaligned (t0 = -0.9 T)": 0.9}
    for n in NS[:-1]:
        specs.append((KINKS["kinked"], n, REF_TOL, 0.9, False))
    specs.sort(key=lambda s: -s[1] * (1 + 0.1 * -math.log10(s[2])))  # longest first
    jobs: dict[tuple, dict] = {}
    unal: dict[int, dict] = {}
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futs = {pool.submit(scene_job, *spec): spec for spec in specs}
        smooth_futs = {pool.submit(smooth_job, em, n): (em, n)
                       for em in ("half", "full") for n in SMOOTH_NS}
        for fut, spec in futs.items():
            res = fut.result()
            if spec[3] is None:
                jobs[spec[:3]] = res
            else:
                unal[spec[1]] = res
            print(f"  kink {spec[0]:.4f} N {spec[1]:5d} tol {spec[2]:g}"
                  f"{' t0 -0.9T' if spec[3] else ''}: {res['wall']:6.1f} s, "
                  f"{res['nsteps']} steps", flush=True)
        smooth_res = {key: fut.result() for fut, key in smooth_futs.items()}
    pool_time = time.perf_counter() - start

    proj = projection_table(KINKS["kinked"], unaligned, (50, 100, 200, 400, 800, 1600, 3200))
    profiles = kink_start_profiles(KINKS["kinked"], (50, 100, 200, 400))

    conv = {kink: convergence(jobs, kink, REF_TOL, NS) for kink in KINKS.values()}
    conv_unal = None
    if len(unal) >= 3:
        ns_u = tuple(sorted(unal))
        X = {n: stack(unal[n]) for n in ns_u}
        conv_unal = [{"n": n, "d": float(sup(X[ns_u[i + 1]] - X[n]))}
                     for i, n in enumerate(ns_u[:-1])]
    smooth: dict[str, list] = {}
    for em in ("half", "full"):
        X = {n: np.stack([smooth_res[(em, n)]["x"], smooth_res[(em, n)]["y"]])
             for n in SMOOTH_NS}
        rows = [{"n": n, "d": float(sup(X[SMOOTH_NS[i + 1]] - X[n]))}
                for i, n in enumerate(SMOOTH_NS[:-1])]
        for i in range(len(rows) - 1):
            rows[i + 1]["p"] = math.log2(rows[i]["d"] / rows[i + 1]["d"])
        smooth[em] = rows
    step_costs = {kink: [{"n": n, "ms_per_step": 1e3 * jobs[(kink, n, REF_TOL)]["wall"]
                          / jobs[(kink, n, REF_TOL)]["nsteps"],
                          "steps": jobs[(kink, n, REF_TOL)]["nsteps"]} for n in NS]
                  for kink in KINKS.values()}
    wp: dict[tuple, dict] = {}
    for kink in KINKS.values():
        x_inf = conv[kink]["x_inf"]
        for n in NS:
            for tol in TOLS:
                job = jobs[(kink, n, tol)]
                wp[(kink, n, tol)] = {
                    "wall": job["wall"], "nsteps": job["nsteps"], "nfev": job["nfev"],
                    "err": float(sup(stack(job) - x_inf)),
                    "err_time": float(sup(stack(job) - stack(jobs[(kink, n, REF_TOL)]))),
                    "energy": job["energy_residual"] / job["energy_scale"],
                }

    for kink, c in conv.items():
        print(f"kink {kink:.4f}: orders {[round(r.get('p_d', math.nan), 2) for r in c['rows']]}"
              f", max dev (extrapolated) {c['dev_inf'].max():.4f} +- {c['uncert'].max():.1e}"
              f", t<0 {c['dev_inf'][c['pre']].max():.4f}; E = {c['E']:.4f}")
    print("smooth:", {em: [round(r.get("p", math.nan), 2) for r in rows]
                      for em, rows in smooth.items()})
    print("rhs us:", [(r["n"], round(r["us"], 1)) for r in costs])
    total = time.perf_counter() - start
    print(f"pool {pool_time:.0f} s, total {total:.0f} s")
    if args.quick and args.out is None:
        return

    imgs = figures(jobs, conv, costs, serial_steps, smooth, profiles, wp)
    total = time.perf_counter() - start
    write_doc(jobs, conv, conv_unal, smooth, costs, serial_steps, step_costs, wp, proj,
              profiles, imgs, total, args.jobs)
    summary = {
        "command": COMMAND, "seconds": total, "jobs": args.jobs,
        "orders": {str(k): [r.get("p_d") for r in c["rows"]] for k, c in conv.items()},
        "max_deviation_extrapolated": {str(k): float(c["dev_inf"].max())
                                       for k, c in conv.items()},
        "max_deviation_before_t0": {str(k): float(c["dev_inf"][c["pre"]].max())
                                    for k, c in conv.items()},
        "uncertainty": {str(k): float(c["uncert"].max()) for k, c in conv.items()},
        "E": {str(k): c["E"] for k, c in conv.items()},
        "smooth_orders": {em: [r.get("p") for r in rows] for em, rows in smooth.items()},
        "rhs_us": costs, "rhs_fit": fit_linear([r["n"] for r in costs],
                                               [r["us"] for r in costs]),
        "step_ms": serial_steps, "step_fit": fit_linear([r["n"] for r in serial_steps],
                                                        [r["ms"] for r in serial_steps]),
        "work_precision": [{"kink": k[0], "n": k[1], "tol": k[2], **v} for k, v in wp.items()],
        "min_tension": [{"kink": k[0], "n": k[1], "value": j["min_tension"],
                         "t": j["min_tension_t"], "s": j["min_tension_s"],
                         "compressed_frames": j["compressed_frames"],
                         "compressed_links_max": j["compressed_links_max"]}
                        for k, j in jobs.items() if k[2] == REF_TOL],
        "projection": proj,
    }
    JSON_OUT.write_text(json.dumps(summary, indent=1, sort_keys=True, default=float) + "\n")
    print(f"wrote {DOC}, {len(imgs)} images, {JSON_OUT}")


def write_doc(jobs: dict, conv: dict, conv_unal: list | None, smooth: dict, costs: list,
              serial_steps: list, step_costs: dict, wp: dict, proj: list, profiles: dict,
              imgs: list[str], total: float, njobs: int) -> None:
    c0, ck = conv[KINKS["continuous"]], conv[KINKS["kinked"]]
    j0 = jobs[(KINKS["continuous"], NS[-1], REF_TOL)]
    a, b, resid = fit_linear([r["n"] for r in costs], [r["us"] for r in costs])
    md: list[str] = []
    w = md.append
    w("# How far is the pseudosolution from the real string?")
    w("")
    w("*Generated by `benchmarks/simulation_study.py`; do not edit by hand.*")
    w("")
    w("`stringsplice simulate` integrates the string itself, as a chain of N rigid links, "
      "towed by the pseudosolution's own motion of the towed end s = L (the exact bulk there, "
      "plus the scene's velocity) and started from the pseudosolution's shape and velocity at "
      "t0. This page measures how well that chain converges, what it costs, and how far the "
      "motion it converges to (the real string's, for these initial data and this tow) is "
      "from the pseudosolution, compared with the paper's error measure E.")
    w("")
    w("Reproduce (about " + f"{total / 60:.0f}" + f" minutes with {njobs} processes):")
    w("")
    w("```")
    w(COMMAND)
    w("```")
    w("")
    w(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
      f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
      f"{time.strftime('%Y-%m-%d')}. The scene runs go {njobs} at a time (one per core), each "
      "with one BLAS thread (OpenBLAS threads fighting over two cores made DOP853's stage "
      "products five times slower at N = 6400; `stringsplice simulate` sets "
      "OPENBLAS_NUM_THREADS=1 unless it is already set, and a Python caller may want to do "
      "the same); the per-right-hand-side and per-step timings are serial, in CPU time.")
    w("")
    pre0, prek = c0["pre"], ck["pre"]
    rel0 = c0["rel_free"][pre0][1:]
    relk = ck["rel_free"][prek][1:]
    jk = jobs[(KINKS["kinked"], NS[-1], REF_TOL)]
    pres = j0["pkinetic"] - j0["pkinetic"][0] - j0["pwork"]
    presk = jk["pkinetic"] - jk["pkinetic"][0] - jk["pwork"]
    w("## Findings")
    w("")
    w(f"* The chain converges, at about first order for these scenes (their data are not "
      f"smooth) and second order on smooth motions; at N = {NS[-1]} the motion is known to "
      f"about {max(c0['uncert'].max(), ck['uncert'].max()):.0e} L.")
    w(f"* The real string leaves the pseudosolution from the start. By t = 0, when the "
      f"splice point reaches the free end, max_s |X - X_pseudo| / L is "
      f"{c0['dev_inf'][pre0].max():.3f} (continuous tangents) and "
      f"{ck['dev_inf'][prek].max():.3f} (kink 4/9); over the whole window it reaches "
      f"{c0['dev_inf'].max():.3f} and {ck['dev_inf'].max():.3f}. E = {c0['E']:.4f} for both.")
    w(f"* Measured the way E is defined, as a relative error of the end's acceleration "
      f"(accumulated into the free end's displacement, t < 0): "
      f"{rel0.min():.2f} to {rel0.max():.2f} for continuous tangents "
      f"({rel0.min() / c0['E']:.1f} to {rel0.max() / c0['E']:.1f} times E); "
      f"{relk.min():.2f} to {relk.max():.2f} for the kinked splice "
      f"({relk.min() / ck['E']:.1f} to {relk.max() / ck['E']:.1f} times E).")
    w(f"* The pseudosolution does not conserve energy: the work its towed end does and its "
      f"kinetic energy change differ by up to {np.max(np.abs(pres)):.3f} (continuous) and "
      f"{np.max(np.abs(presk)):.3f} (kinked), against a kinetic energy of "
      f"{j0['pkinetic'].min():.2f} to {j0['pkinetic'].max():.2f}. Its bulk alone balances "
      "exactly (tests/test_simulate.py), so the imbalance is the end piece's and the "
      "splice's. The chain balances to the integrator's tolerance.")
    w(f"* The kink the pseudosolution carries is not one a real string keeps: at t0 the "
      f"chain's tension is continuous across it ({profiles['chain_below']:.2f} | "
      f"{profiles['chain_above']:.2f}) where the pseudosolution's jumps "
      f"({profiles['sigma_end']:.2f} | {profiles['sigma_bulk']:.2f}), and the end piece "
      f"is pulled harder (slope {profiles['chain_slope']:.2f} against "
      f"{profiles['pseudo_slope']:.2f}).")
    w("* Compression: brief, in the one or two links at the free end, after the end has "
      "whipped round; nowhere else. The pseudosolution's own stress is never negative.")
    w("")
    w("## The model")
    w("")
    w("* **Chain.** Nodes at s_j = jL/N (node 0 the free end, node N the towed end), links of "
      "length h = L/N, the N link angles and their rates as the state, so every link keeps "
      "its length to rounding. Tensions solve the tridiagonal system obtained by "
      "differentiating each link's constraint twice, with the towed end's prescribed "
      "acceleration in the last row and no tension beyond the free end; the matrix is "
      "symmetric positive definite, so LAPACK's `dptsv` solves it in O(N) (2 to 14 times "
      "faster than `solve_banded` at these N, same answers). DOP853 at rtol = atol = tol.")
    w("* **End masses.** Node masses are mu h inside and mu h / 2 at the two ends: the "
      "trapezoidal rule for the mass, which makes the chain a second-order approximation of "
      "the string. Full masses mu h at the ends put mass mu L (N+1)/N on the chain and give "
      "first order. Measured on a smooth motion (a straight chain spinning about its towed "
      "end at rate " + f"{SMOOTH['spin']:g}" + ", the towed end oscillating as "
      f"{SMOOTH['amplitude']:g} sin({SMOOTH['rate']:g} t), 0 <= t <= {SMOOTH['t_end']:g}, "
      "tol 1e-12):")
    w("")
    w("  | N | half: max dX | order | full: max dX | order |")
    w("  |---|---|---|---|---|")
    for rh, rf in zip(smooth["half"], smooth["full"], strict=True):
        w(f"  | {rh['n']} | {g(rh['d'])} | {rh.get('p', math.nan):.2f} | {g(rf['d'])} | "
          f"{rf.get('p', math.nan):.2f} |")
    w("")
    w("  (dX = max over 11 frames and 26 common nodes of |X_2N - X_N|.) The tests check the "
      "two exact cases: a straight string pulled along itself has sigma = mu a s exactly at "
      "the link midpoints with half end masses (mu a (s + h/2) with full ones), and a chain "
      "spinning rigidly about its towed end has the continuum's mu omega^2 (L^2 - rho^2)/2 "
      "plus exactly mu omega^2 h^2 / 8.")
    w("* **Start.** Link angles are the chords' angles of the pseudosolution at t0; the "
      "velocities are projected onto the links' constraints in the mass metric (impulsive "
      "tensions, the same tridiagonal matrix), keeping the towed end's.")
    w("* **Window.** The default (t0, t1) = (-f T, f T), f = 0.8^(3/4) = "
      f"{DEFAULT_START_SPLICE ** 0.75:.4f}, the instants at which the splice point is at "
      "s_m = 0.8 L, for every kink. The towed end's motion is singular at |t| = T for "
      "continuous tangents (s = L is then the bulk's critical point, where its angular "
      "velocity and acceleration diverge as 1/w), and the pseudosolution ends there for every "
      "kink; at f T the towed end's acceleration is at most 1/sqrt(1 - f^2) = "
      f"{1 / math.sqrt(1 - DEFAULT_START_SPLICE ** 1.5):.2f} times its t = 0 value. "
      "s_m(t0) = 0.8 L is a node of every chain with N divisible by 5, so a kinked start is "
      "projected the same way for every N of this study (below). "
      f"T = {c0['T']:.4f} (continuous), {ck['T']:.4f} (kinked).")
    w("")
    w("![shapes](img/simulation-shapes.png)")
    w("")
    w(f"The snapshots (N = {NS[-1]}, eleven frames over the window, as in the paper's "
      "Figure 2) show the chain and the pseudosolution agreeing at first, then parting as "
      "the splice point approaches the free end: the chain's end does not flip through the "
      "pseudosolution's instantaneous turn of 2 phi_e at t = 0, it whips round and curls, and "
      "after t = 0 it is nowhere near the pseudosolution's straight end piece.")
    w("")
    w("## Convergence in N")
    w("")
    w(f"tol = {REF_TOL:g}, {FRAMES} frames; d = max over frames and the {BASE + 1} nodes "
      f"s = j/{BASE} of |X_2N - X_N| / L (L = 1); p = log2 of successive ratios.")
    w("")
    w("| N | continuous d | p | d, t < 0 | p | kinked d | p | d, t < 0 | p |")
    w("|---|---|---|---|---|---|---|---|---|")
    for r0, rk in zip(c0["rows"], ck["rows"], strict=True):
        w(f"| {r0['n']} | {g(r0['d'])} | {r0.get('p_d', math.nan):.2f} | {g(r0['d_pre'])} | "
          f"{r0.get('p_d_pre', math.nan):.2f} | {g(rk['d'])} | {rk.get('p_d', math.nan):.2f} | "
          f"{g(rk['d_pre'])} | {rk.get('p_d_pre', math.nan):.2f} |")
    w("")
    w("![convergence](img/simulation-convergence.png)")
    w("")
    w("The Figure 2 scenes converge at about first order, not the chain's second: the "
      "initial data are not smooth (a kink, or for continuous tangents a curvature that "
      "diverges like (s - s_m)^(-1/2) at the splice point), the end whips round at t = 0, "
      "and the observed order wanders between successive pairs of N. The differences "
      "between the two finest chains are still two orders of magnitude below the distance "
      "to the pseudosolution, which is what this study is after.")
    w("")
    if conv_unal:
        w("Starting where the kink is not at a node (t0 = -0.9 T, where s_m N/L has an "
          "erratic fractional part) still converges, less regularly: d = " +
          ", ".join(f"{g(r['d'])} (N = {r['n']})" for r in conv_unal) + ".")
        w("")
    w("## The pseudosolution against the real string")
    w("")
    w("X_inf = X_1600 + (X_1600 - X_800) / (2^p - 1), the Richardson extrapolation with the "
      f"last observed order (p = {c0['p']:.2f} continuous, {ck['p']:.2f} kinked; clamped to "
      "[0.5, 2]); its uncertainty is taken as |X_1600 - X_800| / (2^p - 1).")
    w("")
    w("| | E (eq. properr) | max over the window of max_s abs(X_inf - X_pseudo)/L | same, t < 0 "
      "| at t1 | uncertainty |")
    w("|---|---|---|---|---|---|")
    for label, c in (("continuous", c0), ("kinked", ck)):
        w(f"| {label} | {c['E']:.4f} | {c['dev_inf'].max():.4f} | "
          f"{c['dev_inf'][c['pre']].max():.4f} | {c['dev_inf'][-1]:.4f} | "
          f"{c['uncert'].max():.1e} |")
    w("")
    w("![deviation](img/simulation-deviation.png)")
    w("")
    idx = np.linspace(0, FRAMES - 1, 9).round().astype(int)
    w("The same at nine frames, with the free end's relative error: the distance between "
      "the two free ends' displacements since t0 (less the initial velocity's part, "
      "v(0, t0) (t - t0)), over the pseudosolution's; a relative error of accelerations, "
      "accumulated, which is what E measures for the end piece:")
    w("")
    w("| t / T | continuous dev | free-end rel. error | kinked dev | free-end rel. error |")
    w("|---|---|---|---|---|")
    for i in idx[1:]:  # at t0 both displacements vanish
        w(f"| {c0['t'][i] / c0['T']:+.3f} | {c0['dev_inf'][i]:.4f} | "
          f"{c0['rel_free'][i]:.3f} | {ck['dev_inf'][i]:.4f} | {ck['rel_free'][i]:.3f} |")
    w("")
    w("## The kinked start")
    w("")
    w("At a kink the pseudosolution's velocity jumps by [v] = -ds_m/dt [t] (continuity of "
      "position at a moving kink). The one link that straddles the kink, or the link beside "
      "a kink sitting on a node, shortens at an O(1) rate under that velocity field, which a "
      "rigid link cannot do; the projection removes that rate with impulsive tensions. The "
      "table shows the energy it removes (Carnot's loss, sum m |u - v|^2 / 2), the largest "
      "velocity change, and the number of nodes changed by more than 10 % of that, for the "
      "aligned default start and an unaligned one (offset: where s_m(t0) falls inside its "
      "link, in units of h):")
    w("")
    w("| start | N | offset | energy removed | / KE | max abs(dv) | nodes > 10 % |")
    w("|---|---|---|---|---|---|---|")
    for r in proj:
        w(f"| {r['start']} | {r['n']} | {r['offset']:.3f} | {g(r['removed'])} | "
          f"{g(r['removed'] / r['ke'])} | {r['dv_max']:.3f} | {r['layer']} |")
    w("")
    w("With the kink on a node, the projection changes the velocity of that one node, by "
      "an amount that does not shrink with N (the node ends up between the two pieces' "
      "velocities, left panel below); so the energy it removes falls as h. The chain "
      "resolves the jump at the resolution it has: one node, and later a few links "
      "turning fast as the discrete kink moves from node to node. Off the nodes the "
      "change and its energy jump about with the offset, which is why the default "
      "window starts with the kink on a node (runs from such starts still converge, more "
      "irregularly: above).")
    w("")
    w(f"The tension the chain finds at t0 (right panel) converges with N and is continuous "
      f"across the kink, {profiles['chain_below']:.3f} | {profiles['chain_above']:.3f} "
      f"either side of s_m at N = {max(profiles['chains'])}; the pseudosolution's jumps there "
      f"from A s_m = {profiles['sigma_end']:.3f} to sigma^b = {profiles['sigma_bulk']:.3f}. "
      "For a real string a kink needs exactly that continuity: with [v] = -ds_m/dt [t], eq. "
      "jump reads sigma^b t^b - sigma^e t^e = mu (ds_m/dt)^2 (t^b - t^e), so "
      "sigma^b = sigma^e = mu (ds_m/dt)^2 for any non-zero kink; here "
      f"mu (ds_m/dt)^2 = {profiles['mu_sdot2']:.3f}. (In general mu (ds_m/dt)^2 = "
      "(1 + c^2) sigma^b(s_m) at every t, from eqs. sm and the bulk stress: the splice "
      "point runs at exactly the bulk's wave speed sqrt(sigma^b/mu) for continuous tangents, "
      "and faster for any kink.) The chain's kink moves at the speed its tension allows, "
      f"sqrt({profiles['chain_below']:.3f}/mu) = {math.sqrt(profiles['chain_below']):.2f} "
      f"through the material against ds_m/dt = {math.sqrt(profiles['mu_sdot2']):.2f}, and "
      "falls behind the pseudosolution's splice point (at t = 0 "
      "the kinked chain's tension below still jumps close to the free end: its kink has "
      "not arrived yet). The end piece is pulled harder than in the pseudosolution "
      f"(d sigma/ds = {profiles['chain_slope']:.3f} against A = "
      f"{profiles['pseudo_slope']:.3f}), which is why its acceleration is off by much more "
      "than E.")
    w("")
    w("![kink start](img/simulation-kink-start.png)")
    w("")
    w("## Tension, compression and energy")
    w("")
    w("![tension and energy](img/simulation-tension-energy.png)")
    w("")
    w("| scene | N | min tension | at t / T | at s | frames with a compressed link | "
      "most links compressed at once |")
    w("|---|---|---|---|---|---|---|")
    for label, kink in KINKS.items():
        for n in NS:
            j = jobs[(kink, n, REF_TOL)]
            w(f"| {label} | {n} | {j['min_tension']:.3g} | {j['min_tension_t'] / j['T']:+.3f} "
              f"| {j['min_tension_s']:.4f} | {j['compressed_frames']} / {FRAMES} | "
              f"{j['compressed_links_max']} |")
    w("")
    w("Compression appears only after the end has whipped round (t > 0) and only in the "
      "one or two links at the free end (s <= 2h for N >= 200), where the tension is small "
      "anyway. Its depth does not settle as N grows (it is a grid-scale event at the tip, "
      "where the string equations have no bending stiffness to smooth the whip), so read "
      "it as a flag, not a number: the string model assumes sigma >= 0, and this is where "
      "the model and its discretization are least trustworthy. Everywhere else the tension "
      "is positive; the pseudosolution's own stress is never negative. After the kink has "
      "reflected, the kinked chain's tension also carries grid-scale ripples (upper right), "
      "another sign of the moving kink being resolved link by link; the positions still "
      "converge.")
    w("")
    w("Energy: the chain's KE(t) - KE(t0) - W(t) stays at the integrator's tolerance (table "
      "below). The continuum pseudosolution does not balance: its kinetic energy change "
      "differs from the work its towed end's tension does by up to "
      f"{np.max(np.abs(pres)):.3f} (continuous) and {np.max(np.abs(presk)):.3f} (kinked), "
      f"against kinetic energies of {j0['pkinetic'].min():.2f} to "
      f"{j0['pkinetic'].max():.2f}; the mismatch is symmetric in t and returns to zero at "
      "t1 = -t0 (KE is even in t and the tow's power odd, for the sym scene). The bulk "
      "balances on its own (d/dt of its kinetic energy = the tow's power minus the flux "
      "sigma t.v + (ds_m/dt) mu |v|^2 / 2 out through the splice point, to 1e-9 in the "
      "tests), so the imbalance sits in the end piece and at the splice.")
    w("")
    w("## Cost")
    w("")
    by_n = {r["n"]: r["us"] for r in costs}
    st_n = {r["n"]: r["ms"] for r in serial_steps}
    w(f"One right-hand side costs a + b N with a = {a:.1f} us and b = {b * 1e3:.2f} ns per "
      f"link (least squares over N = 50 to 12800; largest relative misfit {resid:.0%}, the "
      "small-N timings being noisy on a shared machine): linear. Doubling N from 6400 to "
      f"12800 multiplies it by {by_n[12800] / by_n[6400]:.2f} (a step: "
      f"{st_n[12800] / st_n[6400]:.2f}). "
      "| " + " | ".join(f"N = {r['n']}: {r['us']:.0f} us" for r in costs) + " |")
    w("")
    a2, b2, resid2 = fit_linear([r["n"] for r in serial_steps], [r["ms"] for r in serial_steps])
    w(f"One accepted DOP853 step (kinked scene, tol 1e-9, serial) costs {a2:.2f} + "
      f"{b2 * 1e3:.3f}e-3 N ms (largest relative misfit {resid2:.0%}): linear too, with "
      + ", ".join(f"{r['fev_per_step']:.1f}" for r in serial_steps[:3])
      + " ... right-hand sides per step (12 per accepted step, more when steps are rejected)."
      " | " + " | ".join(f"N = {r['n']}: {r['ms']:.2f} ms" for r in serial_steps) + " |")
    w("")
    w("Steps per run, at each tolerance (both scenes):")
    w("")
    w("| N | " + " | ".join(f"continuous {t:g}" for t in TOLS) + " | "
      + " | ".join(f"kinked {t:g}" for t in TOLS) + " |")
    w("|---|" + "---|" * (2 * len(TOLS)))
    for n in NS:
        cells = [str(wp[(k, n, t)]["nsteps"]) for k in KINKS.values() for t in TOLS]
        w(f"| {n} | " + " | ".join(cells) + " |")
    w("")
    n_lo, n_hi = NS[0], NS[-1]
    ratio = wp[(KINKS["kinked"], n_hi, REF_TOL)]["nsteps"] / wp[(KINKS["kinked"], n_lo,
                                                                  REF_TOL)]["nsteps"]
    tol_ratio = wp[(KINKS["kinked"], n_hi, TOLS[-1])]["nsteps"] / wp[(KINKS["kinked"], n_hi,
                                                                      TOLS[0])]["nsteps"]
    w(f"The number of steps grows in proportion to N at every tolerance ({ratio:.0f} times "
      f"more steps for {n_hi // n_lo} times the links, kinked, tol {REF_TOL:g}), and like "
      f"tol^(-1/8) at fixed N ({tol_ratio:.1f} times more from {TOLS[0]:g} to "
      f"{TOLS[-1]:g} at N = {n_hi}; DOP853 is of order 8). So the step is set by accuracy, "
      "not by stability, even at 1e-5; that it still shrinks like h suggests the motion "
      "holds features moving on the grid's time scale h / sqrt(sigma/mu) (the resolved "
      "kink, the whip at the tip). A run therefore costs O(N^2): linear per step, linear "
      "in steps.")
    w("")
    w("![cost](img/simulation-cost.png)")
    w("")
    w("## Speed against accuracy")
    w("")
    w("err = max over frames and common nodes of |X - X_inf| / L (the extrapolated motion); "
      f"time err = the same against the same N at tol {REF_TOL:g}; energy = "
      "max |KE - KE0 - W| / max KE.")
    w("")
    w("| scene | N | tol | wall (s) | steps | err | time err | energy |")
    w("|---|---|---|---|---|---|---|---|")
    for label, kink in KINKS.items():
        for n in NS:
            for tol in TOLS:
                v = wp[(kink, n, tol)]
                w(f"| {label} | {n} | {tol:g} | {v['wall']:.2f} | {v['nsteps']} | "
                  f"{g(v['err'])} | {g(v['err_time'])} | {g(v['energy'])} |")
    w("")
    w("![work-precision](img/simulation-work-precision.png)")
    w("")
    n_mid = 400 if 400 in NS else NS[-1]
    d400 = wp[(KINKS["continuous"], n_mid, 1e-7)]
    k400 = wp[(KINKS["kinked"], n_mid, 1e-7)]
    loosest = {}
    for label, kink in KINKS.items():
        for n in NS:
            ok = [t for t in TOLS if wp[(kink, n, t)]["err_time"] < 0.1 * wp[(kink, n, t)]["err"]]
            loosest[(label, n)] = max(ok) if ok else None
    w("Which setting buys what. The loosest tolerance whose time error is under a tenth of "
      "the chain's (N) error: " + "; ".join(
          f"{label}: " + ", ".join(f"N = {n}: {loosest[(label, n)]:g}" for n in NS)
          for label in KINKS) + ". "
      "The kinked scene at large N, with its fast kink and whip, wants a tighter one. "
      "Each factor 100 in tolerance costs about 1.8 times the steps; each doubling of N "
      "doubles the steps and, once N is in the hundreds, nearly doubles the cost of each. "
      "N buys accuracy (about halving the error per doubling); the tolerance only "
      "has to keep up. The command's default, N = 400 at tol 1e-8, takes a few seconds "
      f"(N = {n_mid} at 1e-7: {d400['wall']:.1f} s continuous, {k400['wall']:.1f} s kinked) and "
      f"gets the motion to {d400['err']:.1%} (continuous) and {k400['err']:.1%} (kinked) "
      "of L, so the deviations from the pseudosolution it reports (tens of percent of L) "
      "are good to about two digits. The chain's energy balance is a cheap check of the "
      "integration: it tracks tol.")
    w("")
    w("## Using it")
    w("")
    w("```")
    w("stringsplice simulate --kink 4/9 -o kinked-sim.h5        # N = 400, tol 1e-8, seconds")
    w("stringsplice simulate --kink 0 --n 1600 --rtol 1e-10 --atol 1e-10 --json")
    w("stringsplice plot kinked-sim.h5 -o figures              # overlay and diagnostics")
    w("```")
    w("")
    w("```python")
    w("from stringsplice.simulate import simulate")
    w("sim = simulate(4/9, scene='sym', n=400, rtol=1e-8, atol=1e-8)")
    w("sim.deviation, sim.free_end_distance, sim.run.tension, sim.pseudo_sigma, "
      "sim.min_tension")
    w("")
    w("from stringsplice.chain import Chain, run_chain      # any towed-end motion")
    w("run = run_chain(Chain(100), tow, theta0, omega0, t0, t1)  # tow(t) -> (3, 2) array")
    w("```")
    w("")
    w("Times outside the open window (-T, T), t1 <= t0, N < 2, tolerances that are not "
      "positive (or rtol below 100 eps) are refused before any work with a one-line "
      "error (exit 2 from the command); an integration that cannot go on raises "
      "`SimulationFailed` (exit 1), naming the simulated time.")
    w("")
    w("### The file (`kind = \"simulate\"`)")
    w("")
    w("Written atomically, with the root provenance, dimension scales and units / long_name "
      "conventions of docs/hdf5-format.md, so `stringsplice.io.read` and "
      "`xarray.open_dataset(path, engine=\"h5netcdf\", group=...)` read it.")
    w("")
    w("| where | what |")
    w("|---|---|")
    w("| root attributes | the provenance; the splice constants and `mu`, `mu_tilde`, "
      "`length` as in solve files; `scene`, `scene_vx`, `scene_vy`; the run: `n`, "
      "`end_mass`, `t0`, `t1`, `rtol`, `atol`, `frames`, `nsteps`, `nfev`, `wall_time`; "
      "the results: `min_tension` (and `_t`, `_s`), `compression` (int8), "
      "`projection_energy`, `max_deviation`, `max_energy_residual` |")
    w("| group `nodes`, dims (t, s), s = j L / N | `x`, `y`, `vx`, `vy` of the chain; "
      "`x_pseudo`, `y_pseudo`, `vx_pseudo`, `vy_pseudo` |")
    w("| group `links`, dims (t, s), s = the link midpoints | `tension` (chain), "
      "`sigma_pseudo`, `theta` (link angle) |")
    w("| group `frames`, dim t | `x_free`, `y_free`, `x_free_pseudo`, `y_free_pseudo` (the "
      "free-end trajectories), `s_m`, `deviation`, `free_end_distance`, `min_tension`, "
      "`kinetic`, `work`, `energy_residual`, `kinetic_pseudo`, `work_pseudo` |")
    w("")
    DOC.write_text("\n".join(md))


if __name__ == "__main__":
    sys.exit(main())
