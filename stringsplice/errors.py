"""Exceptions raised by stringsplice: one root class, each also a built-in kind."""

from __future__ import annotations

import math


class StringspliceError(Exception):
    """Root of every error stringsplice raises on purpose."""


class KinkOutOfRange(ValueError, StringspliceError):
    """A kink outside [0, pi/2), or not a finite number.

    Attributes
    ----------
    kink : the offending value (the first one found, for array input).
    """

    def __init__(self, kink: float | str) -> None:
        self.kink = kink
        if isinstance(kink, str):
            why = "it is not a number"
        elif math.isnan(kink) or math.isinf(kink):
            why = "it is not a finite number"
        elif kink < 0:
            why = (
                "a negative kink needs c < 0, but c = (mu_tilde s_m^(3/2) - t^2)^(1/2)/|t| "
                "is a square root and never negative"
            )
        else:
            why = (
                "a kink of pi/2 or more needs c = infinity, a splice point moving "
                "infinitely fast, with d^2 = 0"
            )
        super().__init__(
            f"kink {kink!r} is outside the valid range 0 <= kink < pi/2 "
            f"(= {math.pi / 2!r}): no pseudosolution exists there, because {why}"
        )


class ParameterError(ValueError, StringspliceError):
    """A physical parameter (mu, mu_tilde, length, ...) that is not positive and finite."""


class DomainError(ValueError, StringspliceError):
    """A point (s, t) where the requested solution does not exist (e.g. the bulk for
    s^(3/2) < t^2/mu_tilde), or a time outside a model's window."""


class DataError(ValueError, StringspliceError):
    """Someone's motion data that cannot be compared with a pseudosolution: missing or
    mismatched arrays, non-monotone axes, NaN, points outside the model's domain, or a
    string whose length is not the model's L. The message is one line naming the problem."""
