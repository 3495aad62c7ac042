"""Numbers written as text: ``0.44``, ``1e-3``, ``4/9``, ``pi/2 - 1``, ``(pi/4)^2``.

A small recursive-descent parser (no ``eval``): numbers, ``pi``, ``+ - * /``, ``^`` or
``**``, unary signs and parentheses. An expression without ``pi`` and with integer powers
is evaluated exactly (fractions) and rounded once, so ``0.1 + 0.2`` is the float 0.3 and
``4/9`` the float nearest 4/9. One with ``pi`` (or a fractional power) is evaluated with
mpmath at ``digits`` + 10 significant digits (40 for a float result) and then rounded.

Bounded whatever the text (else :class:`~stringsplice.errors.NumeralError`, one line): at
most MAX_LENGTH characters; parentheses and powers nested at most MAX_DEPTH deep (a run of
signs is folded as it is read and sums and products are flat lists, so neither parsing nor
evaluation recurses deeper); every literal, intermediate value and result within
10^(+-MAX_MAGNITUDE), a power's size estimated from logarithms before it is computed, so
``9^9^9^9`` or ``1e999999999`` is refused at once instead of building a number of 10^9
digits. Fractions stay exact up to EXACT_BITS bits; beyond, mpmath takes over.

Light: nothing is imported until needed (the command line parses options with it).
"""

from __future__ import annotations

import math
import re
from typing import Any

from .errors import NumeralError

#: A token: a number, a name, ``**``, or one operator or parenthesis.
_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|([A-Za-z_]+)"
                    r"|(\*\*|[-+*/^()]))")
#: The names an expression may use.
NAMES = ("pi",)
#: Digits of a float result computed through mpmath (pi), before rounding to float64.
FLOAT_DIGITS = 40
#: The longest expression taken (a guard against pathological input).
MAX_LENGTH = 1000
#: The deepest nesting of parentheses and powers (``((x))`` is 2, ``2^2^2`` is 2).
MAX_DEPTH = 50
#: Every value met while evaluating lies within 10^(+-MAX_MAGNITUDE) (or is 0): float64
#: spans 1e-308 to 1e308, and mpmath's cost does not grow with magnitude, only Fractions'.
MAX_MAGNITUDE = 10_000
#: A Fraction (numerator plus denominator) is kept exact up to this many bits (about
#: 19700 digits); a larger result is computed by mpmath instead.
EXACT_BITS = 1 << 16
#: The largest exponent of a power computed by mpmath (pi, a fractional power): a^b
#: carries |b| times the base's rounding, and mpmath works with 10 digits to spare.
MAX_MP_EXPONENT = 10**9
#: log2(10), for magnitudes in bits.
_LOG2_10 = math.log2(10)

Node = tuple[Any, ...]


def _shown(text: str) -> str:
    """The text as a message quotes it: stripped, cut after 60 characters."""
    text = text.strip()
    return repr(text) if len(text) <= 60 else repr(text[:60]) + f"... ({len(text)} characters)"


def _out_of_range(text: str) -> NumeralError:
    return NumeralError(f"{_shown(text)} is out of range: it, or a part of it, is beyond "
                        f"10^+-{MAX_MAGNITUDE} (float64 holds about 1e-308 to 1e308)")


def _tokens(text: str) -> list[str]:
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise NumeralError(f"{_shown(text)} is not a number: unexpected "
                               f"{text[pos:].strip()[:10]!r}")
        out.append(next(g for g in m.groups() if g is not None))
        pos = m.end()
    return out


