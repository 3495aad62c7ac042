"""Material parameters of the string and the constants derived from them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .errors import ParameterError

#: The paper's choice, "for simplicity": with mu = 1 it makes sigma^b = sqrt(s). As an exact
#: fraction (numerator, denominator) too, for callers that work beyond float64.
MU_TILDE_PAPER_FRACTION = (16, 9)
MU_TILDE_PAPER = MU_TILDE_PAPER_FRACTION[0] / MU_TILDE_PAPER_FRACTION[1]


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:60]}... ({type(value).__name__})"


def real(name: str, value: object) -> float:
    """``value`` as a finite float, or ParameterError (one line, naming ``name``) for what is
    not one real number: text ("0.01" was taken, then a TypeError far from here), a bool,
    a complex, an array, None, NaN or infinity. The one check of a number the library is
    given (shapes, the string, the chain)."""
    kind = getattr(getattr(value, "dtype", None), "kind", "f")
    if isinstance(value, (str, bytes, bool, complex)) or value is None or kind not in "fiu" \
            or getattr(value, "ndim", 0) != 0:
        raise ParameterError(f"{name} must be a real number, got {_shown(value)}")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} must be a real number, got {_shown(value)}") from None
    if not math.isfinite(number):
        raise ParameterError(f"{name} must be a finite number, got {_shown(value)}")
    return number


def real_array(name: str, value: object, where: str = "the data", copy: bool = True) -> Any:
    """``value`` as a float64 array (a new one, unless ``copy`` is false and it is one
    already), or DataError (one line) if it holds complex values (their imaginary parts
    were dropped, with numpy's ComplexWarning), text or other objects that are not real
    numbers. Shapes and finiteness are the caller's."""
    import numpy as np

    from .errors import DataError

    try:
        a = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested lists
        raise DataError(f"{where}: {name} is not an array of numbers") from None
    if a.dtype.kind == "c":
        raise DataError(f"{where}: {name} holds complex values; give its real numbers")
    if a.dtype.kind == "O":
        if any(isinstance(v, complex) for v in a.ravel()):
            raise DataError(f"{where}: {name} holds complex values; give its real numbers")
        try:
            return np.array(a, dtype=np.float64)
        except (TypeError, ValueError):
            raise DataError(f"{where}: {name} is not an array of numbers") from None
    if a.dtype.kind not in "fiu":
        raise DataError(f"{where}: {name} is not an array of numbers ({a.dtype})")
    return np.array(a, dtype=np.float64) if copy else np.asarray(a, dtype=np.float64)


def positive(name: str, value: float) -> float:
    """``value`` as a float (``real``), or ParameterError if it is not positive."""
    value = real(name, value)
    if not value > 0:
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
