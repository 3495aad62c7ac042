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


def energy_line() -> str:
    chain = Chain(200, gravity=1.0, drag_normal=1.0, drag_tangent=0.2, drag_law="quadratic")
    t = np.linspace(0.0, 6.0, 8)
    r = _run(chain, PathTow(t, 0 * t, 0 * t), HangingMode(1, 0.2), 6.0, 121)
    ke = r.kinetic + r.potential
    return (f"hanging chain (N = 200) from mode 1 at a = 0.2 through quadratic drag CN = 1, "
            f"CT = 0.2 over 6 tau: KE + PE falls by {float(ke[0] - ke[-1]):.4g}, the drag's "
            f"work W = {float(r.work[-1]):.4g}, the balance's residual "
            f"{r.relative_energy_residual:.1e} of the {r.energy_balance.exchanged:.3g} exchanged")


def main() -> None:
    print(drag_table())
    print()
    print(pull_table())
    print()
    print(tip_table())
    print()
    print(energy_line())


if __name__ == "__main__":
    main()
