"""Checks a user can run on any model, computed from its fields (not from closed forms).

* ``jump_residual``: eq. jump, [sigma dX/ds] + mu ds_m/dt [dX/dt] at s = s_m(t), from the
  stress, tangent and velocity fields of each piece, relative to its largest term.
* ``string_residual``: eq. vectorwave, mu d^2X/dt^2 - d/ds(sigma dX/ds), by 4th-order central
  differences of the position and of sigma * (cos phi, sin phi), relative to the stress force
  |d/ds(sigma dX/ds)|.
  Zero to truncation on the bulk; E on the pseudosolution's end piece.
* ``stretch_residual``: eq. vectorconstraint, |dX/ds| - 1 by central differences of position.
* ``continuity``: |X_bulk(s_m) - X_end(s_m)| / s_m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .model import Model, Piece
from .reprs import summary_repr

FloatArray = NDArray[np.float64]
#: Relative step of the finite differences: near-optimal for 4th-order stencils in float64.
FD_STEP = 2e-3


@dataclass(frozen=True)
class Residual:
    """A residual vector field (rx, ry), its scale, and |r| / scale (the shape of the input)."""

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    rx: FloatArray
    ry: FloatArray
    scale: FloatArray

    @property
    def relative(self) -> FloatArray:
        return np.hypot(self.rx, self.ry) / self.scale


def _unit(phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    return np.cos(phi), np.sin(phi)


def jump_residual(model: Model, t: ArrayLike, end: Piece = "end") -> Residual:
    """Eq. jump at s_m(t) (t != 0), from each piece's fields, relative to the largest of
    |sigma^b|, |sigma^e| and mu |ds_m/dt| |[dX/dt]|.

    ``end="end-exact"`` uses the pseudosolution's end solution before X^err is subtracted,
    the one the paper's jumpx/jumpy are derived from.
    """
    t = np.asarray(t, dtype=np.float64)
    sm = model.splice_point(t)
    names = ("sigma", "phi", "vx", "vy")
    b = model.evaluate(sm, t, names, piece="bulk")
    e = model.evaluate(sm, t, names, piece=end)
    mu, sdot = model.params.mu, model.splice_speed(t)
    tbx, tby = _unit(b["phi"])
    tex, tey = _unit(e["phi"])
    # the velocity jump, not each velocity: the scene's uniform velocity cancels in it
    terms = [
        (b["sigma"] * tbx, b["sigma"] * tby),
        (-e["sigma"] * tex, -e["sigma"] * tey),
        (mu * sdot * (b["vx"] - e["vx"]), mu * sdot * (b["vy"] - e["vy"])),
    ]
    rx = sum(tx for tx, _ in terms)
    ry = sum(ty for _, ty in terms)
    scale = np.max([np.hypot(tx, ty) for tx, ty in terms], axis=0)
    return Residual(np.asarray(rx), np.asarray(ry), scale)


def _d1(f: FloatArray, h: float | FloatArray, axis: int = 0) -> FloatArray:
    """4th-order central first derivative from samples at offsets (-2, -1, 1, 2) h."""
    m2, m1, p1, p2 = (np.take(f, i, axis=axis) for i in range(4))
    return (m2 - 8 * m1 + 8 * p1 - p2) / (12 * h)


def _steps(
    model: Model, s: FloatArray, t: FloatArray, piece: Piece, step: float
) -> tuple[FloatArray, FloatArray]:
    """Finite-difference steps that keep every stencil inside its piece: ``step`` times the
    distance, in s, to the splice point (and to s = 0), and, in t, to the instant the
    splice point passes s and to the window's edge."""
    sm = model.splice_point(t)
    if piece == "bulk":
        hs = step * (s - sm)
    else:
        hs = step * np.minimum(s, sm - s)
    ht = step * np.minimum(
        np.abs(model.splice_time(s) - np.abs(t)), model.half_window - np.abs(t)
    )
    if np.any(hs <= 0) or np.any(ht <= 0):
        raise ParameterError(
            f"points must lie strictly inside the {piece} piece (s != s_m, s > 0 on the "
            "end piece) and the window (|t| < T) for a finite-difference check"
        )
    return hs, ht


def string_residual(
    model: Model, s: ArrayLike, t: ArrayLike, piece: Piece, step: float = FD_STEP
) -> Residual:
    """Eq. vectorwave at points (s, t) strictly inside one piece, by 4th-order central
    differences whose steps shrink near the splice (see ``_steps``)."""
    s, t = np.broadcast_arrays(np.asarray(s, np.float64), np.asarray(t, np.float64))
    hs, ht = _steps(model, s, t, piece, step)
    offs = np.array([-2.0, -1.0, 0.0, 1.0, 2.0]).reshape((5,) + (1,) * s.ndim)
    pos = model.evaluate(s, t + offs * ht, ("x", "y"), piece=piece)
    w = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]).reshape(offs.shape)
    ax = (w * pos["x"]).sum(axis=0) / (12 * ht**2)
    ay = (w * pos["y"]).sum(axis=0) / (12 * ht**2)
    o4 = np.array([-2.0, -1.0, 1.0, 2.0]).reshape((4,) + (1,) * s.ndim)
    f = model.evaluate(s + o4 * hs, t, ("sigma", "phi"), piece=piece)
    fx, fy = f["sigma"] * np.cos(f["phi"]), f["sigma"] * np.sin(f["phi"])
    gx, gy = _d1(fx, hs), _d1(fy, hs)
    mu = model.params.mu
    return Residual(mu * ax - gx, mu * ay - gy, np.hypot(gx, gy))


def stretch_residual(
    model: Model, s: ArrayLike, t: ArrayLike, piece: Piece, step: float = FD_STEP
) -> FloatArray:
    """|dX/ds| - 1 by 4th-order central differences of position, strictly inside one piece."""
    s, t = np.broadcast_arrays(np.asarray(s, np.float64), np.asarray(t, np.float64))
    hs, _ = _steps(model, s, t, piece, step)
    o4 = np.array([-2.0, -1.0, 1.0, 2.0]).reshape((4,) + (1,) * s.ndim)
    p = model.evaluate(s + o4 * hs, t, ("x", "y"), piece=piece)
    return np.hypot(_d1(p["x"], hs), _d1(p["y"], hs)) - 1.0


def continuity(model: Model, t: ArrayLike) -> FloatArray:
    """|X_bulk - X_end| / s_m at the splice point s_m(t), t != 0."""
    t = np.asarray(t, dtype=np.float64)
    sm = model.splice_point(t)
    b = model.evaluate(sm, t, ("x", "y"), piece="bulk")
    e = model.evaluate(sm, t, ("x", "y"), piece="end")
    return np.hypot(b["x"] - e["x"], b["y"] - e["y"]) / sm
