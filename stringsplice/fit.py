"""Which pseudosolution does a motion follow? A least-squares fit of the kink, a time offset
and a planar rigid motion (docs/compare.md, "--fit"):

    X_data(s, t) = R(rotation) X_ps(s, t - time_offset) + translation,

R the counter-clockwise rotation by ``rotation`` (rad), time_offset in tau, X_ps the
pseudosolution of the kink (eqs. fisheq, pulleq with the scene and string as given), on the
data's own points (t_i, s_i). Every frame must stay inside the window |t - time_offset| < T
(the kink's half window): the offset is searched as tau = mid + u (T(kink) - h), |u| <= 1,
with mid and h the centre and half span of the data's times, so no search step leaves it.

The search is global, then local: on a grid of kinks and offsets the best rotation and
translation are the closed-form Procrustes solution (``rigid_fit``); the best few grid points
start ``scipy.optimize.least_squares`` over all five parameters (``polish``). Uncertainties
are s^2 (J^T J)^-1, J the Jacobian in the five parameters at the optimum, s^2 the residual
sum of squares over (2 n_points - n_parameters): they assume independent errors of one size;
model error (a real string is no pseudosolution) is correlated, and makes them too small.

Parameters the data cannot tell apart (a rank-deficient or near-singular J, e.g. one frame at
t = 0, where the end piece has no length and the kink no effect; an uncertainty wider than
the parameter's whole range, ``RANGES``; fewer numbers than unknowns) are named in
``Fit.undetermined`` and have no uncertainty; the others' are then those with the
undetermined held fixed.

Pure numerics: numpy and scipy, no files.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .compare import Comparison, Motion
from .errors import KINK_RANGE, DataError
from .params import StringParams, real_array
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
#: The most points a fit takes: its cost is about 0.4 ms a point (the grid search's 208
#: evaluations of every point, then up to 4 x 200 of the polish), 80 s here at this bound;
#: 10^6 frames of tracked data ran for hours, silently.
MAX_POINTS = 200_000
#: The towed-end check of ``compare`` without --fit: RMS over frames of the distance between
#: the data's and the pseudosolution's last point, as a fraction of L (docs/compare.md).
TOWED_END_TOLERANCE = 0.01


@dataclass(frozen=True)
class Points:
    """Data points (n,) each: time t, arc length s from the free end, position (x, y)."""

    t: FloatArray
    s: FloatArray
    x: FloatArray
    y: FloatArray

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


@dataclass(frozen=True)
class Fit:
    """The fitted parameters (``PARAMETERS``), their standard uncertainties (None where the
    data cannot determine a parameter: it is then named in ``undetermined``), the RMS over
    the points of |X_data - X_fit| (``residual``, in L), the number of points and the
    least-squares cost (half the sum of squared residuals)."""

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

    def align(self, m: Motion) -> Motion:
        """The data moved into the pseudosolution's frame: X -> R^T (X - translation),
        t -> t - time_offset (the inverse of the fitted map), for ``compare_motion``."""
        c, s = np.cos(self.rotation), np.sin(self.rotation)
        dx, dy = m.x - self.translation[0], m.y - self.translation[1]
        return Motion(m.t - self.time_offset, m.s, c * dx + s * dy, -s * dx + c * dy,
                      m.sigma, m.s_sigma, m.source)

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
        }


def window(kink: float, params: StringParams) -> float:
    """T(kink) = sqrt(mu_tilde L^(3/2) / (1 + c^2)), c = (3/2) tan(kink) (the half window)."""
    c = 1.5 * np.tan(kink)
    return float(np.sqrt(params.mu_tilde * params.length**1.5 / (1.0 + c * c)))


def window_slope(kink: float, params: StringParams) -> float:
    """dT/dkink = -T c (dc/dkink) / (1 + c^2), dc/dkink = (3/2) / cos^2(kink)."""
    c = 1.5 * np.tan(kink)
    return float(-window(kink, params) * c * 1.5 / np.cos(kink) ** 2 / (1.0 + c * c))


@dataclass(frozen=True)
class Problem:
    """The points, the string and scene, and the data's times' centre and half span.

    The points' times are held relative to ``origin`` (their centre as given): a clock far
    from 0 (a Unix time, 1.7e9 tau) is subtracted once, exactly for times within a factor
    2 of it, so no offset or window below is computed at its magnitude (t - tau at t ~ 1000
    rounded past the window's margin). ``mid`` is the relative times' centre (about 0),
    offsets ``offset()`` are relative too, and a Fit adds ``origin`` back."""

    points: Points
    params: StringParams
    scene: str | tuple[float, float]
    mid: float
    half_span: float
    kink_max: float
    origin: float = 0.0

    @classmethod
    def make(cls, points: Points, params: StringParams,
             scene: str | tuple[float, float] = "sym") -> Problem:
        """Raises DataError if no kink's window is long enough for the data's times, or
        for more than MAX_POINTS points."""
        if points.t.size > MAX_POINTS:
            raise DataError(f"the data hold {points.t.size} points, more than the "
                            f"{MAX_POINTS:.0e} a fit takes (about 0.4 ms a point, 80 s at "
                            "the bound): fit every k-th frame, or fewer points a frame")
        origin = 0.5 * (float(np.min(points.t)) + float(np.max(points.t)))
        points = Points(points.t - origin, points.s, points.x, points.y)
        t0, t1 = float(np.min(points.t)), float(np.max(points.t))
        h = 0.5 * (t1 - t0)
        T0 = window(0.0, params)
        if h >= T0:
            raise DataError(f"the data's frames span {t1 - t0:.6g} tau, as long as or longer "
                            f"than the widest pseudosolution window 2T = {2 * T0:.6g} "
                            "(kink 0): leave out the frames it cannot cover")
        # T(k) = h: 1 + c^2 = mu_tilde L^(3/2) / h^2, tan k = 2c/3
        kmax = KINK_RANGE[1] if h == 0 else float(np.arctan(
            2.0 / 3.0 * np.sqrt(params.mu_tilde * params.length**1.5 / h**2 - 1.0)))
        return cls(points, params, scene, 0.5 * (t0 + t1), h,
                   min(kmax, KINK_RANGE[1]) * (1.0 - 1e-6), origin)

    def offset(self, kink: float, u: float) -> float:
        """tau = mid + u (T(kink) - h) (1 - WINDOW_MARGIN), relative to ``origin``."""
        return self.mid + u * (window(kink, self.params) - self.half_span) * (1 - WINDOW_MARGIN)

    def model(self, kink: float) -> Pseudosolution:
        return Pseudosolution.from_kink(kink, self.params, self.scene)

    def evaluate(self, kink: float, tau: float, names: tuple[str, ...] = ("x", "y")
                 ) -> dict[str, FloatArray]:
        """The pseudosolution of ``kink`` at the points (s_i, t_i - tau)."""
        p = self.points
        s = np.clip(p.s, 0.0, self.params.length)
        return self.model(kink).evaluate(s, p.t - tau, names)


def rotate(theta: float, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """R(theta) (x, y), counter-clockwise."""
    c, s = np.cos(theta), np.sin(theta)
    return c * x - s * y, s * x + c * y


def rigid_fit(px: FloatArray, py: FloatArray, x: FloatArray, y: FloatArray
              ) -> tuple[float, float, float, float]:
    """The rotation and translation minimising sum |R P + b - X|^2 (2-D Procrustes, proper
    rotations only): theta = atan2(sum P' x X', sum P' . X') on the centred points. Returns
    (theta, bx, by, half the minimal sum of squares)."""
    pcx, pcy, xcx, xcy = px - px.mean(), py - py.mean(), x - x.mean(), y - y.mean()
    theta = float(np.arctan2(np.sum(pcx * xcy - pcy * xcx), np.sum(pcx * xcx + pcy * xcy)))
    rx, ry = rotate(theta, px, py)
    bx, by = float(np.mean(x - rx)), float(np.mean(y - ry))
    return theta, bx, by, 0.5 * float(np.sum((rx + bx - x) ** 2 + (ry + by - y) ** 2))


def residuals(prob: Problem, kink: float, tau: float, theta: float, bx: float, by: float
              ) -> FloatArray:
    """R X_ps(s_i, t_i - tau) + b - X_i, x components then y components (2n,)."""
    f = prob.evaluate(kink, tau)
    rx, ry = rotate(theta, f["x"], f["y"])
    p = prob.points
    return np.concatenate([rx + bx - p.x, ry + by - p.y])


def _columns(prob: Problem, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(d r/d kink at fixed u, d r/d tau, the Jacobian in q = (kink, u, theta, bx, by))."""
    k, u, th, bx, by = (float(v) for v in q)
    tau = prob.offset(k, u)
    f = prob.evaluate(k, tau, ("x", "y", "vx", "vy"))
    rx, ry = rotate(th, f["x"], f["y"])
    vx, vy = rotate(th, f["vx"], f["vy"])
    n = rx.size
    d_tau = -np.concatenate([vx, vy])  # d/dtau X_ps(s, t - tau) = -v at fixed s
    lo, hi = max(k - KINK_STEP, 0.0), min(k + KINK_STEP, prob.kink_max)
    d_k = (residuals(prob, hi, prob.offset(hi, u), th, bx, by)
           - residuals(prob, lo, prob.offset(lo, u), th, bx, by)) / (hi - lo)
    d_u = d_tau * (window(k, prob.params) - prob.half_span) * (1 - WINDOW_MARGIN)
    one, zero = np.ones(n), np.zeros(n)
    J = np.stack([d_k, d_u, np.concatenate([-ry, rx]), np.concatenate([one, zero]),
                  np.concatenate([zero, one])], axis=1)
    return d_k, d_tau, J


def jacobian(prob: Problem, q: FloatArray) -> FloatArray:
    """The Jacobian (2n, 5) in the physical parameters (PARAMETERS) at q: d r/d kink at
    fixed tau = d r/d kink at fixed u - (d r/d tau) u (1 - WINDOW_MARGIN) dT/dkink."""
    k, u = float(q[0]), float(q[1])
    d_k, d_tau, J = _columns(prob, q)
    J = J.copy()
    J[:, 0] = d_k - d_tau * u * (1 - WINDOW_MARGIN) * window_slope(k, prob.params)
    J[:, 1] = d_tau
    return J


def undetermined(J: FloatArray) -> NDArray[np.bool_]:
    """Which columns of J the data cannot determine: a zero column, or a large share
    (> NULL_SHARE) of a right singular vector of the column-normalised J whose singular
    value is below RANK_RTOL of the largest (rank-deficient or near-singular J^T J)."""
    norms = np.linalg.norm(J, axis=0)
    out = ~(norms > RANK_RTOL * np.max(norms)) if np.max(norms) > 0 else np.ones(
        J.shape[1], dtype=bool)
    live = np.flatnonzero(~out)
    if live.size:
        _, sv, vt = np.linalg.svd(J[:, live] / norms[live], full_matrices=False)
        for row in vt[sv < RANK_RTOL * sv[0]]:
            out[live[np.abs(row) > NULL_SHARE]] = True
        if J.shape[0] < live.size:  # fewer equations than unknowns: the SVD is short
            out[live] = True
    return out


def uncertainties(J: FloatArray, r: FloatArray) -> tuple[list[float | None], NDArray[np.bool_]]:
    """Standard uncertainties sqrt(diag(s^2 (J^T J)^-1)) of the determined parameters,
    s^2 = |r|^2 / (len(r) - their number), the undetermined held fixed; None for the
    undetermined, and for all if there are no degrees of freedom left. Also the mask."""
    bad = undetermined(J)
    keep = np.flatnonzero(~bad)
    dof = r.size - keep.size
    out: list[float | None] = [None] * J.shape[1]
    if keep.size == 0 or dof <= 0:
        return out, bad
    s2 = float(r @ r) / dof
    Jk = J[:, keep]
    cov = s2 * np.linalg.inv(Jk.T @ Jk)
    for i, v in zip(keep, np.sqrt(np.maximum(np.diag(cov), 0.0)), strict=True):
        out[int(i)] = float(v)
    return out, bad


def grid_search(prob: Problem) -> list[FloatArray]:
    """The STARTS best starts q = (kink, u, theta, bx, by), one per kink: on GRID_KINKS
    kinks x GRID_OFFSETS offsets, each with its best rigid motion (``rigid_fit``)."""
    p = prob.points
    s = np.clip(p.s, 0.0, prob.params.length)
    best = []
    for k in np.linspace(0.0, prob.kink_max, GRID_KINKS):
        model = prob.model(float(k))
        row = []
        for u in np.linspace(-1.0, 1.0, GRID_OFFSETS):
            f = model.evaluate(s, p.t - prob.offset(float(k), float(u)), ("x", "y"))
            th, bx, by, cost = rigid_fit(f["x"], f["y"], p.x, p.y)
            row.append((cost, np.array([k, u, th, bx, by])))
        best.append(min(row, key=lambda r: r[0]))
    best.sort(key=lambda r: r[0])
    return [q for _, q in best[:STARTS]]


def polish(prob: Problem, q0: FloatArray) -> FloatArray:
    """scipy.optimize.least_squares (trf, analytic Jacobian) from q0; the optimum q."""
    from scipy.optimize import least_squares

    def fun(q: FloatArray) -> FloatArray:
        k, u = float(q[0]), float(q[1])
        return residuals(prob, k, prob.offset(k, u), float(q[2]), float(q[3]), float(q[4]))

    lo = [0.0, -1.0, -np.inf, -np.inf, -np.inf]
    hi = [prob.kink_max, 1.0, np.inf, np.inf, np.inf]
    x0 = np.clip(np.asarray(q0, dtype=np.float64), lo, hi)
    res = least_squares(fun, x0, jac=lambda q: _columns(prob, q)[2], bounds=(lo, hi),
                        method="trf", x_scale="jac", ftol=1e-12, xtol=1e-12, gtol=1e-12,
                        max_nfev=200)
    return np.asarray(res.x, dtype=np.float64)


def finish(prob: Problem, q: FloatArray) -> Fit:
    """The Fit at q: parameters, uncertainties and the undetermined."""
    k, u, th, bx, by = (float(v) for v in q)
    tau = prob.offset(k, u)
    r = residuals(prob, k, tau, th, bx, by)
    sig, bad = uncertainties(jacobian(prob, q), r)
    ranges = {**RANGES, "time_offset": 2 * window(0.0, prob.params)}
    for i, name in enumerate(PARAMETERS):
        v = sig[i]
        if name in ranges and v is not None and v > ranges[name]:
            bad[i], sig[i] = True, None
    n = prob.points.t.size
    cost = 0.5 * float(r @ r)
    check_clock(prob, tau)
    return Fit(kink=k, time_offset=prob.origin + tau,
               rotation=float(np.arctan2(np.sin(th), np.cos(th))), translation=(bx, by),
               kink_uncertainty=sig[0], time_offset_uncertainty=sig[1], rotation_uncertainty=sig[2],
               translation_uncertainty=(sig[3], sig[4]), residual=float(np.sqrt(2 * cost / n)),
               points=n, cost=cost,
               undetermined=tuple(PARAMETERS[i] for i in np.flatnonzero(bad)))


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


def fit_points(points: Points, params: StringParams | None = None,
               scene: str | tuple[float, float] = "sym") -> Fit:
    """The least-squares fit of the module docstring on ``points``: the grid search, then
    the best STARTS polished, and the least cost kept. Raises DataError if no window holds
    the data's times."""
    prob = Problem.make(points, params or StringParams(), scene)
    starts = grid_search(prob)
    if 2 * points.t.size < len(PARAMETERS):  # fewer numbers than unknowns: all undetermined
        return finish(prob, starts[0])
    qs = [polish(prob, q) for q in starts]
    costs = [0.5 * float(np.sum(residuals(prob, float(q[0]), prob.offset(float(q[0]),
             float(q[1])), float(q[2]), float(q[3]), float(q[4])) ** 2)) for q in qs]
    return finish(prob, qs[int(np.argmin(costs))])


def local_fit(points: Points, start: tuple[float, float, float, float, float],
              params: StringParams | None = None,
              scene: str | tuple[float, float] = "sym") -> Fit:
    """``polish`` alone from start = (kink, time_offset, rotation, bx, by): a local fit
    (no grid search), which can stop in a local minimum."""
    prob = Problem.make(points, params or StringParams(), scene)
    k = float(np.clip(start[0], 0.0, prob.kink_max))
    span = (window(k, prob.params) - prob.half_span) * (1 - WINDOW_MARGIN)
    u = float(np.clip((start[1] - prob.origin - prob.mid) / span, -1.0, 1.0)) \
        if span > 0 else 0.0
    return finish(prob, polish(prob, np.array([k, u, *start[2:]], dtype=np.float64)))


def fit_motion(m: Motion, params: StringParams | None = None,
               scene: str | tuple[float, float] = "sym") -> Fit:
    """``fit_points`` on a motion's grid."""
    return fit_points(Points.from_motion(m), params, scene)


def towed_end_distance(c: Comparison) -> FloatArray:
    """|X(s_last, t) - X_ps(s_last, t)| / L at each frame (nt,): at the towed end, whose
    path the pseudosolution prescribes (a towed simulation follows it exactly)."""
    m = c.motion
    return np.hypot(m.x[:, -1] - c.pseudo_x[:, -1], m.y[:, -1] - c.pseudo_y[:, -1]) / c.length
