"""Which pseudosolution does a motion follow? A least-squares fit of the kink, a time offset
and a planar rigid motion (docs/compare.md, "--fit"):

    X_data(s, t) = R(rotation) X_ps(s, t - time_offset) + translation,

R the counter-clockwise rotation by ``rotation`` (rad), time_offset in tau, X_ps the
pseudosolution of the kink (eqs. fisheq, pulleq with the scene and string as given), on the
data's own points (t_i, s_i). Every frame must stay inside the window |t - time_offset| < T
(the kink's half window): the offset is searched as tau = mid + u (T(kink) - h), |u| <= 1,
with mid and h the centre and half span of the data's times, so no search step leaves it.

Points whose s is not known (tracked data, ``Points.free_s``) are fitted with their arc
lengths as unknowns (orthogonal distance, errors in variables): at every step of the least
squares each point's s_i is its projection onto the model curve at its time
(``stringsplice.projection``), the residual is its distance from the curve, and the
Jacobian is taken at fixed s with each point's tangential part removed (variable
projection: d r_i/dq = (I - e e^T) dr_i/dq|_s to first order, e the curve's tangent); the
given s (the polyline's arc length) is only the starting guess. Each such point then gives
one equation (its normal distance), not two, in the degrees of freedom.

The search is global, then local: on a grid of kinks and offsets the best rotation and
translation are the closed-form Procrustes solution (``rigid_fit``); the best few grid points
start ``scipy.optimize.least_squares`` over the free parameters (``polish``). Any parameter
may be held fixed at a known value (``fixed``; lmfit's vary=False). Uncertainties are
s^2 (J^T J)^-1, J the Jacobian in the free parameters at the optimum, s^2 the residual sum
of squares over the degrees of freedom (the reduced chi^2 of unit weights: lmfit's default
scaling): they assume independent errors of one size; model error (a real string is no
pseudosolution) is correlated, and makes them too small. The misfit verdict compares
s = sqrt(s^2) (``Fit.scatter``) with the noise (given, or estimated from the data alone,
``projection.noise_estimate``): ``Fit.misfit`` when s > MISFIT_RATIO times the noise.
``bootstrap`` refits frames drawn with replacement: the spread it gives counts errors
correlated within a frame, which s^2 (J^T J)^-1 does not.

Parameters the data cannot tell apart (a rank-deficient or near-singular J, e.g. one frame at
t = 0, where the end piece has no length and the kink no effect; an uncertainty wider than
the parameter's whole range, ``RANGES``; fewer numbers than unknowns) are named in
``Fit.undetermined`` and have no uncertainty; the others' are then those with the
undetermined held fixed.

Pure numerics: numpy and scipy, no files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .compare import Comparison, Motion
from .errors import KINK_RANGE, DataError, ParameterError
from .params import StringParams, real_array
from .projection import Projection, noise_estimate, project
from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

#: The fitted parameters, in the order of the Jacobian's columns.
PARAMETERS = ("kink", "time_offset", "rotation", "translation_x", "translation_y")
#: The global search: kinks evenly over [0, the largest kink whose window holds the data),
#: offsets u evenly over [-1, 1]; the best STARTS grid points (distinct kinks) are polished.
GRID_KINKS = 16
GRID_OFFSETS = 13
STARTS = 4
#: Every frame stays this fraction of (T - h) inside the open window (-T, T).
WINDOW_MARGIN = 1e-9
#: A singular value of the column-normalised Jacobian below this fraction of the largest is
#: a direction the data cannot see (a finite-difference kink column is good to ~1e-8).
RANK_RTOL = 1e-6
#: A parameter whose share of such a null direction exceeds this is undetermined.
NULL_SHARE = 0.1
#: An uncertainty wider than the parameter's whole range also means undetermined: the kink
#: range's width (pi/2), a rotation's half turn (pi); the offset's is 2 T(0), set per fit.
RANGES = {"kink": KINK_RANGE[1] - KINK_RANGE[0], "rotation": np.pi}
#: The kink's finite-difference step (rad), central where both sides are in range.
KINK_STEP = 1e-6
#: The most points a fit takes: its cost is about 0.15 ms a point with s known and 0.8 ms
#: with s projected (tracked: the projection at every step; measured at 2e3 and 1e4
#: points here), 30 s and 160 s at this bound; 10^6 frames of tracked data ran for hours,
#: silently.
MAX_POINTS = 200_000
#: The towed-end check of ``compare`` without --fit: RMS over frames of the distance between
#: the data's and the pseudosolution's last point, as a fraction of L (docs/compare.md).
TOWED_END_TOLERANCE = 0.01
#: The misfit verdict: the fit's scatter s (per coordinate) above this many times the noise.
#: Data that follow a pseudosolution give s / noise near 1 (s estimates the noise to
#: 1/sqrt(2 dof), a few %; the data-only estimate is off by the curve's bending between
#: sparse points): over the calibration (python -m studies.fit_calibration: 24 seeds, 20-60
#: points, noise 1e-3 to 5e-3 L) the ratio was 0.87 to 1.21, so 3 leaves a margin of 2.5;
#: a chain's data (kink 4/9, noise 2e-3 L) gave 10, and 31 with its frame fixed.
MISFIT_RATIO = 3.0
#: ... and above this (L): exact data's scatter and noise are both rounding (1e-16 L).
MISFIT_FLOOR = 1e-9


@dataclass(frozen=True)
class Points:
    """Data points (n,) each: time t, arc length s from the free end, position (x, y).
    ``free_s``: s is only a starting guess (tracked data), found by the fit (module
    docstring); the points of a frame are in order along the string (for the noise)."""

    t: FloatArray
    s: FloatArray
    x: FloatArray
    y: FloatArray
    free_s: bool = False

    def __post_init__(self) -> None:
        """Each a 1-D float64 array, all of one length, at least one point, all finite;
        else DataError (one line), not a bare ValueError from deep in the search."""
        for name in ("t", "s", "x", "y"):
            v = real_array(name, getattr(self, name), "the points", copy=False).reshape(-1)
            object.__setattr__(self, name, v)
            if not np.all(np.isfinite(v)):
                raise DataError(f"the points: {name} holds NaN or infinite values")
        sizes = {self.t.size, self.s.size, self.x.size, self.y.size}
        if len(sizes) > 1:
            raise DataError(f"the points: t, s, x and y must be of one length, not "
                            f"{sorted(sizes)}")
        if self.t.size == 0:
            raise DataError("the points: there are none")

    @classmethod
    def from_motion(cls, m: Motion) -> Points:
        """A motion's grid (nt, ns) flattened to nt ns points."""
        T, S = np.meshgrid(m.t, m.s, indexing="ij")
        return cls(T.ravel(), S.ravel(), m.x.ravel(), m.y.ravel())


