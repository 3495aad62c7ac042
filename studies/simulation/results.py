"""The study's numbers, as frozen dataclasses, from the runs."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import plan
from .compare import Errors, errors, orders
from .runs import Run, Setup


@dataclass(frozen=True)
class Point:
    """One point of the work-precision diagram."""

    label: str
    n: int
    wall_time: float
    cpu_time: float
    nsteps: int
    nfev: int
    error_window: float
    error_t0: float


def work_precision(runs: dict[Setup, Run], scene: str) -> list[Point]:
    ref = runs[plan.reference(scene)]
    out = []
    for s in plan.work_precision(scene):
        r, e = runs[s], errors(runs[s], ref)
        out.append(Point(s.label, s.n, r.wall_time, r.cpu_time, r.nsteps, r.nfev, e.window,
                         e.t0))
    return out


@dataclass(frozen=True)
class Speed:
    """DOP853 at N = 1600 (today's default run) against RATTLE at equal accuracy: the wall
    time a RATTLE series (uniform or graded) needs to reach DOP853's error on both measures,
    interpolated log-log between its bracketing chains; the best series wins. Also the
    ratio at equal N = 1600, and the steps both take there."""

    dop853_wall: float
    dop853_error_window: float
    dop853_error_t0: float
    rattle_label: str
    rattle_wall: float
    ratio: float
    rattle_1600_wall: float
    rattle_1600_error_window: float
    rattle_1600_error_t0: float
    equal_n_ratio: float
    rattle_1600_steps: int
    dop853_1600_steps: int
    dop853_cpu: float
    rattle_cpu: float
    cpu_ratio: float
    rattle_1600_cpu: float
    equal_n_cpu_ratio: float


def _time_to(points: list[Point], attr: str, target: float, clock: str = "wall_time"
             ) -> float:
    """Wall time at which the series (sorted by N) reaches error ``target``, log-log
    interpolated between the first chain at or below it and the one before; inf if none."""
    pts = sorted(points, key=lambda p: p.n)
    for a, b in zip(pts, pts[1:], strict=False):
        ea, eb = getattr(a, attr), getattr(b, attr)
        if eb <= target < ea:
            f = math.log(ea / target) / math.log(ea / eb)
            ta, tb = getattr(a, clock), getattr(b, clock)
            return math.exp(math.log(ta) + f * math.log(tb / ta))
    first = pts[0]
    return getattr(first, clock) if getattr(first, attr) <= target else math.inf


def _equal_accuracy(points: list[Point], d: Point, clock: str) -> tuple[str, float]:
    """The RATTLE series (uniform or graded) and the time it needs to reach d's errors."""
    best, best_time = "none", math.inf
    for label in ("rattle uniform", f"rattle graded {plan.GRADING:g}"):
        series = [p for p in points if p.label == label]
        t = max(_time_to(series, "error_window", d.error_window, clock),
                _time_to(series, "error_t0", d.error_t0, clock))
        if t < best_time:
            best, best_time = label, t
    return best, best_time


def speed(points: list[Point]) -> Speed:
    d = next(p for p in points if p.label == "dop853 uniform" and p.n == 1600)
    best, best_wall = _equal_accuracy(points, d, "wall_time")
    _, best_cpu = _equal_accuracy(points, d, "cpu_time")
    r16 = next(p for p in points if p.label == "rattle uniform" and p.n == 1600)
    return Speed(d.wall_time, d.error_window, d.error_t0, best, best_wall,
                 d.wall_time / best_wall, r16.wall_time, r16.error_window, r16.error_t0,
                 d.wall_time / r16.wall_time, r16.nsteps, d.nsteps, d.cpu_time, best_cpu,
                 d.cpu_time / best_cpu, r16.cpu_time, d.cpu_time / r16.cpu_time)


@dataclass(frozen=True)
class Cost:
    """RATTLE's wall time and steps against N (uniform, kink 0, N = 100..6400): fitted
    log-log slopes."""

    ns: list[int]
    wall: list[float]
    cpu: list[float]
    steps: list[int]
    wall_slope: float
    cpu_slope: float
    steps_slope: float


def cost(runs: dict[Setup, Run], scene: str) -> Cost:
    have = [s for s in plan.work_precision(scene) if s.label == "rattle uniform"]
    have.append(plan.reference(scene))
    ns = [s.n for s in have]
    wall = [runs[s].wall_time for s in have]
    cpu = [runs[s].cpu_time for s in have]
    steps = [runs[s].nsteps for s in have]
    fit = [float(np.polyfit(np.log(ns), np.log(v), 1)[0]) for v in (wall, cpu, steps)]
    return Cost(ns, wall, cpu, steps, fit[0], fit[1], fit[2])


@dataclass(frozen=True)
class Convergence:
    """Errors against the reference and observed orders for one (integrator, grading)
    series: positions at t = 0, over the window, the free end after t = 0, its speed."""

    label: str
    ns: list[int]
    t0: list[float]
    window: list[float]
    tip_after: list[float]
    tip_speed_after: list[float]
    order_t0: list[float]
    order_window: list[float]
    order_tip_after: list[float]
    order_tip_speed_after: list[float]


def convergence(runs: dict[Setup, Run], scene: str, grading: float,
                ns: tuple[int, ...]) -> Convergence:
    ref = runs[plan.reference(scene)]
    es: list[Errors] = [errors(runs[Setup(scene, n, grading=grading)], ref) for n in ns]
    col = {k: [getattr(e, k) for e in es] for k in ("t0", "window", "tip_after",
                                                     "tip_speed_after")}
    label = Setup(scene, ns[0], grading=grading).label
    return Convergence(label, list(ns), col["t0"], col["window"], col["tip_after"],
                       col["tip_speed_after"], orders(col["t0"]), orders(col["window"]),
                       orders(col["tip_after"]), orders(col["tip_speed_after"]))


@dataclass(frozen=True)
class Agreement:
    """DOP853 and RATTLE on the same chain (N = AGREE_N) at t = 0: max_s |X_a - X_b| / L.

    rattle_error: RATTLE's time error at its default step, estimated by Richardson from
    the run at half the step (4/3 |X_C - X_C/2|, second order), against which
    rattle_vs_dop853 (RATTLE against tight DOP853) is checked; dop853_error: DOP853 at its
    default tolerances against tight DOP853."""

    n: int
    rattle_error: float
    rattle_vs_dop853: float
    rattle_half_vs_dop853: float
    dop853_error: float


def _gap_t0(a: Run, b: Run) -> float:
    i0 = a.i0
    return float(np.max(np.hypot(a.x[i0] - b.x[i0], a.y[i0] - b.y[i0])))


def agreement(runs: dict[Setup, Run], scene: str) -> Agreement:
    r, r_half, d, d_tight = (runs[s] for s in plan.agreement(scene))
    return Agreement(plan.AGREE_N, 4 / 3 * _gap_t0(r, r_half), _gap_t0(r, d_tight),
                     _gap_t0(r_half, d_tight), _gap_t0(d, d_tight))


@dataclass(frozen=True)
class Crack:
    """The free end's greatest speed over every step (the whip's crack), when and where,
    for each chain of a series; the estimate is the finest chain's, its error bar the
    change from the next finest."""

    label: str
    ns: list[int]
    speed: list[float]
    time: list[float]
    x: list[float]
    y: list[float]
    speed_estimate: float
    speed_error: float
    time_estimate: float
    time_error: float
    place_error: float


def crack(runs: dict[Setup, Run], setups: list[Setup]) -> Crack:
    tips = [runs[s].tip_max for s in setups]
    sp, tm, x, y = (list(map(float, v)) for v in zip(*tips, strict=True))
    return Crack(setups[0].label, [s.n for s in setups], sp, tm, x, y, sp[-1],
                 abs(sp[-1] - sp[-2]), tm[-1], abs(tm[-1] - tm[-2]),
                 float(np.hypot(x[-1] - x[-2], y[-1] - y[-2])))


@dataclass(frozen=True)
class Starts:
    """The headline numbers of one chain started "mass" and "links"."""

    label: str
    n: int
    deviation_t0: tuple[float, float]
    max_deviation: tuple[float, float]
    final_deviation: tuple[float, float]
    tip_max_speed: tuple[float, float]
    tip_max_time: tuple[float, float]
    projection_energy: tuple[float, float]


def starts(runs: dict[Setup, Run], scene: str) -> list[Starts]:
    ss = plan.starts(scene)
    out = []
    for m, lk in (ss[0:2], ss[2:4]):
        a, b = runs[m], runs[lk]
        out.append(Starts(m.label, m.n, (a.deviation_t0, b.deviation_t0),
                          (a.max_deviation, b.max_deviation),
                          (a.final_deviation, b.final_deviation),
                          (a.tip_max[0], b.tip_max[0]), (a.tip_max[1], b.tip_max[1]),
                          (a.projection_energy, b.projection_energy)))
    return out


@dataclass(frozen=True)
class Comparison:
    """The pseudosolution against the real string on the reference chain (N = REF_N) and
    the next (N = 3200): deviations, E's analogue at t0, energies, least tension."""

    n: int
    deviation_t0: tuple[float, float]
    max_deviation: tuple[float, float]
    final_deviation: tuple[float, float]
    free_end_acceleration_error_t0: tuple[float, float]
    relative_energy_residual: float
    pseudo_relative_energy_residual: float
    min_tension: float
    min_tension_time: float
    min_tension_s: float


def comparison(runs: dict[Setup, Run], scene: str) -> Comparison:
    a, b = runs[plan.reference(scene)], runs[Setup(scene, plan.UNIFORM_NS[-1])]
    ph = a.physics
    return Comparison(
        a.setup.n, (a.deviation_t0, b.deviation_t0), (a.max_deviation, b.max_deviation),
        (a.final_deviation, b.final_deviation),
        (ph.free_end_acceleration_error_t0, b.physics.free_end_acceleration_error_t0),
        ph.relative_energy_residual, ph.pseudo_relative_energy_residual, ph.min_tension,
        ph.min_tension_time, ph.min_tension_s)
