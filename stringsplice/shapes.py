"""The chain's initial state for any tow: a sampled shape, or a built-in one.

A shape gives the positions (and velocities, default rest) of the chain's nodes s_j at t0,
s measured from the free end (s = 0) to the towed end (s = L). ``Chain.project`` then makes
the state consistent with the rigid links (``--start mass|links``) and rebuilds the nodes
from the towed end, so only the links' directions (and the velocities) are taken from the
shape.

* :class:`SampledShape`: samples s_i, x_i, y_i [, vx_i, vy_i] (a file's), interpolated
  linearly in s at the nodes (exact where the samples are the nodes). Its polygon must
  have the string's length L to within LENGTH_TOL L, and its s = L end must be where the
  tow is at t0, to within the same.
* :class:`StraightShape`: a straight line, every link at the angle ``theta`` (the tangent
  from the free end toward the towed end, as the chain's theta: pi/2 hangs straight down
  from the towed end).
* :class:`HangingMode`: the hanging chain's k-th normal mode, lateral displacement
  u(s) = a L J0(j_{0,k} sqrt(s/L)) (s from the free end; J0(j_{0,k}) = 0 at the fixed
  top), below the towed end. Its angular frequency is omega_k = (j_{0,k}/2) sqrt(g/L),
  period 4 pi / j_{0,k} sqrt(L/g): 5.22548, 2.27648, 1.45213 for k = 1, 2, 3 at g = L = 1
  (small amplitude). Each link keeps its length: the chords are (du_k, -sqrt(h_k^2 - du_k^2)).

``builtin_shape`` reads the command line's names: ``straight:THETA``, ``hanging`` (the same
as ``straight:pi/2``) and ``hanging:K:A`` (mode K, amplitude A as a fraction of L).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DataError, ParameterError
from .params import real, real_array
from .reprs import summary_repr

FloatArray = NDArray[np.float64]

#: A sampled shape's polygon length, and the distance of its towed end from the tow, may
#: miss L and 0 by this fraction of L.
LENGTH_TOL = 1e-3
#: The fewest samples a shape may have.
MIN_SHAPE_POINTS = 2
#: The highest hanging mode offered (j_{0,k} for k <= this, scipy.special.jn_zeros).
MAX_MODE = 50
BUILTINS = ("straight:THETA", "hanging", "hanging:K:A")

NodeState = tuple[FloatArray, FloatArray, FloatArray, FloatArray]


class Shape(Protocol):
    """What ``simulate`` asks of a start: the node states at the chain's nodes."""

    def nodes(self, s: FloatArray, length: float, anchor: FloatArray) -> NodeState:
        """x, y, vx, vy (N+1,) at the nodes s (0 .. L), the towed end at ``anchor`` (2,)."""
        ...


@dataclass(frozen=True)
class SampledShape:
    """Samples of a shape (module docstring): s (M,) strictly increasing from 0 to L,
    x, y (M,), optional vx, vy (M,)."""

    __repr__ = summary_repr

    s: FloatArray
    x: FloatArray
    y: FloatArray
    vx: FloatArray | None = None
    vy: FloatArray | None = None
    source: str = "the shape"

    def __post_init__(self) -> None:
        cols = {k: getattr(self, k) for k in ("s", "x", "y", "vx", "vy")
                if getattr(self, k) is not None}
        if ("vx" in cols) != ("vy" in cols):
            raise DataError(f"{self.source}: give vx and vy together")
        arrs = {k: real_array(k, v, self.source).reshape(-1) for k, v in cols.items()}
        m = arrs["s"].size
        if m < MIN_SHAPE_POINTS:
            raise DataError(f"{self.source} has {m} samples, fewer than {MIN_SHAPE_POINTS}")
        for k, v in arrs.items():
            if v.size != m:
                raise DataError(f"{self.source}: column {k!r} has {v.size} values, s has {m}")
            if not np.all(np.isfinite(v)):
                i = int(np.flatnonzero(~np.isfinite(v))[0])
                raise DataError(f"{self.source}: {k} is NaN or infinite at row {i + 1}")
        if np.any(np.diff(arrs["s"]) <= 0):
            i = int(np.flatnonzero(np.diff(arrs["s"]) <= 0)[0])
            raise DataError(f"{self.source}: s must increase strictly (row {i + 2})")
        for k, v in arrs.items():
            object.__setattr__(self, k, v)

    def polygon_length(self) -> float:
        """sum_i |X_{i+1} - X_i|."""
        return float(np.sum(np.hypot(np.diff(self.x), np.diff(self.y))))

    def check_length(self, length: float) -> None:
        """DataError unless s runs from 0 to L and the polygon is L long, to LENGTH_TOL L."""
        tol = LENGTH_TOL * length
        s0, s1, poly = float(self.s[0]), float(self.s[-1]), self.polygon_length()
        if abs(s0) > tol or abs(s1 - length) > tol:
            raise DataError(f"{self.source}: s runs from {s0:.6g} to {s1:.6g}, not from 0 "
                            f"(the free end) to L = {length:.6g}, within {LENGTH_TOL:g} L")
        if abs(poly - length) > tol:
            raise DataError(f"{self.source}: the shape's polygon is {poly:.6g} long, not "
                            f"L = {length:.6g} within {LENGTH_TOL:g} L (the wrong length)")

    def nodes(self, s: FloatArray, length: float, anchor: FloatArray) -> NodeState:
        self.check_length(length)
        end = np.array([self.x[-1], self.y[-1]])
        gap = float(np.hypot(*(end - np.asarray(anchor))))
        if gap > LENGTH_TOL * length:
            raise DataError(
                f"{self.source}: its s = L end ({end[0]:.6g}, {end[1]:.6g}) is {gap:.3g} "
                f"from where the tow is at t0 ({anchor[0]:.6g}, {anchor[1]:.6g}); at most "
                f"{LENGTH_TOL:g} L")
        u = self.s * (length / float(self.s[-1]))  # exactly 0 .. L at the ends
        u[0] = 0.0
        vals = [np.interp(s, u, v) for v in (self.x, self.y)]
        if self.vx is None or self.vy is None:
            vals += [np.zeros_like(s), np.zeros_like(s)]
        else:
            vals += [np.interp(s, u, self.vx), np.interp(s, u, self.vy)]
        return vals[0], vals[1], vals[2], vals[3]


