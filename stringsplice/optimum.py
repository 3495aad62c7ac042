"""The kink of least error E (the paper: "a shallow minimum ... of about 1/3 radian").

With sa = sin(alpha) = 1/sqrt(1 + c^2) and R = sqrt(4 + 5 sa^2), eq. properr squares to

    E^2 = (100 + 93 sa^2 - 40 sa^4 - 5 sa R (19 - 10 sa^2)) / (8 sa^2 R^4),

and dE^2/d(sa) = 5 h(sa) / (2 sa^3 R^5) with

    h(sa) = R (4 sa^4 - 25 sa^2 - 10) - sa (25 sa^4 - 105 sa^2 - 19)

(docs/paper-audit.md §4; tests/test_engine_splice.py checks the identity against mpmath's
numerical derivative). h(0) = -20 and h(1) = 6: its one root in (0, 1) is the minimum. We
find it with Brent's method on h, to a relative tolerance named in units of machine
epsilon, and map it back to the kink by tan(kink) = 2c/3 = (2/3) cot(alpha).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ParameterError
from .params import StringParams
from .splice import Precision, Splice, solve

EPS = float(np.finfo(np.float64).eps)
#: The default relative tolerance of the minimum's root finder (the tightest scipy's brentq
#: accepts; ours reaches it too).
DEFAULT_RTOL = 4 * EPS
#: The loosest tolerance taken: beyond it the kink has fewer than 3 digits (and an rtol of 1
#: or more would accept the first bracket, [0.5, 1] in sin(alpha), as the minimum).
MAX_RTOL = 1e-3


def _h(sa: Any, sqrt: Any) -> Any:
    """The numerator of dE^2/d(sa), up to the positive factor 5/(2 sa^3 R^5)."""
    s2 = sa * sa
    r = sqrt(4 + 5 * s2)
    return r * ((4 * s2 - 25) * s2 - 10) - sa * ((25 * s2 - 105) * s2 - 19)


def _illinois(f: Callable[[float], float], a: float, b: float, rtol: float,
              maxiter: int = 200) -> tuple[float, int, int, bool]:
    """Root of f in [a, b] (f(a) f(b) < 0) by the Illinois variant of regula falsi: the
    bracket always holds the root, convergence is superlinear, and it stops once the
    bracket is narrower than rtol |x| (or f hits 0). Returns (root, iterations, calls,
    converged); after ``maxiter`` iterations without converging, the last estimate with
    converged False (as scipy's RootResults.converged).

    Pure Python floats: the minimum needs no scipy, which costs 0.4 s to import.
    """
    fa, fb = f(a), f(b)
    calls = 2
    if not fa * fb < 0:
        raise ParameterError(f"no sign change of the derivative in [{a}, {b}]")
    side = 0
    for iterations in range(1, maxiter + 1):
        x = (a * fb - b * fa) / (fb - fa)
        fx = f(x)
        calls += 1
        if fx == 0:
            return x, iterations, calls, True
        if fx * fb < 0:  # root in [x, b]: drop a
            a, fa = b, fb
            if side == -1:
                fa /= 2
            side = -1
        else:  # root in [a, x]: keep a, halve its weight if it was kept last time too
            if side == 1:
                fa /= 2
            side = 1
        b, fb = x, fx
        if abs(b - a) <= rtol * abs(b):
            return b, iterations, calls, True
    return b, maxiter, calls, False


def _kink_from_sin_alpha(sa: Any, atan: Any, sqrt: Any) -> Any:
    # c = cot(alpha); (1 - sa)(1 + sa) keeps 1 - sa^2 accurate near sa = 1.
    return atan(2 * sqrt((1 - sa) * (1 + sa)) / (3 * sa))


@dataclass(frozen=True)
class ErrorMinimum:
    """Where E(kink) is least. ``splice`` holds c, d^2, phi_e, E there.

    kink : the minimizing kink (rad). rtol : the tolerance handed to the root finder.
    iterations, function_calls : as reported by the root finder (mpmath's findroot reports
    no counts: None in high precision).
    converged : whether the root finder met its tolerance (double: the bracket narrower
    than rtol |x|; high: findroot's own test, |h|^2 <= its tol); if not, ``kink`` is its
    last estimate.
    """

    kink: Any
    E: Any
    splice: Splice
    rtol: float
    iterations: int | None
    function_calls: int | None
    converged: bool


def error_minimum(
    params: StringParams | None = None,
    *,
    rtol: float = DEFAULT_RTOL,
    precision: Precision = "double",
    digits: int = 40,
) -> ErrorMinimum:
    """Locate the minimum of E over kink in (0, pi/2) by root-finding dE/d(kink) = 0.

    ``rtol`` (double precision) is the relative tolerance on sin(alpha) of the bracketing
    root finder; at the default 4 eps the kink is exact to a few ulps.
    ``precision="high"`` finds the root with mpmath at ``digits`` significant digits.
    """
    if precision == "double":
        if not (math.isfinite(rtol) and DEFAULT_RTOL <= rtol <= MAX_RTOL):
            raise ParameterError(
                f"rtol must be a number from 4*eps = {DEFAULT_RTOL!r} to {MAX_RTOL:g} (a "
                f"looser one locates the kink to fewer than 3 digits), got {float(rtol)!r}"
            )
        sa, iterations, calls, converged = _illinois(lambda x: _h(x, math.sqrt), 0.5, 1.0,
                                                     rtol)
        kink = float(_kink_from_sin_alpha(sa, math.atan, math.sqrt))
        sol = solve(kink, params)
        return ErrorMinimum(kink, sol.E, sol, rtol, iterations, calls, converged)
    if precision == "high":
        import mpmath

        with mpmath.workdps(digits + 10):
            tol = mpmath.mp.eps * 2**10  # findroot's own default at this precision
            sa = mpmath.findroot(lambda x: _h(x, mpmath.sqrt), (0.5, 1.0),
                                 solver="anderson", tol=tol, verify=False)
            converged = bool(abs(_h(sa, mpmath.sqrt)) ** 2 <= tol)  # findroot's verify test
            kink = _kink_from_sin_alpha(sa, mpmath.atan, mpmath.sqrt)
            sol = solve(kink, params, precision="high", digits=digits)
            return ErrorMinimum(+kink, sol.E, sol, float(tol), None, None, converged)
    raise ParameterError(f"precision must be 'double' or 'high', got {precision!r}")
