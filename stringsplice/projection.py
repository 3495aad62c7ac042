"""Each tracked point's arc length found on the model curve: the orthogonal projection of a
point onto the pseudosolution at its frame's time, s_i = argmin_s |X_ps(s, t_i) - P_i|
(docs/compare.md, "Tracked data"). The fit (``stringsplice.fit``) projects inside its least
squares (errors in variables: the s_i are unknowns, eliminated at each step), and ``compare``
measures a tracked point's deviation as its distance from the curve there.

How: each frame's curve is sampled at DENSE arc lengths plus the splice point s_m(t) (the
corner between the straight end piece and the bulk), the nearest segment of that polyline
within WINDOW L of the point's starting guess is found, then NEWTON Newton steps on
g(s) = e(phi) . (X(s) - P) = 0 (g' = 1 + kappa n(phi) . (X - P), e = (cos phi, sin phi) the
tangent, kappa = dphi/ds), kept inside the smooth piece ([0, s_m] or [s_m, L]) and one
sample either side. A point whose nearest s is a piece's end (s = 0, the corner s_m, or
s = L) is ``on_edge``: its residual is not normal to the curve.

Also the noise of tracked points, estimated from the data alone (``noise_estimate``).

Pure numerics: no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .model import Model

FloatArray = NDArray[np.float64]

#: Samples of each frame's curve for the coarse search: the polyline through them is within
#: kappa h^2 / 8 of the curve (h = L/256, kappa <= 10 / L: 2e-5 L), well inside Newton's reach.
DENSE = 257
#: The projection stays within this fraction of L of the starting guess (the frame's
#: polyline arc length scaled to L: off by the noise's stretch, a few % of L, and by a cut
#: tip), so a curve that folds back near itself is not jumped across.
WINDOW = 0.2
#: Newton steps after the coarse search (quadratic convergence from 2e-5 L: 3 reach rounding).
NEWTON = 5
#: The median absolute deviation's ratio to the standard deviation of a normal variable.
MAD_NORMAL = 1.4826


@dataclass(frozen=True)
class Projection:
    """The arc lengths s (n,), whether each is a piece's end (``on_edge``), the curve's
    tangent angle phi there and the position X_ps(s, t) (x, y)."""

    s: FloatArray
    on_edge: NDArray[np.bool_]
    phi: FloatArray
    x: FloatArray
    y: FloatArray


def _frames(t: FloatArray) -> list[NDArray[np.intp]]:
    """The indices of each distinct time's points, in their order."""
    order = np.argsort(t, kind="stable")
    return list(np.split(order, np.flatnonzero(np.diff(t[order])) + 1))


