"""Appendix B ("Another Splice Job"): two straight segments, an exact splice.

For t != 0 the splice point moves as s_m = (c^2/mu) |t|^(1/2) (eq. sm2) and both pieces carry
sigma = A(t) s with A = (c^2/4) |t|^(-3/2) (eq. slope2; sigma^b_0 = 0), so the stress is
continuous. Both pieces slide along their own tangents, X = (s - s_m(t)) e(phi): the splice
point stays at the origin and material moves toward the free end. The bulk angle phi_b is
fixed; the end angle is phi_b - kink for t > 0 and phi_b + kink for t < 0 (the mirror of
the pseudosolution's convention; the appendix leaves phi^e_0(sgn t) free). Any kink
angle is allowed. The velocity blows up as |t|^(-1/2) and the stress as |t|^(-3/2) at t = 0,
so t = 0 is outside the model: ``evaluate`` refuses it and ``snapshot_times`` leaves it out.

Derivation (checked in docs/paper-audit.md): matching positions gives A^e = A^b = A and
D(t) = int int A/mu = -s_m; the jump condition (eq. jump) then leaves
d/dt[s_m int A dt] = 0 with int A dt = -mu ds_m/dt, i.e. s_m^2 linear in t, so
s_m = k |t|^(1/2) and A = -mu d^2 s_m/dt^2 = (mu k/4) |t|^(-3/2); the paper writes k = c^2/mu.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import DomainError, ParameterError, plain
from .model import Model, Piece
from .params import StringParams

FloatArray = NDArray[np.float64]


class StraightSplice(Model):
    """Appendix B's exact two-segment splice, with the same interface as Pseudosolution.

    Parameters: ``c2`` (the appendix's c^2 > 0, units M tau^(-1/2): s_m = c^2 t^(1/2)/mu),
    ``phi_b`` (bulk angle, rad), ``kink`` (rad, any finite value: the end
    angle is phi_b - kink for t > 0), ``params`` (mu and L are used; mu_tilde plays no
    role). The window is 0 < |t| <= T with s_m(T) = L, i.e. T = (mu L / c^2)^2.

    >>> m = StraightSplice(c2=1.0, kink=0.5)
    >>> m
    StraightSplice(c2=1.0, phi_b=0.0, kink=0.5, params=StringParams(mu=1.0, \
mu_tilde=1.7777777777777777, length=1.0))
    >>> float(m.half_window)
    1.0
    """

    #: t = 0 is singular (velocity ~ |t|^(-1/2)): snapshot_times leaves it out.
    singular_at_zero = True

    def __init__(
        self,
        c2: float = 1.0,
        phi_b: float = 0.0,
        kink: float = 0.0,
        params: StringParams | None = None,
    ) -> None:
        self.params = StringParams() if params is None else params
        for name, v in (("c2", c2), ("phi_b", phi_b), ("kink", kink)):
            if not math.isfinite(v):
                raise ParameterError(f"{name} must be finite, got {v!r}")
        if c2 <= 0:
            raise ParameterError(f"c2 must be positive, got {plain(c2)}")
        self.c2, self.phi_b, self.kink = float(c2), float(phi_b), float(kink)
        self._k = self.c2 / self.params.mu  # s_m = k |t|^(1/2)
        # T = (L/k)^2 in logarithms first: a float ** 2 beyond float64 raises OverflowError
        log_t = 2 * (math.log(self.params.length) - math.log(self.c2) + math.log(self.params.mu))
        if not (math.isfinite(self._k) and self._k > 0 and -708 < log_t < 709):
            raise ParameterError(
                f"the window T = (mu L / c2)^2 = 10^{log_t / math.log(10):.4g} (c2 = "
                f"{self.c2!r}, mu = {self.params.mu!r}, L = {self.params.length!r}) is not a "
                "positive finite float64")

    def __repr__(self) -> str:
        return (f"StraightSplice(c2={self.c2!r}, phi_b={self.phi_b!r}, kink={self.kink!r}, "
                f"params={self.params!r})")

    @property
    def phi_e(self) -> float:
        """The end piece's angle for t > 0, phi_b - kink (phi_b + kink for t < 0)."""
        return self.phi_b - self.kink

    @property
    def half_window(self) -> float:
        """T = (mu L / c^2)^2: s_m(T) = L."""
        return (self.params.length / self._k) ** 2

    def splice_trajectory(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s_m, x, y) of the splice point at times t: both pieces slide along themselves
        and the splice point stays at the origin."""
        t = np.asarray(t, dtype=np.float64)
        self.check_times(t)
        return self.splice_point(t), np.zeros(t.shape), np.zeros(t.shape)

    def splice_point(self, t: ArrayLike) -> FloatArray:
        return self._k * np.sqrt(np.abs(np.asarray(t, dtype=np.float64)))

    def splice_speed(self, t: ArrayLike) -> FloatArray:
        """ds_m/dt = (k/2) sgn(t) |t|^(-1/2)."""
        t = np.asarray(t, dtype=np.float64)
        return 0.5 * self._k * np.sign(t) / np.sqrt(np.abs(t))

    def splice_time(self, s: ArrayLike) -> FloatArray:
        return (np.asarray(s, dtype=np.float64) / self._k) ** 2

    def check_times(self, t: FloatArray) -> None:
        super().check_times(t)
        if np.any(t == 0):
            raise DomainError("the straight splice is singular at t = 0 (velocity ~ |t|^(-1/2))")

    def _evaluate(
        self, s: FloatArray, t: FloatArray, names: tuple[str, ...], piece: Piece | None
    ) -> dict[str, FloatArray]:
        if piece == "end-exact":
            raise ParameterError("piece 'end-exact' exists only for the pseudosolution")
        sm = self.splice_point(t)
        on_end = (s < sm) if piece is None else np.full(s.shape, piece == "end")
        sg = np.sign(t)
        phi = np.where(on_end, self.phi_b - sg * self.kink, self.phi_b)
        ex, ey = np.cos(phi), np.sin(phi)
        at = np.abs(t)
        # A^e = A^b = mu d^2 D/dt^2 = (c^2/4) |t|^(-3/2), D = -s_m; sigma = A s is formed as
        # (c^2/4)(s/|t|)/|t|^(1/2): 0 at s = 0 and no intermediate overflow. Where the value
        # itself exceeds float64's range (|t| below ~1e-205) it is inf, not a warning.
        with np.errstate(over="ignore"):
            sigma = 0.25 * self.c2 * (s / at) / np.sqrt(at)
            acc = 0.25 * self.c2 / at / np.sqrt(at) / self.params.mu
        vel = -self.splice_speed(t)  # dD/dt
        # inf * 0 would be NaN: a zero direction component stays zero (as bulk.acceleration)
        ax, ay = np.zeros(np.broadcast(acc, ex).shape), np.zeros(np.broadcast(acc, ey).shape)
        np.multiply(acc, ex, out=ax, where=ex != 0)
        np.multiply(acc, ey, out=ay, where=ey != 0)
        vals = {
            "x": (s - sm) * ex, "y": (s - sm) * ey, "phi": phi,
            "sigma": sigma, "kappa": np.zeros(s.shape),
            "vx": vel * ex, "vy": vel * ey, "ax": ax, "ay": ay,
        }
        return {n: np.asarray(vals[n], dtype=np.float64) for n in names}
