"""Settings, each declared once: name, kind, default, bounds, unit, help, meaning, owners.

A setting is a field of a frozen dataclass (an integrator, or the chain's
``SimulateOptions``) made by :func:`setting`, which keeps its :class:`Setting` in the field's
metadata::

    @dataclass(frozen=True)
    class Rattle:
        name: ClassVar[str] = "rattle"
        courant: float = setting(0.5, low=0, high=1, low_open=True, help="...")

        def __post_init__(self) -> None:
            check_declared(self)          # every field through its declaration

From the declarations alone come the command line's options (``stringsplice.cli.chainopts``),
the refusal of a setting the chosen integrator does not own, the checks with their bounds,
the names table's rows (``stringsplice.io.names``), the summaries and files (``described``)
and docs/cli.md's option table. Light: the standard library only (``--help`` reads these).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from .errors import ParameterError, plain

Kind = Literal["float", "int", "choice", "flag", "text"]

__all__ = ["Kind", "Setting", "check_declared", "declared", "defaults_text", "merged",
           "recorded", "setting", "settings_of"]


@dataclass(frozen=True)
class Setting:
    """One setting's declaration.

    name : the Python name (the field's; ``--name-with-dashes`` on the command line).
    kind : "float", "int", "choice", "flag" or "text".
    default : the value when not given (None: absent, e.g. an inextensible chain's EA).
    low, high, low_open, high_open : the bounds (None: unbounded), open or closed;
        ``low_text``, ``high_text`` how messages write them ("100*eps").
    choices : a choice's values. unit : its units ("1": a pure number; "" for text).
    help : what the option says (the owners and bounds are added). meaning : the names
        table's row (default: help). owners : the integrators (or "chain") that own it.
    flag : the command-line flag without dashes (default: the name with dashes);
        ``sweep_flag``: sweep's, where another option has the name (``sim-rtol``).
    commands : the commands that offer it (empty: every command that runs the chain).
    why, fix : said in a refusal, after the bounds and after the value.
    metavar : the option's metavar in --help.
    group : settings recorded together (``recorded``): a group whose members are all at
        their defaults is left out of summaries and files (which then read as before the
        group existed); "" records the setting always.
    integrators : a chain setting's integrators, when it works under some only (empty:
        all); another is refused when the setting is not at its default.
    """

    name: str = ""
    kind: Kind = "float"
    default: Any = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    low_text: str = ""
    high_text: str = ""
    choices: tuple[str, ...] = ()
    unit: str = "1"
    help: str = ""
    meaning: str = ""
    owners: tuple[str, ...] = ()
    flag: str = ""
    sweep_flag: str = ""
    commands: tuple[str, ...] = ()
    why: str = ""
    fix: str = ""
    metavar: str = ""
    group: str = ""
    integrators: tuple[str, ...] = ()

    @property
    def cli_flag(self) -> str:
        """The long flag without the dashes."""
        return self.flag or self.name.replace("_", "-")

    @property
    def interval(self) -> str:
        """The bounds as text: ``(0, 1]``, ``[100*eps, 0.1]``, ``>= 0``; "" if none."""
        def text(x: float) -> str:
            return str(int(x)) if self.kind == "int" else f"{x:g}"

        lo = self.low_text or ("" if self.low is None else text(self.low))
        hi = self.high_text or ("" if self.high is None else text(self.high))
        if lo and hi:
            return f"{'(' if self.low_open else '['}{lo}, {hi}{')' if self.high_open else ']'}"
        if lo:
            return f"{'>' if self.low_open else '>='} {lo}"
        if hi:
            return f"{'<' if self.high_open else '<='} {hi}"
        return ""

    def within(self, value: float) -> bool:
        """Whether ``value`` lies inside the bounds (NaN never does)."""
        if math.isnan(value):
            return False
        if self.low is not None and (value < self.low or self.low_open and value == self.low):
            return False
        return not (self.high is not None
                    and (value > self.high or self.high_open and value == self.high))

    def refusal(self, value: object) -> str:
        """The message for a value outside the bounds (or of the wrong kind)."""
        where = self.interval
        unit = f" {self.unit}" if self.unit == "rad" else ""
        if self.kind == "choice":
            return f"{self.name} must be one of {self.choices}, got {value!r}"
        what = "an integer" if self.kind == "int" else "a number"
        bounds = f"in {where}{unit}" if where and where[0] in "[(" else (
            f"{what} {where}{unit}" if where else f"{what}")
        why = f" ({self.why})" if self.why else ""
        fix = f": {self.fix}" if self.fix else ""
        return f"{self.name} must be {bounds}{why}, got {plain(value)}{fix}"

    def check(self, value: Any) -> Any:
        """``value`` as this setting's kind, inside its bounds, or ParameterError naming
        them (None passes where the default is None: the setting is absent)."""
        if value is None and self.default is None:
            return None
        if self.kind == "choice":
            if value not in self.choices:
                raise ParameterError(self.refusal(value))
            return value
        if self.kind == "text":
            return str(value)
        if self.kind == "flag":
            return bool(value)
        return self._number(value)

    def _number(self, value: Any) -> float | int:
        """A float (any real number) or an int (an integer type only), within bounds."""
        if isinstance(value, (bool, str)) or (self.kind == "int"
                                              and not isinstance(value, numbers.Integral)):
            raise ParameterError(self.refusal(value))
        try:
            number: float | int = int(value) if self.kind == "int" else float(value)
        except (TypeError, ValueError):
            raise ParameterError(self.refusal(value)) from None
        if not (math.isfinite(number) and self.within(float(number))):
            raise ParameterError(self.refusal(value))
        return number

    def shown(self, value: Any) -> str:
        """A value as --help and the docs write it (``1e-08``, ``0.5``, ``rattle``)."""
        return "none" if value is None else str(value)


def setting(default: Any = None, **declaration: Any) -> Any:
    """A dataclass field with ``default`` carrying its :class:`Setting` (the keywords)."""
    return field(default=default, metadata={"setting": Setting(default=default,
                                                               **declaration)})


def declared(cls: type, owner: str | None = None) -> tuple[Setting, ...]:
    """The settings a dataclass declares, in field order, each with its name, default and
    owner (``owner``, else the class's ``name``) filled in."""
    who = owner if owner is not None else getattr(cls, "name", cls.__name__)
    out = []
    for f in dataclasses.fields(cls):
        s = f.metadata.get("setting")
        if s is None:
            continue
        out.append(dataclasses.replace(s, name=f.name, default=f.default,
                                       owners=s.owners or (who,)))
    return tuple(out)


def check_declared(obj: object, skip: Sequence[str] = ()) -> None:
    """Check every declared field of the frozen dataclass ``obj`` through its declaration
    (``Setting.check``), storing the checked value (a float as a float, an int as an int);
    ``skip``: fields checked elsewhere."""
    for s in declared(type(obj)):
        if s.name not in skip:
            object.__setattr__(obj, s.name, s.check(getattr(obj, s.name)))


def settings_of(obj: object) -> dict[str, Any]:
    """An object's declared settings by name, as files, tables and JSON record them."""
    return {s.name: getattr(obj, s.name) for s in declared(type(obj))}


def recorded(settings: Sequence[Setting], values: Mapping[str, Any]) -> dict[str, Any]:
    """The settings as summaries and files record them: each by name, but a group
    (``Setting.group``) only if one of its members is not at its default, and then its
    members that are not None."""
    changed = {s.group for s in settings if s.group and values[s.name] != s.default}
    return {s.name: values[s.name] for s in settings
            if not s.group or (s.group in changed and values[s.name] is not None)}


def merged(groups: Sequence[Sequence[Setting]]) -> dict[str, Setting]:
    """Settings by name over several classes: one entry per name, owned by every class that
    declares it (a shared name such as ``rtol``: one option, each owner's own default)."""
    out: dict[str, Setting] = {}
    for group in groups:
        for s in group:
            if s.name in out:
                old = out[s.name]
                out[s.name] = dataclasses.replace(old, owners=(*old.owners, *s.owners))
            else:
                out[s.name] = s
    return out


def defaults_text(s: Setting, defaults: Callable[[str], Any]) -> str:
    """A shared setting's defaults as --help shows them: ``1e-08`` for one owner, else
    ``dop853: 1e-08, radau: 1e-06`` (``defaults(owner)``: that owner's default)."""
    values = [(o, defaults(o)) for o in s.owners]
    if len({repr(v) for _, v in values}) == 1:
        return s.shown(values[0][1])
    return ", ".join(f"{o}: {s.shown(v)}" for o, v in values)