def _coarse(model: Model, t: FloatArray, x: FloatArray, y: FloatArray, guess: FloatArray,
            length: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(s0, lo, hi): the nearest point of each frame's sampled curve within WINDOW L of the
    guess, and the interval Newton may search (its piece, one sample either side)."""
    frames = _frames(t)
    tf = np.array([t[i[0]] for i in frames])
    sm = np.clip(model.splice_point(tf), 0.0, length)
    grid = np.sort(np.concatenate([np.tile(np.linspace(0.0, length, DENSE), (tf.size, 1)),
                                   sm[:, None]], axis=1), axis=1)
    f = model.evaluate(grid.ravel(), np.repeat(tf, grid.shape[1]), ("x", "y"))
    gx, gy = f["x"].reshape(grid.shape), f["y"].reshape(grid.shape)
    s0, lo, hi = np.empty(t.size), np.empty(t.size), np.empty(t.size)
    for k, idx in enumerate(frames):
        g = grid[k]
        ax, ay, dx, dy = gx[k, :-1], gy[k, :-1], np.diff(gx[k]), np.diff(gy[k])
        d2 = np.maximum(dx * dx + dy * dy, 1e-300)
        px, py = x[idx, None] - ax, y[idx, None] - ay  # (points, segments)
        lam = np.clip((px * dx + py * dy) / d2, 0.0, 1.0)
        dist = (px - lam * dx) ** 2 + (py - lam * dy) ** 2
        far = (g[None, 1:] < guess[idx, None] - WINDOW * length) | (
            g[None, :-1] > guess[idx, None] + WINDOW * length)
        dist[far & ~np.all(far, axis=1, keepdims=True)] = np.inf
        j = np.argmin(dist, axis=1)
        s0[idx] = g[j] + lam[np.arange(idx.size), j] * (g[j + 1] - g[j])
        piece_lo = np.where(s0[idx] >= sm[k], sm[k], 0.0)
        piece_hi = np.where(s0[idx] >= sm[k], length, sm[k])
        if sm[k] <= 0.0:
            piece_lo, piece_hi = np.zeros(idx.size), np.full(idx.size, length)
        lo[idx] = np.maximum(piece_lo, g[np.maximum(j - 1, 0)])
        hi[idx] = np.minimum(piece_hi, g[np.minimum(j + 2, g.size - 1)])
    return s0, lo, hi


def project(model: Model, t: FloatArray, x: FloatArray, y: FloatArray, guess: FloatArray,
            length: float) -> Projection:
    """The orthogonal projection (module docstring) of the points (t_i, x_i, y_i), in the
    model's own frame and clock, starting from the arc lengths ``guess``."""
    s, lo, hi = _coarse(model, t, x, y, guess, length)
    names = ("x", "y", "phi", "kappa")
    for _ in range(NEWTON):
        f = model.evaluate(s, t, names)
        c, sn = np.cos(f["phi"]), np.sin(f["phi"])
        ex, ey = f["x"] - x, f["y"] - y
        g = c * ex + sn * ey
        gp = 1.0 + f["kappa"] * (-sn * ex + c * ey)
        step = np.where(gp > 0.1, -g / np.where(gp > 0.1, gp, 1.0), -g)
        s = np.clip(s + step, lo, hi)
    f = model.evaluate(s, t, ("x", "y", "phi"))
    sm = np.clip(model.splice_point(t), 0.0, length)
    tiny = 1e-12 * length
    on_edge = (s <= tiny) | (s >= length - tiny) | (np.abs(s - sm) <= tiny)
    return Projection(s, on_edge, f["phi"], f["x"], f["y"])


def noise_estimate(t: FloatArray, x: FloatArray, y: FloatArray) -> float | None:
    """The tracking noise per coordinate (L), from the data alone: at each interior point of
    a frame (points in order along the string), its height h above the chord from its
    neighbours, h = n . (X_i - (1 - lam) X_(i-1) - lam X_(i+1)), lam its share of the chord,
    has variance sigma^2 (1 + (1 - lam)^2 + lam^2) from noise and a bias kappa d1 d2 / 2
    from the curve's own bending (d1, d2 the spacings); 1.4826 times the median of
    |h| / sqrt(1 + (1 - lam)^2 + lam^2) is robust to the corner at the splice point. None
    without interior points. The bending's bias makes it an overestimate for sparse points
    on a curved string (docs/compare.md measures it)."""
    hs = []
    for idx in _frames(t):
        if idx.size < 3:
            continue
        X, Y = x[idx], y[idx]
        cx, cy = X[2:] - X[:-2], Y[2:] - Y[:-2]
        chord = np.hypot(cx, cy)
        ok = chord > 0
        d1x, d1y = X[1:-1] - X[:-2], Y[1:-1] - Y[:-2]
        lam = np.clip((d1x * cx + d1y * cy) / np.where(ok, chord**2, 1.0), 0.0, 1.0)
        h = (d1x * cy - d1y * cx) / np.where(ok, chord, 1.0)
        hs.append((np.abs(h) / np.sqrt(1 + (1 - lam) ** 2 + lam**2))[ok])
    if not hs or not np.concatenate(hs).size:
        return None
    return float(MAD_NORMAL * np.median(np.concatenate(hs)))
