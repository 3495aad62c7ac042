"""Any towed path: the towed end s = L follows a motion the user gives as samples.

The chain (module ``chain``) takes its towed end's motion as a callable t -> (3, 2) array of
position, velocity and acceleration (``chain.TowMotion``); ``simulate.PseudosolutionTow`` is
the pseudosolution's own. :class:`PathTow` is the same for a sampled path t_i -> (x_i, y_i),
optionally with the velocities (vx_i, vy_i) and accelerations (ax_i, ay_i):

* positions only: scipy's ``CubicSpline`` of x and y in t, with its "not-a-knot" ends (the
  first and last two cubic pieces are one cubic: nothing is assumed about the motion at the
  ends, where "natural" would force a zero acceleration and "clamped" a given velocity).
  It is C^2: the velocity and the acceleration are its first and second derivatives,
  continuous, as the chain's tensions need (they are set by the towed end's acceleration).
* with velocities: positions by the cubic Hermite interpolant of (x, vx) (C^1), velocities by
  the not-a-knot cubic spline of v (C^2), or by the Hermite interpolant of (v, a) when the
  accelerations are given too; the acceleration is the velocity's derivative.

A path too rough for its sampling is refused (``check_smooth``): the acceleration of the
spline on every other sample is compared with the full spline's at the samples left out;
where the two differ by more than ROUGHNESS_TOL of the path's largest acceleration, the
spline's acceleration is an artefact of the sampling, not the path's. Given derivatives
must be those of the samples (``check_derivatives``): each interval's mean velocity from
the positions against the given velocities' (and the same for given accelerations), to
DERIVATIVE_TOL.

:class:`Towed` is a chain run from any tow and start (module ``shapes``), with no
pseudosolution beside it; ``towed_run`` makes one.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import Chain, StartModel, TowMotion, tow_array
from .errors import DataError, DomainError, ParameterError
from .integrators import ChainRun, EnergyBalance, described, run_chain
from .loads import is_free
from .options import elastic_recorded, loads_recorded
from .params import real_array
from .pseudosolution import Pseudosolution
from .reprs import summary_repr
from .shapes import Shape
from .simulate import Simulation, compared, start_data

FloatArray = NDArray[np.float64]

#: The fewest samples a path may have (the not-a-knot spline needs 4; the roughness check
#: leaves out every other one, and needs 4 in what remains).
MIN_POINTS = 8
#: A path whose spline acceleration moves by more than this fraction of its largest
#: acceleration when every other sample is left out is too rough for its sampling.
ROUGHNESS_TOL = 0.05
#: The most samples a path may have: its interpolant keeps about 250 bytes a sample and
#: needs 420 while it is built (measured at 10^6 samples: 420 MB, 8 s on the shared
#: machine); a file at the 10^7-value bound of the readers took 4.3 GiB.
MAX_SAMPLES = 1_000_000
#: The window may reach past the path's samples by this much of its span (rounding).
WINDOW_SLACK = 1e-12
#: Given velocities (accelerations) may miss the positions' (velocities') mean over a
#: sample interval by this fraction of the largest: the trapezoid rule they are compared by
#: is off by (w dt)^2 / 12 for a circle at angular frequency w (9.1% at 6 samples a turn,
#: 3.3% at 10), with the given accelerations' correction by (w dt)^4 / 720.
DERIVATIVE_TOL = 0.1
#: The spline's acceleration is known to this many eps times the rounding of what it is made
#: of (``PathTow.acceleration_rounding``): positions over dt^2, velocities over dt.
ACCELERATION_ROUNDING = 16
COLUMNS = ("t", "x", "y")
DERIVATIVES = ("vx", "vy", "ax", "ay")


def _spline(t: FloatArray, v: FloatArray) -> object:
    from scipy.interpolate import CubicSpline

    return CubicSpline(t, v, axis=0, bc_type="not-a-knot")


def _hermite(t: FloatArray, v: FloatArray, dv: FloatArray) -> object:
    from scipy.interpolate import CubicHermiteSpline

    return CubicHermiteSpline(t, v, dv, axis=0)


def check_samples(t: ArrayLike, columns: dict[str, ArrayLike], where: str = "the path"
                  ) -> tuple[FloatArray, dict[str, FloatArray]]:
    """The samples as float arrays, or DataError (one line) for too few points, t not
    strictly increasing, a column of another length, or NaN/infinite values."""
    tt = real_array("t", t, where).reshape(-1)
    cols = {k: real_array(k, v, where).reshape(-1) for k, v in columns.items()}
    if tt.size < MIN_POINTS:
        raise DataError(f"{where} has {tt.size} samples, fewer than {MIN_POINTS} (a cubic "
                        "spline and its roughness check need that many)")
    if tt.size > MAX_SAMPLES:
        raise DataError(f"{where} has {tt.size} samples, more than the {MAX_SAMPLES:.0e} a "
                        "path may have (its interpolant keeps about 250 bytes a sample): "
                        "resample it more coarsely")
    for k, v in cols.items():
        if v.size != tt.size:
            raise DataError(f"{where}: column {k!r} has {v.size} values, t has {tt.size}")
    for k, v in {"t": tt, **cols}.items():
        if not np.all(np.isfinite(v)):
            i = int(np.flatnonzero(~np.isfinite(v))[0])
            raise DataError(f"{where}: {k} is NaN or infinite at row {i + 1}")
    bad = np.flatnonzero(np.diff(tt) <= 0)
    if bad.size:
        i = int(bad[0])
        raise DataError(f"{where}: t must increase strictly, but t = {tt[i]!r} at row {i + 1} "
                        f"is followed by t = {tt[i + 1]!r}")
    return tt, cols


def check_smooth(t: FloatArray, xy: FloatArray, where: str = "the path") -> float:
    """The largest change of the spline's acceleration when every other sample is left
    out, over the largest acceleration (0 for a path without acceleration); DataError if
    above ROUGHNESS_TOL. xy: (M, 2)."""
    with np.errstate(all="ignore"):  # samples too close for float64: refused below
        full = _spline(t, xy)
        half = _spline(t[::2], xy[::2])
        a_full = full(t, 2)  # type: ignore[operator]
        a_half = half(t[1::2], 2)  # type: ignore[operator]
        # the largest acceleration, or the path's extent over its duration squared if
        # larger: a path at constant velocity has only rounding for an acceleration
        span = float(t[-1] - t[0])
        extent = float(np.max(np.ptp(xy, axis=0))) / span / span
        scale = max(float(np.max(np.hypot(a_full[:, 0], a_full[:, 1]))), extent)
    if not (math.isfinite(scale) and np.all(np.isfinite(a_half))):
        raise DataError(f"{where}: its acceleration is not finite in float64 (samples "
                        f"{float(np.min(np.diff(t))):.3g} tau apart, over {span:.3g} tau): "
                        "give t in tau, over a span the motion takes")
    d = np.hypot(*(a_half - a_full[1::2]).T)
    if scale == 0.0 or float(np.max(d)) == 0.0:
        return 0.0
    worst = float(np.max(d)) / scale
    if not worst <= ROUGHNESS_TOL:
        i = int(np.argmax(d))
        raise DataError(
            f"{where} is too rough for its sampling: its spline's acceleration changes by "
            f"{100 * worst:.3g}% of its largest ({scale:.3g}) near t = {t[1::2][i]:.6g} when "
            f"every other sample is left out (at most {100 * ROUGHNESS_TOL:g}%): sample it "
            "more finely, smooth it, or give vx, vy, ax, ay")
    return worst


def _mismatch(t: FloatArray, f: FloatArray, df: FloatArray, d2f: FloatArray | None
              ) -> tuple[float, int]:
    """max_i |(f_{i+1} - f_i)/dt_i - mean_i(df)| over the largest of |df| and those means,
    and its interval i; mean_i(df) is the trapezoid (df_i + df_{i+1})/2, with
    dt_i (d2f_i - d2f_{i+1})/12 added when d2f is given (the cubic Hermite's mean). f, df,
    d2f: (M, 2)."""
    dt = np.diff(t)[:, None]
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is a mismatch (inf)
        slope = np.diff(f, axis=0) / dt
        mean = 0.5 * (df[1:] + df[:-1])
        if d2f is not None:
            mean = mean + dt * (d2f[:-1] - d2f[1:]) / 12.0
        d = np.hypot(*(slope - mean).T)
    scale = max(float(np.max(np.hypot(*df.T))), float(np.max(np.hypot(*slope.T))))
    if scale == 0.0:
        return 0.0, 0
    i = int(np.argmax(d))
    return float(d[i]) / scale, i


def check_derivatives(t: FloatArray, cols: dict[str, FloatArray], where: str = "the path"
                      ) -> float:
    """The given velocities against the positions, and the given accelerations against the
    velocities (``_mismatch``, the larger of the two); DataError above DERIVATIVE_TOL."""
    xy = np.stack([cols["x"], cols["y"]], axis=-1)
    v = np.stack([cols["vx"], cols["vy"]], axis=-1)
    a = np.stack([cols["ax"], cols["ay"]], axis=-1) if "ax" in cols else None
    worst = 0.0
    for names, f, df, d2f in (("vx, vy", xy, v, a), ("ax, ay", v, a, None)):
        if df is None:
            continue
        m, i = _mismatch(t, f, df, d2f)
        if not m <= DERIVATIVE_TOL:
            raise DataError(
                f"{where}: {names} are not the derivatives of the samples: between t = "
                f"{t[i]:.6g} and {t[i + 1]:.6g} their mean misses the samples' by "
                f"{100 * m:.3g}% of the largest (at most {100 * DERIVATIVE_TOL:g}%)")
        worst = max(worst, m)
    return worst


@dataclass(frozen=True)
class PathTow:
    """The towed end following a sampled path (module docstring): calling it at t in
    [t[0], t[-1]] returns a (3, 2) array (position, velocity, acceleration).

    ``t`` (M,) strictly increasing, ``x``, ``y`` (M,), and optionally ``vx``, ``vy`` and
    then ``ax``, ``ay`` (M,), all finite and the derivatives those of the samples
    (``check_derivatives``); M >= MIN_POINTS. ``roughness`` is what ``check_smooth``
    measured (positions only; 0 otherwise). ``acceleration_rounding`` is what the
    acceleration is known to: ACCELERATION_ROUNDING eps times max |x|, |y| over dt_min^2
    (positions only), max |v| over dt_min (with velocities), plus max |a| (with
    accelerations); the chain's tensions are known to that times its mass at best.
    """

    __repr__ = summary_repr

    t: FloatArray
    x: FloatArray
    y: FloatArray
    vx: FloatArray | None = None
    vy: FloatArray | None = None
    ax: FloatArray | None = None
    ay: FloatArray | None = None
    source: str = "the path"
    roughness: float = field(init=False)
    acceleration_rounding: float = field(init=False)
    _breaks: list[float] = field(init=False, repr=False, compare=False)
    _coef: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        given = {k: getattr(self, k) for k in ("x", "y", *DERIVATIVES)
                 if getattr(self, k) is not None}
        if ("vx" in given) != ("vy" in given) or ("ax" in given) != ("ay" in given) or (
                "ax" in given and "vx" not in given):
            raise DataError(f"{self.source}: give vx and vy together, and ax and ay only "
                            "with them")
        t, cols = check_samples(self.t, given, self.source)
        for k, v in cols.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "t", t)
        xy = np.stack([cols["x"], cols["y"]], axis=-1)
        if "vx" not in cols:
            object.__setattr__(self, "roughness", check_smooth(t, xy, self.source))
            pos = _spline(t, xy)
            vel = pos.derivative()  # type: ignore[attr-defined]
        else:
            object.__setattr__(self, "roughness", 0.0)
            check_derivatives(t, cols, self.source)
            v = np.stack([cols["vx"], cols["vy"]], axis=-1)
            pos = _hermite(t, xy, v)
            vel = (_hermite(t, v, np.stack([cols["ax"], cols["ay"]], axis=-1))
                   if "ax" in cols else _spline(t, v))
        acc = vel.derivative()  # type: ignore[attr-defined]
        coef = np.zeros((4, t.size - 1, 3, 2))  # cubic pieces of position, velocity, acc.
        for row, pp in enumerate((pos, vel, acc)):
            c = pp.c  # type: ignore[attr-defined]
            coef[4 - c.shape[0]:, :, row] = c
        object.__setattr__(self, "_breaks", [float(v) for v in t])
        object.__setattr__(self, "_coef", coef)
        object.__setattr__(self, "acceleration_rounding", _acceleration_rounding(t, cols))

    @property
    def window(self) -> tuple[float, float]:
        """(t[0], t[-1]): the times the path covers."""
        return self._breaks[0], self._breaks[-1]

    def check_window(self, t0: float, t1: float) -> None:
        """DomainError unless [t0, t1] lies inside the sampled times."""
        a, b = self.window
        slack = WINDOW_SLACK * (b - a)
        if t0 < a - slack or t1 > b + slack:
            raise DomainError(
                f"{self.source} covers t in [{a:.6g}, {b:.6g}], which does not cover the "
                f"run's window [{t0:.6g}, {t1:.6g}]: give a longer path or a shorter window")

    def __call__(self, t: float) -> FloatArray:
        t = float(t)
        b = self._breaks
        a0, a1 = b[0], b[-1]
        if not a0 - WINDOW_SLACK * (a1 - a0) <= t <= a1 + WINDOW_SLACK * (a1 - a0):
            raise DomainError(f"{self.source} is sampled for t in [{a0!r}, {a1!r}], "
                              f"not at t = {t!r}")
        i = min(max(bisect.bisect_right(b, t) - 1, 0), len(b) - 2)
        d = t - b[i]
        c = self._coef[:, i]
        return np.asarray(((c[0] * d + c[1]) * d + c[2]) * d + c[3])


def _acceleration_rounding(t: FloatArray, cols: dict[str, FloatArray]) -> float:
    """``PathTow.acceleration_rounding`` of checked samples."""
    eps = float(np.finfo(np.float64).eps)
    dt = float(np.min(np.diff(t)))
    if "vx" not in cols:
        pos = max(float(np.max(np.abs(cols["x"]))), float(np.max(np.abs(cols["y"]))))
        return ACCELERATION_ROUNDING * eps * pos / dt / dt
    size = float(np.max(np.hypot(cols["vx"], cols["vy"]))) / dt
    if "ax" in cols:
        size += float(np.max(np.hypot(cols["ax"], cols["ay"])))
    return ACCELERATION_ROUNDING * eps * size


@dataclass(frozen=True)
class Towed:
    """A chain run from any tow and start, with no pseudosolution beside it.

    Attributes
    ----------
    run : the chain's motion (``ChainRun``; its chain carries mu, L, the grading, gravity).
    t0, t1 : the simulated window. start : "mass" or "links" (``Chain.start``).
    projection_energy : the kinetic energy the start's impulse gave (> 0) or took (< 0):
        KE(t0) - the shape's own KE, over all N+1 nodes (``ChainStart.energy``).
    tow, shape : what towed the chain and what it started from, as text (e.g. a path).
    """

    __repr__ = summary_repr

    run: ChainRun
    t0: float
    t1: float
    start: str
    projection_energy: float
    tow: str
    shape: str

    @property
    def t(self) -> FloatArray:
        return self.run.t

    @property
    def n(self) -> int:
        return self.run.chain.n

    @property
    def gravity(self) -> float:
        return self.run.chain.gravity

    @property
    def compression(self) -> bool:
        """True if some link was ever compressed, beyond the tensions' rounding
        (``ChainRun.compression``): the string model breaks down there."""
        return self.run.compression

    @property
    def energy_residual(self) -> FloatArray:
        """KE - KE(t0) + PE - PE(t0) - W (nt,)."""
        return self.run.energy_residual

    @property
    def energy_balance(self) -> EnergyBalance:
        """The balance in a few numbers (``integrators.EnergyBalance``)."""
        return self.run.energy_balance

    def summary(self) -> dict[str, object]:
        """The run's numbers by name (``simulate``'s table and JSON, the file's root
        attributes; meanings and units: ``io.names.TOW_SUMMARY_INFO``)."""
        r = self.run
        c = r.chain
        b = r.energy_balance
        return {
            "tow": self.tow, "shape": self.shape, "gravity": c.gravity, "n": c.n,
            "t0": self.t0, "t1": self.t1, **described(r.integrator), "nsteps": r.nsteps,
            "nsolves": r.nsolves, "wall_time": r.wall_time,
            "min_tension": r.min_tension, "min_tension_t": r.min_tension_time,
            "min_tension_s": r.min_tension_s, "tension_rounding": r.tension_rounding,
            "compression": bool(self.compression),
            "max_tip_speed": r.tip_max_speed, "max_tip_speed_t": r.tip_max_time,
            "max_energy_residual": b.residual, "energy_scale": b.scale,
            "max_relative_energy_residual": b.relative, "max_energy_jump": b.jump,
            "max_energy_jump_t0": b.jump_t0, "max_energy_jump_t1": b.jump_t1,
            "projection_energy": self.projection_energy, "mu": c.mu, "length": c.length,
            "frames": int(self.t.size), "end_mass": c.end_mass, "grading": c.grading,
            "start": self.start, **elastic_recorded(c), **loads_recorded(c),
        }


def towed_run(chain: Chain, tow: TowMotion, x: FloatArray, y: FloatArray, vx: FloatArray,
              vy: FloatArray, t0: float, t1: float, *, start: StartModel = "mass",
              times: FloatArray, names: tuple[str, str] = ("path", "shape"),
              progress: Callable[[float], None] | None = None, **integration: object
              ) -> Towed:
    """Start the chain from x, y, vx, vy at its nodes (N+1,), its towed end at the tow's
    velocity at t0 (``Chain.start``: the impulse of least kinetic energy), and run it from
    t0 to t1 towed by ``tow``, recording ``times``. ``integration``: ``run_chain``'s
    integrator settings."""
    st = chain.start(x, y, vx, vy, start, tow_array(tow, t0)[1], free=is_free(tow))
    if is_free(tow):  # node N starts as the impulse left it
        tow = tow.started(x[-1], y[-1], st.vx[-1], st.vy[-1])  # type: ignore[attr-defined]
    run = run_chain(chain, tow, st.theta, st.omega, t0, t1, t_eval=times, progress=progress,
                    **integration)  # type: ignore[arg-type]
    if not math.isfinite(float(run.kinetic[-1])):  # pragma: no cover - run_chain refuses
        raise DomainError("the chain's motion is not finite")
    return Towed(run, float(times[0]), float(times[-1]), start, st.energy, names[0],
                 names[1])


def simulate_towed(chain: Chain, tow: TowMotion, shape: Shape | None, t0: float, t1: float,
                   times: FloatArray, *, model: Pseudosolution | None = None,
                   start: StartModel = "mass", names: tuple[str, str] = ("path", "shape"),
                   progress: Callable[[float], None] | None = None, **integration: object
                   ) -> Towed | Simulation:
    """The chain towed by ``tow`` from t0 to t1, recorded at ``times``, started from
    ``shape`` (module ``shapes``; None: ``model``'s pseudosolution at t0, as ``simulate``).
    With a ``model``, the run is compared with its pseudosolution (a ``Simulation``, as
    ``simulate.simulate_model`` gives); without, a ``Towed``. A ``PathTow`` must cover
    [t0, t1]. ``integration``: ``run_chain``'s integrator settings."""
    if isinstance(tow, PathTow):
        tow.check_window(t0, t1)
    anchor = np.asarray(tow(t0), dtype=np.float64)[0]
    if shape is not None:
        x, y, vx, vy = shape.nodes(chain.s, chain.length, anchor)
    elif model is not None:
        f0 = start_data(model, chain.s, t0)
        x, y, vx, vy = f0["x"], f0["y"], f0["vx"], f0["vy"]
    else:
        raise ParameterError("a run without a pseudosolution needs a shape to start from")
    if is_free(tow):  # node N starts as the shape's s = L end (module loads)
        tow = tow.started(x[-1], y[-1], vx[-1], vy[-1])  # type: ignore[attr-defined]
    if model is None:
        return towed_run(chain, tow, x, y, vx, vy, t0, t1, start=start, times=times,
                         names=names, progress=progress, **integration)
    st = chain.start(x, y, vx, vy, start, tow_array(tow, t0)[1])
    run = run_chain(chain, tow, st.theta, st.omega, t0, t1, t_eval=times, progress=progress,
                    **integration)  # type: ignore[arg-type]
    return compared(model, run, times, st.energy, start, t0)
