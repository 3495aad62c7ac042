"""The continuum pseudosolution's energy balance: its kinetic energy and the tow's power
into it by quadrature (``pseudo_energy``), and the work since the first frame
(``cumulative_work``), beside the chain's in a ``Simulation``."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

__all__ = ["cumulative_work", "pseudo_energy"]


def pseudo_energy(model: Pseudosolution, t: FloatArray, order: int = 48) -> tuple[
    FloatArray, FloatArray
]:
    """Kinetic energy of the continuum pseudosolution and the tow's power into it at times t.

    KE = mu s_m |v_end|^2 / 2 (the end piece translates rigidly) + int_{s_m}^{L} mu |v|^2/2 ds
    (Gauss-Legendre of ``order`` points in u, s = s_m + (L - s_m) u^4, which smooths both the
    bulk's (s - s_m)^(1/2) angle at c = 0 and its s^(1/4) speed at t = 0, when s_m = 0).
    Power = sigma^b(L) t^b(L) . v(L).
    """
    t = np.asarray(t, dtype=np.float64)
    L, mu = model.params.length, model.params.mu
    u, wq = np.polynomial.legendre.leggauss(order)
    u, wq = 0.5 * (u + 1.0), 0.5 * wq
    sm = model.splice_point(t)
    s = sm[:, None] + (L - sm[:, None]) * u[None, :] ** 4
    f = model.evaluate(s, t[:, None], ("vx", "vy"))
    jac = 4.0 * (L - sm[:, None]) * u[None, :] ** 3
    ke_bulk = 0.5 * mu * np.sum(wq * jac * (f["vx"] ** 2 + f["vy"] ** 2), axis=-1)
    e = model.evaluate(np.zeros_like(t), t, ("vx", "vy"))  # the end piece, where s_m > 0
    ke_end = np.where(sm > 0, 0.5 * mu * sm * (e["vx"] ** 2 + e["vy"] ** 2), 0.0)
    end = model.evaluate(np.full_like(t, L), t, ("sigma", "phi", "vx", "vy"))
    power = end["sigma"] * (np.cos(end["phi"]) * end["vx"] + np.sin(end["phi"]) * end["vy"])
    return ke_bulk + ke_end, power


def cumulative_work(model: Pseudosolution, t: FloatArray, order: int = 8) -> FloatArray:
    """int_{t[0]}^{t} P dt at each frame, Gauss-Legendre on every frame interval."""
    u, wq = np.polynomial.legendre.leggauss(order)
    a, b = t[:-1], t[1:]
    tq = 0.5 * (a[:, None] + b[:, None]) + 0.5 * (b - a)[:, None] * u[None, :]
    _, p = pseudo_energy(model, tq.reshape(-1))
    inc = 0.5 * (b - a) * np.sum(wq * p.reshape(tq.shape), axis=-1)
    return np.concatenate([[0.0], np.cumsum(inc)])
