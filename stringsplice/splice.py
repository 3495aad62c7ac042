"""The splice constants: c, d^2 and phi_e for a kink, the error E, and the four conditions.

The paper (eqs. jumpx, jumpy) leaves c and d^2 as roots of a transcendental system. Both jump
conditions are linear in d^2, and writing them with alpha = arctan(1/c) (so that
(c^2+1)/c = 1/(sin(alpha) cos(alpha))) removes every 0/0 and gives them in closed form:

    tan(kink) = 2c/3,   d^2 = (4/5) sqrt(9 + 4c^2) / (1 + c^2),
    phi_b = -(2/3) alpha,   phi_e = phi_b - kink        (t > 0; both flip sign for t < 0),

derived in docs/paper-audit.md and checked there against a 40-digit root-finding of the
paper's own equations. So a solve is a handful of ufuncs, exact to a few ulps for every kink
in [0, pi/2), with no iteration and no tolerance.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import numerals
from .errors import KINK_RANGE, KinkOutOfRange, ParameterError, plain
from .params import StringParams
from .reprs import EDGEITEMS, THRESHOLD, summary_repr

Precision = Literal["double", "high"]
FloatArray = NDArray[np.float64]

#: Upper end (excluded) of the kink domain (errors.KINK_RANGE says it once).
KINK_MAX = KINK_RANGE[1]


def _numeral(v: Any) -> float:
    try:
        return numerals.evaluate(v)
    except ValueError:
        raise KinkOutOfRange(str(v)) from None


def check_kink(kink: ArrayLike) -> FloatArray:
    """Return ``kink`` as a float64 array, or raise :class:`KinkOutOfRange`. Text is read by
    :mod:`.numerals` (``"4/9"``, ``"pi/2 - 1"``), as on the command line."""
    if isinstance(kink, str):
        kink = _numeral(kink)
    elif not isinstance(kink, np.ndarray) and isinstance(kink, (list, tuple)) and any(
            isinstance(v, str) for v in np.ravel(np.array(kink, dtype=object))):
        kink = np.vectorize(lambda v: _numeral(v) if isinstance(v, str) else float(v),
                            otypes=[np.float64])(np.array(kink, dtype=object))
    elif isinstance(kink, np.ndarray) and kink.dtype.kind in "US":
        kink = np.vectorize(_numeral, otypes=[np.float64])(kink)
    k = np.array(kink, dtype=np.float64)  # a copy: never alias the caller's array
    bad = ~(np.isfinite(k) & (k >= 0) & (k < KINK_MAX))
    if bad.any():
        raise KinkOutOfRange(float(k[bad].flat[0]))
    return k


def _closed_forms(k: Any, xp: ModuleType) -> dict[str, Any]:
    """c, d^2, phi_b, phi_e, E for kink k, written once for numpy (arrays) and mpmath.

    sa = sin(alpha) = 1/sqrt(1+c^2) and ca = cos(alpha) = c sa. The position errors
    (bracketx, brackety)/s_m, rotated into the frame of the bulk tangent, are
    ex = (2/5) sa^2 - 4 ca^2 / (R (3 sa + R)),  ey = 2 ca (sa/5 - 1/R),  R = sqrt(4 + 5 sa^2),
    free of cancellation at both ends of the domain; E = hypot(ex, ey) / d^2 (eq. properr).
    """
    c = 1.5 * xp.tan(k)
    h = xp.hypot(1, c)
    sa = 1 / h
    ca = c / h
    r = xp.sqrt(4 + 5 * sa * sa)
    d2 = 4 * sa * r / 5
    alpha = xp.atan2(1, c)
    phi_b = -2 * alpha / 3
    ex = (2 * sa * sa - 20 * ca * ca / (r * (3 * sa + r))) / 5
    ey = 2 * ca * (sa / 5 - 1 / r)
    return {
        "c": c,
        "d2": d2,
        "phi_b": phi_b,
        "phi_e": phi_b - k,
        "E": xp.hypot(ex, ey) / d2,
    }


#: The per-kink values a Splice holds, in order.
SPLICE_VALUES = ("kink", "c", "d2", "phi_e", "phi_b", "E", "phase_shift",
                 "accel_prefactor", "half_window")


@dataclass(frozen=True)
class Splice:
    """Solved constants of the pseudosolution, one entry per kink (shape of ``kink``).

    Angles are those of the t > 0 half of the motion; for t < 0 they flip sign.

    Attributes
    ----------
    kink : phi_b - phi_e >= 0, the jump in tangent angle at the splice (rad).
    c, d2 : the constants of eqs. sm and slope.
    phi_e, phi_b : end-segment angle and bulk tangent angle at s_m, t > 0 (rad).
    E : relative error of the end segment, eq. properr.
    phase_shift : phi_e(0+) - phi_e(0-) = 2 phi_e, the angle the end turns through at t = 0.
    accel_prefactor : P in |mu d^2 X^e/dt^2| = A(t) = P |t|^(-2/3);
        P = (4/9) mu d^2 (c^2+1)^(2/3) mu_tilde^(-2/3).
    half_window : T = sqrt(mu_tilde L^(3/2) / (c^2+1)), the time at which s_m reaches s = L.
    params : the string (mu, mu_tilde, length).
    precision : "double" (float64 arrays) or "high" (object arrays of mpmath numbers).
    """

    kink: Any
    c: Any
    d2: Any
    phi_e: Any
    phi_b: Any
    E: Any
    phase_shift: Any
    accel_prefactor: Any
    half_window: Any
    params: StringParams
    precision: Precision = "double"
    #: Significant digits of a high-precision solve (None for double).
    digits: int | None = None

    def __repr__(self) -> str:
        """Every value at its precision: float64 as the shortest repr that round-trips,
        high precision at ``digits`` significant digits (not mpmath's global 15)."""
        vals = ", ".join(f"{n}={_show(getattr(self, n), self.digits)}" for n in SPLICE_VALUES)
        tail = f", digits={self.digits}" if self.digits is not None else ""
        return (f"Splice({vals}, params={self.params!r}, precision={self.precision!r}"
                f"{tail})")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(np.shape(self.kink))

    def __getitem__(self, index: Any) -> Splice:
        """The constants of some kinks, e.g. ``sol[3]`` for a scalar result."""
        vals = {n: np.asarray(getattr(self, n))[index] for n in SPLICE_VALUES}
        return Splice(**vals, params=self.params, precision=self.precision,
                      digits=self.digits)

    def as_float(self) -> Splice:
        """The same constants rounded to float64 (a no-op for double precision)."""
        if self.precision == "double":
            return self
        vals = {n: _to_float(getattr(self, n)) for n in SPLICE_VALUES}
        return Splice(**vals, params=self.params, precision="double")


def _show(x: Any, digits: int | None) -> str:
    """One value (or array of values) for a repr; an array of more than
    reprs.THRESHOLD values as numpy summarises one: the first and last EDGEITEMS values,
    ``...`` between, and its shape (1000 kinks printed 150 000 characters)."""
    arr = np.asarray(x)
    flat = list(arr.flat)
    summarised = arr.ndim > 0 and arr.size > THRESHOLD
    if summarised:
        flat = flat[:EDGEITEMS] + flat[-EDGEITEMS:]
    if arr.dtype == object:
        import mpmath

        items = [mpmath.nstr(v, digits or 15, strip_zeros=False) for v in flat]
    else:
        items = [repr(float(v)) for v in flat]
    if arr.ndim == 0:
        return items[0]
    if summarised:
        items = [*items[:EDGEITEMS], "...", *items[EDGEITEMS:]]
        return "[" + ", ".join(items) + f"] (shape {arr.shape})"
    return "[" + ", ".join(items) + "]"


def _to_float(x: Any) -> Any:
    arr = np.asarray(x)
    out = np.array([float(v) for v in arr.flat], dtype=np.float64).reshape(arr.shape)
    return out[()] if out.ndim == 0 else out


def solve(
    kink: ArrayLike,
    params: StringParams | None = None,
    *,
    precision: Precision = "double",
    digits: int = 40,
    exact_params: Mapping[str, Any] | None = None,
) -> Splice:
    """Solve the jump conditions (eqs. jumpx, jumpy) for c, d^2, phi_e and E at each kink.

    Parameters
    ----------
    kink : scalar or array, rad, in [0, pi/2); text is read as on the command line
        (``"4/9"``, ``"pi/2 - 1"``, module ``numerals``). Scalar in gives 0-d fields out.
    params : the string; defaults to mu = 1, mu_tilde = 16/9, L = 1 (the paper's).
    precision : "double" evaluates the closed forms in float64 (vectorized, a few ulps);
        "high" evaluates them in mpmath with ``digits`` significant digits (fields are then
        object arrays of ``mpmath.mpf``). A float kink is taken exactly as the float64 it
        is; in "high" a kink may also be a decimal string or an mpf, to give it more digits
        than float64 holds (near pi/2, c = 1.5 tan(kink) amplifies the kink's own error).
    exact_params : "high" only: mu, mu_tilde and/or length as decimal strings, fractions
        ("16/9") or mpf, used instead of the float64 values in ``params`` for T and the
        acceleration prefactor; each must round to the float64 value in ``params``.

    Raises
    ------
    KinkOutOfRange : any kink negative, >= pi/2 or not finite.
    """
    params = StringParams() if params is None else params
    if precision == "high":
        return _solve_high(kink, params, digits, exact_params or {})
    if exact_params:
        raise ParameterError("exact_params are used only with precision='high'")
    if precision == "double":
        return _solve_double(check_kink(kink), params)
    raise ParameterError(f"precision must be 'double' or 'high', got {precision!r}")


def _solve_double(k: FloatArray, params: StringParams) -> Splice:
    """The closed forms in float64 for checked kinks ``k``, with T and P."""
    f = _closed_forms(k, np)
    c2p1 = 1.0 + f["c"] * f["c"]
    mt, mu, length = params.mu_tilde, params.mu, params.length
    # cube roots and square roots taken separately: no intermediate overflow for
    # extreme mu_tilde or L; half_window uses the same operations as
    # Pseudosolution.splice_time(L), bit for bit
    with np.errstate(over="ignore"):  # checked just below
        half_window = np.full(c2p1.shape, length) ** 0.75 * np.sqrt(mt / c2p1)
        prefactor = (4.0 / 9.0) * mu * f["d2"] * (np.cbrt(c2p1) / np.cbrt(mt)) ** 2
    if not (np.all(np.isfinite(half_window)) and np.all(half_window > 0)
            and np.all(np.isfinite(prefactor))):
        raise ParameterError(
            "mu, mu_tilde and length are too extreme: the window T or the acceleration "
            "prefactor is not a positive finite float64"
        )
    return Splice(
        kink=k[()],
        c=f["c"][()],
        d2=f["d2"][()],
        phi_e=f["phi_e"][()],
        phi_b=f["phi_b"][()],
        E=f["E"][()],
        phase_shift=(2.0 * f["phi_e"])[()],
        accel_prefactor=prefactor[()],
        half_window=half_window[()],
        params=params,
        precision="double",
    )


def _high_kinks(kink: Any) -> NDArray[Any]:
    """Kinks as an object array of mpf at the current precision: floats exactly, strings
    (decimal) and mpf as given, so a kink near pi/2 can carry more digits than float64."""
    import mpmath

    arr = np.array(kink, dtype=object)
    out = np.empty(arr.shape, dtype=object)
    for i, v in np.ndenumerate(arr):
        try:
            if isinstance(v, str):  # "4/9", "pi/2 - 1": at the working precision
                m = numerals.to_mpf(v, mpmath.mp.dps)
            else:
                m = v if isinstance(v, mpmath.mpf) else mpmath.mpf(float(v))
        except (TypeError, ValueError):
            raise KinkOutOfRange(str(v)) from None
        if not (mpmath.isfinite(m) and 0 <= m < mpmath.pi / 2):
            raise KinkOutOfRange(float(m))
        out[i] = m
    return out


def _exact_param(name: str, given: Any, value: float) -> Any:
    """An mpf for parameter ``name``: ``given`` (text, fraction or mpf) if any, else the
    float64 ``value`` exactly; ``given`` must round to ``value``."""
    import mpmath

    if given is None:
        return mpmath.mpf(value)
    try:
        if isinstance(given, str):  # "16/9", "pi/2": at the working precision
            x = numerals.to_mpf(given, mpmath.mp.dps)
        else:
            x = mpmath.mpf(given)
    except (TypeError, ValueError, ZeroDivisionError):
        raise ParameterError(f"{name} {given!r} is not a number") from None
    if not (mpmath.isfinite(x) and abs(x - value) <= 1e-15 * abs(value)):
        raise ParameterError(f"exact {name} {given!r} does not round to params.{name} = "
                             f"{value!r}")
    return x


def _solve_high(kink: Any, params: StringParams, digits: int,
                exact: Mapping[str, Any]) -> Splice:
    import mpmath

    if not (isinstance(digits, int) and 15 <= digits <= 10000):
        raise ParameterError(f"digits must be an integer from 15 to 10000, got {plain(digits)}")
    unknown = set(exact) - {"mu", "mu_tilde", "length"}
    if unknown:
        raise ParameterError(f"unknown exact parameter(s): {', '.join(sorted(unknown))}")
    cols: dict[str, list[Any]] = {n: [] for n in SPLICE_VALUES}
    with mpmath.workdps(digits + 10):
        mu = _exact_param("mu", exact.get("mu"), params.mu)
        mt = _exact_param("mu_tilde", exact.get("mu_tilde"), params.mu_tilde)
        length = _exact_param("length", exact.get("length"), params.length)
        k = _high_kinks(kink)
        for km in k.flat:
            f = _closed_forms(km, mpmath.mp)
            c2p1 = 1 + f["c"] ** 2
            row = {
                "kink": km, **f, "phase_shift": 2 * f["phi_e"],
                "accel_prefactor": 4 * mu * f["d2"] * mpmath.cbrt(c2p1 / mt) ** 2 / 9,
                "half_window": length ** mpmath.mpf(0.75) * mpmath.sqrt(mt / c2p1),
            }
            for n in SPLICE_VALUES:
                cols[n].append(+row[n])
    out: dict[str, Any] = {}
    for n in SPLICE_VALUES:
        flat = np.empty(len(cols[n]), dtype=object)
        flat[:] = cols[n]
        shaped = flat.reshape(k.shape)
        out[n] = shaped[()] if shaped.ndim == 0 else shaped
    return Splice(**out, params=params, precision="high", digits=digits)


@dataclass(frozen=True)
class Conditions:
    """The paper's four conditions at given (c, d^2, phi_e), all zero for an exact splice.

    x_err, y_err : X^err/s_m and Y^err/s_m (eqs. bracketx, brackety).
    jump_x, jump_y : the jump conditions divided by their common factor (eqs. jumpx, jumpy).
    """

    __repr__ = summary_repr  # arrays summarised, as numpy prints them

    x_err: Any
    y_err: Any
    jump_x: Any
    jump_y: Any


def conditions(c: ArrayLike, d2: ArrayLike, phi_e: ArrayLike, sign: int = 1) -> Conditions:
    """Evaluate eqs. bracketx, brackety, jumpx, jumpy for sgn(t) = ``sign``.

    The (c^2+1)/c [...] terms are evaluated as -2 sin(alpha/3)/sin(alpha) and
    2 cos(alpha/3)/sin(alpha) (alpha = arctan(1/c)), their exact rewrites, finite at c = 0.
    """
    c, d2, pe = (np.asarray(v, dtype=np.float64) for v in (c, d2, phi_e))
    a = np.arctan2(1.0, c)
    sa = np.sin(a)
    c2p1 = 1.0 / (sa * sa)
    a3 = a / 3.0
    jump_x = 1.25 * d2 * c2p1 * np.cos(pe) - np.cos(2 * a3) - 2.0 * np.sin(a3) / sa
    jump_y = 1.25 * d2 * c2p1 * np.sin(pe) + sign * (np.sin(2 * a3) + 2.0 * np.cos(a3) / sa)
    x_err = (d2 + 1.0) * np.cos(pe) - 2.0 * np.cos(2 * a3) + np.cos(4 * a3)
    y_err = (d2 + 1.0) * np.sin(pe) + sign * (2.0 * np.sin(2 * a3) + np.sin(4 * a3))
    return Conditions(x_err[()], y_err[()], jump_x[()], jump_y[()])
