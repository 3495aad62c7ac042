"""``stringsplice sweep``: the splice constants over a grid of kinks, and the E minimum.

validate (options) -> compute (the minimum; the grid a chunk at a time, lazily) -> emit (the
file and one of table, CSV, JSON, summary, consuming the chunks as they come).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import click

from .chainopts import ChainArgs
from .config import config_opt, where
from .errors import check_kink, check_output, handle_errors, needs
from .main import SHORT_HELP
from .options import digits_opt, force_opt, output_opt, precision_opt
from .output import columns, command_line, format_value, json_rows, stream_json
from .simsweep import SimArgs, check_usage, plan, simulate_options, simulated_sweep
from .types import NUMBER, POSITIVE, Numeral, SweepArgs

if TYPE_CHECKING:
    from stringsplice.splice import Precision

#: Columns of the table, the CSV and the JSON rows, in this order (JSON sorts them).
COLUMNS = ("kink", "c", "d2", "phi_e", "E")
#: Kinks solved at a time: memory stays bounded and the progress bar can move.
CHUNK = {"double": 100_000, "high": 1_000}
KINK_TO_DEFAULT = 1.5
#: At most this many kinks: 40 GB of HDF5 and about 20 minutes here (10^6 take 0.5 s).
MAX_NUM = 1_000_000_000
#: In high precision (mpmath, 1000 kinks a chunk, about 3000 kinks a second at 40 digits).
MAX_NUM_HIGH = 1_000_000

Chunks = Iterator[tuple[int, Any]]


@click.command(short_help=SHORT_HELP["sweep"])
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
def sweep(ctx: click.Context, kink_from: Numeral, kink_to: Numeral, num: int,
          rtol: Numeral | None, precision: Precision, digits: int, as_json: bool, as_csv: bool,
          simulate: bool, scene: str, mu: Numeral, mu_tilde: Numeral, length: Numeral,
          settings: ChainArgs, frames: int, workers: int | None, scheduler: str | None,
          scheduler_timeout: float | None, output: str | None, force: bool) -> None:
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

    With --simulate, every kink's chain is also simulated (stringsplice.kinksweep) in
    worker processes, one per core (--workers), or on a Dask cluster (--scheduler);
    finished kinks are kept beside -o's file, so rerunning an interrupted sweep resumes.
    """
    args = SweepArgs(kink_from, kink_to, num, rtol, precision, digits, as_json, as_csv,
                     output, force)
    sim = SimArgs(simulate, num, scene, mu, mu_tilde, length, frames, workers, scheduler,
                  scheduler_timeout, settings)
    check_usage(ctx, sim, precision)  # --simulate's options (cli/simsweep.py)
    validate(ctx, args)
    planned = plan(ctx, sim) if simulate else None  # before any work, too
    minimum = locate_minimum(ctx, args)
    if planned is not None:
        kinks = grid(args.kink_from, args.kink_to, args.num, 0, args.num)
        return simulated_sweep(args, sim, kinks, _header(args, minimum),
                               _minimum_attrs(minimum, None), planned)
    emit(args, minimum, solve_chunks(args))


def validate(ctx: click.Context, a: SweepArgs) -> None:
    """Refuse inconsistent options before any work (usage errors, exit 2)."""
    if a.as_json and a.as_csv:
        raise click.UsageError("--json and --csv are exclusive: choose one.")
    needs(ctx, "digits", a.high, "needs --precision high.")
    needs(ctx, "rtol", not a.high, "applies to --precision double; --precision high "
          "locates the minimum with mpmath's findroot at --digits.")
    check_kink(ctx, "kink_from", a.kink_from)
    check_kink(ctx, "kink_to", a.kink_to)
    if a.kink_from > a.kink_to:
        raise click.UsageError(
            f"--from ({a.kink_from!r}) must not exceed --to ({a.kink_to!r}).")
    if a.high and a.num > MAX_NUM_HIGH:
        raise click.BadParameter(
            f"{a.num} kinks in --precision high is more than 10^6 (about 6 minutes at 40 "
            "digits here, 3000 kinks a second; more digits cost more)",
            param_hint=where(ctx, "num"))
    check_output(a.output, a.force)


def locate_minimum(ctx: click.Context, a: SweepArgs) -> dict[str, Any]:
    """The E minimum (stringsplice.optimum.error_minimum), as printed and stored."""
    from stringsplice.optimum import DEFAULT_RTOL, error_minimum

    rtol = DEFAULT_RTOL if a.rtol is None else a.rtol
    try:
        best = error_minimum(rtol=rtol, precision=a.precision, digits=a.digits)
    except ValueError as e:  # the engine names the bad rtol and its bound
        raise click.BadParameter(str(e), param_hint=where(ctx, "rtol")) from None
    return {
        "kink": best.kink, "E": best.E, "c": best.splice.c, "d2": best.splice.d2,
        "phi_e": best.splice.phi_e, "rtol": best.rtol, "converged": best.converged,
        "iterations": best.iterations, "function_calls": best.function_calls,
        "in_range": bool(a.kink_from <= float(best.kink) <= a.kink_to),
    }


def solve_chunks(a: SweepArgs) -> Chunks:
    """(first index, Splice) for the grid, CHUNK kinks at a time, solved as consumed."""
    from stringsplice.io.atomic import check_interrupted
    from stringsplice.splice import solve

    step = CHUNK[a.precision]
    for i in range(0, a.num, step):
        check_interrupted()  # an interrupt whose exception was lost stops here
        j = min(i + step, a.num)
        yield i, solve(grid(a.kink_from, a.kink_to, a.num, i, j), precision=a.precision,
                       digits=a.digits)


