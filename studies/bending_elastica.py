"""The kink-0 scene with bending and stretch, against PyElastica at equal EI, EA and N.

    pip install pyelastica        # into a study venv only: never a dependency
    nice -n 10 python -m studies.bending elastica

PyElastica 1.0's Cosserat rod (N elements, planar, density 1/(pi r^2) so that mu = 1,
radius r = 0.0025 so that rotary inertia is negligible, mu r^2 / 4 = 1.6e-6 per length),
its bend matrix set to EI and its shear matrix to (EA, EA, EA) (stretch EA; shear as stiff,
so the rod is Euler-Bernoulli's), integrated by its PositionVerlet at a fixed step
DT_ELASTICA, its node s = L moved exactly as the pseudosolution's towed end (a constraint
setting that node's position and velocity; the last element's director free: a hinge),
started from the chain's own start (the pseudosolution's shape and velocity at t0 made
consistent with the links, each link stretched by the rigid chain's T_k / EA:
``integrators.stretched_start``; each element's angular velocity from its chord's
rotation), so both codes start from one state, recorded every RECORD steps.
Beside it, ``simulate_model(kink 0, n=N, bending=EI, stretch=EA)`` (RATTLE's stages as
velocity Verlet on the nodes, module stringsplice.forces). Both tip paths, the tip's
greatest speed and when, steps and seconds are cached in studies/bending.json.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

N = 200
EI = 1e-4
EA = 1e4
RADIUS = 0.0025
DT_ELASTICA = 1.25e-5
RECORD = 8


def elastica_run(n: int = N, ei: float = EI, ea: float = EA) -> dict[str, Any]:
    import elastica as pe

    from stringsplice.chain import Chain
    from stringsplice.integrators import stretched_start
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import PseudosolutionTow, default_window, start_data

    model = Pseudosolution.from_kink(0.0)
    tow = PseudosolutionTow(model)
    t0, t1 = default_window(model)
    chain = Chain(n, bending=ei, stretch=ea)
    d = start_data(model, chain.s, t0)
    st = chain.start(d["x"], d["y"], d["vx"], d["vy"], "mass", tow(t0)[1])
    z = stretched_start(chain, st.theta, st.omega, tow(t0)).z  # the chain's own start
    f0 = {"x": z.real, "y": z.imag, "vx": st.vx, "vy": st.vy}

    class Scene(pe.BaseSystemCollection, pe.Constraints, pe.CallBacks):
        pass

    class Towed(pe.ConstraintBase):
        def __init__(self, **kw: Any) -> None:
            super().__init__(**kw)

        def constrain_values(self, system: Any, time: float) -> None:
            system.position_collection[:2, -1] = tow(t0 + time)[0]

        def constrain_rates(self, system: Any, time: float) -> None:
            system.velocity_collection[:2, -1] = tow(t0 + time)[1]

    record: list[tuple[float, float, float, float, float]] = []

    class Tip(pe.CallBackBaseClass):
        def make_callback(self, system: Any, time: float, current_step: int) -> None:
            if current_step % RECORD == 0:
                p, v = system.position_collection[:, 0], system.velocity_collection[:, 0]
                record.append((t0 + time, p[0], p[1], v[0], v[1]))

    scene = Scene()
    density = 1.0 / (math.pi * RADIUS**2)
    rod = pe.CosseratRod.straight_rod(n, np.zeros(3), np.array([1.0, 0, 0]),
                                      np.array([0, 0, 1.0]), 1.0, RADIUS, density,
                                      youngs_modulus=1.0, shear_modulus=1.0)
    _initial_state(rod, f0)
    rod.bend_matrix[0, 0, :] = rod.bend_matrix[1, 1, :] = ei
    rod.bend_matrix[2, 2, :] = ei
    for i in range(3):
        rod.shear_matrix[i, i, :] = ea
    scene.append(rod)
    scene.constrain(rod).using(Towed)
    scene.collect_diagnostics(rod).using(Tip)
    scene.finalize()
    steps = int(math.ceil((t1 - t0) / DT_ELASTICA))
    start, cpu = time.perf_counter(), time.process_time()
    pe.integrate(pe.PositionVerlet(), scene, t1 - t0, steps, progress_bar=False)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    rec = np.array(record)
    speed = np.hypot(rec[:, 3], rec[:, 4])
    i = int(np.argmax(speed))
    return {"n": n, "ei": ei, "ea": ea, "dt": DT_ELASTICA, "nsteps": steps, "wall_time": wall,
            "cpu_time": cpu, "t": rec[:, 0].tolist(), "x": rec[:, 1].tolist(),
            "y": rec[:, 2].tolist(), "max_tip_speed": float(speed[i]),
            "max_tip_speed_t": float(rec[i, 0])}


def _initial_state(rod: Any, f0: dict[str, np.ndarray]) -> None:
    """The pseudosolution's nodes, directors along its chords (d1 out of the plane,
    d3 the tangent), velocities as given, angular velocities the chords' rotation rates."""
    x, y, vx, vy = f0["x"], f0["y"], f0["vx"], f0["vy"]
    rod.position_collection[0], rod.position_collection[1] = x, y
    rod.position_collection[2] = 0.0
    rod.velocity_collection[0], rod.velocity_collection[1] = vx, vy
    rod.velocity_collection[2] = 0.0
    dx, dy, dvx, dvy = np.diff(x), np.diff(y), np.diff(vx), np.diff(vy)
    th = np.arctan2(dy, dx)
    c, s = np.cos(th), np.sin(th)
    q = rod.director_collection
    q[0] = np.array([0.0, 0.0, 1.0])[:, None]
    q[1, 0], q[1, 1], q[1, 2] = s, -c, 0.0
    q[2, 0], q[2, 1], q[2, 2] = c, s, 0.0
    rod.omega_collection[:] = 0.0
    rod.omega_collection[0] = (dx * dvy - dy * dvx) / (dx * dx + dy * dy)


