"""What the commands print: numbers as text, strict JSON, the name/value/units table, and the
energy balance's warning.

The one place numpy and mpmath scalars become JSON or text (STYLE.md: ``sort_keys=True``,
numpy scalars converted in one place). Light: numpy and mpmath are never imported here,
only recognized.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterable, Iterator, Mapping
from typing import Any, TextIO

import click

#: With bending stiffness a compressed link is the rod's, not a breakdown (issue 29).
BENT_COMPRESSION = ("compression (min tension {}): carried by the bending stiffness (a rod, "
                    "unlike a string, can be compressed)")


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
    if type(value).__module__.startswith("mpmath"):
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
    return json.dumps(to_jsonable(obj, digits), sort_keys=True, allow_nan=False)


def stream_json(out: TextIO, obj: Mapping[str, Any], key: str, chunks: Iterable[str],
                digits: int | None = None) -> None:
    """Write ``obj`` with ``obj[key]`` = a list, as one strict, sorted JSON object; the
    list's items come as ``chunks`` of encoded JSON (see :func:`json_rows`), written as
    they come (a sweep of 10^9 kinks never sits in memory).

    ``key`` lands wherever sort_keys puts it, found
    as the unescaped ``"key": null`` in the encoding of the rest (a string value cannot
    hold that sequence unescaped).
    """
    marker = f"{json.dumps(key)}: null"
    head, found, tail = dumps({**obj, key: None}, digits).partition(marker)
    if not found:
        raise ValueError(f"{key!r} was not found in the encoded object")
    out.write(f"{head}{json.dumps(key)}: [")
    sep = ""
    for chunk in chunks:
        if chunk:
            out.write(sep + chunk)
            sep = ", "
    out.write("]" + tail + "\n")
    out.flush()


#: One encoder for every row: json.dumps with options builds a new one per call (1.6x slower).
_ROW_ENCODER = json.JSONEncoder(sort_keys=True, allow_nan=False)


def json_rows(rows: Iterable[Mapping[str, Any]]) -> str:
    """Rows as comma-separated strict JSON objects with sorted keys (one chunk of a
    :func:`stream_json` list); values must already be JSON types."""
    return ", ".join(map(_ROW_ENCODER.encode, rows))


def format_value(value: Any, digits: int | None = None) -> str:
    """A value for a table: repr for floats, ``digits`` digits for mpmath numbers; a
    density's long ``table:`` form (``--density PATH``) by its size (JSON and files keep
    it whole)."""
    v = to_jsonable(value, digits)
    if v is None:
        return "inf" if value == math.inf else ("-inf" if value == -math.inf else "nan")
    if isinstance(v, str) and v.startswith("table:") and len(v) > TABLE_SHOWN:
        return f"table: {v.count(';') + 1} samples s,mu"
    return v if isinstance(v, str) else repr(v)


#: A density's ``table:`` form longer than this shows in a table by its size.
TABLE_SHOWN = 60


def table(head: str, rows: Iterable[tuple[str, str, str, str]]) -> str:
    """The readable table of solve and simulate: a head line, then name, value, units and
    meaning in aligned columns."""
    rows = list(rows)
    w0, w1, w2 = (max(len(r[i]) for r in rows) for i in range(3))
    return "\n".join([head, *(f"{n:<{w0}}  {v:<{w1}}  {u:<{w2}}  {m}" for n, v, u, m in rows)])


def columns(rows: Iterable[Iterable[str]], width: int) -> Iterator[str]:
    """Rows of text right-aligned in columns ``width`` wide (sweep's table)."""
    for row in rows:
        yield "  ".join(f"{v:>{width}}" for v in row)


#: Above this max |KE - KE(t0) - W| over the energy exchanged (or a jump of that much
#: between two frames), the integration, not the model, is in doubt.
ENERGY_WARN = 1e-3


def energy_line(balance: Any, dop853: bool = True) -> str | None:
    """The energy warning, or None: the balance off by more than ENERGY_WARN of the energy
    the run exchanged (``integrators.EnergyBalance``), or jumping by that much between two
    frames (a crack, a compression, an integrator in trouble), naming when. Its advice
    names --integrator dop853 only if DOP853 can run the scene (``dop853``; not with drag,
    a stretch, a free or pulled end), else RATTLE's --courant."""
    rel, jump = balance.relative, balance.relative_jump
    if rel <= ENERGY_WARN and jump <= ENERGY_WARN:
        return None
    advice = ("or --integrator dop853 and tighten --rtol and --atol" if dop853 else
              "or lower --courant: this scene runs under rattle only")
    return (f"the chain's energy balance is off by {rel:.3g} of the energy it exchanged "
            f"({balance.scale:.3g}: the largest of |tow work|, |KE - KE(t0)|, |PE - PE(t0)|),"
            f" {jump:.3g} of it between the frames at t = {balance.jump_t0:.6g} and "
            f"{balance.jump_t1:.6g}: the integration is not accurate there (use more links, "
            f"{advice})")

