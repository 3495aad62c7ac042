"""``--config FILE.toml``: a TOML file of option values, under the command line.

``--config`` is an eager option: its callback runs before any other option is processed,
reads the file, checks every key and value against the command's own options, and puts the
values in ``ctx.default_map``. Click then takes each configured value through its option's
type like a typed one, ``ctx.get_parameter_source(name)`` is DEFAULT_MAP for it (and
COMMANDLINE for a typed one, which wins), and the command sees plain parameters.

click's default_map alone would ignore a misspelt key and take TOML's ``nan``: hence the
checks here (docs/cli.md, "Config files").
"""

from __future__ import annotations

from typing import Any

import click
from click.core import ParameterSource

from .types import FieldList, Number, TimeList

#: Sources that mean "the user typed it": a config file never overrides these.
TYPED = (ParameterSource.COMMANDLINE, ParameterSource.ENVIRONMENT, ParameterSource.PROMPT)
#: Options a file may not set: where the output goes, and the file itself.
NOT_CONFIGURABLE = ("output", "force", "config")


def config_key(param: click.Parameter) -> str:
    """The config-file key of an option: its long flag without the dashes (``--mu-tilde``
    -> ``mu_tilde``; a file may also write ``mu-tilde``)."""
    longs = [o for o in getattr(param, "opts", []) if o.startswith("--")]
    flag = max(longs, key=len) if longs else f"--{param.name}"
    return flag[2:].replace("-", "_")


def configurable(command: click.Command) -> dict[str, click.Parameter]:
    """Config key -> option, for every option of ``command`` a file may set: all but the
    flags (--json, --csv, --force) and NOT_CONFIGURABLE."""
    return {config_key(p): p for p in command.params
            if isinstance(p, click.Option) and not p.is_flag
            and p.name not in NOT_CONFIGURABLE}


def typed(ctx: click.Context, name: str) -> bool:
    """Whether the user gave option ``name`` on the command line (not the file, no default)."""
    return ctx.get_parameter_source(name) in TYPED


def given(ctx: click.Context, name: str) -> bool:
    """Whether option ``name`` was typed or set by the config file."""
    return typed(ctx, name) or ctx.get_parameter_source(name) is ParameterSource.DEFAULT_MAP


def where(ctx: click.Context, name: str) -> str:
    """How a message names option ``name``: its config key if the config file set it,
    else its flag (typed, or its default: never a config key when no file gave it)."""
    param = next(p for p in ctx.command.params if p.name == name)
    key = config_key(param)
    if ctx.get_parameter_source(name) is ParameterSource.DEFAULT_MAP:
        return f"config key {key!r}"
    return f"'--{key.replace('_', '-')}'"


def _toml_type_ok(param: click.Parameter, value: Any) -> bool:
    """Whether a TOML value has a Python type the option's type takes (a bool never
    counts as a number)."""
    t = param.type
    if getattr(param, "multiple", False):  # compare's --fix: a list of strings
        return isinstance(value, list) and all(isinstance(v, str) for v in value)
    if isinstance(value, bool):
        return isinstance(t, click.types.BoolParamType)
    if isinstance(t, Number):
        return isinstance(value, (int, float, str))
    if isinstance(t, (click.IntRange, click.types.IntParamType)):
        return isinstance(value, int)
    if isinstance(t, (click.Choice, click.types.StringParamType, click.Path)):
        return isinstance(value, str)
    if isinstance(t, FieldList):
        return isinstance(value, (str, list))
    if isinstance(t, TimeList):
        return isinstance(value, (str, list)) and (
            isinstance(value, str) or all(isinstance(v, (int, float, str))
                                          and not isinstance(v, bool) for v in value))
    return False


def _type_name(param: click.Parameter) -> str:
    t = param.type
    if getattr(param, "multiple", False):
        return "a list of strings (e.g. [\"rotation=0\", \"translation=0,0\"])"
    if isinstance(t, Number):
        return "a number (or a string such as \"4/9\" or \"pi/2 - 1\")"
    if isinstance(t, (click.IntRange, click.types.IntParamType)):
        return "an integer"
    if isinstance(t, click.Choice):
        return "one of " + ", ".join(map(repr, t.choices))
    if isinstance(t, FieldList):
        return "a list of field names"
    if isinstance(t, TimeList):
        return "a list of times, fractions of the half window (e.g. [-1, -0.5, 0.2])"
    if isinstance(t, (click.types.StringParamType, click.Path)):
        return "a string (in quotes)"
    return t.name


