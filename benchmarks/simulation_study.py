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
#: The conservative order for the error bound of the finest chain: the observed orders
#: between successive N wander (0.5 to 1.6) and cannot justify a Richardson step.
P_MIN = 0.5
#: The free end's acceleration is compared with E after the start-up transient:
SKIP_START = 0.05  # ... from t0 + SKIP_START T on
STARTUP_SPAN, STARTUP_FRAMES, STARTUP_TOL = 0.1, 41, 1e-10
SETTLED = 0.01  # the start-up curves are compared across N from t0 + SETTLED T on
STARTUP_NS = (200, 800, 3200)
START_NS = (100, 400, 1600, 6400, 25600, 102400)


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
        "compressed_t_min": float(sim.t[compressed.any(axis=1)].min())
        if compressed.any() else math.nan,
        "acc_err": sim.free_end_acceleration_error.copy(),
        "relative_energy_residual": sim.relative_energy_residual,
        "pseudo_relative_energy_residual": sim.pseudo_relative_energy_residual,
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


def startup_job(kink: float, n: int) -> dict[str, Any]:
    """The first STARTUP_SPAN T after t0, finely framed: the free end's acceleration."""
    ps = ss.Pseudosolution.from_kink(kink)
    T = ps.half_window
    t0 = -(DEFAULT_START_SPLICE ** 0.75) * T
    sim = simulate_model(ps, n=n, t0=t0, t1=t0 + STARTUP_SPAN * T, frames=STARTUP_FRAMES,
                         rtol=STARTUP_TOL, atol=STARTUP_TOL)
    a_c, a_p = sim.free_end_acceleration, sim.pseudo_free_end_acceleration
    return {"kink": kink, "n": n, "dt": (sim.t - t0) / T, "err": sim.free_end_acceleration_error,
            "ratio": np.hypot(*a_c.T) / np.hypot(*a_p.T), "wall": sim.run.wall_time}