def _literal(tok: str) -> tuple[int, int]:
    """A numeric token as (digits, exp10), its value digits * 10^exp10, without building
    10^exp10 (Fraction("1e999999999") would)."""
    mantissa, _, exp = tok.lower().partition("e")
    whole, _, frac = mantissa.partition(".")
    return int(whole + frac or "0"), int(exp or "0") - len(frac)


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.depth = 0

    def fail(self, why: str) -> NumeralError:
        return NumeralError(f"{_shown(self.text)} is not a number ({why}; write e.g. 0.44, "
                            "1e-3, 4/9 or pi/2 - 1)")

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise self.fail("it ends too soon")
        self.i += 1
        return tok

    def deeper(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.fail(f"it nests parentheses and powers more than {MAX_DEPTH} deep")

    def expr(self) -> Node:
        items = [("+", self.term())]
        while self.peek() in ("+", "-"):
            items.append((self.take(), self.term()))
        return items[0][1] if len(items) == 1 else ("sum", tuple(items))

    def term(self) -> Node:
        items = [("*", self.factor())]
        while self.peek() in ("*", "/"):
            items.append((self.take(), self.factor()))
        return items[0][1] if len(items) == 1 else ("prod", tuple(items))

    def factor(self) -> Node:
        negative = False
        while self.peek() in ("+", "-"):  # a run of signs, folded: no recursion
            negative ^= self.take() == "-"
        node = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            self.deeper()
            node = ("^", node, self.factor())  # right-associative, binds tighter than sign
            self.depth -= 1
        return ("neg", node) if negative else node

    def atom(self) -> Node:
        tok = self.take()
        if tok == "(":
            self.deeper()
            node = self.expr()
            self.depth -= 1
            if self.take() != ")":
                raise self.fail("a parenthesis is not closed")
            return node
        if tok[0].isdigit() or tok[0] == ".":
            digits, exp10 = _literal(tok)
            if digits and abs(exp10 + len(str(digits)) - 1) > MAX_MAGNITUDE:
                raise _out_of_range(self.text)
            return ("num", tok, digits, exp10)
        if tok in NAMES:
            return ("name", tok)
        if tok.lower() in ("nan", "inf", "infinity"):
            raise NumeralError(f"{_shown(self.text)} is not a finite number")
        if tok[0].isalpha() or tok[0] == "_":
            raise self.fail(f"unknown name {tok!r}; the only name allowed is pi")
        raise self.fail(f"unexpected {tok!r}")

    def parse(self) -> Node:
        if not self.toks:
            raise self.fail("it is empty")
        node = self.expr()
        if self.peek() is not None:
            raise self.fail(f"unexpected {self.peek()!r}")
        return node


def parse(text: str) -> Node:
    """The syntax tree of ``text``; NumeralError (a ValueError; one line, quoting it) if it
    is no number or nests more than MAX_DEPTH deep."""
    if not isinstance(text, str):
        raise TypeError(f"expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise NumeralError(f"a number of {len(text)} characters is too long (at most "
                           f"{MAX_LENGTH})")
    return _Parser(text).parse()


def _bits(q: Any) -> int:
    return int(q.numerator.bit_length() + q.denominator.bit_length())


def _exact_pow(a: Any, b: Any) -> Any:
    """a^b exactly, or None if b is fractional or the result would exceed EXACT_BITS."""
    if b.denominator != 1:
        return None
    if a == 0:
        if b < 0:
            raise ZeroDivisionError
        return a ** min(int(b), 1)  # 0^0 = 1
    if abs(a) == 1:
        return a ** int(b % 2)
    if abs(b) * _bits(a) > EXACT_BITS:
        return None
    return a ** int(b)


def _exact(node: Node) -> Any:
    """The value as a Fraction, or None if it needs pi, a fractional power, or more than
    EXACT_BITS bits (each size estimated before computing it)."""
    from fractions import Fraction

    kind = node[0]
    if kind == "num":
        digits, exp10 = node[2], node[3]
        if (len(str(digits)) + abs(exp10)) * _LOG2_10 > EXACT_BITS:
            return None
        return Fraction(digits) * Fraction(10) ** exp10
    if kind == "name":
        return None
    if kind == "neg":
        v = _exact(node[1])
        return None if v is None else -v
    if kind == "^":
        a, b = _exact(node[1]), _exact(node[2])
        return None if a is None or b is None else _within(_exact_pow(a, b))
    total: Any = Fraction(0) if kind == "sum" else Fraction(1)
    for op, child in node[1]:
        v = _exact(child)
        if v is None or _bits(total) + _bits(v) > EXACT_BITS:
            return None
        if op == "/" and v == 0:
            raise ZeroDivisionError
        total = _within(total + v if op == "+" else total - v if op == "-"
                        else total * v if op == "*" else total / v)
        if total is None:
            return None
    return total


def _within(q: Any) -> Any:
    """``q``, or None (for mpmath, which refuses it) if it is beyond 10^(+-MAX_MAGNITUDE)."""
    if q is None or q == 0:
        return q
    log2 = q.numerator.bit_length() - q.denominator.bit_length()
    return q if abs(log2) <= (MAX_MAGNITUDE + 1) * _LOG2_10 else None


def _mp_pow(a: Any, b: Any, mp: Any, text: str) -> Any:
    """a^b in mpmath, its magnitude |b log10|a|| and exponent checked first."""
    if a == 0:
        if b < 0:
            raise ZeroDivisionError
        return mp.mpf(1) if b == 0 else mp.mpf(0)
    if a < 0 and not mp.isint(b):
        raise NumeralError(f"{_shown(text)} is not a number (a negative number to a "
                           "fractional power)")
    if abs(b * mp.log10(abs(a))) > MAX_MAGNITUDE + 1:
        raise _out_of_range(text)
    if abs(b) > MAX_MP_EXPONENT:  # then a is near 1 (or rounded to it): its rounding, times b
        raise NumeralError(f"{_shown(text)} is not a number here (a power to more than "
                           f"1e{round(math.log10(MAX_MP_EXPONENT))} would lose the digits "
                           "asked for; write the power's value)")
    return a**b


def _mp(node: Node, mp: Any, text: str) -> Any:
    kind = node[0]
    if kind == "num":
        value = mp.mpf(node[1])  # rounded once; its exponent was bounded when parsed
    elif kind == "name":
        value = +mp.pi
    elif kind == "neg":
        value = -_mp(node[1], mp, text)
    elif kind == "^":
        value = _mp_pow(_mp(node[1], mp, text), _mp(node[2], mp, text), mp, text)
    else:
        value = mp.mpf(0) if kind == "sum" else mp.mpf(1)
        for op, child in node[1]:
            v = _mp(child, mp, text)
            if op == "/" and v == 0:
                raise ZeroDivisionError
            value = (value + v if op == "+" else value - v if op == "-"
                     else value * v if op == "*" else value / v)
            _check_magnitude(value, mp, text)
    _check_magnitude(value, mp, text)
    return value


def _check_magnitude(value: Any, mp: Any, text: str) -> None:
    if value != 0 and abs(mp.mag(value)) > (MAX_MAGNITUDE + 1) * _LOG2_10:
        raise _out_of_range(text)


def fraction(text: str) -> Any:
    """``text``'s exact value as a ``fractions.Fraction``, or None if it is irrational as
    written (pi), needs a fractional power, or is too large to keep exact (EXACT_BITS)."""
    try:
        return _exact(parse(text))
    except ZeroDivisionError:
        raise NumeralError(f"{_shown(text)} is not a number (it divides by zero)") from None


def evaluate(text: str) -> float:
    """``text`` as the float64 nearest its value; NumeralError (a ValueError) if it is not
    a finite number or exceeds the bounds of the module docstring."""
    node = parse(text)
    try:
        exact = _exact(node)
        if exact is not None:
            value = float(exact)
        else:
            value = float(to_mpf(text, FLOAT_DIGITS))
    except ZeroDivisionError:
        raise NumeralError(f"{_shown(text)} is not a number (it divides by zero)") from None
    except OverflowError:
        value = math.inf
    if not math.isfinite(value):
        raise NumeralError(f"{_shown(text)} is too large for a float64 (at most about "
                           "1.8e308)")
    return value


def to_mpf(text: str, digits: int) -> Any:
    """``text`` as an mpmath number good to ``digits`` significant digits (computed with 10
    more), returned at the caller's precision context."""
    import mpmath

    node = parse(text)
    try:
        with mpmath.workdps(digits + 10):
            exact = _exact(node)
            value = (mpmath.mpf(exact.numerator) / exact.denominator if exact is not None
                     else _mp(node, mpmath.mp, text))
    except ZeroDivisionError:
        raise NumeralError(f"{_shown(text)} is not a number (it divides by zero)") from None
    if not mpmath.isfinite(value):
        raise NumeralError(f"{_shown(text)} is not a finite number")
    return value


def decimal(text: str, digits: int) -> str:
    """``text`` as a decimal string of ``digits`` + 10 significant digits: a plain decimal
    as written, an expression evaluated at that precision."""
    import mpmath

    if re.fullmatch(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*", text):
        return text.strip()
    return str(mpmath.nstr(to_mpf(text, digits + 10), digits + 10, strip_zeros=False))
