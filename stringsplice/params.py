"""Material parameters of the string and the constants derived from them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ParameterError

#: The paper's choice, "for simplicity": with mu = 1 it makes sigma^b = sqrt(s). As an exact
#: fraction (numerator, denominator) too, for callers that work beyond float64.
MU_TILDE_PAPER_FRACTION = (16, 9)
MU_TILDE_PAPER = MU_TILDE_PAPER_FRACTION[0] / MU_TILDE_PAPER_FRACTION[1]


def positive(name: str, value: float) -> float:
    """``value`` as a float, or ParameterError if it is not positive and finite."""
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a positive finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class StringParams:
    """The string: mass density ``mu``, the bulk constant ``mu_tilde`` and the length.

    ``mu_tilde = 4 mu (2/(3B))^(3/2)`` (below eq. kappasq) fixes the bulk stress
    ``sigma^b = (2 B^3 s/3)^(1/2) = (16 mu / (9 mu_tilde)) s^(1/2)``.
    """

    mu: float = 1.0
    mu_tilde: float = MU_TILDE_PAPER
    length: float = 1.0

    def __post_init__(self) -> None:
        for name in ("mu", "mu_tilde", "length"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))

    @property
    def B(self) -> float:
        """The constant B of sigma^2 (d^3 sigma/ds^3)/(d^2 sigma/ds^2) = -B^3:
        B = (2/3) (4 mu / mu_tilde)^(2/3)."""
        return (2.0 / 3.0) * (4.0 * self.mu / self.mu_tilde) ** (2.0 / 3.0)

    @property
    def stress_coefficient(self) -> float:
        """k in sigma^b = k s^(1/2); k = sqrt(2 B^3 / 3) = 16 mu / (9 mu_tilde)."""
        return 16.0 * self.mu / (9.0 * self.mu_tilde)

    @property
    def speed_coefficient(self) -> float:
        """8 / (3 sqrt(mu_tilde)): the bulk's speed is this times s^(1/4), at every t."""
        return 8.0 / (3.0 * math.sqrt(self.mu_tilde))