def chain_run(n: int = N, ei: float = EI, ea: float = EA) -> dict[str, Any]:
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import default_window, simulate_model

    model = Pseudosolution.from_kink(0.0)
    t0, t1 = default_window(model)
    frames = int(round((t1 - t0) / (RECORD * DT_ELASTICA))) + 1
    sim = simulate_model(model, n=n, bending=ei, stretch=ea, frames=frames)
    r = sim.run
    return {"n": n, "ei": ei, "ea": ea, "nsteps": r.nsteps, "wall_time": r.wall_time,
            "cpu_time": r.cpu_time, "t": r.t.tolist(), "x": r.x[:, 0].tolist(),
            "y": r.y[:, 0].tolist(), "max_tip_speed": r.tip_max_speed,
            "max_tip_speed_t": r.tip_max_time,
            "relative_energy_residual": r.relative_energy_residual}


SHARED = "/work/shared/data/pyelastica-kink0-n200.csv.gz"


def shared_run(path: str = SHARED) -> dict[str, Any]:
    """The PyElastica run someone else made (shared data: kink 0, N = 200, EA = 1e4,
    EI = 1e-6, 41 frames from t0 to 0, columns t,s,x,y) against the chain with the same
    EI, EA and N on its frames: the largest node distance, and the rigid flexible
    chain's beside it."""
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import simulate_model

    data = np.loadtxt(path, delimiter=",", skiprows=1)
    t = np.unique(data[:, 0])
    xy = data[:, 2:4].reshape(t.size, -1, 2)
    model = Pseudosolution.from_kink(0.0)
    out: dict[str, Any] = {"frames": int(t.size), "nodes": int(xy.shape[1])}
    for name, kw in (("elastic", {"bending": 1e-6, "stretch": 1e4}), ("rigid", {})):
        r = simulate_model(model, n=xy.shape[1] - 1, t0=float(t[0]), t1=float(t[-1]),
                           times=t, **kw).run  # type: ignore[arg-type]
        gap = np.hypot(r.x - xy[..., 0], r.y - xy[..., 1])
        worst = np.unravel_index(int(np.argmax(gap)), gap.shape)
        out[name] = {"max_distance": float(np.max(gap)),
                     "max_distance_s": float(r.chain.s[worst[1]]),
                     "max_distance_t": float(t[worst[0]]),
                     "tip_distance": float(np.max(gap[:, 0])), "nsteps": r.nsteps}
    return out
