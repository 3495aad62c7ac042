"""``stringsplice sweep``: the splice constants over a grid of kinks, and the E minimum."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterator
from typing import Any

import click

from .options import (
    NUMBER,
    POSITIVE,
    apply_config,
    check_kink_range,
    check_output,
    command_line,
    config_opt,
    digits_opt,
    dumps,
    force_opt,
    format_value,
    handle_errors,
    kink_message,
    output_opt,
    precision_opt,
    where,
)
from .simsweep import CONFIG_KEYS as SIMULATE_KEYS
from .simsweep import check_usage, simulate_options, simulated_sweep

CONFIG_KEYS = ("from", "to", "num", "rtol", "precision", "digits", *SIMULATE_KEYS)
#: Columns of the table, the CSV and the JSON rows, in this order.
COLUMNS = ("kink", "c", "d2", "phi_e", "E")
#: Kinks solved at a time: memory stays bounded and the progress bar can move.
CHUNK = {"double": 100_000, "high": 1_000}
KINK_TO_DEFAULT = 1.5
#: At most this many kinks: 40 GB of HDF5 and about 20 minutes here (10^6 take 0.5 s).
MAX_NUM = 1_000_000_000


@click.command(short_help="Solve a grid of kinks and locate the minimum of E.")
@click.option("--from", "kink_from", type=NUMBER, default=0.0, show_default=True,
              help="First kink of the grid (rad, >= 0).")
@click.option("--to", "kink_to", type=NUMBER, default=KINK_TO_DEFAULT, show_default=True,
              help="Last kink of the grid, included (rad, < pi/2 = 1.5707963...).")
@click.option("--num", type=click.IntRange(1, MAX_NUM), default=151, show_default=True,
              help="Number of kinks, evenly spaced from --from to --to inclusive.")
@click.option("--rtol", type=POSITIVE, default=None, show_default="4*eps",
              help="Relative tolerance of the E minimum's root finding (>= 4*eps; "
                   "--precision double).")
@precision_opt
@digits_opt
@click.option("--json", "as_json", is_flag=True, default=False,
              help="Print one strict JSON object: the grid, the minimum and one row per kink.")
@click.option("--csv", "as_csv", is_flag=True, default=False,
              help="Print CSV (header kink,c,d2,phi_e,E); the minimum goes to stderr.")
@simulate_options
@output_opt
@force_opt
@config_opt
@click.pass_context
@handle_errors
def sweep(ctx: click.Context, **kwargs: Any) -> None:
    """Solve every kink of an evenly spaced grid from --from to --to (inclusive) for c, d^2,
    phi_e and E, and locate the kink where E is least (by root-finding dE/dkink = 0, not
    the best grid point) to --rtol.

    The default grid, 151 kinks over [0, 1.5], stops short of pi/2, where c and E grow
    without bound; --to may be anything below pi/2. The constants do not depend on mu,
    mu_tilde or L. A progress bar appears on stderr when stderr is a terminal and the
    sweep is long (never with --json or --csv, nor when the table goes to the terminal).

    \b
    Examples:
      stringsplice sweep
      stringsplice sweep --from 0.3 --to 0.36 --num 7 --json
      stringsplice sweep --num 1000000 -o sweep.h5
      stringsplice sweep --to 1.57 --num 1000 --csv > sweep.csv
      stringsplice sweep --config configs/sweep-E.toml -o sweep.h5
      stringsplice sweep --simulate --from 0 --to 1.2 --num 25 --n 100 -o true-error.h5

    With --simulate, every kink's chain is also simulated (module stringsplice.kinksweep)
    in worker processes, one per core (--workers), or on a Dask cluster (--scheduler);
    finished kinks are kept beside -o's file, so rerunning an interrupted sweep resumes.
    """
    config = kwargs.pop("config")
    o, typed, configured = apply_config(ctx, kwargs, CONFIG_KEYS, config)
    if o["as_json"] and o["as_csv"]:
        raise click.UsageError("--json and --csv are exclusive: choose one.")
    check_usage(o, typed | configured)
    if o["simulate"]:  # one BLAS thread per process, before numpy loads (cli/simulate.py)
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
    high = o["precision"] == "high"
    if "digits" in typed | configured and not high:
        raise click.UsageError(f"{where(ctx, 'digits', typed)} needs --precision high.")
    if "rtol" in typed | configured and high:
        raise click.UsageError(
            f"{where(ctx, 'rtol', typed)} applies to --precision double; --precision high "
            "locates the minimum with mpmath's findroot at --digits."
        )
    from stringsplice.errors import KinkOutOfRange

    for name in ("kink_from", "kink_to"):
        try:
            check_kink_range(o[name])
        except KinkOutOfRange as e:
            raise click.BadParameter(kink_message(e, o[name]),
                                     param_hint=where(ctx, name, typed)) from None
    a, b, n = o["kink_from"], o["kink_to"], o["num"]
    if a > b:
        raise click.UsageError(f"--from ({a!r}) must not exceed --to ({b!r}).")
    check_output(o["output"], o["force"])

    from stringsplice.optimum import DEFAULT_RTOL, error_minimum
    from stringsplice.splice import solve
    digits = o["digits"] if high else None
    rtol = DEFAULT_RTOL if o["rtol"] is None else o["rtol"]
    try:
        best = error_minimum(rtol=rtol, precision=o["precision"], digits=o["digits"])
    except ValueError as e:  # the engine names the bad rtol and its bound
        raise click.BadParameter(str(e), param_hint=where(ctx, "rtol", typed)) from None

    minimum = {
        "kink": best.kink, "E": best.E, "c": best.splice.c, "d2": best.splice.d2,
        "phi_e": best.splice.phi_e, "rtol": best.rtol, "converged": best.converged,
        "iterations": best.iterations, "function_calls": best.function_calls,
        "in_range": bool(a <= float(best.kink) <= b),
    }
    header = {"grid": {"from": a, "to": b, "num": n}, "minimum": minimum,
              "precision": o["precision"]}
    if high:
        header["digits"] = o["digits"]
    if o["output"] is not None:
        header["output"] = o["output"]

    if o["simulate"]:
        attrs = {"command_line": command_line(), "precision": o["precision"],
                 "kink_from": a, "kink_to": b, "num": n, **_minimum_attrs(minimum, None)}
        return simulated_sweep(o, header, attrs, grid(a, b, n, 0, n))

    from stringsplice.io.atomic import check_interrupted

    def chunks() -> Iterator[tuple[int, Any]]:
        step = CHUNK[o["precision"]]
        for i in range(0, n, step):
            check_interrupted()  # an interrupt whose exception was lost stops here
            j = min(i + step, n)
            yield i, solve(grid(a, b, n, i, j), precision=o["precision"], digits=o["digits"])

    stream: Iterator[tuple[int, Any]] = chunks()
    # never with --json/--csv; and not when the table goes to the same terminal, where
    # the bar's carriage returns would garble it (with -o only a summary line follows)
    text_to_terminal = o["output"] is None and _stdout_is_tty()
    show_bar = (_stderr_is_tty() and not (o["as_json"] or o["as_csv"])
                and not text_to_terminal and n > CHUNK[o["precision"]])
    with _maybe_bar(show_bar, n) as bar:
        stream = _advancing(stream, bar)
        if o["output"] is not None:
            stream = _writing(stream, o, minimum, digits)
        if o["as_json"]:
            _emit_json(header, stream, digits)
        elif o["as_csv"]:
            _emit_csv(stream, digits)
            click.echo(f"# {_minimum_line(minimum, digits)}", err=True)
        elif o["output"] is None:
            _emit_table(stream, digits)
            click.echo(_minimum_line(minimum, digits))
        else:
            for _ in stream:
                pass
            click.echo(f"{n} kinks from {a!r} to {b!r}; {_minimum_line(minimum, digits)}")
    if o["output"] is not None:
        click.echo(f"wrote {o['output']}", err=True)


def grid(a: float, b: float, n: int, i: int, j: int) -> Any:
    """Elements i..j-1 of ``numpy.linspace(a, b, n)``, bit for bit, without making the
    rest: the same arithmetic (start + k * step, the last point set to b) as numpy's."""
    import numpy as np

    if n == 1:
        return np.full(j - i, float(a))
    step = (b - a) / (n - 1)
    if step == 0:
        out = np.arange(i, j, dtype=np.float64) / (n - 1) * (b - a) + a
    else:
        out = np.arange(i, j, dtype=np.float64) * step + a
    if j == n:
        out[-1] = b
    return out