@dataclass(frozen=True)
class StraightShape:
    """A straight line at rest, every link at the angle ``theta`` (rad)."""

    theta: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "theta", real("the straight shape's angle", self.theta))

    def nodes(self, s: FloatArray, length: float, anchor: FloatArray) -> NodeState:
        back = length - np.asarray(s, dtype=np.float64)
        x = anchor[0] - back * math.cos(self.theta)
        y = anchor[1] - back * math.sin(self.theta)
        return x, y, np.zeros_like(x), np.zeros_like(x)


@dataclass(frozen=True)
class HangingMode:
    """The hanging chain's mode ``mode`` (1, 2, ...) at rest, amplitude a = ``amplitude``
    (a fraction of L; |a| j_{0,k}^2 / 4 < 1, every link's lateral step shorter than it)."""

    mode: int
    amplitude: float
    #: a tip mass M as a fraction of the chain's mass mu L (``Chain.tip_mass``): the mode is
    #: then the Bessel combination of ``tip_mode`` (0: J0 alone)
    tip: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.mode, bool) or not isinstance(self.mode, (int, np.integer)) or not (
                1 <= self.mode <= MAX_MODE):
            raise ParameterError(f"the hanging mode must be an integer in 1..{MAX_MODE}, "
                                 f"got {self.mode!r}")
        a = real("the hanging mode's amplitude", self.amplitude)
        object.__setattr__(self, "amplitude", a)
        if not abs(a) * self.root**2 / 4 < 1:
            raise ParameterError(
                f"the hanging mode's amplitude must be finite with |a| j^2 / 4 < 1 "
                f"(|a| < {4 / self.root**2:.4g} for mode {self.mode}), got {self.amplitude!r}")

    @property
    def root(self) -> float:
        """j_{0,k}, the k-th zero of J0."""
        from scipy.special import jn_zeros

        return float(jn_zeros(0, int(self.mode))[-1])

    def period(self, gravity: float, length: float) -> float:
        """The small-amplitude period 4 pi / j_{0,k} sqrt(L / g) (with a tip mass, 2 pi / w,
        w the ``tip_mode`` frequency)."""
        if self.tip:
            return 2 * math.pi / tip_mode(self.tip, self.mode)[0] * math.sqrt(length / gravity)
        return 4 * math.pi / self.root * math.sqrt(length / gravity)

    def lateral(self, s: FloatArray, length: float) -> FloatArray:
        """The mode's lateral displacement at arc lengths s (from the free end): a L
        J0(j_{0,k} sqrt(s/L)), or with a tip mass the ``tip_mode`` shape, a L at s = 0."""
        from scipy.special import j0, y0

        r = np.clip(np.asarray(s, dtype=np.float64) / length, 0, 1)
        if not self.tip:
            return np.asarray(self.amplitude * length * j0(self.root * np.sqrt(r)))
        w, b = tip_mode(self.tip, self.mode)
        u, u0 = 2 * w * np.sqrt(r + self.tip), 2 * w * math.sqrt(self.tip)
        shape = (j0(u) + b * y0(u)) / (j0(u0) + b * y0(u0))
        return np.asarray(self.amplitude * length * shape)

    def nodes(self, s: FloatArray, length: float, anchor: FloatArray) -> NodeState:
        s = np.asarray(s, dtype=np.float64)
        u = self.lateral(s, length)
        u = u - u[-1]  # J0(j) = 0 to rounding; the top stays at the tow
        du, h = np.diff(u), np.diff(s)
        if np.any(np.abs(du) >= h):
            raise ParameterError("the hanging mode's amplitude is too large for this chain: "
                                 "a link's lateral step exceeds its length")
        dy = np.sqrt(h * h - du * du)
        y = np.empty_like(s)
        y[-1] = anchor[1]
        y[:-1] = anchor[1] - np.cumsum(dy[::-1])[::-1]
        x = anchor[0] + u
        return x, y, np.zeros_like(x), np.zeros_like(x)


