"""The towed end's motion in a pseudosolution (``PseudosolutionTow``): the bulk's closed
form at s = L plus the scene's velocity, what tows ``simulate``'s chain."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .errors import DomainError, plain
from .pseudosolution import Pseudosolution

FloatArray = NDArray[np.float64]

__all__ = ["PseudosolutionTow"]


@dataclass(frozen=True)
class PseudosolutionTow:
    """The towed end's motion in a pseudosolution: the bulk at s = L plus the scene velocity,

        X = X^b(L, t) + V t,  dX/dt = dX^b/dt(L, t) + V,  d^2X/dt^2 = d^2X^b/dt^2(L, t),

    in closed form (module ``bulk``). Calling it returns a (3, 2) array (position, velocity,
    acceleration). Only defined for |t| < T, where s = L is on the bulk.
    """

    model: Pseudosolution
    #: sqrt(mu_tilde) L^(3/4) and V0 = (8 / (3 sqrt(mu_tilde))) L^(1/4), derived once
    _r: float = field(init=False, repr=False, compare=False)
    _v: float = field(init=False, repr=False, compare=False)
    #: the model's half window T, where s = L leaves the bulk
    _T: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        p = self.model.params
        L = p.length
        object.__setattr__(self, "_r", math.sqrt(p.mu_tilde) * L**0.75)
        object.__setattr__(self, "_v", p.speed_coefficient * L**0.25)
        object.__setattr__(self, "_T", float(self.model.half_window))

    def __call__(self, t: float) -> FloatArray:
        # bulk.root/angle/position/velocity/acceleration at s = L, written with scalar math:
        # this runs once per right-hand side, where numpy's per-call overhead would cost 4x.
        m = self.model
        t = float(t)
        L, r, v = m.params.length, self._r, self._v
        at = abs(t)
        if at >= self._T:
            raise DomainError(f"the towed end is on the bulk only for |t| < T, got t = {plain(t)}")
        w = math.sqrt((r - at) * (r + at))
        phi = -(2.0 / 3.0) * math.atan2(t, w)
        ch, sh = math.cos(0.5 * phi), math.sin(0.5 * phi)
        vx, vy = m.scene.vx, m.scene.vy
        return np.array([
            [L * (2 * math.cos(phi) - math.cos(2 * phi)) + vx * t,
             L * (2 * math.sin(phi) + math.sin(2 * phi)) + vy * t],
            [-v * sh + vx, -v * ch + vy],
            [v / 3.0 * ch / w, -v / 3.0 * sh / w],
        ])
