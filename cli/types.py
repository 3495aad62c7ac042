"""Parameter types of the command line: numbers (fractions and pi allowed), field lists
and time lists.

Light: click and the standard library only, so that parsing never loads numpy. The field
names are the engine's, stringsplice.fields.FIELD_NAMES; that module imports numpy, and
click converts --fields' default on every call of solve (even for a bad kink, which must
be refused at click's speed), so FIELD_NAMES is copied here and tests/test_layout.py asserts
the copy equals the engine's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import click

if TYPE_CHECKING:
    from stringsplice.splice import Precision


def parse_number(text: str) -> float:
    """A finite float from ``"0.44"``, ``"1e-3"``, ``"4/9"`` or ``"pi/2 - 1"``
    (stringsplice.numerals: no eval; rational text is exact until rounded once)."""
    from stringsplice.numerals import evaluate

    return evaluate(text)


class Numeral(float):
    """A float that remembers the text it was written as (``"4/9"``, ``"pi/2 - 1"``), so
    that --precision high can take the kink with more digits than float64 holds."""

    text: str

    def __new__(cls, value: float, text: str) -> Numeral:
        self = super().__new__(cls, value)
        self.text = text
        return self


def written(value: float) -> str:
    """A number as the user wrote it (a Numeral's text), else its repr."""
    return value.text if isinstance(value, Numeral) else repr(float(value))


class Number(click.ParamType):
    """A finite float (click.FloatRange lets nan and inf through); fractions allowed.

    ``positive=True`` also requires > 0.
    """

    name = "number"

    def __init__(self, positive: bool = False) -> None:
        self.positive = positive

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> Numeral:
        if isinstance(value, bool):
            self.fail(f"{value!r} is not a number", param, ctx)
        if isinstance(value, (int, float)):
            number = float(value)
            if not math.isfinite(number):
                self.fail(f"{value!r} is not a finite number", param, ctx)
        elif isinstance(value, str):
            try:
                number = parse_number(value)
            except ValueError as e:
                self.fail(str(e), param, ctx)
        else:
            self.fail(f"{value!r} is not a number", param, ctx)
        if self.positive and not number > 0:
            self.fail(f"{value!r} is not positive", param, ctx)
        number += 0.0  # -0 is 0: no "-0.0" in the output
        return Numeral(number, value if isinstance(value, str) else repr(number))


NUMBER = Number()
POSITIVE = Number(positive=True)


class Name(click.types.StringParamType):
    """A file or built-in name (--tow, --shape): any text but an empty (or blank) one,
    which no file and no built-in is called and which no option may take for its default
    (``--tow ""`` beside --kink meant the pseudosolution, ``--shape ""`` the directory)."""

    name = "text"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> str:
        text = super().convert(value, param, ctx)
        if not text.strip():
            self.fail("an empty name: give a file (or a built-in name)", param, ctx)
        return text


NAME = Name()


class TimeList(click.ParamType):
    """Instants as fractions of the half window T_half: ``-1,-0.5,0.2`` (or a TOML list),
    each a number as --kink takes it, in [-1, 1]; returned sorted, without repeats."""

    name = "times"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> tuple[float, ...]:
        if isinstance(value, tuple):
            return value
        if isinstance(value, str):
            items: list[Any] = [v for v in value.split(",")]
        elif isinstance(value, list):
            items = value
        else:
            self.fail(f"{value!r} is not a list of times", param, ctx)
        out = []
        for item in items:
            number = NUMBER.convert(item, param, ctx)
            if not -1 <= number <= 1:
                self.fail(f"{item!r}: times are fractions of the half window T_half, "
                          "from -1 to 1", param, ctx)
            out.append(float(number))
        if not out:
            self.fail("name at least one time", param, ctx)
        return tuple(sorted(set(out)))

#: stringsplice.fields.FIELD_NAMES (a copy: see the module docstring).
FIELD_NAMES = ("x", "y", "phi", "sigma", "kappa", "vx", "vy", "ax", "ay")
#: Words --fields accepts besides the engine's own field names and "splice" (the trajectory).
FIELD_ALIASES: dict[str, tuple[str, ...]] = {
    "snapshots": ("x", "y"),
    "stress": ("sigma",),
    "curvature": ("kappa",),
    "angle": ("phi",),
    "velocity": ("vx", "vy"),
    "acceleration": ("ax", "ay"),
}
DEFAULT_FIELDS = "snapshots,splice,stress,curvature"


class FieldList(click.ParamType):
    """A comma-separated list of field names (or a TOML list of them) -> a tuple of the
    engine's names in canonical order, plus ``"splice"`` if the trajectory is wanted."""

    name = "fields"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> tuple[str, ...]:
        if isinstance(value, tuple):
            return value
        if isinstance(value, str):
            items = [v.strip() for v in value.split(",")]
        elif isinstance(value, list) and all(isinstance(v, str) for v in value):
            items = [v.strip() for v in value]
        else:
            self.fail(f"{value!r} is not a list of field names", param, ctx)
        chosen: set[str] = set()
        for item in items:
            if item == "all":
                chosen.update((*FIELD_NAMES, "splice"))
            elif item in FIELD_ALIASES:
                chosen.update(FIELD_ALIASES[item])
            elif item in FIELD_NAMES or item == "splice":
                chosen.add(item)
            else:
                valid = ", ".join(["splice", *FIELD_NAMES, *FIELD_ALIASES, "all"])
                self.fail(f"unknown field {item!r}; choose from {valid}", param, ctx)
        if not chosen:
            self.fail("name at least one field", param, ctx)
        return tuple(n for n in (*FIELD_NAMES, "splice") if n in chosen)


class PrecisionArgs:
    """What solve's and sweep's argument records share: ``precision`` and ``digits`` (the
    dataclasses that inherit this declare them), and what follows from them."""

    precision: str
    digits: int

    @property
    def high(self) -> bool:
        return self.precision == "high"

    @property
    def shown_digits(self) -> int | None:
        """Digits of the printed values: None (repr of float64) unless --precision high."""
        return self.digits if self.high else None


@dataclass(frozen=True)
class SweepArgs(PrecisionArgs):
    """``sweep``'s own options, checked (``cli.sweep.validate``); here, beside the other
    argument types, so that ``cli/simsweep.py`` takes them typed too."""

    kink_from: Numeral
    kink_to: Numeral
    num: int
    rtol: Numeral | None
    precision: Precision
    digits: int
    as_json: bool
    as_csv: bool
    output: str | None
    force: bool