def tip_determinant(w: float, tip: float) -> float:
    """The hanging chain's eigen-equation with a tip mass M = tip mu L (L = g = 1):
    mu y_tt = (T y_s)_s, T = g (mu s + M), has y = a J0(u) + b Y0(u), u = 2 w sqrt(sigma),
    sigma = s/L + tip; the top is fixed, y(u1) = 0, and the mass's own equation
    M y_tt = T y_s at s = 0 is y'(u0) = -u0 y(u0) / 2. Returns the determinant
    (J1(u0) - u0 J0(u0)/2) Y0(u1) - (Y1(u0) - u0 Y0(u0)/2) J0(u1), u0 = 2 w sqrt(tip),
    u1 = 2 w sqrt(1 + tip)."""
    from scipy.special import j0, j1, y0, y1

    u0, u1 = 2 * w * math.sqrt(tip), 2 * w * math.sqrt(1 + tip)
    return float((j1(u0) - u0 * j0(u0) / 2) * y0(u1) - (y1(u0) - u0 * y0(u0) / 2) * j0(u1))


def tip_mode(tip: float, mode: int) -> tuple[float, float]:
    """(w, b): the k-th root w of ``tip_determinant`` (the angular frequency in
    sqrt(g/L)) and the mode's Y0 weight b, y = J0(u) + b Y0(u) with y(u1) = 0. The roots
    are bracketed on a grid up to (k + 1) pi sqrt(1 + tip): holding the mass still
    (y(0) = 0) only raises the k-th eigenvalue (min-max), and so does the tension raised
    everywhere to its largest, g (mu L + M), whose k-th fixed-fixed mode is
    k pi sqrt(1 + tip)."""
    from scipy.optimize import brentq
    from scipy.special import j0, j1, y0, y1

    grid = np.linspace(1e-3, (mode + 1) * math.pi * math.sqrt(1 + tip), 4000 * (mode + 1))
    u0, u1 = 2 * grid * math.sqrt(tip), 2 * grid * math.sqrt(1 + tip)
    d = (j1(u0) - u0 * j0(u0) / 2) * y0(u1) - (y1(u0) - u0 * y0(u0) / 2) * j0(u1)
    roots = np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)
    if roots.size < mode:
        raise ParameterError(f"no hanging mode {mode} found with tip mass {tip!r} mu L")
    i = int(roots[mode - 1])
    w = float(brentq(tip_determinant, grid[i], grid[i + 1], args=(tip,), xtol=1e-15,
                     rtol=4 * np.finfo(float).eps))
    top = 2 * w * math.sqrt(1 + tip)
    return w, float(-j0(top) / y0(top))


def is_builtin(text: str) -> bool:
    """Whether ``text`` names a built-in shape (``straight:...``, ``hanging``,
    ``hanging:...``), whatever follows: then it is never a file's name (``./hanging`` is)."""
    head = text.split(":", 1)[0].strip()
    return text.strip() == "hanging" or (":" in text and head in ("straight", "hanging"))


def builtin_shape(text: str) -> Shape:
    """``straight:THETA``, ``hanging`` or ``hanging:K:A`` (module docstring), numbers as
    ``numerals`` reads them (``pi/4``, ``1e-3``); ParameterError for anything else."""
    from .numerals import evaluate

    parts = [p.strip() for p in text.split(":")]
    try:
        if parts[0] == "straight" and len(parts) == 2:
            return StraightShape(evaluate(parts[1]))
        if parts == ["hanging"]:
            return StraightShape(math.pi / 2)
        if parts[0] == "hanging" and len(parts) == 3:
            k = evaluate(parts[1])
            if k != int(k):
                raise ParameterError(f"the hanging mode must be an integer, got {parts[1]!r}")
            return HangingMode(int(k), evaluate(parts[2]))
    except ValueError as e:
        if isinstance(e, ParameterError):
            raise
        raise ParameterError(f"shape {text!r}: {e}") from None
    raise ParameterError(f"shape {text!r} is not a file or one of {', '.join(BUILTINS)}")


def sampled(s: ArrayLike, x: ArrayLike, y: ArrayLike, vx: ArrayLike | None = None,
            vy: ArrayLike | None = None, source: str = "the shape") -> SampledShape:
    """``SampledShape`` of array-likes."""
    return SampledShape(np.asarray(s), np.asarray(x), np.asarray(y),  # type: ignore[arg-type]
                        None if vx is None else np.asarray(vx),  # type: ignore[arg-type]
                        None if vy is None else np.asarray(vy), source)  # type: ignore[arg-type]
