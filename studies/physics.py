"""The loads of issue 30 (stringsplice.loads) against classical results: docs/towing.md,
"Drag, a tip mass, a pulled end, a free chain".

    python -m studies.physics            # the tables (markdown), about 30 s here

* A straight chain (g = L = mu = 1) falling broadside with nothing holding it
  (``--tow none``) through linear normal drag CN = 2: every node's fall speed at t = 1
  against (mu g / CN)(1 - e^(-CN t/mu)), against the step (the frames' spacing); through
  quadratic drag CN = 4 against v_T tanh(g t / v_T), v_T = sqrt(mu g / CN), and the
  terminal speed at t = 8.
* A straight chain pulled along itself by a constant F = 1 (``--pull``), tip mass M: the
  pulled node at t = 1 against F t^2 / (2 (mu L + M)).
* The hanging chain with a tip mass M (top fixed), started in its own continuum mode
  (``hanging:1:0.01`` with ``--tip-mass``): the free end's period against the exact
  eigen-equation's (Bessel J0, Y0 with the mass's boundary condition; ``shapes.tip_mode``),
  and M >> mu L against the pendulum with the string's mass, 2 pi (1 + mu L / (6 M))^(-1/2).
* The energy balance with drag: a hanging chain swinging through quadratic drag.
* The hanging chain of non-uniform density (``--density``): the discrete chain's own first
  period against the continuum's (power:1, mu = mu s/L: 4 pi sqrt(2 L/g) / j_{1,1};
  linear:1:3: the discrete periods' Richardson limit), and RATTLE started in the discrete
  mode against its own period.
* The falling folded chain (one end held, the other released beside it): the free end's
  fall against the energy-conserving theory (Calkin & March 1989) and free fall.
* A whip tapered toward its tip (``power:A``): the free end's greatest speed against the
  taper, beside the uniform whip's, at three N (a flexible chain's crack is the grid's).
"""

from __future__ import annotations

import math

import numpy as np

from stringsplice.chain import Chain
from stringsplice.loads import FreeEnd
from stringsplice.model import evenly_spaced
from stringsplice.shapes import HangingMode, builtin_shape, tip_mode
from stringsplice.tow import PathTow, simulate_towed


def _run(chain: Chain, tow: object, shape: object, t1: float, frames: int):  # type: ignore[no-untyped-def]
    return simulate_towed(chain, tow, shape, 0.0, t1,  # type: ignore[arg-type]
                          evenly_spaced(0.0, t1, frames)).run


def period(x: np.ndarray, t: np.ndarray) -> float:
    """Twice the mean spacing of the zero crossings of x(t), linearly interpolated."""
    i = np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return 2 * float(np.mean(np.diff(tc)))


def drag_table() -> str:
    exact = 0.5 * (1 - math.exp(-2.0))
    rows = ["| frames over [0, 1] (step) | linear CN = 2: v(1) | error | order |",
            "|---|---|---|---|", f"| exact (1/2)(1 - e^-2) | {exact:.7f} | | |"]
    last = None
    for frames in (11, 21, 41, 101, 201):
        r = _run(Chain(400, gravity=1.0, drag_normal=2.0), FreeEnd(),
                 builtin_shape("straight:0"), 1.0, frames)
        v = -r.vy[-1]
        err = float(np.max(np.abs(v - exact)))
        order = ("" if last is None
                 else f"{math.log(last[0] / err) / math.log((frames - 1) / last[1]):.2f}")
        rows.append(f"| {frames} ({1 / (frames - 1):g}) | {float(v[0]):.7f} | {err:.1e} | "
                    f"{order} |")
        last = (err, frames - 1)
    vt = 0.5
    r = _run(Chain(400, gravity=1.0, drag_normal=4.0, drag_law="quadratic"), FreeEnd(),
             builtin_shape("straight:0"), 8.0, 801)
    quad = (f"quadratic CN = 4 (N = 400, frames 0.01 apart): v(1) = {float(-r.vy[100, 0]):.7f} "
            f"against v_T tanh(g/v_T) = {vt * math.tanh(1 / vt):.7f} "
            f"({float(np.max(np.abs(-r.vy[100] - vt * math.tanh(1 / vt)))):.1e}); v(8) = "
            f"{float(-r.vy[-1, 0]):.12f} against v_T = sqrt(mu g / CN) = 0.5 "
            f"({float(np.max(np.abs(-r.vy[-1] - vt))):.1e}); energy balance "
            f"{r.relative_energy_residual:.1e} of {r.energy_balance.exchanged:.3g}")
    return "\n".join(rows) + "\n\n" + quad