def check_fixed(fixed: Mapping[str, object] | None) -> dict[str, float]:
    """The fixed parameters by PARAMETERS' names (``translation`` = (x, y) sets both), each a
    finite real number; else ParameterError naming the parameter."""
    out: dict[str, float] = {}
    for name, value in (fixed or {}).items():
        if name == "translation":
            pair = np.asarray(value, dtype=object).reshape(-1)
            if pair.size != 2:
                raise ParameterError(f"fixed translation must be two numbers (x, y), not "
                                     f"{value!r}")
            out.update(check_fixed({"translation_x": pair[0], "translation_y": pair[1]}))
            continue
        if name not in PARAMETERS:
            raise ParameterError(f"cannot fix {name!r}: the parameters are kink, "
                                 "time_offset, rotation, translation (translation_x, "
                                 "translation_y)")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                             np.integer)):
            raise ParameterError(f"fixed {name} must be a real number, not {value!r}")
        if not math.isfinite(float(value)):
            raise ParameterError(f"fixed {name} must be finite, not {value!r}")
        out[name] = float(value)
    k = out.get("kink")
    if k is not None and not KINK_RANGE[0] <= k < KINK_RANGE[1]:
        raise ParameterError(f"fixed kink {k!r} is outside [0, pi/2)")
    return out