def _stderr_is_tty() -> bool:
    return sys.stderr.isatty()


def _stdout_is_tty() -> bool:
    return sys.stdout.isatty()


def _minimum_line(m: dict[str, Any], digits: int | None) -> str:
    where_ = "inside" if m["in_range"] else "outside"
    return (f"E is least, {format_value(m['E'], digits)}, at kink "
            f"{format_value(m['kink'], digits)} (c = {format_value(m['c'], digits)}, "
            f"d2 = {format_value(m['d2'], digits)}), located to rtol "
            f"{format_value(m['rtol'])}; {where_} the sweep's range")


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def __enter__(self) -> _NoBar:
        return self

    def __exit__(self, *exc: Any) -> None:
        pass


def _maybe_bar(show: bool, n: int) -> Any:
    if not show:
        return _NoBar()
    return click.progressbar(length=n, label="sweep", file=sys.stderr, show_eta=True)


def _advancing(stream: Iterator[tuple[int, Any]], bar: Any) -> Iterator[tuple[int, Any]]:
    for i, sp in stream:
        yield i, sp
        bar.update(len(sp.shape and sp.kink))


def _writing(stream: Iterator[tuple[int, Any]], o: dict[str, Any],
             minimum: dict[str, Any], digits: int | None) -> Iterator[tuple[int, Any]]:
    """Pass the chunks through, writing each to the HDF5 file; the file appears only when
    the last chunk is written."""
    from stringsplice.io import SweepWriter

    attrs: dict[str, Any] = {
        "command_line": command_line(), "precision": o["precision"],
        "kink_from": o["kink_from"], "kink_to": o["kink_to"], "num": o["num"],
    }
    if digits is not None:
        attrs["digits"] = digits
    attrs.update(_minimum_attrs(minimum, digits))
    with SweepWriter(o["output"], o["num"], attrs, force=o["force"]) as w:
        for i, sp in stream:
            w.write(i, sp)
            yield i, sp