def pull_table() -> str:
    rows = ["| tip mass M | x_N(1) | F t^2 / (2 (mu L + M)) | error | W(1) - F x_N |",
            "|---|---|---|---|---|"]
    t = np.linspace(0.0, 1.0, 5)
    for tip in (0.0, 0.5, 2.0):
        pull = FreeEnd(t, np.ones(5), np.zeros(5), source="pull")
        r = _run(Chain(400, tip_mass=tip), pull, builtin_shape("straight:0"), 1.0, 11)
        exact = 1 / (2 * (1 + tip))
        x = float(r.x[-1, -1])
        rows.append(f"| {tip:g} | {x:.15f} | {exact:.15f} | {x - exact:+.1e} | "
                    f"{float(r.work[-1]) - x:+.1e} |")
    return "\n".join(rows)


def tip_table() -> str:
    rows = ["| M / (mu L) | exact period 2 pi / w | N = 100: error | N = 200: error | "
            "pendulum 2 pi (1 + mu L/(6M))^(-1/2) |", "|---|---|---|---|---|"]
    for tip in (0.1, 1.0, 10.0, 100.0):
        w, _ = tip_mode(tip, 1)
        exact = 2 * math.pi / w
        errs = []
        for n in (100, 200):
            top = np.arange(0.0, 2.2 * exact + 2)
            r = _run(Chain(n, gravity=1.0, tip_mass=tip), PathTow(top, 0 * top, 0 * top),
                     HangingMode(1, 0.01, tip), 2.05 * exact, 601)
            errs.append(period(r.x[:, 0], r.t) / exact - 1)
        pend = 2 * math.pi / math.sqrt(1 + 1 / (6 * tip))
        rows.append(f"| {tip:g} | {exact:.6f} | {errs[0]:+.1e} | {errs[1]:+.1e} | "
                    f"{pend:.6f} ({pend / exact - 1:+.1e}) |")
    return "\n".join(rows)


def discrete_mode(chain: Chain) -> tuple[float, np.ndarray]:
    """The hanging chain's own first mode (top fixed, tensions g times the mass below each
    link): (omega, the lateral displacements of nodes 0..N-1, largest 1)."""
    from scipy.linalg import eigh_tridiagonal

    h, m = chain.links, chain.node_mass
    k = chain.gravity * np.cumsum(m)[:-1] / h
    r = 1 / np.sqrt(m[:-1])
    w2, v = eigh_tridiagonal((k + np.concatenate([[0.0], k[:-1]])) * r * r,
                             -k[:-1] * r[:-1] * r[1:], select="i", select_range=(0, 0))
    mode = v[:, 0] * r
    return math.sqrt(w2[0]), mode / mode[np.argmax(np.abs(mode))]


def rattle_period(chain: Chain, mode: np.ndarray, own: float) -> float:
    """RATTLE's period of the chain started at rest in its discrete ``mode`` (a = 0.01),
    from the modal coordinate's zero crossings over two periods."""
    from stringsplice.shapes import sampled

    u = np.concatenate([0.01 * mode, [0.0]])
    du, h = np.diff(u), chain.links
    y = np.concatenate([-np.cumsum(np.sqrt(h * h - du * du)[::-1])[::-1], [0.0]])
    t = np.linspace(0.0, 2.2 * own + 1, 9)
    r = _run(chain, PathTow(t, 0 * t, 0 * t), sampled(chain.s, u, y), 2.05 * own, 601)
    return period((r.x[:, :-1] * chain.node_mass[:-1] * mode).sum(axis=1), r.t)


def density_table() -> str:
    """power:1 against its closed form 4 pi sqrt(2 L/g) / j_{1,1}; linear:1:3 against the
    discrete periods' Richardson limit from N = 800 and 1600."""
    from scipy.special import jn_zeros

    exact = {"power:1": 4 * math.pi * math.sqrt(2.0) / float(jn_zeros(1, 1)[0])}
    p800, p1600 = (2 * math.pi / discrete_mode(Chain(n, gravity=1.0, density="linear:1:3"))[0]
                   for n in (800, 1600))
    exact["linear:1:3"] = (4 * p1600 - p800) / 3
    rows = ["| N | power:1: discrete - continuum | RATTLE - discrete | linear:1:3: discrete - "
            "continuum | RATTLE - discrete |", "|---|---|---|---|---|",
            f"| continuum period | {exact['power:1']:.7f} | | {exact['linear:1:3']:.7f} | |"]
    for n in (50, 100, 200, 400):
        cells = []
        for d in ("power:1", "linear:1:3"):
            chain = Chain(n, gravity=1.0, density=d)
            w, mode = discrete_mode(chain)
            own = 2 * math.pi / w
            run = rattle_period(chain, mode, own) if n <= 200 else math.nan
            cells += [f"{own / exact[d] - 1:+.2e}", f"{run / own - 1:+.1e}"
                      if math.isfinite(run) else ""]
        rows.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def energy_line() -> str:
    chain = Chain(200, gravity=1.0, drag_normal=1.0, drag_tangent=0.2, drag_law="quadratic")
    t = np.linspace(0.0, 6.0, 8)
    r = _run(chain, PathTow(t, 0 * t, 0 * t), HangingMode(1, 0.2), 6.0, 121)
    ke = r.kinetic + r.potential
    return (f"hanging chain (N = 200) from mode 1 at a = 0.2 through quadratic drag CN = 1, "
            f"CT = 0.2 over 6 tau: KE + PE falls by {float(ke[0] - ke[-1]):.4g}, the drag's "
            f"work W = {float(r.work[-1]):.4g}, the balance's residual "
            f"{r.relative_energy_residual:.1e} of the {r.energy_balance.exchanged:.3g} exchanged")


