"""compare's options for --fit and for data in a camera's units (docs/compare.md): --fit,
--fix NAME=VALUE (repeatable), --noise, --bootstrap, --scale, --flip-y. The decorated
command receives them as one keyword argument, ``fitting`` (a :class:`FitArgs`).

Light: click and the standard library only (parsing never loads numpy)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import click

from .config import given, where
from .types import POSITIVE, parse_number

F = TypeVar("F", bound=Callable[..., Any])

#: What --fix may hold, and how many numbers each takes.
FIXABLE = {"kink": 1, "time_offset": 1, "rotation": 1, "translation": 2}
PARAMS = ("do_fit", "fix", "noise", "bootstrap", "scale", "flip_y")


@dataclass(frozen=True)
class FitArgs:
    """--fit; the fixed parameters (name, values); --noise (L); --scale as L per data unit
    (``per_unit``) or as the string's length in data units (``units_long``); --flip-y."""

    fit: bool
    fixed: tuple[tuple[str, tuple[float, ...]], ...] = ()
    noise: float | None = None
    per_unit: float | None = None
    units_long: float | None = None
    flip_y: bool = False
    bootstrap: int | None = None

    def fixed_values(self) -> dict[str, object]:
        """The fixed parameters as ``stringsplice.fit.fit_points`` takes them."""
        return {n: v if len(v) > 1 else v[0] for n, v in self.fixed}

    def factor(self, length: float) -> float:
        """The data's coordinates times this are in the string's units (1 without --scale)."""
        if self.units_long is not None:
            return length / self.units_long
        return 1.0 if self.per_unit is None else self.per_unit


def _fix(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]
         ) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """--fix NAME=VALUE: NAME one of FIXABLE, VALUE its number(s); each name once."""
    out: dict[str, tuple[float, ...]] = {}
    for text in values:
        name, eq, value = (part.strip() for part in text.partition("="))
        if not eq or name not in FIXABLE:
            raise click.BadParameter(
                f"{text!r}: write NAME=VALUE, NAME one of {', '.join(FIXABLE)} (e.g. "
                "rotation=0, translation=0,0, time_offset=0.1, kink=4/9)", ctx, param)
        parts = value.split(",")
        if len(parts) != FIXABLE[name]:
            raise click.BadParameter(f"{text!r}: {name} takes {FIXABLE[name]} number"
                                     f"{'s (x,y)' if FIXABLE[name] > 1 else ''}", ctx, param)
        try:
            numbers = tuple(parse_number(p.strip()) for p in parts)
        except ValueError as e:
            raise click.BadParameter(f"{text!r}: {e}", ctx, param) from None
        if name == "kink" and not 0.0 <= numbers[0] < math.pi / 2:
            raise click.BadParameter(f"{text!r}: the kink must be in [0, pi/2)", ctx, param)
        if name in out:
            raise click.BadParameter(f"{name} is fixed twice", ctx, param)
        out[name] = numbers
    return tuple(out.items())


def _scale(ctx: click.Context, param: click.Parameter, value: str | None
           ) -> tuple[float | None, float | None] | None:
    """--scale F (L per data unit) or --scale Npx (the string is N data units long)."""
    if value is None:
        return None
    text = value.strip()
    pixels = text.endswith("px")
    try:
        number = parse_number(text[:-2] if pixels else text)
    except ValueError as e:
        raise click.BadParameter(f"{value!r}: {e}", ctx, param) from None
    if not number > 0:
        raise click.BadParameter(f"{value!r}: must be > 0", ctx, param)
    return (None, number) if pixels else (number, None)


def fit_options(f: F) -> F:
    """Add --fit, --fix, --noise, --scale and --flip-y; pass them as ``fitting``."""
    @functools.wraps(f)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        ctx = click.get_current_context()
        taken = {p: kwargs.pop(p) for p in PARAMS}
        for name in ("fix", "noise", "bootstrap"):
            if given(ctx, name) and taken[name] and not taken["do_fit"]:
                raise click.UsageError(f"{where(ctx, name)} applies to --fit only.")
        per_unit, units_long = taken["scale"] or (None, None)
        kwargs["fitting"] = FitArgs(bool(taken["do_fit"]), tuple(taken["fix"] or ()),
                                    None if taken["noise"] is None else float(taken["noise"]),
                                    per_unit, units_long, bool(taken["flip_y"]),
                                    taken["bootstrap"])
        return f(*args, **kwargs)

    wrapper.fit_params = PARAMS  # type: ignore[attr-defined]
    opts = [
        click.option("--fit", "do_fit", is_flag=True, default=False,
                     help="Find the kink, a time offset (tau) and the data's rotation (rad, "
                          "counter-clockwise) and translation (L) by least squares, each with "
                          "its uncertainty, and compare at them (instead of --kink)."),
        click.option("--fix", multiple=True, callback=_fix, metavar="NAME=VALUE",
                     help="With --fit: hold a parameter at a known value (repeatable): "
                          "kink=4/9, time_offset=0.1, rotation=0, translation=0,0."),
        click.option("--noise", type=POSITIVE, default=None,
                     help="With --fit: the data's noise per coordinate (L), for the misfit "
                          "verdict (default: estimated from the data)."),
        click.option("--bootstrap", type=click.IntRange(2, 1000), default=None, metavar="N",
                     help="With --fit: refit N draws of the frames with replacement and "
                          "report each parameter's spread (counts errors correlated within "
                          "a frame; about 0.1-0.5 s a draw)."),
        click.option("--scale", callback=_scale, default=None, metavar="F|Npx",
                     help="The data's lengths (x, y, a grid's s) are in other units "
                          "(pixels): F is the string's unit per data unit (L per pixel), "
                          "or Npx: the string is N data units long."),
        click.option("--flip-y", is_flag=True, default=False,
                     help="y points down (image coordinates): use -y."),
    ]
    out: Any = wrapper
    for opt in reversed(opts):
        out = opt(out)
    return out  # type: ignore[no-any-return]
