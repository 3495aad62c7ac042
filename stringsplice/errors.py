"""Exceptions raised by stringsplice: one root class, each also a built-in kind.

Light on purpose (math only): the command line imports it to check a kink before numpy loads.
"""

from __future__ import annotations

import math

#: The kink domain, [KINK_RANGE[0], KINK_RANGE[1]): the one place its bounds are written.
KINK_RANGE = (0.0, math.pi / 2)

#: Why a kink is outside KINK_RANGE, by KinkOutOfRange.reason.
KINK_REASONS = {
    "not a number": "it is not a number",
    "not finite": "it is not a finite number",
    "negative": (
        "a negative kink needs c < 0, but c = (mu_tilde s_m^(3/2) - t^2)^(1/2)/|t| "
        "is a square root and never negative"
    ),
    "too large": (
        "a kink of pi/2 or more needs c = infinity, a splice point moving "
        "infinitely fast, with d^2 = 0"
    ),
}


def plain(x: object) -> str:
    """A number as messages write it: ``0.1``, not ``np.float64(0.1)`` (numpy 2's repr of its
    scalars); an int as an int, anything else (an mpf, a string) as str."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) and not hasattr(x, "dtype"):
        return str(x)
    if isinstance(x, int) or getattr(getattr(x, "dtype", None), "kind", "") in ("i", "u"):
        return str(int(x))  # type: ignore[call-overload]
    return repr(float(x))  # type: ignore[arg-type]


class StringspliceError(Exception):
    """Root of every error stringsplice raises on purpose."""


class KinkOutOfRange(ValueError, StringspliceError):
    """A kink outside [0, pi/2), or not a finite number.

    Attributes
    ----------
    kink : the offending value (the first one found, for array input); a str if it could
        not be read as a number.
    low, high : the valid range, low <= kink < high (KINK_RANGE).
    reason : a key of KINK_REASONS: "not a number", "not finite", "negative", "too large".
    """

    def __init__(self, kink: float | str) -> None:
        self.kink = kink
        self.low, self.high = KINK_RANGE
        if isinstance(kink, str):
            self.reason = "not a number"
        elif math.isnan(kink) or math.isinf(kink):
            self.reason = "not finite"
        elif kink < self.low:
            self.reason = "negative"
        else:
            self.reason = "too large"
        super().__init__(self.message())

    def __reduce__(self) -> tuple[type, tuple[float | str], dict[str, object]]:
        # rebuilt from the kink, not from the message (args), across processes
        return (type(self), (self.kink,), self.__dict__)

    def message(self, shown: str | None = None) -> str:
        """The message, naming the kink as ``shown`` (default: its repr), e.g. as typed."""
        shown = repr(self.kink) if shown is None else shown
        return (
            f"kink {shown} is outside the valid range {self.low:g} <= kink < pi/2 "
            f"(= {self.high!r}): no pseudosolution exists there, because "
            f"{KINK_REASONS[self.reason]}"
        )


def check_kink_value(kink: float) -> float:
    """One kink as a float, or KinkOutOfRange: the scalar check, without numpy."""
    low, high = KINK_RANGE
    if not (math.isfinite(kink) and low <= kink < high):
        raise KinkOutOfRange(float(kink))
    return float(kink)


class NumeralError(ValueError, StringspliceError):
    """Text that stringsplice.numerals cannot read as a finite number: bad syntax, a
    division by zero, nesting deeper than its bound, or a value (or a part of one) beyond
    the magnitude it evaluates. The message is one line and quotes the text (cut)."""


class ParameterError(ValueError, StringspliceError):
    """A physical parameter (mu, mu_tilde, length, ...) that is not positive and finite."""


class DomainError(ValueError, StringspliceError):
    """A point (s, t) where the requested solution does not exist (e.g. the bulk for
    s^(3/2) < t^2/mu_tilde), or a time outside a model's window."""


class DataError(ValueError, StringspliceError):
    """Someone's motion data that cannot be compared with a pseudosolution: missing or
    mismatched arrays, non-monotone axes, NaN, points outside the model's domain, or a
    string whose length is not the model's L. The message is one line naming the problem."""