def folded_shape(gap: float):  # type: ignore[no-untyped-def]
    """A chain L = 1 folded in two: s from the free end, the free end at (gap, 0), straight
    down to a semicircular fold of diameter ``gap``, straight up to the held end at the
    origin (4001 samples, interpolated at the nodes)."""
    from stringsplice.shapes import sampled

    r = gap / 2
    arm = (1.0 - math.pi * r) / 2
    s = np.linspace(0.0, 1.0, 4001)
    phi = np.clip((s - arm) / r, 0.0, math.pi)
    x = np.where(s <= arm, gap, np.where(s >= arm + math.pi * r, 0.0, r + r * np.cos(phi)))
    y = np.where(s <= arm, -s, np.where(s >= arm + math.pi * r,
                                        -arm + (s - arm - math.pi * r), -arm - r * np.sin(phi)))
    return sampled(s, x, y)


def fold_theory(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The energy-conserving falling folded chain (Calkin & March 1989; g = L = mu = 1):
    only the falling arm, of length (L - x)/2, moves, at the free end's speed v, and energy
    gives v^2 = g x (2L - x)/(L - x), a = g (1 + x (2L - x) / (2 (L - x)^2)); (x, v) at t."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda _, y: [y[1], 1 + y[0] * (2 - y[0]) / (2 * (1 - y[0]) ** 2)],
                    (0.0, float(t[-1])), [0.0, 0.0], t_eval=t, rtol=1e-12, atol=1e-12)
    return sol.y[0], sol.y[1]


def fold_table() -> str:
    """The folded chain (held end fixed at the origin, the other released at rest beside
    it) against the theory, and free fall, at the instants the theory's free end has
    fallen 0.25, 0.5, 0.75 and 0.9 L."""
    rows = ["| N, fold diameter | x_theory | t | chain's free end fallen x | its speed (theory) "
            "| free fall x |", "|---|---|---|---|---|---|"]
    t1 = 1.18
    times = evenly_spaced(0.0, t1, 1181)
    xt, vt = fold_theory(times)
    for n, gap in ((100, 0.02), (200, 0.02), (400, 0.01)):
        top = np.linspace(0.0, 2.0, 9)
        r = _run(Chain(n, gravity=1.0), PathTow(top, 0 * top, 0 * top), folded_shape(gap),
                 t1, times.size)
        for frac in (0.25, 0.5, 0.75, 0.9):
            i = int(np.searchsorted(xt, frac))
            rows.append(f"| {n}, {gap:g} | {xt[i]:.4f} | {times[i]:.3f} | "
                        f"{float(-r.y[i, 0]):.4f} | {float(-r.vy[i, 0]):.3f} ({vt[i]:.3f}) | "
                        f"{0.5 * times[i] ** 2:.4f} |")
    return "\n".join(rows)


def whip_table() -> str:
    """A whip tapered toward its tip, mu(s) = mu (s/L)^A (``power:A``), jerked by the
    docs' whip tow (x = 0.3 (1 - cos 2.4t), y = 0.3 sin 2.4t with its velocities, from
    straight:0, t in [0, 2]): the free end's greatest speed and when, at N = 100, 200,
    400 (A = 1 at N = 400 takes 600 000 steps, left out)."""
    t = np.linspace(0.0, 2.0, 401)
    a, w = 0.3, 2.4
    tow = PathTow(t, a * (1 - np.cos(w * t)), a * np.sin(w * t), a * w * np.sin(w * t),
                  a * w * np.cos(w * t))
    rows = ["| N | uniform: tip speed (t) | power:0.5 | power:1 |", "|---|---|---|---|"]
    for n in (100, 200, 400):
        cells = []
        for d in (None, "power:0.5", "power:1"):
            if n == 400 and d == "power:1":
                cells.append("")
                continue
            r = _run(Chain(n, density=d), tow, builtin_shape("straight:0"), 2.0, 201)
            cells.append(f"{r.tip_max_speed:.3g} ({r.tip_max_time:.3f})")
        rows.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main() -> None:
    print(drag_table())
    print()
    print(pull_table())
    print()
    print(tip_table())
    print()
    print(energy_line())
    print()
    print(density_table())
    print()
    print(fold_table())
    print()
    print(whip_table())


if __name__ == "__main__":
    main()