@dataclass(frozen=True)
class Fit:
    """The fitted parameters (``PARAMETERS``), their standard uncertainties (None where the
    data cannot determine a parameter: it is then named in ``undetermined``; None too for a
    parameter held fixed, named in ``fixed``), the RMS over the points of |X_data - X_fit|
    (``residual``, in L), the number of points and the least-squares cost (half the sum of
    squared residuals); ``scatter`` the residual per degree of freedom and coordinate (the
    square root of the reduced chi^2 of unit weights, in L; None without degrees of
    freedom), ``noise`` the noise per coordinate it is judged against (given, or estimated
    from the data: ``noise_given``); ``bootstrap`` the spread over refits of resampled
    frames, if asked for (``bootstrap``)."""

    kink: float
    time_offset: float
    rotation: float
    translation: tuple[float, float]
    kink_uncertainty: float | None
    time_offset_uncertainty: float | None
    rotation_uncertainty: float | None
    translation_uncertainty: tuple[float | None, float | None]
    residual: float
    points: int
    cost: float
    undetermined: tuple[str, ...] = field(default=())
    fixed: tuple[str, ...] = field(default=())
    scatter: float | None = None
    noise: float | None = None
    noise_given: bool = False
    bootstrap: Bootstrap | None = None

    @property
    def misfit(self) -> bool:
        """The scatter is more than MISFIT_RATIO times the noise, and MISFIT_FLOOR."""
        return (self.scatter is not None and self.noise is not None
                and self.scatter > max(MISFIT_RATIO * self.noise, MISFIT_FLOOR))

    def align(self, m: Motion) -> Motion:
        """The data moved into the pseudosolution's frame: X -> R^T (X - translation),
        t -> t - time_offset (the inverse of the fitted map), for ``compare_motion``."""
        x, y = self._inverse(m.x, m.y)
        return Motion(m.t - self.time_offset, m.s, x, y, m.sigma, m.s_sigma, m.source)

    def align_points(self, p: Points) -> Points:
        """``align`` for points."""
        x, y = self._inverse(p.x, p.y)
        return Points(p.t - self.time_offset, p.s, x, y, p.free_s)

    def _inverse(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
        c, s = np.cos(self.rotation), np.sin(self.rotation)
        dx, dy = x - self.translation[0], y - self.translation[1]
        return c * dx + s * dy, -s * dx + c * dy

    def as_dict(self) -> dict[str, object]:
        """The JSON object of ``compare --fit --json`` (docs/compare.md): an undetermined
        parameter's value is None (null) as well as its uncertainty."""
        def known(name: str, v: float) -> float | None:
            return None if name in self.undetermined else v

        bx, by = self.translation
        return {
            "kink": known("kink", self.kink), "kink_uncertainty": self.kink_uncertainty,
            "time_offset": known("time_offset", self.time_offset),
            "time_offset_uncertainty": self.time_offset_uncertainty,
            "rotation": known("rotation", self.rotation),
            "rotation_uncertainty": self.rotation_uncertainty,
            "translation": [known("translation_x", bx), known("translation_y", by)],
            "translation_uncertainty": list(self.translation_uncertainty),
            "residual": self.residual, "undetermined": list(self.undetermined),
            "fixed": list(self.fixed), "scatter": self.scatter, "noise": self.noise,
            "noise_given": self.noise_given, "misfit": self.misfit,
            "bootstrap": None if self.bootstrap is None else self.bootstrap.as_dict(),
        }


def window(kink: float, params: StringParams) -> float:
    """T(kink) = sqrt(mu_tilde L^(3/2) / (1 + c^2)), c = (3/2) tan(kink) (the half window)."""
    c = 1.5 * np.tan(kink)
    return float(np.sqrt(params.mu_tilde * params.length**1.5 / (1.0 + c * c)))


def window_slope(kink: float, params: StringParams) -> float:
    """dT/dkink = -T c (dc/dkink) / (1 + c^2), dc/dkink = (3/2) / cos^2(kink)."""
    c = 1.5 * np.tan(kink)
    return float(-window(kink, params) * c * 1.5 / np.cos(kink) ** 2 / (1.0 + c * c))


def largest_kink(half: float, params: StringParams) -> float:
    """The largest kink whose window T(k) exceeds ``half``: 1 + c^2 = mu_tilde L^(3/2) /
    half^2, tan k = 2c/3 (KINK_RANGE's top for half = 0), less a relative 1e-6."""
    kmax = KINK_RANGE[1] if half == 0 else float(np.arctan(
        2.0 / 3.0 * np.sqrt(params.mu_tilde * params.length**1.5 / half**2 - 1.0)))
    return min(kmax, KINK_RANGE[1]) * (1.0 - 1e-6)


@dataclass(frozen=True)
class Problem:
    """The points, the string and scene, and the data's times' centre and half span.

    The points' times are held relative to ``origin`` (their centre as given): a clock far
    from 0 (a Unix time, 1.7e9 tau) is subtracted once, exactly for times within a factor
    2 of it, so no offset or window below is computed at its magnitude (t - tau at t ~ 1000
    rounded past the window's margin). ``mid`` is the relative times' centre (about 0),
    offsets ``offset()`` are relative too, and a Fit adds ``origin`` back. ``fixed``: the
    parameters held at known values (a fixed time offset relative to ``origin`` too)."""

    points: Points
    params: StringParams
    scene: str | tuple[float, float]
    mid: float
    half_span: float
    kink_max: float
    origin: float = 0.0
    fixed: Mapping[str, float] = field(default_factory=dict)

    @classmethod
    def make(cls, points: Points, params: StringParams,
             scene: str | tuple[float, float] = "sym",
             fixed: Mapping[str, object] | None = None) -> Problem:
        """Raises DataError if no kink's window is long enough for the data's times (about
        the fixed offset, if fixed), or for more than MAX_POINTS points."""
        fix = check_fixed(fixed)
        if points.t.size > MAX_POINTS:
            raise DataError(f"the data hold {points.t.size} points, more than the "
                            f"{MAX_POINTS:.0e} a fit takes (up to about 0.8 ms a point, 160 "
                            "s at the bound): fit every k-th frame, or fewer points a frame")
        origin = 0.5 * (float(np.min(points.t)) + float(np.max(points.t)))
        points = Points(points.t - origin, points.s, points.x, points.y, points.free_s)
        t0, t1 = float(np.min(points.t)), float(np.max(points.t))
        h = 0.5 * (t1 - t0)
        if "time_offset" in fix:
            fix["time_offset"] -= origin
            reach = max(abs(t0 - fix["time_offset"]), abs(t1 - fix["time_offset"]))
        else:
            reach = h
        T0 = window(0.0, params)
        if reach >= T0:
            what = ("the data's frames less the fixed time offset reach" if "time_offset"
                    in fix else "the data's frames span half of")
            raise DataError(f"{what} {reach:.6g} tau, as long as or longer than the widest "
                            f"pseudosolution half window T = {T0:.6g} (kink 0): leave out "
                            "the frames it cannot cover")
        kmax = largest_kink(reach, params)
        if "kink" in fix and fix["kink"] > kmax:
            raise DataError(f"the fixed kink {fix['kink']!r}'s window T = "
                            f"{window(fix['kink'], params):.6g} tau is shorter than the "
                            f"data's reach {reach:.6g} tau: no such pseudosolution holds them")
        return cls(points, params, scene, 0.5 * (t0 + t1), h, kmax, origin, fix)

    def offset(self, kink: float, u: float) -> float:
        """tau = mid + u (T(kink) - h) (1 - WINDOW_MARGIN), relative to ``origin`` (the fixed
        offset, if fixed)."""
        if "time_offset" in self.fixed:
            return self.fixed["time_offset"]
        return self.mid + u * (window(kink, self.params) - self.half_span) * (1 - WINDOW_MARGIN)

    def model(self, kink: float) -> Pseudosolution:
        return Pseudosolution.from_kink(kink, self.params, self.scene)

    def evaluate(self, kink: float, tau: float, names: tuple[str, ...] = ("x", "y"),
                 s: FloatArray | None = None) -> dict[str, FloatArray]:
        """The pseudosolution of ``kink`` at the points (s_i, t_i - tau), s_i the points'
        own (clipped to [0, L]) unless given."""
        p = self.points
        s = np.clip(p.s if s is None else s, 0.0, self.params.length)
        return self.model(kink).evaluate(s, p.t - tau, names)

    def free(self) -> NDArray[np.bool_]:
        """Which of q = (kink, u, theta, bx, by) the fit varies (PARAMETERS not fixed)."""
        return np.array([n not in self.fixed for n in PARAMETERS])

    def arcs(self, kink: float, tau: float, theta: float, bx: float, by: float
             ) -> Projection | None:
        """For free s, each point's projection onto the curve at these parameters (the
        data moved into the model's frame, X -> R^T (X - b)); else None."""
        p = self.points
        if not p.free_s:
            return None
        x, y = rotate(-theta, p.x - bx, p.y - by)
        return project(self.model(kink), p.t - tau, x, y, p.s, self.params.length)


def rotate(theta: float, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """R(theta) (x, y), counter-clockwise."""
    c, s = np.cos(theta), np.sin(theta)
    return c * x - s * y, s * x + c * y


def rigid_fit(px: FloatArray, py: FloatArray, x: FloatArray, y: FloatArray,
              fixed: Mapping[str, float] | None = None) -> tuple[float, float, float, float]:
    """The rotation and translation minimising sum |R P + b - X|^2 (2-D Procrustes, proper
    rotations only): theta = atan2(sum P' x X', sum P' . X') on the centred points. Returns
    (theta, bx, by, half the minimal sum of squares). With some of rotation, translation_x,
    translation_y ``fixed``: the others by alternating their closed forms (each b component
    the mean residual at theta; theta the Procrustes angle about b), a start for ``polish``."""
    fix = dict(fixed or {})
    pcx, pcy, xcx, xcy = px - px.mean(), py - py.mean(), x - x.mean(), y - y.mean()
    theta = fix.get("rotation", float(np.arctan2(np.sum(pcx * xcy - pcy * xcx),
                                                 np.sum(pcx * xcx + pcy * xcy))))
    bx = by = 0.0
    for _ in range(1 if not {"rotation", "translation_x", "translation_y"} & fix.keys() else 4):
        rx, ry = rotate(theta, px, py)
        bx = fix.get("translation_x", float(np.mean(x - rx)))
        by = fix.get("translation_y", float(np.mean(y - ry)))
        if "rotation" not in fix and fix.keys() & {"translation_x", "translation_y"}:
            ux, uy = x - bx, y - by
            theta = float(np.arctan2(np.sum(px * uy - py * ux), np.sum(px * ux + py * uy)))
    rx, ry = rotate(theta, px, py)
    bx = fix.get("translation_x", float(np.mean(x - rx)))
    by = fix.get("translation_y", float(np.mean(y - ry)))
    return theta, bx, by, 0.5 * float(np.sum((rx + bx - x) ** 2 + (ry + by - y) ** 2))


def residuals(prob: Problem, kink: float, tau: float, theta: float, bx: float, by: float,
              s: FloatArray | None = None) -> FloatArray:
    """R X_ps(s_i, t_i - tau) + b - X_i, x components then y components (2n,), at the
    points' own s or at ``s``."""
    f = prob.evaluate(kink, tau, s=s)
    rx, ry = rotate(theta, f["x"], f["y"])
    p = prob.points
    return np.concatenate([rx + bx - p.x, ry + by - p.y])


@dataclass(frozen=True)
class State:
    """The parameters q = (kink, u, theta, bx, by) with the fixed in place, the offset tau,
    and for free s the points' projection there."""

    q: FloatArray
    tau: float
    arcs: Projection | None

    @classmethod
    def at(cls, prob: Problem, q: FloatArray) -> State:
        q = np.asarray(q, dtype=np.float64).copy()
        for i, name in enumerate(PARAMETERS):
            if name in prob.fixed and name != "time_offset":
                q[i] = prob.fixed[name]
        k, u, th, bx, by = (float(v) for v in q)
        tau = prob.offset(k, u)
        return cls(q, tau, prob.arcs(k, tau, th, bx, by))

    def residuals(self, prob: Problem, kink: float | None = None) -> FloatArray:
        """At this state (or another kink at the same u), s the projected for free s."""
        k, u, th, bx, by = (float(v) for v in self.q)
        k = k if kink is None else kink
        s = None if self.arcs is None else self.arcs.s
        return residuals(prob, k, prob.offset(k, u), th, bx, by, s)

    def equations(self, n: int) -> int:
        """2 for each of the n points, less 1 for each free-s point inside a piece (its
        residual is normal to the curve: one number)."""
        inside = 0 if self.arcs is None else int(np.count_nonzero(~self.arcs.on_edge))
        return 2 * n - inside


def _columns(prob: Problem, st: State) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(d r/d kink at fixed u, d r/d tau, the Jacobian in q = (kink, u, theta, bx, by)), at
    fixed s, with free-s points' tangential part removed (module docstring)."""
    k, u, th, bx, by = (float(v) for v in st.q)
    f = prob.evaluate(k, st.tau, ("x", "y", "vx", "vy"),
                      s=None if st.arcs is None else st.arcs.s)
    rx, ry = rotate(th, f["x"], f["y"])
    vx, vy = rotate(th, f["vx"], f["vy"])
    n = rx.size
    d_tau = -np.concatenate([vx, vy])  # d/dtau X_ps(s, t - tau) = -v at fixed s
    lo, hi = max(k - KINK_STEP, 0.0), min(k + KINK_STEP, prob.kink_max)
    d_k = (st.residuals(prob, hi) - st.residuals(prob, lo)) / (hi - lo)
    d_u = d_tau * (window(k, prob.params) - prob.half_span) * (1 - WINDOW_MARGIN)
    one, zero = np.ones(n), np.zeros(n)
    J = np.stack([d_k, d_u, np.concatenate([-ry, rx]), np.concatenate([one, zero]),
                  np.concatenate([zero, one])], axis=1)
    if st.arcs is not None:
        ex, ey = rotate(th, np.cos(st.arcs.phi), np.sin(st.arcs.phi))
        inside = ~st.arcs.on_edge
        ex, ey = np.where(inside, ex, 0.0), np.where(inside, ey, 0.0)
        e = np.concatenate([ex, ey])[:, None]
        for A in (J, d_k[:, None], d_tau[:, None]):
            dot = ex[:, None] * A[:n] + ey[:, None] * A[n:]
            A -= e * np.concatenate([dot, dot])
    return d_k, d_tau, J


def jacobian(prob: Problem, st: State) -> FloatArray:
    """The Jacobian (2n, 5) in the physical parameters (PARAMETERS) at the state: d r/d kink
    at fixed tau = d r/d kink at fixed u - (d r/d tau) u (1 - WINDOW_MARGIN) dT/dkink (the
    offset fixed: d r/d kink as it is)."""
    k, u = float(st.q[0]), float(st.q[1])
    d_k, d_tau, J = _columns(prob, st)
    J = J.copy()
    J[:, 0] = d_k if "time_offset" in prob.fixed else (
        d_k - d_tau * u * (1 - WINDOW_MARGIN) * window_slope(k, prob.params))
    J[:, 1] = d_tau
    return J


def undetermined(J: FloatArray, equations: int | None = None) -> NDArray[np.bool_]:
    """Which columns of J the data cannot determine: a zero column, or a large share
    (> NULL_SHARE) of a right singular vector of the column-normalised J whose singular
    value is below RANK_RTOL of the largest (rank-deficient or near-singular J^T J); all
    when there are fewer ``equations`` (default J's rows) than unknowns."""
    if J.shape[1] == 0:  # every parameter fixed
        return np.zeros(0, dtype=bool)
    norms = np.linalg.norm(J, axis=0)
    out = ~(norms > RANK_RTOL * np.max(norms)) if np.max(norms) > 0 else np.ones(
        J.shape[1], dtype=bool)
    live = np.flatnonzero(~out)
    if live.size:
        _, sv, vt = np.linalg.svd(J[:, live] / norms[live], full_matrices=False)
        for row in vt[sv < RANK_RTOL * sv[0]]:
            out[live[np.abs(row) > NULL_SHARE]] = True
        if (J.shape[0] if equations is None else equations) < live.size:
            out[live] = True  # fewer equations than unknowns: the SVD is short
    return out


def uncertainties(J: FloatArray, r: FloatArray, equations: int | None = None
                  ) -> tuple[list[float | None], NDArray[np.bool_], float | None]:
    """Standard uncertainties sqrt(diag(s^2 (J^T J)^-1)) of the determined parameters,
    s^2 = |r|^2 / (equations - their number), the undetermined held fixed; None for the
    undetermined, and for all if there are no degrees of freedom left. Also the mask and s
    (None without degrees of freedom). ``equations`` defaults to len(r)."""
    eqs = r.size if equations is None else equations
    bad = undetermined(J, eqs)
    keep = np.flatnonzero(~bad)
    dof = eqs - keep.size
    out: list[float | None] = [None] * J.shape[1]
    if dof <= 0:
        return out, bad, None
    s2 = float(r @ r) / dof
    if keep.size == 0:
        return out, bad, math.sqrt(s2)
    Jk = J[:, keep]
    cov = s2 * np.linalg.inv(Jk.T @ Jk)
    for i, v in zip(keep, np.sqrt(np.maximum(np.diag(cov), 0.0)), strict=True):
        out[int(i)] = float(v)
    return out, bad, math.sqrt(s2)


def grid_search(prob: Problem) -> list[FloatArray]:
    """The STARTS best starts q = (kink, u, theta, bx, by), one per kink: on GRID_KINKS
    kinks x GRID_OFFSETS offsets (one of each if fixed), each with its best rigid motion
    (``rigid_fit``, the fixed of it held), at the points' own (guessed) s."""
    p = prob.points
    s = np.clip(p.s, 0.0, prob.params.length)
    kinks = [prob.fixed["kink"]] if "kink" in prob.fixed else np.linspace(
        0.0, prob.kink_max, GRID_KINKS)
    offsets = [0.0] if "time_offset" in prob.fixed else np.linspace(-1.0, 1.0, GRID_OFFSETS)
    best = []
    for k in kinks:
        model = prob.model(float(k))
        row = []
        for u in offsets:
            f = model.evaluate(s, p.t - prob.offset(float(k), float(u)), ("x", "y"))
            th, bx, by, cost = rigid_fit(f["x"], f["y"], p.x, p.y, prob.fixed)
            row.append((cost, np.array([k, u, th, bx, by])))
        best.append(min(row, key=lambda r: r[0]))
    best.sort(key=lambda r: r[0])
    return [q for _, q in best[:STARTS]]


def polish(prob: Problem, q0: FloatArray) -> FloatArray:
    """scipy.optimize.least_squares (trf, analytic Jacobian) over the free parameters from
    q0; the optimum q (the fixed in place)."""
    from scipy.optimize import least_squares

    free = prob.free()
    base = State.at(prob, q0).q
    cache: dict[bytes, State] = {}

    def state(v: FloatArray) -> State:
        key = v.tobytes()
        if key not in cache:
            q = base.copy()
            q[free] = v
            cache.clear()
            cache[key] = State.at(prob, q)
        return cache[key]

    lo = np.array([0.0, -1.0, -np.inf, -np.inf, -np.inf])[free]
    hi = np.array([prob.kink_max, 1.0, np.inf, np.inf, np.inf])[free]
    x0 = np.clip(base[free], lo, hi)
    res = least_squares(lambda v: state(v).residuals(prob),
                        x0, jac=lambda v: _columns(prob, state(v))[2][:, free],
                        bounds=(lo, hi), method="trf", x_scale="jac", ftol=1e-12,
                        xtol=1e-12, gtol=1e-12, max_nfev=200)
    q = base.copy()
    q[free] = res.x
    return q


def finish(prob: Problem, q: FloatArray, noise: float | None = None) -> Fit:
    """The Fit at q: parameters, uncertainties (of the free), the undetermined, the scatter
    and the noise (``noise``, else estimated from the data)."""
    st = State.at(prob, q)
    k, u, th, bx, by = (float(v) for v in st.q)
    r = st.residuals(prob)
    n = prob.points.t.size
    free = np.flatnonzero(prob.free())
    sub, bad_sub, scatter = uncertainties(jacobian(prob, st)[:, free], r, st.equations(n))
    sig: list[float | None] = [None] * len(PARAMETERS)
    bad = np.zeros(len(PARAMETERS), dtype=bool)
    for j, col in enumerate(free):
        sig[int(col)], bad[int(col)] = sub[j], bad_sub[j]
    ranges = {**RANGES, "time_offset": 2 * window(0.0, prob.params)}
    for i, name in enumerate(PARAMETERS):
        v = sig[i]
        if name in ranges and v is not None and v > ranges[name]:
            bad[i], sig[i] = True, None
    cost = 0.5 * float(r @ r)
    check_clock(prob, st.tau)
    p = prob.points
    return Fit(kink=k, time_offset=prob.origin + st.tau,
               rotation=float(np.arctan2(np.sin(th), np.cos(th))), translation=(bx, by),
               kink_uncertainty=sig[0], time_offset_uncertainty=sig[1], rotation_uncertainty=sig[2],
               translation_uncertainty=(sig[3], sig[4]), residual=float(np.sqrt(2 * cost / n)),
               points=n, cost=cost,
               undetermined=tuple(PARAMETERS[i] for i in np.flatnonzero(bad)),
               fixed=tuple(name for name in PARAMETERS if name in prob.fixed),
               scatter=scatter, noise=noise if noise is not None else noise_estimate(
                   p.t, p.x, p.y), noise_given=noise is not None)


def check_clock(prob: Problem, tau: float) -> None:
    """DataError unless the data's times, less the fitted offset, stay apart in float64
    as they are: a window T so long (mu_tilde = 1e300: T = 1e150 tau) that the fit may put
    the clock anywhere in it can round every frame onto one instant."""
    t = np.unique(prob.points.t)
    if np.unique(t - tau).size < t.size:
        T = window(0.0, prob.params)
        raise DataError(
            f"the fitted time offset, {prob.origin + tau:.3g} tau, is too large for the "
            f"frames {float(np.min(np.diff(t))) if t.size > 1 else 0.0:.3g} tau apart: t - "
            f"offset rounds them together in float64; the pseudosolution's window 2T = "
            f"{2 * T:.3g} tau (mu_tilde = {prob.params.mu_tilde:.3g}) is far longer than "
            "the data, which cannot place the clock in it: give mu_tilde in units where "
            "the window is of the data's length")


def check_noise(noise: float | None) -> float | None:
    """A given noise: a finite real number > 0 (L, per coordinate); else ParameterError."""
    if noise is None:
        return None
    if isinstance(noise, bool) or not isinstance(noise, (int, float, np.floating,
                                                         np.integer)):
        raise ParameterError(f"noise must be a real number, not {noise!r}")
    if not (math.isfinite(float(noise)) and noise > 0):
        raise ParameterError(f"noise must be finite and > 0, not {noise!r}")
    return float(noise)


def fit_points(points: Points, params: StringParams | None = None,
               scene: str | tuple[float, float] = "sym",
               fixed: Mapping[str, object] | None = None,
               noise: float | None = None) -> Fit:
    """The least-squares fit of the module docstring on ``points``: the grid search, then
    the best STARTS polished, and the least cost kept. ``fixed``: parameters held at known
    values, by PARAMETERS' names (``translation``: the pair); ``noise``: the noise per
    coordinate (L) for the misfit verdict, else estimated from the data. Raises DataError
    if no window holds the data's times, ParameterError for a bad ``fixed`` or ``noise``."""
    noise = check_noise(noise)
    prob = Problem.make(points, params or StringParams(), scene, fixed)
    starts = grid_search(prob)
    if 2 * points.t.size < int(np.count_nonzero(prob.free())) or not prob.free().any():
        return finish(prob, starts[0], noise)  # fewer numbers than unknowns, or none free
    qs = [polish(prob, q) for q in starts]
    costs = [float(np.sum(State.at(prob, q).residuals(prob) ** 2)) for q in qs]
    return finish(prob, qs[int(np.argmin(costs))], noise)


def local_fit(points: Points, start: tuple[float, float, float, float, float],
              params: StringParams | None = None,
              scene: str | tuple[float, float] = "sym",
              fixed: Mapping[str, object] | None = None) -> Fit:
    """``polish`` alone from start = (kink, time_offset, rotation, bx, by): a local fit
    (no grid search), which can stop in a local minimum."""
    prob = Problem.make(points, params or StringParams(), scene, fixed)
    k = float(np.clip(start[0], 0.0, prob.kink_max))
    span = (window(k, prob.params) - prob.half_span) * (1 - WINDOW_MARGIN)
    u = float(np.clip((start[1] - prob.origin - prob.mid) / span, -1.0, 1.0)) \
        if span > 0 else 0.0
    return finish(prob, polish(prob, np.array([k, u, *start[2:]], dtype=np.float64)))


def fit_motion(m: Motion, params: StringParams | None = None,
               scene: str | tuple[float, float] = "sym",
               fixed: Mapping[str, object] | None = None,
               noise: float | None = None) -> Fit:
    """``fit_points`` on a motion's grid."""
    return fit_points(Points.from_motion(m), params, scene, fixed, noise)


@dataclass(frozen=True)
class Bootstrap:
    """The spread (sample standard deviation) of each parameter (PARAMETERS' order; None
    for a fixed one) over ``n`` refits of the data's frames drawn with replacement, of
    ``tried`` draws (a draw whose frames no window holds is left out)."""

    n: int
    tried: int
    spread: tuple[float | None, ...]

    def as_dict(self) -> dict[str, object]:
        return {"n": self.n, "tried": self.tried, **dict(zip(PARAMETERS, self.spread,
                                                                strict=True))}


def bootstrap(points: Points, fit: Fit, n: int, params: StringParams | None = None,
              scene: str | tuple[float, float] = "sym",
              fixed: Mapping[str, object] | None = None, seed: int = 0) -> Bootstrap:
    """Resample the frames with replacement ``n`` times and refit each draw locally from
    ``fit`` (``local_fit``): the parameters' spread, which counts errors correlated within
    a frame (a real string's model error) that the stated uncertainties do not. Raises
    DataError for fewer than 2 frames or fewer than 2 draws that fit."""
    frames = list(np.split(np.argsort(points.t, kind="stable"), np.flatnonzero(
        np.diff(np.sort(points.t))) + 1))
    if len(frames) < 2:
        raise DataError("the bootstrap resamples frames: it needs 2 frames or more")
    rng = np.random.default_rng(seed)
    start = (fit.kink, fit.time_offset, fit.rotation, *fit.translation)
    got = []
    for _ in range(n):
        idx = np.concatenate([frames[i] for i in rng.integers(0, len(frames), len(frames))])
        try:
            f = local_fit(Points(points.t[idx], points.s[idx], points.x[idx], points.y[idx],
                                 points.free_s), start, params, scene, fixed)
        except DataError:
            continue
        turn = fit.rotation + float(np.angle(np.exp(1j * (f.rotation - fit.rotation))))
        got.append([f.kink, f.time_offset, turn, *f.translation])
    if len(got) < 2:
        raise DataError(f"the bootstrap: {len(got)} of {n} draws could be fitted")
    sd = np.std(np.array(got), axis=0, ddof=1)
    names = set(fit.fixed)
    return Bootstrap(len(got), n, tuple(None if name in names else float(v)
                                        for name, v in zip(PARAMETERS, sd, strict=True)))


def towed_end_distance(c: Comparison) -> FloatArray:
    """|X(s_last, t) - X_ps(s_last, t)| / L at each frame (nt,): at the towed end, whose
    path the pseudosolution prescribes (a towed simulation follows it exactly). Tracked
    data (s unknown, the last point maybe short of s = L): the last point's distance from
    the curve at its projected s (``Comparison.towed_end``)."""
    if c.towed_end is not None:
        return c.towed_end
    m = c.motion
    return np.hypot(m.x[:, -1] - c.pseudo_x[:, -1], m.y[:, -1] - c.pseudo_y[:, -1]) / c.length