def start_states(kink: float, ns: tuple[int, ...]) -> dict[str, Any]:
    """The projected start on chains up to N = 102400 (no integration): the tension at s_m
    and the free end's acceleration error at t0, and tension profiles near s_m."""
    ps = ss.Pseudosolution.from_kink(kink)
    tow = PseudosolutionTow(ps)
    t0 = -(DEFAULT_START_SPLICE ** 0.75) * ps.half_window
    sm = float(ps.splice_point(t0))
    f0 = ps.evaluate(0.0, t0, ("ax", "ay"))
    a_p = np.array([float(f0["ax"]), float(f0["ay"])])
    rows, curves = [], {}
    for n in ns:
        chain = Chain(n)
        f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
        th, om, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
        tension = chain.tensions(th, om, tow(t0)[2])
        j = int(round(sm * n / ps.params.length))  # node j sits at s_m
        a0 = tension[0] / chain.node_mass[0] * np.array([math.cos(th[0]), math.sin(th[0])])
        rows.append({"n": n, "below": float(tension[j - 1]), "above": float(tension[j]),
                     "towed": float(tension[-1]),
                     "acc_err": float(np.linalg.norm(a0 - a_p) / np.linalg.norm(a_p))})
        keep = np.abs(chain.s_link - sm) < 0.15
        step = max(1, int(np.count_nonzero(keep) // 400))
        curves[n] = (chain.s_link[keep][::step], tension[keep][::step])
    return {"kink": kink, "sm": sm, "rows": rows, "curves": curves,
            "sigma_bulk": float(ps.evaluate(sm, t0, ("sigma",), piece="bulk")["sigma"]),
            "sigma_end": float(ps.evaluate(sm, t0, ("sigma",), piece="end")["sigma"])}


def solver_speed(ns: tuple[int, ...]) -> list[dict[str, float]]:
    """The tension solve: LAPACK dptsv against scipy.linalg.solve_banded on the same
    tridiagonal system (kinked start, best of 7, CPU time), and their largest difference."""
    from scipy.linalg import solve_banded
    from scipy.linalg.lapack import dptsv

    ps = ss.Pseudosolution.from_kink(4 / 9)
    tow = PseudosolutionTow(ps)
    t0 = -0.5 * ps.half_window
    rows = []
    for n in ns:
        chain = Chain(n)
        f = ps.evaluate(chain.s, t0, ("x", "y", "vx", "vy"))
        th, om, _ = chain.project(f["x"], f["y"], f["vx"], f["vy"])
        im = 1.0 / chain.node_mass[:-1]
        diag = im.copy()
        diag[:-1] += im[1:]
        off = -np.cos(np.diff(th)) * im[1:]
        rhs = chain.h * om * om
        a = tow(t0)[2]
        rhs[-1] += math.cos(th[-1]) * a[0] + math.sin(th[-1]) * a[1]
        ab = np.zeros((3, n))
        ab[0, 1:], ab[1], ab[2, :-1] = off, diag, off
        number = max(20, int(2e5 / n))
        t_pt = min(timeit.repeat(lambda d=diag, e=off, b=rhs: dptsv(d, e, b), number=number,
                                 repeat=7, timer=time.process_time)) / number
        t_bd = min(timeit.repeat(lambda m=ab, b=rhs: solve_banded((1, 1), m, b),
                                 number=number, repeat=7, timer=time.process_time)) / number
        x1, x2 = dptsv(diag, off, rhs)[2], solve_banded((1, 1), ab, rhs)
        rows.append({"n": n, "dptsv_us": 1e6 * t_pt, "banded_us": 1e6 * t_bd,
                     "rel_diff": float(np.max(np.abs(x1 - x2)) / np.max(np.abs(x2)))})
    return rows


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
    # No Richardson step: the observed orders wander, so the finest chain is reported as
    # it is, with the bound |X_N - X_N/2| / (2^p - 1) for the smallest order p seen
    # (or P_MIN, if that is smaller): |X_N - X_inf| <= that if the error falls at least
    # as fast as N^-p from here on.
    orders = [r[k] for r in rows for k in ("p_d", "p_d_pre") if k in r]
    p_min = min([P_MIN, *orders])
    factor = 1.0 / (2.0**p_min - 1.0)
    fine, coarse = X[ns[-1]], X[ns[-2]]
    job = jobs[(kink, ns[-1], tol)]
    P = np.stack([job["px"], job["py"]])
    dev_fine = sup(fine - P, axis=-1)
    bound = sup(fine - coarse, axis=-1) * factor
    acc = {n: jobs[(kink, n, tol)]["acc_err"] for n in ns}
    after = (t - t[0] >= SKIP_START * job["T"]) & pre
    return {"rows": rows, "orders": orders, "p_min": p_min, "factor": factor, "fine": fine,
            "dev_fine": dev_fine, "bound": bound, "t": t, "pre": pre, "after": after,
            "acc": acc, "E": job["E"], "T": job["T"]}


def fit_linear(ns: list[float], cost: list[float]) -> tuple[float, float, float]:
    """cost = a + b N by least squares; returns a, b and the largest relative residual."""
    A = np.vstack([np.ones(len(ns)), ns]).T
    (a, b), *_ = np.linalg.lstsq(A, np.array(cost), rcond=None)
    resid = np.max(np.abs(A @ [a, b] - cost) / np.array(cost))
    return float(a), float(b), float(resid)


# ------------------------------------------------------------------------------ figures


def figures(jobs: dict, conv: dict, costs: list, serial_steps: list, smooth: dict,
            profiles: dict, wp: dict, startup: dict, starts: dict) -> list[str]:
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

    # 2. deviation from the pseudosolution against time, per N, the finest with its bound
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, (label, kink) in zip(axs, KINKS.items(), strict=True):
        c = conv[kink]
        t = c["t"] / c["T"]
        for n in NS[:-1]:
            X = stack(jobs[(kink, n, REF_TOL)])
            P = np.stack([jobs[(kink, n, REF_TOL)]["px"], jobs[(kink, n, REF_TOL)]["py"]])
            ax.plot(t, sup(X - P, axis=-1), lw=0.7, label=f"N = {n}")
        ax.plot(t, c["dev_fine"], "k", lw=1.4, label=f"N = {NS[-1]}")
        ax.fill_between(t, c["dev_fine"] - c["bound"], c["dev_fine"] + c["bound"],
                        color="k", alpha=0.25,
                        label=f"N = {NS[-1]} +- |X_{NS[-1]} - X_{NS[-2]}| / "
                              f"(2^{c['p_min']:.2f} - 1)")
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel("t / T")
        ax.set_title(f"{label}: max over s of |X_chain - X_pseudo| / L")
        ax.legend(fontsize=7)
    fig.suptitle("A distance from the pseudosolution, accumulated since t0: not comparable "
                 "with E (a ratio of accelerations)", fontsize=10)
    save(fig, "simulation-deviation.png")

    # 2b. the free end's relative acceleration error, the analogue of E
    fig = Figure(figsize=(11, 8), layout="constrained")
    axs = fig.subplots(2, 2)
    for col, (label, kink) in enumerate(KINKS.items()):
        c = conv[kink]
        t = c["t"] / c["T"]
        ax = axs[0, col]
        for n in NS[2:]:
            ax.semilogy(t, c["acc"][n], lw=1.4 if n == NS[-1] else 0.7,
                        color="k" if n == NS[-1] else None, label=f"N = {n}")
        ax.axhline(c["E"], color="C3", ls=":", label=f"E = {c['E']:.4f}")
        ax.axvspan(t[0], t[0] + SKIP_START, color="C1", alpha=0.2,
                   label=f"start-up, first {SKIP_START:g} T")
        ax.axvline(0, color="0.6", lw=0.6)
        ax.set_xlabel("t / T")
        ax.set_title(f"{label}: |a_chain - a_pseudo| / |a_pseudo| at the free end")
        ax.legend(fontsize=7)
        ax = axs[1, col]
        for n in STARTUP_NS:
            st = startup[(kink, n)]
            ax.plot(st["dt"], st["err"], ".-", ms=3, lw=0.8, label=f"N = {n}")
        ax.axhline(c["E"], color="C3", ls=":", label="E")
        ax.axvline(SKIP_START, color="C1", lw=0.8)
        ax.set_xlabel("(t - t0) / T")
        ax.set_title(f"{label}: the first {STARTUP_SPAN:g} T (tol {STARTUP_TOL:g})")
        ax.legend(fontsize=7)
    save(fig, "simulation-free-end-acceleration.png")

    # 2c. the projected start's tension near s_m, N up to 102400
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, (label, kink) in zip(axs, KINKS.items(), strict=True):
        st = starts[kink]
        for n, (sl, tn) in st["curves"].items():
            ax.plot(sl, tn, lw=0.8, label=f"N = {n}")
        ax.axvline(st["sm"], color="0.6", lw=0.6)
        ax.plot([st["sm"]], [st["sigma_bulk"]], "k^", ms=6, label="pseudosolution sigma^b(s_m)")
        ax.plot([st["sm"]], [st["sigma_end"]], "kv", ms=6, label="pseudosolution A s_m")
        ax.set_xlabel("s")
        ax.set_title(f"{label}: chain tension at t0 near s_m = {st['sm']:.1f}")
        ax.legend(fontsize=7)
    axs[0].set_ylabel("tension")
    save(fig, "simulation-start-tension.png")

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
            tols = [tol for tol in TOLS if wp[(kink, n, tol)]["err"] > 0]  # 0: the reference
            pts = [(wp[(kink, n, tol)]["wall"], wp[(kink, n, tol)]["err"]) for tol in tols]
            dependent = n in NS[-2:]
            ax.loglog(*zip(*pts, strict=True), "o--" if dependent else "o-",
                      mfc="none" if dependent else None,
                      label=f"N = {n}" + (" (not independent)" if dependent else ""))
            for (wall, err), tol in zip(pts, tols, strict=True):
                if n == NS[-1]:
                    ax.annotate(f"{tol:g}", (wall, err), fontsize=6)
        ax.axhline(conv[kink]["bound"].max(), color="k", ls=":", lw=0.8,
                   label=f"B, bound on N = {NS[-1]}'s own error: no accuracy below")
        ax.set_xlabel("wall time of the run (s)")
        ax.set_title(f"{label}: difference from N = {NS[-1]}, tol {REF_TOL:g}")
        ax.legend(fontsize=7)
    axs[0].set_ylabel(f"max |X - X_{NS[-1]}| / L")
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
            note = " (t0: not converged in N)" if i == 0 and kink == 0 else ""
            ln, = ax.plot(job["s_link"], job["tension"][i], lw=0.8,
                          ls=":" if note else "-",
                          label=f"t/T = {job['t'][i] / job['T']:.2f}{note}")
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
    speed = solver_speed(NS)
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
        startup_futs = {pool.submit(startup_job, kink, n): (kink, n)
                        for kink in KINKS.values() for n in STARTUP_NS}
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
        startup = {key: fut.result() for fut, key in startup_futs.items()}
    pool_time = time.perf_counter() - start

    proj = projection_table(KINKS["kinked"], unaligned, (50, 100, 200, 400, 800, 1600, 3200))
    profiles = kink_start_profiles(KINKS["kinked"], (50, 100, 200, 400))
    starts = {kink: start_states(kink, START_NS) for kink in KINKS.values()}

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
        x_ref, bound = conv[kink]["fine"], float(conv[kink]["bound"].max())
        for n in NS:
            for tol in TOLS:
                job = jobs[(kink, n, tol)]
                err = float(sup(stack(job) - x_ref))
                wp[(kink, n, tol)] = {
                    "wall": job["wall"], "nsteps": job["nsteps"], "nfev": job["nfev"],
                    "err": err, "err_bound": err + bound,
                    "err_time": float(sup(stack(job) - stack(jobs[(kink, n, REF_TOL)]))),
                    "energy": job["energy_residual"] / job["energy_scale"],
                }

    for kink, c in conv.items():
        print(f"kink {kink:.4f}: orders {[round(r.get('p_d', math.nan), 2) for r in c['rows']]}"
              f", max dev (N = {NS[-1]}) {c['dev_fine'].max():.4f} +- {c['bound'].max():.1e}"
              f" (p = {c['p_min']:.2f}), t<0 {c['dev_fine'][c['pre']].max():.4f}; "
              f"E = {c['E']:.4f}")
    print("smooth:", {em: [round(r.get("p", math.nan), 2) for r in rows]
                      for em, rows in smooth.items()})
    print("rhs us:", [(r["n"], round(r["us"], 1)) for r in costs])
    total = time.perf_counter() - start
    print(f"pool {pool_time:.0f} s, total {total:.0f} s")
    if args.quick and args.out is None:
        return

    imgs = figures(jobs, conv, costs, serial_steps, smooth, profiles, wp, startup, starts)
    total = time.perf_counter() - start
    write_doc(jobs, conv, conv_unal, smooth, costs, serial_steps, step_costs, wp, proj,
              profiles, imgs, total, args.jobs, startup, starts, speed)
    summary = {
        "command": COMMAND, "seconds": total, "jobs": args.jobs,
        "orders": {str(k): [r.get("p_d") for r in c["rows"]] for k, c in conv.items()},
        "max_deviation_finest": {str(k): float(c["dev_fine"].max()) for k, c in conv.items()},
        "max_deviation_before_t0": {str(k): float(c["dev_fine"][c["pre"]].max())
                                    for k, c in conv.items()},
        "deviation_bound": {str(k): float(c["bound"].max()) for k, c in conv.items()},
        "deviation_bound_order": {str(k): c["p_min"] for k, c in conv.items()},
        "free_end_acceleration_error": {
            str(k): {"t0": float(c["acc"][NS[-1]][0]),
                     "after_start_before_0": [float(np.min(c["acc"][NS[-1]][c["after"]])),
                                              float(np.max(c["acc"][NS[-1]][c["after"]]))]}
            for k, c in conv.items()},
        "start_states": {str(k): v["rows"] for k, v in starts.items()},
        "startup": [{"kink": k[0], "n": k[1], "dt": v["dt"].tolist(), "err": v["err"].tolist()}
                    for k, v in startup.items()],
        "tension_solver": speed,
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
              imgs: list[str], total: float, njobs: int, startup: dict, starts: dict,
              speed: list) -> None:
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
    jk = jobs[(KINKS["kinked"], NS[-1], REF_TOL)]
    pres = j0["pkinetic"] - j0["pkinetic"][0] - j0["pwork"]
    presk = jk["pkinetic"] - jk["pkinetic"][0] - jk["pwork"]
    nf, nc = NS[-1], NS[-2]

    def orders(c: dict, key: str) -> list[float]:
        return [r[key] for r in c["rows"] if key in r]

    def span(v: list[float] | np.ndarray, fmt: str = ".2f") -> str:
        return f"{min(v):{fmt}} to {max(v):{fmt}}"

    def acc_stats(c: dict) -> dict[str, Any]:
        a, a2 = c["acc"][nf], c["acc"][nc]
        post = ~c["pre"] & np.isfinite(a)
        ta = c["t"][c["after"]] / c["T"]
        tail = int(np.argmax(a[c["after"]])) == 0  # the max is the first frame kept
        return {"tail": tail, "t0": float(a[0]), "lo": float(a[c["after"]].min()),
                "hi": float(a[c["after"]].max()),
                "t_lo": float(ta[np.argmin(a[c["after"]])]),
                "t_hi": float(ta[np.argmax(a[c["after"]])]),
                "conv": float(np.max(np.abs(a - a2)[c["after"]])),
                "post_lo": float(a[post].min()), "post_hi": float(a[post].max()),
                "post_conv": float(np.max(np.abs(a - a2)[post] / a[post]))}

    A0, Ak = acc_stats(c0), acc_stats(ck)
    s0, sk = starts[KINKS["continuous"]], starts[KINKS["kinked"]]

    def startup_peak(kink: float) -> dict[str, Any]:
        runs = [startup[(kink, n)] for n in STARTUP_NS]
        top = runs[-1]
        first = (top["dt"] > 0) & (top["dt"] <= SKIP_START)
        i = int(np.argmax(np.where(first, top["err"], -np.inf)))
        late = top["dt"] >= SETTLED
        spread = {r["n"]: float(np.max(np.abs(r["err"] - top["err"])[late])) for r in runs[:-1]}
        return {"peak": float(top["err"][i]), "at": float(top["dt"][i]),
                "ratio0": float(top["ratio"][0]), "ratio_peak": float(top["ratio"][i]),
                "ratio_settled": float(np.interp(SETTLED, top["dt"], top["ratio"])),
                "at_skip": float(np.interp(SKIP_START, top["dt"], top["err"])),
                "spread": spread}

    S0, Sk = startup_peak(KINKS["continuous"]), startup_peak(KINKS["kinked"])
    w("## Findings")
    w("")
    w(f"* The chain converges at about first order over the window (orders between successive "
      f"N: {span(orders(c0, 'p_d'))} for continuous tangents, {span(orders(ck, 'p_d'))} "
      f"kinked); before t = 0 the kinked scene converges at only "
      f"{span(orders(ck, 'p_d_pre'), '.1f')}. Smooth motions converge at second order. The "
      "orders wander too much for a Richardson extrapolation, so the finest chain "
      f"(N = {nf}) is reported as it is, with the conservative bound "
      f"|X_{nf} - X_{nc}| / (2^p - 1), p = {c0['p_min']:.2f} (continuous) and "
      f"{ck['p_min']:.2f} (kinked; the smallest order observed, or {P_MIN:g}): "
      f"+-{c0['bound'].max():.1e} L and +-{ck['bound'].max():.1e} L.")
    w(f"* The real string leaves the pseudosolution from the start. By t = 0, when the "
      f"splice point reaches the free end, max_s |X - X_pseudo| / L is "
      f"{c0['dev_fine'][pre0].max():.4f} +- {c0['bound'][pre0].max():.4f} (continuous "
      f"tangents) and {ck['dev_fine'][prek].max():.4f} +- {ck['bound'][prek].max():.4f} "
      f"(kink 4/9); over the whole window it reaches {c0['dev_fine'].max():.4f} +- "
      f"{c0['bound'].max():.4f} and {ck['dev_fine'].max():.4f} +- {ck['bound'].max():.4f}. "
      "This is a distance accumulated since t0, not a quantity E bounds.")
    w(f"* What E measures, a relative error of accelerations in the end piece, measured at "
      f"the free end, |a_chain - a_pseudo| / |a_pseudo| (E = {c0['E']:.4f} for both): at t0 "
      f"itself, from the starting data, {Ak['t0']:.2f} for the kinked splice and "
      f"{A0['t0']:.2f} for continuous tangents (still growing with N: "
      f"{s0['rows'][0]['acc_err']:.2f} at N = {s0['rows'][0]['n']}, "
      f"{s0['rows'][-1]['acc_err']:.2f} at N = {s0['rows'][-1]['n']}; below). A start-up "
      f"transient follows (up to {Sk['peak']:.2f} kinked and {S0['peak']:.2f} continuous "
      f"in the first {SKIP_START:g} T; N = {STARTUP_NS[-2]} and {STARTUP_NS[-1]} agree "
      f"to {max(Sk['spread'][STARTUP_NS[-2]], S0['spread'][STARTUP_NS[-2]]):.2f} from "
      f"t0 + {SETTLED:g} T on: real dynamics from starting data that are not a solution). "
      f"From t0 + {SKIP_START:g} T to t = 0: {A0['lo']:.2f} to "
      f"{A0['hi']:.2f} for continuous tangents ({A0['lo'] / c0['E']:.1f} to "
      f"{A0['hi'] / c0['E']:.1f} times E) and {Ak['lo']:.2f} to {Ak['hi']:.2f} kinked "
      f"({Ak['lo'] / ck['E']:.1f} to {Ak['hi'] / ck['E']:.1f} times E). After t = 0 the "
      "free end whips round and its acceleration is a grid-scale quantity, not converged.")
    w(f"* The pseudosolution does not conserve energy: the work its towed end does and its "
      f"kinetic energy change differ by up to {np.max(np.abs(pres)):.3f} (continuous) and "
      f"{np.max(np.abs(presk)):.3f} (kinked), {j0['pseudo_relative_energy_residual']:.0%} and "
      f"{jk['pseudo_relative_energy_residual']:.0%} of its largest kinetic energy. Its bulk "
      "alone balances exactly (tests/test_simulate.py), so the imbalance is the end piece's "
      "and the splice's. The chain balances to the integrator's tolerance (at most "
      f"{max(j['relative_energy_residual'] for k, j in jobs.items() if k[2] == REF_TOL):.0e} "
      f"of its kinetic energy at tol {REF_TOL:g}).")
    w(f"* The kink the pseudosolution carries breaks the jump condition (eq. jump): a kink "
      f"moving through a string at ds_m/dt needs sigma = mu (ds_m/dt)^2 = "
      f"{profiles['mu_sdot2']:.2f} on both sides, and the pseudosolution has "
      f"{profiles['sigma_end']:.2f} | {profiles['sigma_bulk']:.2f}. The chain, started from "
      f"it, has tension {profiles['chain_below']:.2f} at the kink, so its kink travels at "
      f"sqrt({profiles['chain_below']:.2f}/mu) = {math.sqrt(profiles['chain_below']):.2f} "
      f"through the material, not {math.sqrt(profiles['mu_sdot2']):.2f}, and falls behind; "
      f"its end piece is pulled harder (slope {profiles['chain_slope']:.2f} against "
      f"{profiles['pseudo_slope']:.2f}).")
    comp = [j for k, j in jobs.items() if k[2] == REF_TOL and j["compressed_frames"]]
    if comp:
        t_first = min(j["compressed_t_min"] / j["T"] for j in comp)
        fine_links = max(round(j["compressed_s_max"] * j["n"] + 0.5) for j in comp
                         if j["n"] >= 200)
        w(f"* Compression: brief, from t = {t_first:+.2f} T on (after the end has whipped "
          f"round), in the first {fine_links} links at the free end for N >= 200; nowhere "
          "else. The pseudosolution's own stress is never negative.")
    w("")
    w("## The model")
    w("")
    w("* **Chain.** Nodes at s_j = jL/N (node 0 the free end, node N the towed end), links of "
      "length h = L/N, the N link angles and their rates as the state, so every link keeps "
      "its length to rounding. Tensions solve the tridiagonal system obtained by "
      "differentiating each link's constraint twice, with the towed end's prescribed "
      "acceleration in the last row and no tension beyond the free end; the matrix is "
      "symmetric positive definite, so LAPACK's `dptsv` solves it in O(N) ("
      + span([r["banded_us"] / r["dptsv_us"] for r in speed], ".1f")
      + f" times faster than `solve_banded` for N = {speed[0]['n']} to {speed[-1]['n']}, "
      f"answers within {max(r['rel_diff'] for r in speed):.0e} of each other). The tests "
      "check the right-hand side against an independent dense chain in full coordinates "
      "with Lagrange multipliers. DOP853 at rtol = atol = tol, its first step turning no "
      "link by more than 0.1 rad.")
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
      "and the observed order wanders between successive pairs of N "
      f"({span(orders(c0, 'p_d'))} and {span(orders(ck, 'p_d'))} over the window, "
      f"{span(orders(c0, 'p_d_pre'))} and {span(orders(ck, 'p_d_pre'))} before t = 0). "
      "With orders that wander, neither a Richardson extrapolation nor an error estimate "
      "from the last pair's order is justified; what the table does support is a bound "
      "with the smallest order seen. The differences between the two finest chains are "
      f"{c0['dev_fine'].max() / c0['rows'][-1]['d']:.0f} (continuous) and "
      f"{ck['dev_fine'].max() / ck['rows'][-1]['d']:.0f} (kinked) times smaller than the "
      "largest distance to the pseudosolution, which is what this study is after.")
    w("")
    if conv_unal:
        w("Starting where the kink is not at a node (t0 = -0.9 T, where s_m N/L has an "
          "erratic fractional part) still converges, less regularly: d = " +
          ", ".join(f"{g(r['d'])} (N = {r['n']})" for r in conv_unal) + ".")
        w("")
    w("## The pseudosolution against the real string")
    w("")
    w(f"Reported: the finest chain, N = {nf} at tol {REF_TOL:g}, with the bound "
      f"B(t) = max_s |X_{nf} - X_{nc}| / (2^p - 1) on its own error, p the smallest order "
      f"observed in the table above or {P_MIN:g} if that is smaller (p = {c0['p_min']:.2f} "
      f"continuous, {ck['p_min']:.2f} kinked: B = {c0['factor']:.2f} and "
      f"{ck['factor']:.2f} times the last difference). B holds if the error keeps falling "
      f"at least as fast as N^-p beyond N = {nf}; it is not an independent measurement.")
    w("")
    w("| | max over the window of max_s abs(X - X_pseudo)/L | same, t < 0 | at t1 | B, max "
      "over the window |")
    w("|---|---|---|---|---|")
    for label, c in (("continuous", c0), ("kinked", ck)):
        w(f"| {label} | {c['dev_fine'].max():.4f} +- {c['bound'].max():.4f} | "
          f"{c['dev_fine'][c['pre']].max():.4f} +- {c['bound'][c['pre']].max():.4f} | "
          f"{c['dev_fine'][-1]:.4f} +- {c['bound'][-1]:.4f} | {c['bound'].max():.1e} |")
    w("")
    w("This distance starts at 0 and accumulates; E is a ratio of accelerations, so the two "
      "are not to be compared (the plot has no E line). E's analogue is below.")
    w("")
    w("![deviation](img/simulation-deviation.png)")
    w("")
    idx = np.linspace(0, FRAMES - 1, 9).round().astype(int)
    w(f"The same at nine frames, N = {nf} with B, and the free end's relative acceleration "
      f"error |a_chain - a_pseudo| / |a_pseudo| at N = {nc} and {nf} (undefined at t = 0, "
      "where the pseudosolution's end acceleration A(t) ~ |t|^(-2/3) is infinite):")
    w("")
    w(f"| t / T | continuous dev | accel. error N = {nc} | N = {nf} | kinked dev | "
      f"accel. error N = {nc} | N = {nf} |")
    w("|---|---|---|---|---|---|---|")
    for i in idx:
        w(f"| {c0['t'][i] / c0['T']:+.3f} | {c0['dev_fine'][i]:.4f} +- {c0['bound'][i]:.4f} | "
          f"{c0['acc'][nc][i]:.3f} | {c0['acc'][nf][i]:.3f} | "
          f"{ck['dev_fine'][i]:.4f} +- {ck['bound'][i]:.4f} | {ck['acc'][nc][i]:.3f} | "
          f"{ck['acc'][nf][i]:.3f} |")
    w("")
    w("### The free end's acceleration, against E")
    w("")
    w("E (eq. properr) is the relative size of the force imbalance on the pseudosolution's end "
      "piece, |mu d^2X/dt^2 - d/ds(sigma dX/ds)| over |d/ds(sigma dX/ds)|. The fair "
      "measurement against the real string is the same kind of ratio: the chain's free-end "
      "acceleration T_0 e_0 / m_0 against the pseudosolution's, "
      "|a_chain - a_pseudo| / |a_pseudo|, at s = 0 (both files and `stringsplice simulate` "
      "report it).")
    w("")
    w("![free-end acceleration](img/simulation-free-end-acceleration.png)")
    w("")
    w("| | E | at t0 | start-up peak (0 < t - t0 <= "
      f"{SKIP_START:g} T) | t0 + {SKIP_START:g} T <= t < 0 | in units of E | "
      f"max change N = {nc} -> {nf} there |")
    w("|---|---|---|---|---|---|---|")
    for label, c, A, S in (("continuous", c0, A0, S0), ("kinked", ck, Ak, Sk)):
        w(f"| {label} | {c['E']:.4f} | {A['t0']:.3f} | {S['peak']:.2f} at t0 + "
          f"{S['at']:.4f} T | {A['lo']:.3f} to {A['hi']:.3f} | {A['lo'] / c['E']:.1f} to "
          f"{A['hi'] / c['E']:.1f} | {A['conv']:.1e} |")
    w("")
    w(f"* **At t0** the value comes from the starting data alone (the pseudosolution's shape "
      f"and velocity, projected). For the kinked splice it has converged "
      f"({sk['rows'][1]['acc_err']:.4f} at N = {sk['rows'][1]['n']}, "
      f"{sk['rows'][-1]['acc_err']:.4f} at N = {sk['rows'][-1]['n']}); for continuous "
      "tangents it has not (next section).")
    w(f"* **Start-up.** Right after t0 the chain's free-end acceleration changes fast: "
      f"|a_chain| / |a_pseudo| goes from {Sk['ratio0']:.2f} at t0 to {Sk['ratio_peak']:.2f} "
      f"at t0 + {Sk['at']:.4f} T and {Sk['ratio_settled']:.2f} at t0 + {SETTLED:g} T "
      f"(kinked), and from {S0['ratio0']:.2f} to {S0['ratio_settled']:.2f} by "
      f"t0 + {SETTLED:g} T (continuous); the error is {Sk['at_skip']:.2f} and "
      f"{S0['at_skip']:.2f} at t0 + {SKIP_START:g} T. From t0 + {SETTLED:g} T on, the "
      f"curves of N = {' and '.join(str(n) for n in STARTUP_NS[:-1])} differ from "
      f"N = {STARTUP_NS[-1]}'s by at most "
      + " and ".join(f"{max(Sk['spread'][n], S0['spread'][n]):.3f}" for n in STARTUP_NS[:-1])
      + f" respectively (lower panels, tol {STARTUP_TOL:g}; the coarsest oscillates about "
      "the others): the transient is not a grid effect but the real string's "
      "answer to starting data that do not satisfy its equations, a transient the "
      "comparison with E should leave out.")
    w(f"* **Until t = 0** the error stays {span([A0['lo'], A0['hi']])} (continuous) and "
      f"{span([Ak['lo'], Ak['hi']])} (kinked): {A0['lo'] / c0['E']:.1f} to "
      f"{A0['hi'] / c0['E']:.1f} and {Ak['lo'] / ck['E']:.1f} to {Ak['hi'] / ck['E']:.1f} "
      f"times E, lowest at t = {A0['t_lo']:+.3f} T and {Ak['t_lo']:+.3f} T, highest at "
      f"{A0['t_hi']:+.3f} T and {Ak['t_hi']:+.3f} T"
      + "".join(f" ({label}: the first frame kept, the start-up's tail)"
                for label, A in (("continuous", A0), ("kinked", Ak)) if A["tail"])
      + ". Both accelerations grow as t -> 0-, the "
      "pseudosolution's without bound (A(t) ~ |t|^(-2/3)); for continuous tangents the "
      "chain's is the larger until their magnitudes cross, which is where the low end "
      "comes from, and the smaller after.")
    w(f"* **After t = 0** the free end whips round; its acceleration at N = {nf} ranges over "
      f"{A0['post_lo']:.2g} to {A0['post_hi']:.3g} (continuous) and {Ak['post_lo']:.2g} to "
      f"{Ak['post_hi']:.3g} (kinked) times the pseudosolution's, and changes by up to "
      f"{max(A0['post_conv'], Ak['post_conv']):.0%} of itself from N = {nc} to {nf}: a "
      "grid-scale quantity (the tip's compression, below), not a measurement.")
    w("")
    w("### The start for continuous tangents converges slowly")
    w("")
    w("At t0 the chain's tension (and with it the free end's acceleration, T_0 / m_0 at the "
      "tip) comes from one tridiagonal solve on the projected start, so it can be followed to "
      "N = 102400 without integrating. Tension at the link below s_m and the free end's "
      "acceleration error at t0:")
    w("")
    w("| N | continuous T(s_m) | order | accel. error | kinked T(s_m) | accel. error |")
    w("|---|---|---|---|---|---|")
    for i, (r0, rk) in enumerate(zip(s0["rows"], sk["rows"], strict=True)):
        p = ""
        if i >= 2:
            d1 = s0["rows"][i - 1]["below"] - s0["rows"][i - 2]["below"]
            d2 = r0["below"] - s0["rows"][i - 1]["below"]
            p = f"{math.log2(d1 / d2) / math.log2(r0['n'] / s0['rows'][i - 1]['n']):.2f}"
        w(f"| {r0['n']} | {r0['below']:.4f} | {p} | {r0['acc_err']:.4f} | {rk['below']:.4f} | "
          f"{rk['acc_err']:.4f} |")
    w("")
    w(f"(sigma^b(s_m) = {s0['sigma_bulk']:.4f}; order = log2 of successive differences per "
      "doubling of N.) For continuous tangents s_m is the bulk's critical point at every t "
      "(c = 0, where w = 0), the curvature there diverges like kappa^2 ~ 1/(s - s_m), and "
      "the chain's tension near it converges at an order below 0.3 that is still falling, "
      "and drags the whole profile with it (figure): at t0 neither the tension nor the free "
      "end's acceleration is known to better than several percent, and their limits cannot "
      "be read off these N. The kinked start, "
      "whose s_m is not a critical point, converges at once. The defect lasts only an "
      f"instant: from t0 + {SETTLED:g} T on the acceleration error curves of "
      f"N = {STARTUP_NS[-2]} and {STARTUP_NS[-1]} agree to "
      f"{S0['spread'][STARTUP_NS[-2]]:.3f} (start-up, above), and the positions converge as "
      "in the table of the convergence section.")
    w("")
    w("![start tension](img/simulation-start-tension.png)")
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
    w(f"The tension the chain finds at t0 (right panel) converges with N: "
      f"{profiles['chain_below']:.3f} | {profiles['chain_above']:.3f} in the links either "
      f"side of s_m at N = {max(profiles['chains'])}, where the pseudosolution's jumps from "
      f"A s_m = {profiles['sigma_end']:.3f} to sigma^b = {profiles['sigma_bulk']:.3f}. "
      "(That the chain's two values agree says little by itself: neighbouring links of any "
      "chain differ by O(h).) What rules the pseudosolution's kink out is the jump "
      "condition. With [v] = -ds_m/dt [t] (continuity of position at a moving kink), eq. "
      "jump reads sigma^b t^b - sigma^e t^e = mu (ds_m/dt)^2 (t^b - t^e), and for a non-zero "
      "kink (t^b and t^e independent) both sides must match term by term: "
      "sigma^b = sigma^e = mu (ds_m/dt)^2. A string can carry a kink only with the same "
      "tension on both sides, and only if the kink moves through the material at the wave "
      "speed sqrt(sigma/mu). The pseudosolution has neither: its tensions differ, and "
      f"mu (ds_m/dt)^2 = {profiles['mu_sdot2']:.3f} exceeds both. (In general "
      "mu (ds_m/dt)^2 = (1 + c^2) sigma^b(s_m) at every t, from eqs. sm and the bulk stress: "
      "the splice point runs at exactly the bulk's wave speed sqrt(sigma^b/mu) for "
      "continuous tangents, and faster for any kink.) The chain's kink obeys the condition: "
      f"it moves at sqrt({profiles['chain_below']:.3f}/mu) = "
      f"{math.sqrt(profiles['chain_below']):.2f} through the material against "
      f"ds_m/dt = {math.sqrt(profiles['mu_sdot2']):.2f}, and falls behind the "
      "pseudosolution's splice point (at t = 0 the kinked chain's tension below still jumps "
      "close to the free end: its kink has not arrived yet). The end piece is pulled harder "
      f"than in the pseudosolution (d sigma/ds = {profiles['chain_slope']:.3f} against A = "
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
    comp = [j for k, j in jobs.items() if k[2] == REF_TOL and j["compressed_frames"]]
    if comp:
        t_first = min(j["compressed_t_min"] / j["T"] for j in comp)
        links = {j["n"]: round(j["compressed_s_max"] * j["n"] + 0.5) for j in comp}
        fine_links = max(v for n, v in links.items() if n >= 200)
        coarse = {n: v for n, v in links.items() if n < 200 and v > fine_links}
        w(f"Compression appears only from t = {t_first:+.3f} T on, after the end has whipped "
          f"round, and for N >= 200 only in the first {fine_links} links at the free end"
          + ("" if not coarse else " (" + ", ".join(
              f"the first {v} at N = {n}" for n, v in sorted(coarse.items())) + ")")
          + ", where the tension is small anyway. Its depth does not settle as N grows (it is "
          "a grid-scale event at the tip, where the string equations have no bending "
          "stiffness to smooth the whip), so read it as a flag, not a number: the string "
          "model assumes sigma >= 0, and this is where the model and its discretization are "
          "least trustworthy. Everywhere else the tension is positive; the pseudosolution's "
          "own stress is never negative.")
        w("")
    w("After the kink has reflected, the kinked chain's tension carries grid-scale ripples "
      "(upper right), another sign of the moving kink being resolved link by link; the "
      "positions still converge. The dotted t0 curve of the continuous case (upper left) is "
      "the start whose tension near s_m has not converged in N (above).")
    w("")
    rel_chain = max(j["relative_energy_residual"] for k, j in jobs.items() if k[2] == REF_TOL)
    w("Energy: the chain's KE(t) - KE(t0) - W(t) stays at the integrator's tolerance (at most "
      f"{rel_chain:.1e} of its largest kinetic energy at tol {REF_TOL:g}; the speed table "
      "below has every tolerance). The continuum pseudosolution does not balance: its "
      "kinetic energy change differs from the work its towed end's tension does by up to "
      f"{np.max(np.abs(pres)):.3f} (continuous) and {np.max(np.abs(presk)):.3f} (kinked), "
      f"{j0['pseudo_relative_energy_residual']:.0%} and "
      f"{jk['pseudo_relative_energy_residual']:.0%} of its largest kinetic energy "
      f"({j0['pkinetic'].max():.2f} and {jk['pkinetic'].max():.2f}); the mismatch is "
      "symmetric in t and returns to zero at t1 = -t0 (KE is even in t and the tow's power "
      "odd, for the sym scene). The bulk balances on its own (d/dt of its kinetic energy = "
      "the tow's power minus the flux sigma t.v + (ds_m/dt) mu |v|^2 / 2 out through the "
      "splice point, to 1e-9 in the tests), so the imbalance sits in the end piece and at "
      "the splice.")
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
    decades = math.log10(TOLS[0] / TOLS[-1])
    w(f"The number of steps grows in proportion to N at every tolerance ({ratio:.0f} times "
      f"more steps for {n_hi // n_lo} times the links, kinked, tol {REF_TOL:g}), and like "
      f"tol^(-{math.log10(tol_ratio) / decades:.2f}) at fixed N ({tol_ratio:.1f} times more "
      f"from {TOLS[0]:g} to {TOLS[-1]:g} at N = {n_hi}; DOP853 is of order 8, tol^(-1/8) = "
      f"tol^(-0.125)). So the step is set by accuracy, not by stability, even at "
      f"{TOLS[0]:g}; that it still shrinks like h suggests the motion holds features moving "
      "on the grid's time scale h / sqrt(sigma/mu) (the resolved kink, the whip at the tip). "
      "A run therefore costs O(N^2): linear per step, linear in steps.")
    w("")
    w("![cost](img/simulation-cost.png)")
    w("")
    w("## Speed against accuracy")
    w("")
    w(f"diff = max over frames and common nodes of |X - X_{nf}| / L, the difference from the "
      f"finest chain at tol {REF_TOL:g}; bound = diff + B, B = max over the window of the "
      f"finest chain's own error bound ({c0['bound'].max():.1e} continuous, "
      f"{ck['bound'].max():.1e} kinked), so that |X - X_true| / L <= bound (triangle "
      f"inequality); time err = the difference from the same N at tol {REF_TOL:g}; "
      "energy = max |KE - KE0 - W| / max KE. Rows marked * are not independent of the "
      f"reference: for N = {nf} diff is the time error alone, and for N = {nc} at "
      f"{REF_TOL:g} it is the very difference B is made from; for them only the bound column "
      "means anything, and it is mostly B.")
    w("")
    w("| scene | N | tol | wall (s) | steps | diff | bound | time err | energy |")
    w("|---|---|---|---|---|---|---|---|---|")
    for label, kink in KINKS.items():
        for n in NS:
            for tol in TOLS:
                v = wp[(kink, n, tol)]
                star = " *" if n in (nc, nf) else ""
                w(f"| {label} | {n}{star} | {tol:g} | {v['wall']:.2f} | {v['nsteps']} | "
                  f"{g(v['err'])} | {g(v['err_bound'])} | {g(v['err_time'])} | "
                  f"{g(v['energy'])} |")
    w("")
    w("![work-precision](img/simulation-work-precision.png)")
    w("")
    n_mid = 400 if 400 in NS else NS[-1]
    d400 = wp[(KINKS["continuous"], n_mid, 1e-7)]
    k400 = wp[(KINKS["kinked"], n_mid, 1e-7)]
    loosest: dict[tuple[str, int], str] = {}
    for label, kink in KINKS.items():
        for n in NS:
            ok = [t for t in TOLS
                  if wp[(kink, n, t)]["err_time"] < 0.1 * wp[(kink, n, t)]["err_bound"]]
            loosest[(label, n)] = f"{max(ok):g}" if ok else "none"
    # steps per factor 100 in tolerance, per doubling of N; the error per doubling of N
    per100 = [(wp[(k, n, TOLS[-1])]["nsteps"] / wp[(k, n, TOLS[0])]["nsteps"])
              ** (2 / decades) for k in KINKS.values() for n in NS]
    per2n = [wp[(k, NS[i + 1], t)]["nsteps"] / wp[(k, NS[i], t)]["nsteps"]
             for k in KINKS.values() for t in TOLS for i in range(len(NS) - 1)]
    st_n = {r["n"]: r["ms"] for r in serial_steps}
    cost2n = [st_n[2 * n] / st_n[n] for n in st_n if 2 * n in st_n and n >= 400]
    indep = [n for n in NS if n < nc]
    err2n = [wp[(k, indep[i], REF_TOL)]["err"] / wp[(k, indep[i + 1], REF_TOL)]["err"]
             for k in KINKS.values() for i in range(len(indep) - 1)]
    w("Which setting buys what. The loosest tolerance whose time error is under a tenth of "
      "the bound on the chain's error: " + "; ".join(
          f"{label}: " + ", ".join(f"N = {n}: {loosest[(label, n)]}" for n in NS)
          for label in KINKS) + ". "
      + ("The kinked scene at large N, with its fast kink and whip, wants a tighter one. "
         if loosest[("kinked", NS[-1])] != loosest[("kinked", NS[0])] else "")
      + f"Each factor 100 in tolerance costs {span(per100)} times the steps; each doubling of "
      f"N multiplies the steps by {span(per2n)} and, for N >= 400, the cost of each by "
      f"{span(cost2n)}. N buys accuracy"
      + (f" (the difference from N = {nf} falls by {span(err2n, '.1f')} times per doubling "
         f"for N = {indep[0]} to {indep[-1]})" if err2n else "")
      + "; the tolerance only has to keep up. The command's default, N = 400 at tol 1e-8, "
      f"takes seconds (N = {n_mid} at 1e-7: {d400['wall']:.1f} s continuous, "
      f"{k400['wall']:.1f} s kinked) "
      f"and gets the motion to within {d400['err_bound']:.1%} (continuous) and "
      f"{k400['err_bound']:.1%} (kinked) of L, so the deviations from the pseudosolution "
      "it reports (tens of percent of L) are good to one or two digits. The chain's energy "
      "balance is a cheap check of the integration: it tracks tol.")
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
    w("sim.deviation, sim.free_end_distance, sim.free_end_acceleration_error, "
      "sim.run.tension, sim.pseudo_sigma, sim.min_tension, sim.relative_energy_residual")
    w("")
    w("from stringsplice.chain import Chain, run_chain      # any towed-end motion")
    w("run = run_chain(Chain(100), tow, theta0, omega0, t0, t1)  # tow(t) -> (3, 2) array")
    w("```")
    w("")
    w("Times outside the open window (-T, T), t1 <= t0, N < 2, tolerances that are not "
      "positive (or rtol below 100 eps) are refused before any work with a one-line "
      "error (exit 2 from the command); an integration that cannot go on raises "
      "`SimulationFailed` (exit 1), naming the simulated time. The command warns on stderr, "
      "one line each, when a link was compressed, when E > 1 (near kink pi/2, where the "
      "pseudosolution is no approximation: at kink 1.5707963, E = 5e7 and T = 2.4e-8), and "
      "when the chain's energy balance is off by more than 1e-3 of its kinetic energy.")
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
      "`projection_energy`, `max_deviation`, `max_energy_residual`, "
      "`max_relative_energy_residual` and `max_relative_pseudo_energy_residual` (over the "
      "largest kinetic energy), `free_end_acceleration_error_t0` |")
    w("| group `nodes`, dims (t, s), s = j L / N | `x`, `y`, `vx`, `vy` of the chain; "
      "`x_pseudo`, `y_pseudo`, `vx_pseudo`, `vy_pseudo` |")
    w("| group `links`, dims (t, s), s = the link midpoints | `tension` (chain), "
      "`sigma_pseudo`, `theta` (link angle) |")
    w("| group `frames`, dim t | `x_free`, `y_free`, `x_free_pseudo`, `y_free_pseudo` (the "
      "free-end trajectories), `ax_free`, `ay_free`, `ax_free_pseudo`, `ay_free_pseudo` "
      "(the free ends' accelerations; the pseudosolution's is infinite at t = 0), "
      "`free_end_acceleration_error` (NaN at t = 0), `s_m`, `deviation`, "
      "`free_end_distance`, `min_tension`, `kinetic`, `work`, `energy_residual`, "
      "`kinetic_pseudo`, `work_pseudo` |")
    w("")
    DOC.write_text("\n".join(md))


if __name__ == "__main__":
    sys.exit(main())
