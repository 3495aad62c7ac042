"""The classical checks of bending and stretch (``python -m studies.bending classical``):
the same runs as tests/test_bending.py, at more N, cached in studies/bending.json."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

Cached = Callable[[str, str, Callable[[], dict[str, Any]]], dict[str, Any]]
CANTILEVER_NS = (25, 50, 100, 200)
STATIC_NS = (25, 50, 100, 200, 400)
STRETCHES = (1e2, 1e3, 1e4)
PULSE_NS = (100, 200, 400)
LIMIT_EIS = (1e-5, 1e-6, 1e-7, 1e-8)
LIMIT_EAS = (1e3, 1e4, 1e5, 1e6)


def cantilever(n: int, k: int) -> dict[str, Any]:
    from test_bending import cantilever_period  # the test's own measurement

    period, exact = cantilever_period(n, k)
    return {"n": n, "mode": k + 1, "period": period, "exact": exact,
            "error": period / exact - 1}


def static(n: int) -> dict[str, Any]:
    from test_bending import static_cantilever

    from stringsplice.chain import Chain

    ei, g = 0.01, 1e-5
    chain = Chain(n, gravity=g, bending=ei, towed_end="clamped", clamp_angle=0.0)
    _, y = chain.positions(static_cantilever(chain), np.zeros(2))
    delta = g / (8 * ei)
    return {"n": n, "deflection": float(-y[0]), "exact": delta,
            "error": float(-y[0] / delta - 1)}


def hanging_stretch(ea: float, n: int = 100) -> dict[str, Any]:
    """The hanging chain started unstrained at rest (a step load, through the forced step
    as tests/test_bending.py does): its tip stretch averaged over 8 axial periods."""
    from stringsplice import rattle
    from stringsplice.chain import Chain
    from stringsplice.forces import ElasticForces

    chain = Chain(n, gravity=1.0, stretch=ea)
    t1 = 8 * 4.0 / math.sqrt(ea)
    t = np.linspace(0.0, t1, 2001)
    z0 = (-1j * (1.0 - chain.s)).astype(complex)
    st = rattle.State(z0, np.zeros(n + 1, complex), np.zeros(n), np.zeros(n))
    geo = rattle.Geometry(chain.links, 1.0 / chain.node_mass[:-1], chain.mu, 1.0)
    res = rattle.integrate(geo, lambda _: np.zeros((3, 2)), st, t, 0.0, courant=0.5,
                           max_turn=0.1, max_step=math.inf, forces=ElasticForces(chain))
    stretch = -res.y[:-1, 0] - 1.0
    exact = 1.0 / (2 * ea)
    return {"ea": ea, "n": n, "mean": float(np.mean(stretch)), "exact": exact,
            "error": float(np.mean(stretch) / exact - 1), "max_over_exact":
            float(np.max(stretch) / exact), "nsteps": res.nsteps}


def pulse(n: int, ea: float = 100.0) -> dict[str, Any]:
    from test_bending import crossings, smooth_pull

    from stringsplice.chain import Chain
    from stringsplice.integrators import run_chain

    ramp, v0 = 0.01, 0.1
    t = np.linspace(0.0, 0.15, 1501)
    run = run_chain(Chain(n, stretch=ea), smooth_pull(v0, ramp), np.zeros(n), np.zeros(n),
                    0.0, 0.15, t_eval=t)
    arrival = float(crossings(t, run.vx[:, 0] - v0)[0])
    exact = 1.0 / math.sqrt(ea) + ramp / 2
    return {"n": n, "ea": ea, "arrival": arrival, "exact": exact, "error": arrival - exact}


def limit(**elastic: float) -> dict[str, Any]:
    """Kink 0, N = 400, the default window: the run's numbers against the flexible rigid
    chain's at N = 400 (its max distance over the window and at t = 0, the same
    numbers). The rigid runs (the reference and the bending ones) at courant 0.05, so
    that RATTLE's own time error (3.6e-5 at t = 0 at 0.5) stays below the distances; the
    stretchy ones at the default 0.5 of their far shorter axial limit."""
    from stringsplice.integrators import Rattle
    from stringsplice.measures import of_simulation
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import simulate_model

    model = Pseudosolution.from_kink(0.0)
    fine = Rattle(courant=0.05)
    base = simulate_model(model, n=400, integrator=fine)
    integrator = fine if "bending" in elastic else Rattle()
    sim = simulate_model(model, n=400, integrator=integrator,
                         **elastic)  # type: ignore[arg-type]
    m = of_simulation(model, sim)
    r = sim.run
    gap = np.hypot(r.x - base.run.x, r.y - base.run.y)
    return {**elastic, "max_distance": float(np.max(gap)),
            "distance_t0": float(np.max(gap[r.t.size // 2])),
            "max_tip_speed": r.tip_max_speed, "max_tip_speed_t": r.tip_max_time,
            "deviation_at_zero": m.deviation_at_zero,
            "free_end_acceleration_error": m.free_end_acceleration_error,
            "nsteps": r.nsteps, "wall_time": r.wall_time}


def start_energy(n: int, ei: float = 1e-4) -> dict[str, Any]:
    """The rod's bending energy at t0 on kink 0's start, and its largest turning angle
    (at the splice point s_m(t0), where the bulk's curvature is singular)."""
    from stringsplice.chain import Chain
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    ps = Pseudosolution.from_kink(0.0)
    tow = PseudosolutionTow(ps)
    t0, _ = default_window(ps)
    chain = Chain(n, bending=ei)
    f0 = start_data(ps, chain.s, t0)
    st = chain.start(f0["x"], f0["y"], f0["vx"], f0["vy"], "mass", tow(t0)[1])
    psi = chain.turning_angles(st.theta)
    j = int(np.argmax(np.abs(psi)))
    return {"n": n, "ei": ei, "energy": float(chain.bending_energy(st.theta)),
            "max_turn": float(psi[j]), "at_s": float(chain.s[j])}


def classical(cached: Cached) -> None:
    cached("limit", "rigid", limit)
    for n in (400, 800, 1600, 3200, 6400):
        cached("start_energy", str(n), lambda n=n: start_energy(n))
    for n in STATIC_NS:
        cached("static", str(n), lambda n=n: static(n))
    for ea in STRETCHES:
        cached("hanging_stretch", f"{ea:g}", lambda ea=ea: hanging_stretch(ea))
    for n in PULSE_NS:
        cached("pulse", str(n), lambda n=n: pulse(n))
    for k in (0, 1):
        for n in CANTILEVER_NS:
            cached("cantilever", f"{k + 1}/{n}", lambda n=n, k=k: cantilever(n, k))
    for ei in LIMIT_EIS:
        cached("limit", f"bending {ei:g}", lambda ei=ei: limit(bending=ei))
    for ea in LIMIT_EAS:
        cached("limit", f"stretch {ea:g}", lambda ea=ea: limit(stretch=ea))