#: The largest config file read (the paper's scenes take a few hundred bytes).
CONFIG_MAX_BYTES = 1 << 20


def _config_bytes(path: str) -> bytes:
    """The file's bytes, if it is a regular file of at most CONFIG_MAX_BYTES: /dev/zero or
    a FIFO would be read until memory ran out (and a read in C never sees SIGTERM)."""
    import os
    import stat

    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise click.UsageError(f"config {path}: not a regular file")
        if st.st_size > CONFIG_MAX_BYTES:
            raise click.UsageError(f"config {path}: {st.st_size / (1 << 20):.3g} MiB, more "
                                   "than the 1 MiB a config file may hold")
        data = os.read(fd, CONFIG_MAX_BYTES + 1)
    finally:
        os.close(fd)
    if len(data) > CONFIG_MAX_BYTES:  # it grew while we looked
        raise click.UsageError(f"config {path}: more than the 1 MiB a config file may hold")
    return data


def load_toml(path: str) -> dict[str, Any]:
    """The TOML file at ``path``, or a one-line click.UsageError saying what is wrong."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    try:
        text = _config_bytes(path).decode("utf-8")
        text = text.removeprefix("\ufeff")  # a BOM (some editors write one): not TOML's
        return tomllib.loads(text)
    except OSError as e:
        raise click.UsageError(f"config {path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise click.UsageError(f"config {path}: not valid TOML: {e}") from None
    except RecursionError:  # tomllib parses nested arrays and tables recursively
        raise click.UsageError(f"config {path}: nested too deeply (arrays or tables within "
                               "each other); a stringsplice config is flat") from None
    except UnicodeDecodeError as e:  # tomllib decodes the bytes itself, as UTF-8
        raise click.UsageError(
            f"config {path}: not UTF-8 text (byte 0x{e.object[e.start]:02x} at offset "
            f"{e.start}); TOML files must be UTF-8"
        ) from None


def _shown(value: Any) -> str:
    """A value as an error message echoes it: cut after 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:60]}... ({len(text)} characters)"


def check_config(ctx: click.Context, path: str, data: dict[str, Any]) -> dict[str, Any]:
    """The file's values by parameter name, each checked against its option: an unknown
    key, a key given twice, a value of the wrong type or one the option's type rejects is
    a click.UsageError (exit 2) naming the key and the file."""
    params = configurable(ctx.command)
    allowed = sorted(params)
    out: dict[str, Any] = {}
    for key, value in data.items():
        param = params.get(key.replace("-", "_"))
        if param is None or param.name is None:
            raise click.UsageError(
                f"config {path}: unknown key {key!r} for '{ctx.info_name}' "
                f"(valid keys: {', '.join(allowed)})"
            )
        if param.name in out:
            raise click.UsageError(f"config {path}: key {key!r} is given twice")
        if not _toml_type_ok(param, value):
            raise click.UsageError(
                f"config {path}: key {key!r} must be {_type_name(param)}, got "
                f"{_shown(value)}"
            )
        try:  # here, to name the key; click converts the raw value again, as if typed
            param.type.convert(value, param, ctx)
        except click.BadParameter as e:
            raise click.UsageError(f"config {path}: key {key!r}: {e.message}") from None
        out[param.name] = value
    return out


def _read_config(ctx: click.Context, param: click.Parameter, path: str | None) -> None:
    if path is None or ctx.resilient_parsing:
        return
    values = check_config(ctx, path, load_toml(path))
    ctx.default_map = {**(ctx.default_map or {}), **values}
    ctx.meta["config_path"] = path  # files it names are relative to it (config_relative)


def config_relative(ctx: click.Context, name: str, text: str) -> str:
    """Option ``name``'s value ``text``: a file name the config file gave, relative to
    that file's directory (never the working directory: a missing file there is missing,
    not another of that name where the command runs); an absolute or typed one as given."""
    from pathlib import Path

    where_ = ctx.meta.get("config_path")
    if where_ is None or ctx.get_parameter_source(name) is not ParameterSource.DEFAULT_MAP:
        return text
    return text if Path(text).is_absolute() else str(Path(where_).parent / text)


config_opt = click.option(
    "--config", type=click.Path(exists=True, dir_okay=False), default=None,
    is_eager=True, expose_value=False, callback=_read_config,
    help="Read options from this TOML file (keys as the long options, e.g. mu_tilde = "
         "\"16/9\"); options given on the command line win.")