def emit(a: SweepArgs, minimum: dict[str, Any], stream: Chunks) -> None:
    """Consume the chunks: into the file (with -o) and to stdout as JSON, CSV, a table, or
    (with -o and no format) a one-line summary."""
    digits = a.shown_digits
    with _maybe_bar(_show_bar(a), a.num) as bar:
        stream = _advancing(stream, bar)
        if a.output is not None:
            stream = _writing(stream, a, minimum)
        if a.as_json:
            stream_json(sys.stdout, _header(a, minimum), "rows", _json_chunks(stream, digits),
                        digits)
        elif a.as_csv:
            _emit_csv(stream, digits)
            click.echo(f"# {_minimum_line(minimum, digits)}", err=True)
        elif a.output is None:
            _emit_table(stream, digits)
            click.echo(_minimum_line(minimum, digits))
        else:
            for _ in stream:
                pass
            click.echo(f"{a.num} kinks from {a.kink_from!r} to {a.kink_to!r}; "
                       f"{_minimum_line(minimum, digits)}")
    if a.output is not None:
        click.echo(f"wrote {a.output}", err=True)
    if not minimum["converged"]:
        click.echo("warning: the root finder did not converge: the minimum is its last "
                   "estimate", err=True)


def _header(a: SweepArgs, minimum: dict[str, Any]) -> dict[str, Any]:
    """The JSON object around the rows: the grid, the minimum, the precision."""
    header: dict[str, Any] = {
        "grid": {"from": a.kink_from, "to": a.kink_to, "num": a.num}, "minimum": minimum,
        "precision": a.precision,
    }
    if a.high:
        header["digits"] = a.digits
    if a.output is not None:
        header["output"] = a.output
    return header


def grid(a: float, b: float, n: int, i: int, j: int) -> Any:
    """Elements i..j-1 of the grid of n kinks from a to b, as written
    (``stringsplice.grid.kink_grid``: each the float64 nearest the exact value)."""
    from stringsplice.grid import kink_grid

    return kink_grid(a, b, n, i, j)


def _stderr_is_tty() -> bool:
    return sys.stderr.isatty()


def _stdout_is_tty() -> bool:
    return sys.stdout.isatty()


def _show_bar(a: SweepArgs) -> bool:
    # never with --json/--csv; and not when the table goes to the same terminal, where
    # the bar's carriage returns would garble it (with -o only a summary line follows)
    text_to_terminal = a.output is None and _stdout_is_tty()
    return (_stderr_is_tty() and not (a.as_json or a.as_csv) and not text_to_terminal
            and a.num > CHUNK[a.precision])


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


def _advancing(stream: Chunks, bar: Any) -> Chunks:
    for i, sp in stream:
        yield i, sp
        bar.update(len(sp.shape and sp.kink))


def _writing(stream: Chunks, a: SweepArgs, minimum: dict[str, Any]) -> Chunks:
    """Pass the chunks through, writing each to the HDF5 file; the file appears only when
    the last chunk is written."""
    from stringsplice.io import SweepWriter

    attrs: dict[str, Any] = {
        "command_line": command_line(), "precision": a.precision,
        "kink_from": a.kink_from, "kink_to": a.kink_to, "num": a.num,
    }
    if a.high:
        attrs["digits"] = a.digits
    attrs.update(_minimum_attrs(minimum, a.shown_digits))
    assert a.output is not None
    with SweepWriter(a.output, a.num, attrs, force=a.force) as w:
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


def _rows(sp: Any, digits: int | None) -> Iterator[list[Any]]:
    """Each kink's COLUMNS: float64 values, or (high precision) the float64 kink and the
    rest as decimal strings of ``digits`` digits."""
    import numpy as np

    if digits is None:
        cols = [np.asarray(getattr(sp, n), dtype=np.float64).ravel().tolist()
                for n in COLUMNS]
        yield from map(list, zip(*cols, strict=True))
    else:
        import mpmath

        kinks = np.asarray(sp.as_float().kink).reshape(-1).tolist()
        high = [np.asarray(getattr(sp, n)).reshape(-1) for n in COLUMNS[1:]]
        for j, k in enumerate(kinks):
            yield [k] + [mpmath.nstr(c[j], digits, strip_zeros=False) for c in high]


def _json_chunks(stream: Chunks, digits: int | None) -> Iterator[str]:
    """Each chunk's rows as JSON objects keyed by COLUMNS (sorted, as every JSON we print)."""
    for _, sp in stream:
        yield json_rows(dict(zip(COLUMNS, row, strict=True)) for row in _rows(sp, digits))


def _text(row: list[Any]) -> list[str]:
    # repr of a Python float is the shortest string that round-trips
    return [v if isinstance(v, str) else repr(v) for v in row]


def _emit_csv(stream: Chunks, digits: int | None) -> None:
    out = sys.stdout
    out.write(",".join(COLUMNS) + "\n")
    for _, sp in stream:
        out.write("".join(",".join(_text(row)) + "\n" for row in _rows(sp, digits)))
    out.flush()


def _emit_table(stream: Chunks, digits: int | None) -> None:
    width = 22 if digits is None else digits + 8
    click.echo(next(columns([COLUMNS], width)))
    for _, sp in stream:
        click.echo("\n".join(columns(map(_text, _rows(sp, digits)), width)))