def _minimum_attrs(m: dict[str, Any], digits: int | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k in ("kink", "E", "c", "d2", "phi_e", "rtol"):
        out[f"minimum_{k}"] = float(m[k])
    for k in ("converged", "in_range"):
        out[f"minimum_{k}"] = bool(m[k])  # flags: stored as int8 0/1 (no bool attributes)
    for k in ("iterations", "function_calls"):
        if m[k] is not None:  # mpmath's findroot (--precision high) reports no counts
            out[f"minimum_{k}"] = int(m[k])
    if digits is not None:
        import mpmath

        for k in ("kink", "E"):
            out[f"minimum_{k}_decimal"] = mpmath.nstr(m[k], digits, strip_zeros=False)
    return out


def _rows(sp: Any, digits: int | None) -> Iterator[list[str]]:
    """Each kink's values as text: repr of float64 (round-trips), or decimal strings."""
    import numpy as np

    if digits is None:
        # repr of a Python float is the shortest string that round-trips
        cols = [list(map(repr, np.asarray(getattr(sp, n), dtype=np.float64).ravel().tolist()))
                for n in COLUMNS]
        yield from map(list, zip(*cols, strict=True))
    else:
        import mpmath

        kinks = np.asarray(sp.as_float().kink).reshape(-1).tolist()
        high = [np.asarray(getattr(sp, n)).reshape(-1) for n in COLUMNS[1:]]
        for j, k in enumerate(kinks):
            yield [repr(k)] + [mpmath.nstr(c[j], digits, strip_zeros=False) for c in high]


def _emit_json(header: dict[str, Any], stream: Iterator[tuple[int, Any]],
               digits: int | None) -> None:
    """One JSON object, sorted keys, its "rows" streamed a chunk at a time."""
    head = dumps(header, digits)
    assert all(k < "rows" for k in header), "rows must sort last"
    out = sys.stdout
    out.write(head[:-1] + ', "rows": [')
    order = sorted(range(len(COLUMNS)), key=lambda j: COLUMNS[j])  # sort_keys within a row
    quote = [digits is not None and j != 0 for j in order]  # high precision: strings
    template = "{" + ", ".join(
        f"{json.dumps(COLUMNS[j])}: " + ('"%s"' if q else "%s") for j, q in zip(order, quote,
                                                                               strict=True)
    ) + "}"
    first = True
    for _, sp in stream:
        lines = [template % tuple(row[j] for j in order) for row in _rows(sp, digits)]
        if lines:
            out.write(("" if first else ", ") + ", ".join(lines))
            first = False
    out.write("]}\n")
    out.flush()


def _emit_csv(stream: Iterator[tuple[int, Any]], digits: int | None) -> None:
    out = sys.stdout
    out.write(",".join(COLUMNS) + "\n")
    for _, sp in stream:
        out.write("".join(",".join(row) + "\n" for row in _rows(sp, digits)))
    out.flush()


def _emit_table(stream: Iterator[tuple[int, Any]], digits: int | None) -> None:
    width = 22 if digits is None else digits + 8
    click.echo("  ".join(f"{c:>{width}}" for c in COLUMNS))
    for _, sp in stream:
        click.echo("\n".join("  ".join(f"{v:>{width}}" for v in row)
                             for row in _rows(sp, digits)))

