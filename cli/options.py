"""Options, parameter types and helpers shared by the commands (defined once, as in rio).

Nothing heavy is imported here: ``stringsplice --help`` loads this module and click only.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TypeVar

import click
from click.core import ParameterSource

F = TypeVar("F", bound=Callable[..., Any])

#: The paper's mu_tilde, "for simplicity" (sigma^b = sqrt(s) when mu = 1).
MU_TILDE_DEFAULT = 16.0 / 9.0
#: Sources that mean "the user typed it": a config file never overrides these.
_TYPED = (ParameterSource.COMMANDLINE, ParameterSource.ENVIRONMENT, ParameterSource.PROMPT)


# ---------------------------------------------------------------------------- types


def parse_number(text: str) -> float:
    """A finite float from ``"0.44"``, ``"1e-3"`` or an exact fraction like ``"4/9"``."""
    text = text.strip()
    try:
        if "/" in text:
            from fractions import Fraction  # only when needed: it imports decimal

            value = float(Fraction(text))
        else:
            value = float(text)
    except (ValueError, ZeroDivisionError, OverflowError):
        raise ValueError(f"{text!r} is not a number (write e.g. 0.44, 1e-3 or 4/9)") from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not a finite number")
    return value


class Numeral(float):
    """A float that remembers the text it was written as (``"4/9"``, ``"1.5707963"``), so
    that --precision high can take the kink with more digits than float64 holds."""

    text: str

    def __new__(cls, value: float, text: str) -> Numeral:
        self = super().__new__(cls, value)
        self.text = text
        return self

    def decimal(self, digits: int) -> str:
        """The number as a decimal string good to about ``digits`` + 10 digits: a written
        decimal as it is, a fraction p/q evaluated at that precision."""
        if "/" not in self.text:
            return self.text.strip()
        from fractions import Fraction

        import mpmath

        f = Fraction(self.text.strip())
        with mpmath.workdps(digits + 20):
            return str(mpmath.mpf(f.numerator) / f.denominator)


class Number(click.ParamType):
    """A finite float (click.FloatRange lets nan and inf through); fractions allowed.

    ``positive=True`` also requires > 0.
    """

    name = "number"

    def __init__(self, positive: bool = False) -> None:
        self.positive = positive

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> float:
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

#: What ``--fields`` may name: the engine's fields, ``splice`` (the trajectory) and aliases.
FIELD_ALIASES: dict[str, tuple[str, ...]] = {
    "snapshots": ("x", "y"),
    "stress": ("sigma",),
    "curvature": ("kappa",),
    "angle": ("phi",),
    "velocity": ("vx", "vy"),
    "acceleration": ("ax", "ay"),
}
ENGINE_FIELDS = ("x", "y", "phi", "sigma", "kappa", "vx", "vy", "ax", "ay")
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
                chosen.update(ENGINE_FIELDS + ("splice",))
            elif item in FIELD_ALIASES:
                chosen.update(FIELD_ALIASES[item])
            elif item in ENGINE_FIELDS or item == "splice":
                chosen.add(item)
            else:
                valid = ", ".join(["splice", *ENGINE_FIELDS, *FIELD_ALIASES, "all"])
                self.fail(f"unknown field {item!r}; choose from {valid}", param, ctx)
        if not chosen:
            self.fail("name at least one field", param, ctx)
        return tuple(n for n in (*ENGINE_FIELDS, "splice") if n in chosen)


# ---------------------------------------------------------------------------- options

config_opt = click.option(
    "--config", type=click.Path(exists=True, dir_okay=False), default=None,
    help="Read options from this TOML file (keys as the long options, e.g. mu_tilde = "
         "\"16/9\"); options given on the command line win.")
output_opt = click.option(
    "-o", "--output", type=click.Path(dir_okay=False), default=None,
    help="Write an HDF5 file here (written to a temporary file and moved into place).")
force_opt = click.option(
    "--force", is_flag=True, default=False, help="Replace an existing output file.")
json_opt = click.option(
    "--json", "as_json", is_flag=True, default=False,
    help="Print one strict JSON object (sorted keys) instead of the table.")
kink_opt = click.option(
    "--kink", type=NUMBER, default=None,
    help="Jump in tangent angle at the splice, rad, 0 <= kink < pi/2 "
         "(fractions allowed: 4/9). 0 is continuous tangents.")
scene_opt = click.option(
    "--scene", type=click.Choice(["sym", "pull", "none"]), default="sym", show_default=True,
    help="Uniform velocity of the scene: sym = eq. fisheq (Figure 2), pull = eq. pulleq "
         "(Figure 3), none = the bare pseudosolution.")
mu_opt = click.option(
    "--mu", type=POSITIVE, default=1.0, show_default=True,
    help="Mass per unit length mu; stresses are in units where mu = 1 unless given.")
mu_tilde_opt = click.option(
    # the default as text: --precision high takes it as the exact fraction
    "--mu-tilde", type=POSITIVE, default="16/9", show_default="16/9",
    help="The bulk constant mu_tilde (the paper uses 16/9).")
length_opt = click.option(
    "--length", type=POSITIVE, default=1.0, show_default=True,
    help="Length L of the string (the towed end is s = L).")
precision_opt = click.option(
    "--precision", type=click.Choice(["double", "high"]), default="double",
    show_default=True,
    help="double: float64, a few ulps. high: mpmath at --digits significant digits; "
         "values are then printed as decimal strings.")
digits_opt = click.option(
    "--digits", type=click.IntRange(15, 10000), default=40, show_default=True,
    help="Significant digits for --precision high.")


# ---------------------------------------------------------------------------- config files

#: Python types a TOML value may have, per click type class (a bool is never a number).
def _toml_type_ok(param: click.Parameter, value: Any) -> bool:
    if isinstance(value, bool):
        return isinstance(param.type, click.types.BoolParamType)
    t = param.type
    if isinstance(t, Number):
        return isinstance(value, (int, float, str))
    if isinstance(t, (click.IntRange, click.types.IntParamType)):
        return isinstance(value, int)
    if isinstance(t, click.Choice):
        return isinstance(value, str)
    if isinstance(t, FieldList):
        return isinstance(value, (str, list))
    return False


def _type_name(param: click.Parameter) -> str:
    t = param.type
    if isinstance(t, Number):
        return "a number (or a fraction string such as \"4/9\")"
    if isinstance(t, (click.IntRange, click.types.IntParamType)):
        return "an integer"
    if isinstance(t, click.Choice):
        return "one of " + ", ".join(map(repr, t.choices))
    if isinstance(t, FieldList):
        return "a list of field names"
    return t.name


def config_key(param: click.Parameter) -> str:
    """The config-file key of an option: its long flag without the dashes (``--mu-tilde``
    -> ``mu_tilde``; a file may also write ``mu-tilde``)."""
    longs = [o for o in getattr(param, "opts", []) if o.startswith("--")]
    flag = max(longs, key=len) if longs else f"--{param.name}"
    return flag[2:].replace("-", "_")


def read_config(path: str, ctx: click.Context, keys: Iterable[str]) -> dict[str, Any]:
    """Read ``path`` (TOML) and check every key and value against the command's options.

    ``keys`` are the config keys (see :func:`config_key`) a file may set. Returns the
    converted values by parameter name. Raises click.UsageError (exit 2) naming the key for
    an unknown key, a value of the wrong type or a value the option rejects.
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise click.UsageError(f"config {path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise click.UsageError(f"config {path}: not valid TOML: {e}") from None
    except UnicodeDecodeError as e:  # tomllib decodes the bytes itself, as UTF-8
        raise click.UsageError(
            f"config {path}: not UTF-8 text (byte 0x{e.object[e.start]:02x} at offset "
            f"{e.start}); TOML files must be UTF-8"
        ) from None
    allowed = sorted(keys)
    params = {config_key(p): p for p in ctx.command.params if config_key(p) in allowed}
    out: dict[str, Any] = {}
    for key, value in data.items():
        norm = key.replace("-", "_")
        if norm not in params:
            raise click.UsageError(
                f"config {path}: unknown key {key!r} for '{ctx.info_name}' "
                f"(valid keys: {', '.join(allowed)})"
            )
        param = params[norm]
        assert param.name is not None
        if param.name in out:
            raise click.UsageError(f"config {path}: key {key!r} is given twice")
        if not _toml_type_ok(param, value):
            raise click.UsageError(
                f"config {path}: key {key!r} must be {_type_name(param)}, got {value!r}"
            )
        try:
            out[param.name] = param.type.convert(value, param, ctx)
        except click.BadParameter as e:
            raise click.UsageError(f"config {path}: key {key!r}: {e.message}") from None
    return out


def apply_config(ctx: click.Context, kwargs: dict[str, Any], keys: Iterable[str],
                 config: str | None) -> tuple[dict[str, Any], set[str], set[str]]:
    """Merge a config file under the command line.

    Returns the merged options, the names the user typed on the command line, and the
    names the config file set (a typed option always wins over the file).
    """
    typed = {n for n in kwargs if ctx.get_parameter_source(n) in _TYPED}
    if config is None:
        return dict(kwargs), typed, set()
    from_file = read_config(config, ctx, keys)
    merged = dict(kwargs)
    for name, value in from_file.items():
        if name not in typed:
            merged[name] = value
    return merged, typed, set(from_file) - typed


def where(ctx: click.Context, name: str, typed: set[str]) -> str:
    """How a message names option ``name``: its flag if typed, else its config key."""
    param = next(p for p in ctx.command.params if p.name == name)
    key = config_key(param)
    return f"'--{key.replace('_', '-')}'" if name in typed else f"config key {key!r}"


# ---------------------------------------------------------------------------- errors


def handle_errors(func: F) -> F:
    """Turn the engine's and the OS's errors into one-line click errors: a bad parameter
    is a usage error (exit 2), anything else that we raise on purpose exits 1. Never a
    traceback for a user's mistake; a real bug still shows one."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from stringsplice.errors import KinkOutOfRange, ParameterError, StringspliceError

        try:
            return func(*args, **kwargs)
        except (click.ClickException, BrokenPipeError):
            raise  # a closed stdout pipe ends the command quietly (cli/main.py)
        except (KinkOutOfRange, ParameterError) as e:
            raise click.UsageError(str(e)) from None
        except StringspliceError as e:
            raise click.ClickException(str(e)) from None
        except OSError as e:
            where = f"{e.filename}: " if e.filename else ""
            raise click.ClickException(f"{where}{e.strerror or e}") from None
        except MemoryError as e:  # e.g. plot reading a very large file whole
            why = f": {e}" if str(e) else ""
            raise click.ClickException(f"out of memory{why}") from None

    return wrapper  # type: ignore[return-value]


def check_kink_range(value: float) -> None:
    """The engine's range check, 0 <= kink < pi/2, without importing numpy, so that a bad
    kink is refused at click's speed. Raises stringsplice.KinkOutOfRange."""
    from stringsplice.errors import KinkOutOfRange

    if not (math.isfinite(value) and 0 <= value < math.pi / 2):
        raise KinkOutOfRange(float(value))


def _same_decimal(a: str, b: str) -> bool:
    from decimal import Decimal, InvalidOperation

    try:
        return Decimal(a) == Decimal(b)
    except InvalidOperation:  # a fraction such as 16/9
        return False


def kink_message(e: Exception, value: Any, high: bool = False) -> str:
    """The engine's KinkOutOfRange message, naming the kink as it was typed: a typed
    ``1.5707963267948965`` is the float64 1.5707963267948966 (pi/2 rounded), and saying
    only the latter looks like a different number. In high precision the typed digits
    themselves were compared."""
    message = str(e)
    text = getattr(value, "text", None)
    if text is None:
        return message
    text = text.strip()
    flt = repr(float(value))
    if high or _same_decimal(text, flt):  # "3" is 3.0 and "0.1" is 0.1: nothing to add
        shown = text
    else:
        shown = f"{text} (as a float64, {flt})"
    for old in (f"kink {getattr(e, 'kink', None)!r}", f"kink {flt}"):
        if message.startswith(old):
            return f"kink {shown}" + message[len(old):]
    return message


def check_output(path: str | None, force: bool) -> None:
    """Refuse an unusable ``-o`` before any work is done (exit 2, naming the problem)."""
    if path is None:
        return
    from stringsplice.io.atomic import OutputPathError, check_output_path

    try:
        check_output_path(path, force)
    except OutputPathError as e:
        raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None


# ---------------------------------------------------------------------------- output


def command_line() -> str:
    """The command line as typed (for the files' provenance): ``stringsplice`` and the
    arguments the group was given, shell-quoted."""
    import shlex

    ctx = click.get_current_context(silent=True)
    argv = ctx.meta.get("stringsplice.argv") if ctx is not None else None
    if argv is None:  # a command invoked on its own, outside the group
        argv = sys.argv[1:]
    return shlex.join(["stringsplice", *argv])


def to_jsonable(value: Any, digits: int | None = None) -> Any:
    """The one place numpy and mpmath scalars become JSON: floats at full precision
    (repr round-trips), mpmath numbers as decimal strings of ``digits`` digits, and
    anything non-finite as null (strict JSON has no NaN or Infinity)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v, digits) for v in value]
    if isinstance(value, int):
        return value
    mod = type(value).__module__
    if mod.startswith("mpmath"):
        import mpmath

        if not mpmath.isfinite(value):
            return None
        return mpmath.nstr(value, digits or 40, strip_zeros=False)
    if hasattr(value, "item"):  # numpy scalar or 0-d array
        value = value.item()
        if isinstance(value, (bool, int)):
            return value
    number = float(value)
    return number if math.isfinite(number) else None


def dumps(obj: Any, digits: int | None = None) -> str:
    """Strict, sorted JSON of ``obj`` (after :func:`to_jsonable`)."""
    import json

    return json.dumps(to_jsonable(obj, digits), sort_keys=True, allow_nan=False)


def format_value(value: Any, digits: int | None = None) -> str:
    """A value for a table: repr for floats, ``digits`` digits for mpmath numbers."""
    v = to_jsonable(value, digits)
    if v is None:
        return "inf" if value == math.inf else ("-inf" if value == -math.inf else "nan")
    return v if isinstance(v, str) else repr(v)
