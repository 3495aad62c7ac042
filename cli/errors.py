"""Library exceptions as one-line click errors: a bad value is a usage error (exit 2), a
failure we raise on purpose exits 1, a real bug still shows its traceback.

rio's convention: click.BadParameter / UsageError for what the user can fix by changing the
command line, click.ClickException for the rest; the group (main.py) prints each as one line.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

import click

from stringsplice.errors import (
    KinkOutOfRange,
    ParameterError,
    StringspliceError,
    check_kink_value,
)

from .config import given, where

F = TypeVar("F", bound=Callable[..., Any])


def handle_errors(func: F) -> F:
    """Turn the engine's and the OS's errors into one-line click errors: a bad parameter
    is a usage error (exit 2), anything else that we raise on purpose exits 1. Never a
    traceback for a user's mistake; a real bug still shows one."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (click.ClickException, BrokenPipeError):
            raise  # a closed stdout pipe ends the command quietly (cli/main.py)
        except (KinkOutOfRange, ParameterError) as e:
            raise click.UsageError(str(e)) from None
        except StringspliceError as e:
            raise click.ClickException(str(e)) from None
        except OSError as e:
            named = f"{e.filename}: " if e.filename else ""
            raise click.ClickException(f"{named}{e.strerror or e}") from None
        except MemoryError as e:  # e.g. plot reading a very large file whole
            why = f": {e}" if str(e) else ""
            raise click.ClickException(f"out of memory{why}") from None

    return wrapper  # type: ignore[return-value]


def _same_decimal(a: str, b: str) -> bool:
    from decimal import Decimal, InvalidOperation

    try:
        return Decimal(a) == Decimal(b)
    except InvalidOperation:  # a fraction such as 16/9
        return False


def kink_message(e: KinkOutOfRange, value: float, high: bool = False) -> str:
    """KinkOutOfRange ``e``'s message, naming the kink as it was typed: a typed
    ``1.5707963267948965`` is the float64 1.5707963267948966 (pi/2 rounded), and saying
    only the latter looks like a different number. In high precision the typed digits
    themselves were compared."""
    text = getattr(value, "text", None)
    if text is None:
        return e.message()
    text = text.strip()
    flt = repr(float(value))
    if high or _same_decimal(text, flt):  # "3" is 3.0 and "0.1" is 0.1: nothing to add
        return e.message(text)
    return e.message(f"{text} (as a float64, {flt})")


def bad_kink(ctx: click.Context, name: str, e: KinkOutOfRange, value: float,
             high: bool = False) -> click.BadParameter:
    """The usage error for KinkOutOfRange ``e`` raised for option ``name`` = ``value``."""
    return click.BadParameter(kink_message(e, value, high), param_hint=where(ctx, name))


def check_kink(ctx: click.Context, name: str, value: float) -> None:
    """Refuse a kink outside [0, pi/2) at click's speed (the engine's check, no numpy):
    a BadParameter naming option ``name`` and the kink as typed."""
    try:
        check_kink_value(value)
    except KinkOutOfRange as e:
        raise bad_kink(ctx, name, e, value) from None


def check_output(path: str | None, force: bool) -> None:
    """Refuse an unusable ``-o`` before any work is done (exit 2, naming the problem)."""
    if path is None:
        return
    from stringsplice.io.atomic import OutputPathError, check_output_path

    try:
        check_output_path(path, force)
    except OutputPathError as e:
        raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None


def needs(ctx: click.Context, name: str, condition: bool, what: str) -> None:
    """A usage error if option ``name`` was given (typed or configured) but ``condition``
    does not hold: ``'--digits' needs --precision high``."""
    if given(ctx, name) and not condition:
        raise click.UsageError(f"{where(ctx, name)} {what}")
