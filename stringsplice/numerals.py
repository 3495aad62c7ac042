"""Numbers written as text: ``0.44``, ``1e-3``, ``4/9``, ``pi/2 - 1``, ``(pi/4)^2``.

A small recursive-descent parser (no ``eval``): numbers, ``pi``, ``+ - * /``, ``^`` or
``**``, unary signs and parentheses. An expression without ``pi`` and with integer powers
is evaluated exactly (fractions) and rounded once, so ``0.1 + 0.2`` is the float 0.3 and
``4/9`` the float nearest 4/9. One with ``pi`` (or a fractional power) is evaluated with
mpmath at ``digits`` + 10 significant digits (40 for a float result) and then rounded.

Light: nothing is imported until needed (the command line parses options with it).
"""

from __future__ import annotations

import math
import re
from typing import Any

#: A token: a number, a name, ``**``, or one operator or parenthesis.
_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|([A-Za-z_]+)"
                    r"|(\*\*|[-+*/^()]))")
#: The names an expression may use.
NAMES = ("pi",)
#: Digits of a float result computed through mpmath (pi), before rounding to float64.
FLOAT_DIGITS = 40
#: The longest expression taken (a guard against pathological input).
MAX_LENGTH = 1000

Node = tuple[Any, ...]


def _tokens(text: str) -> list[str]:
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise ValueError(f"{text.strip()!r} is not a number: unexpected "
                             f"{text[pos:].strip()[:10]!r}")
        out.append(next(g for g in m.groups() if g is not None))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text.strip()
        self.toks = _tokens(text)
        self.i = 0

    def fail(self, why: str) -> ValueError:
        return ValueError(f"{self.text!r} is not a number ({why}; write e.g. 0.44, 1e-3, "
                          "4/9 or pi/2 - 1)")

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> str:
        tok = self.peek()
        if tok is None:
            raise self.fail("it ends too soon")
        self.i += 1
        return tok

    def expr(self) -> Node:
        node = self.term()
        while self.peek() in ("+", "-"):
            op = self.take()
            node = (op, node, self.term())
        return node

    def term(self) -> Node:
        node = self.factor()
        while self.peek() in ("*", "/"):
            op = self.take()
            node = (op, node, self.factor())
        return node

    def factor(self) -> Node:
        if self.peek() in ("+", "-"):
            op = self.take()
            return ("neg" if op == "-" else "pos", self.factor())
        base = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            return ("^", base, self.factor())  # right-associative, binds tighter than sign
        return base

    def atom(self) -> Node:
        tok = self.take()
        if tok == "(":
            node = self.expr()
            if self.take() != ")":
                raise self.fail("a parenthesis is not closed")
            return node
        if tok[0].isdigit() or tok[0] == ".":
            return ("num", tok)
        if tok in NAMES:
            return ("name", tok)
        if tok.lower() in ("nan", "inf", "infinity"):
            raise ValueError(f"{self.text!r} is not a finite number")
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
    """The syntax tree of ``text``; ValueError (one line, quoting it) if it is no number."""
    if not isinstance(text, str):
        raise TypeError(f"expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ValueError(f"a number of {len(text)} characters is too long")
    return _Parser(text).parse()


def _exact(node: Node) -> Any:
    """The value as a Fraction, or None if it needs pi or a fractional power."""
    from fractions import Fraction

    kind = node[0]
    if kind == "num":
        return Fraction(node[1])
    if kind == "name":
        return None
    if kind in ("neg", "pos"):
        v = _exact(node[1])
        return None if v is None else (-v if kind == "neg" else v)
    a, b = _exact(node[1]), _exact(node[2])
    if a is None or b is None:
        return None
    if kind == "+":
        return a + b
    if kind == "-":
        return a - b
    if kind == "*":
        return a * b
    if kind == "/":
        if b == 0:
            raise ZeroDivisionError
        return a / b
    if b.denominator != 1 or abs(b) > 10_000:
        return None  # a fractional (or huge) power: mpmath
    if a == 0 and b < 0:
        raise ZeroDivisionError
    return a ** int(b)


def _mp(node: Node, mp: Any) -> Any:
    kind = node[0]
    if kind == "num":
        return mp.mpf(node[1])
    if kind == "name":
        return +mp.pi
    if kind in ("neg", "pos"):
        v = _mp(node[1], mp)
        return -v if kind == "neg" else v
    a, b = _mp(node[1], mp), _mp(node[2], mp)
    if kind == "+":
        return a + b
    if kind == "-":
        return a - b
    if kind == "*":
        return a * b
    if kind == "/":
        if b == 0:
            raise ZeroDivisionError
        return a / b
    if a < 0 and b != int(b):
        raise ValueError("a negative number to a fractional power")
    if a == 0 and b < 0:
        raise ZeroDivisionError
    return a**b


def fraction(text: str) -> Any:
    """``text``'s exact value as a ``fractions.Fraction``, or None if it is irrational as
    written (pi) or needs a fractional power."""
    try:
        return _exact(parse(text))
    except ZeroDivisionError:
        raise ValueError(f"{text.strip()!r} is not a number (it divides by zero)") from None


def evaluate(text: str) -> float:
    """``text`` as the float64 nearest its value; ValueError if it is not a finite number."""
    node = parse(text)
    try:
        exact = _exact(node)
        if exact is not None:
            value = float(exact)
        else:
            value = float(to_mpf(text, FLOAT_DIGITS))
    except ZeroDivisionError:
        raise ValueError(f"{text.strip()!r} is not a number (it divides by zero)") from None
    except OverflowError:
        raise ValueError(f"{text.strip()!r} is too large for a float64") from None
    if not math.isfinite(value):
        raise ValueError(f"{text.strip()!r} is not a finite number")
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
                     else _mp(node, mpmath.mp))
    except ZeroDivisionError:
        raise ValueError(f"{text.strip()!r} is not a number (it divides by zero)") from None
    if not mpmath.isfinite(value):
        raise ValueError(f"{text.strip()!r} is not a finite number")
    return value


def decimal(text: str, digits: int) -> str:
    """``text`` as a decimal string of ``digits`` + 10 significant digits: a plain decimal
    as written, an expression evaluated at that precision."""
    import mpmath

    if re.fullmatch(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*", text):
        return text.strip()
    return str(mpmath.nstr(to_mpf(text, digits + 10), digits + 10, strip_zeros=False))
