"""``stringsplice sweep --simulate``: one chain simulation per kink, in parallel.

The kinks run in worker processes (``--workers``, one per core by default; 1 runs them in
this process), or on a Dask cluster (``--scheduler ADDRESS``, imported only then). The
parent process is the only writer: with ``-o`` each finished kink is appended to a hidden
sidecar next to the output (``stringsplice.io.partial``), so a rerun of the same command
resumes, and the output is written whole, atomically, when every kink is done. A kink that
fails is reported on stderr with its kink; the others go on.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
from collections.abc import Iterator
from typing import Any

import click

#: Columns of the simulated sweep's table, CSV and JSON rows, in order.
SPLICE_COLUMNS = ("kink", "c", "d2", "phi_e", "E")


def _worker_init(lifeline: Any) -> None:
    """Ctrl-C reaches the whole process group: the parent alone handles it (and stops the
    workers), so the workers do not each print a KeyboardInterrupt traceback. And a worker
    ends itself when the sweep's process is gone (killed, say): ``lifeline`` is the read
    end of a pipe whose write end only that process holds, so it reads EOF then. Without
    this an orphaned worker (and the forkserver) would wait for tasks forever."""
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        with contextlib.suppress(EOFError, OSError):
            lifeline.recv()
        os._exit(1)

    threading.Thread(target=watch, name="stringsplice-lifeline", daemon=True).start()


@contextlib.contextmanager
def executor(workers: int, scheduler: str | None) -> Iterator[Any]:
    """None (in this process) for one worker, a process pool, or a Dask cluster's
    executor for ``scheduler``."""
    if scheduler is not None:
        try:
            from distributed import Client
        except ModuleNotFoundError:
            raise click.UsageError("--scheduler needs Dask: pip install "
                                   "'dask[distributed]' (the extra: pip install '.[dask]' "
                                   "in a checkout)") from None
        try:
            client = Client(scheduler, timeout=10, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as e:
            raise click.ClickException(f"cannot reach the Dask scheduler {scheduler!r}: "
                                       f"{str(e).splitlines()[0] if str(e) else e!r}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    if workers == 1:
        yield None
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # forkserver: workers forked from a clean, warm server (never from a parent that may
    # hold threads), with the simulation code imported once there
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["stringsplice.kinksweep"])
    lifeline, keep = ctx.Pipe(duplex=False)
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init,
                               initargs=(lifeline,))
    try:
        yield pool
    except BaseException:
        _stop(pool)
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        keep.close()  # the workers are done (or stopped): nothing to keep alive
        lifeline.close()


def _check_address(address: str) -> None:
    """A usage error for a scheduler address dask cannot parse (before a Client is made: a
    half-made one hangs for 20 s at exit, closing itself)."""
    try:
        from distributed.comm.addressing import parse_address, parse_host_port
    except ModuleNotFoundError:
        raise click.UsageError("--scheduler needs Dask: pip install "
                               "'dask[distributed]' (the extra: pip install '.[dask]' in a "
                               "checkout)") from None

    try:
        scheme, location = parse_address(address)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except ValueError as e:
        raise click.BadParameter(f"{address!r} is not a scheduler address ({e}); write "
                                 "tcp://HOST:PORT", param_hint="'--scheduler'") from None


def _stop(pool: Any) -> None:
    """Cancel what has not started and end the running workers at once (an interrupt: their
    kinks are lost anyway, and shutdown would wait for them). ProcessPoolExecutor has no
    public way to end its workers, so its process table is used if it is there."""
    procs = dict(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs.values():
        with contextlib.suppress(Exception):
            proc.terminate()


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
        os.cpu_count() or 1)


class Progress:
    """One line per finished kink on stderr: how many are done, the kink, its numbers."""

    def __init__(self, total: int, resumed: int) -> None:
        self.total, self.done, self.start = total, resumed, time.perf_counter()
        if resumed:
            click.echo(f"sweep: resuming, {resumed} of {total} kinks already done", err=True)

    def __call__(self, result: Any) -> None:
        self.done += 1
        head = f"sweep: {self.done}/{self.total} kinks, {time.perf_counter() - self.start:.1f} s"
        if hasattr(result, "error"):
            click.echo(f"{head}; error: kink {result.kink!r} (index {result.index}): "
                       f"{result.error}", err=True)
        else:
            click.echo(f"{head}; kink {result.kink!r}: deviation at t = 0 "
                       f"{result.deviation_at_zero:.4g}, max {result.max_deviation:.4g}, "
                       f"free-end acceleration error {result.free_end_acceleration_error:.4g}"
                       f" (E = {result.E:.4g})", err=True)
        sys.stderr.flush()


def result_row(result: Any) -> dict[str, Any]:
    """A finished kink as the sidecar keeps it: index, kink, E and the simulated columns."""
    return {"index": result.index, "kink": result.kink, "E": result.E, **result.row()}


def run(tasks: list[Any], *, workers: int, scheduler: str | None, output: str | None,
        force: bool, header: dict[str, Any]) -> tuple[dict[int, dict[str, Any]], list[Any]]:
    """Run the tasks not finished already (with -o: those not in the sidecar); return every
    finished row by grid index, and the failures."""
    from stringsplice.io.partial import PartialBusy, PartialMismatch, PartialSweep
    from stringsplice.kinksweep import sweep_kinks

    with contextlib.ExitStack() as stack:
        partial = None
        if output is not None:
            try:
                partial = stack.enter_context(PartialSweep(output, header, force))
            except PartialMismatch as e:
                raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None
            except PartialBusy as e:
                raise click.ClickException(str(e)) from None
        rows: dict[int, dict[str, Any]] = dict(partial.rows) if partial else {}
        # the larger kinks first: their runs take longest (about twice the steps at 1.2
        # rad as at 0), so starting them early leaves no long task alone at the end
        todo = sorted((t for t in tasks if t.index not in rows), key=lambda t: -t.kink)
        report = Progress(len(tasks), len(tasks) - len(todo))
        pool = stack.enter_context(executor(min(workers, max(1, len(todo))), scheduler))
        failures = []
        results = sweep_kinks(todo, pool, in_flight=2 * max(1, workers))
        stack.callback(results.close)  # an interrupt cancels what has not started
        for result in results:
            report(result)
            if hasattr(result, "error"):
                failures.append(result)
                continue
            row = result_row(result)
            if partial is not None:
                partial.add(row)
            rows[result.index] = row
        return rows, failures


def table_rows(kinks: Any, rows: dict[int, dict[str, Any]]) -> list[dict[str, Any]]:
    """Every kink's row in grid order: the splice constants (solved here, cheap) and the
    simulated columns (NaN for a kink that failed)."""
    import math

    from stringsplice.kinksweep import SIMULATED_COLUMNS
    from stringsplice.splice import solve

    sp = solve(kinks)
    out = []
    for i, k in enumerate(kinks.tolist()):
        row = {"kink": k, **{n: float(getattr(sp, n)[i]) for n in SPLICE_COLUMNS[1:]}}
        done = rows.get(i, {})
        row.update({n: float(done.get(n, math.nan)) for n in SIMULATED_COLUMNS})
        out.append(row)
    return out


def columns() -> tuple[str, ...]:
    from stringsplice.kinksweep import SIMULATED_COLUMNS

    return SPLICE_COLUMNS + SIMULATED_COLUMNS


def emit(table: list[dict[str, Any]], header: dict[str, Any], how: str) -> None:
    """Print the rows: "json" (one object, the header's keys and "rows"), "csv" or a table."""
    from .output import dumps

    cols = columns()
    if how == "json":
        click.echo(dumps({**header, "rows": table}))
    elif how == "csv":
        click.echo(",".join(cols))
        for r in table:
            click.echo(",".join(repr(r[c]) for c in cols))
    else:
        width = max(22, *(len(c) for c in cols))
        click.echo("  ".join(f"{c:>{width}}" for c in cols))
        for r in table:
            click.echo("  ".join(f"{r[c]!r:>{width}}" for c in cols))


def write_file(output: str, table: list[dict[str, Any]], kinks: Any, attrs: dict[str, Any],
               force: bool) -> None:
    """The sweep file with the simulated columns, written whole (atomically); then the
    sidecar goes."""
    import numpy as np

    from stringsplice.io.partial import discard
    from stringsplice.io.sweep import SweepWriter
    from stringsplice.kinksweep import SIMULATED_COLUMNS
    from stringsplice.splice import solve

    with SweepWriter(output, len(table), attrs, force=force, extra=SIMULATED_COLUMNS) as w:
        w.write(0, solve(kinks))
        w.write_columns(0, {n: np.array([r[n] for r in table]) for n in SIMULATED_COLUMNS})
    discard(output)


def summary_line(header: dict[str, Any]) -> str:
    """One line: the grid, E's minimum, and where the true errors are least."""
    g, m = header["grid"], header["minimum"]
    parts = [f"{g['num']} kinks from {g['from']!r} to {g['to']!r}; E is least, "
             f"{m['E']:.6g}, at kink {m['kink']:.6g}"]
    parts += [f"{name} is least, {v['value']:.4g}, at grid kink {v['kink']:.6g}"
              for name, v in header["least"].items()]
    return "; ".join(parts)


def least(table: list[dict[str, Any]]) -> dict[str, Any]:
    """For each simulated error, the grid kink where it is least (and the value)."""
    import math

    out = {}
    for n in ("deviation_at_zero", "max_deviation", "free_end_acceleration_error"):
        ok = [r for r in table if math.isfinite(r[n])]
        if ok:
            best = min(ok, key=lambda r: r[n])
            out[n] = {"kink": best["kink"], "value": best[n]}
    return out


def options_of(o: dict[str, Any]) -> Any:
    """The SimulateOptions the command's options give (``extra``: options simulate_model
    gained that this command passes through by name)."""
    from stringsplice.kinksweep import SimulateOptions

    extra = tuple((k, float(o[k]) if k == "grading" else o[k]) for k in EXTRA_OPTIONS
                  if o.get(k) is not None)
    return SimulateOptions(n=o["n"], frames=o["frames"], rtol=float(o["sim_rtol"]),
                           atol=float(o["sim_atol"]), end_mass=o["end_mass"], extra=extra)


#: Options of simulate_model passed through by name when given (the integrator, the link
#: grading and the start model, where simulate_model has them); absent: its own defaults.
EXTRA_OPTIONS: tuple[str, ...] = ("integrator", "grading", "start")


def identity(o: dict[str, Any], options: Any) -> dict[str, Any]:
    """What makes two simulated sweeps the same sweep (the sidecar's header)."""
    return {"grid": {"from": float(o["kink_from"]), "to": float(o["kink_to"]),
                     "num": o["num"]},
            "scene": o["scene"], "mu": float(o["mu"]), "mu_tilde": float(o["mu_tilde"]),
            "length": float(o["length"]), "simulate": options.kwargs()}


def simulated_sweep(args: Any, sim: dict[str, Any], kinks: Any, header: dict[str, Any],
                    minimum_attrs: dict[str, Any]) -> None:
    """The body of ``sweep --simulate`` once the grid (``args``, cli.sweep.SweepArgs; the
    kinks) and E's minimum are known: ``header`` is the plain sweep's JSON header,
    ``minimum_attrs`` its file attributes for the minimum."""
    from stringsplice.kinksweep import KinkTask
    from stringsplice.params import StringParams

    o = {**sim, "kink_from": args.kink_from, "kink_to": args.kink_to, "num": args.num,
         "output": args.output, "force": args.force}
    options = options_of(o)
    params = StringParams(float(o["mu"]), float(o["mu_tilde"]), float(o["length"]))
    tasks = [KinkTask(i, k, params, o["scene"], options) for i, k in enumerate(kinks.tolist())]
    ident = identity(o, options)
    rows, failures = run(tasks, workers=o["workers"] or default_workers(),
                         scheduler=o["scheduler"], output=o["output"], force=o["force"],
                         header=ident)
    table = table_rows(kinks, rows)
    header = {**header, **{k: v for k, v in ident.items() if k != "grid"},
              "simulate": options.described(), "least": least(table),
              "failed": [f.kink for f in failures]}
    if failures and o["output"] is not None:
        from stringsplice.io.partial import sidecar_path

        raise click.ClickException(
            f"{len(failures)} of {len(tasks)} kinks failed (on stderr above); the "
            f"{len(rows)} finished are kept in {str(sidecar_path(o['output']))!r}: rerun "
            "the same command to retry the others")
    if o["output"] is not None:
        write_file(o["output"], table, kinks, file_attrs(o, options, minimum_attrs),
                   o["force"])
    how = "json" if args.as_json else "csv" if args.as_csv else "table"
    if o["output"] is None or how != "table":
        emit(table, header, how)
    else:  # as the plain sweep: a summary line
        click.echo(summary_line(header))
    if o["output"] is not None:
        click.echo(f"wrote {o['output']}", err=True)
    if failures:
        raise click.ClickException(f"{len(failures)} of {len(tasks)} kinks failed "
                                   "(on stderr above; their values are NaN)")


def file_attrs(o: dict[str, Any], options: Any, minimum_attrs: dict[str, Any]
               ) -> dict[str, Any]:
    """The sweep file's root attributes: the plain sweep's, the string, simulate's options."""
    from .output import command_line

    return {"command_line": command_line(), "precision": "double",
            "kink_from": o["kink_from"], "kink_to": o["kink_to"], "num": o["num"],
            **minimum_attrs, "scene": o["scene"], "mu": float(o["mu"]),
            "mu_tilde": float(o["mu_tilde"]), "length": float(o["length"]),
            **{f"simulate_{k}": v for k, v in options.described().items()}}


#: Options that mean something only with --simulate (name -> flag, for the message).
SIMULATE_ONLY = {"scene": "--scene", "mu": "--mu", "mu_tilde": "--mu-tilde",
                 "length": "--length", "n": "--n", "frames": "--frames",
                 "sim_rtol": "--sim-rtol", "sim_atol": "--sim-atol", "end_mass": "--end-mass",
                 "workers": "--workers", "scheduler": "--scheduler",
                 "integrator": "--integrator", "grading": "--grading", "start": "--start"}
CONFIG_KEYS = ("simulate", "scene", "mu", "mu_tilde", "length", "n", "frames", "sim_rtol",
               "sim_atol", "end_mass", "workers", *EXTRA_OPTIONS)


def simulate_options(f: Any) -> Any:
    """The options ``sweep`` gains for --simulate (the string's and simulate's, and where
    the kinks run)."""
    from .options import length_opt, mu_opt, mu_tilde_opt, scene_opt
    from .types import NUMBER, POSITIVE

    opts = [
        click.option("--simulate", is_flag=True, default=False,
                     help="Also simulate the chain at every kink and record the true error "
                          "(deviation at t = 0, over the window, free-end acceleration "
                          "error) beside E; see docs/kinks.md."),
        scene_opt, mu_opt, mu_tilde_opt, length_opt,
        click.option("--n", "n", type=click.IntRange(min=2), default=100, show_default=True,
                     help="With --simulate: links in each chain."),
        click.option("--frames", type=click.IntRange(min=3), default=101, show_default=True,
                     help="With --simulate: frames over each kink's window (odd, so that "
                          "t = 0 is one)."),
        click.option("--sim-rtol", type=POSITIVE, default=1e-8, show_default=True,
                     help="With --simulate: the integrator's relative tolerance."),
        click.option("--sim-atol", type=POSITIVE, default=1e-8, show_default=True,
                     help="With --simulate: the integrator's absolute tolerance."),
        click.option("--end-mass", type=click.Choice(["half", "full"]), default="half",
                     show_default=True, help="With --simulate: mass of the end nodes."),
        click.option("--integrator", type=click.Choice(["rattle", "dop853"]), default=None,
                     help="With --simulate: simulate's time stepper [default: simulate's]."),
        click.option("--grading", type=NUMBER, default=None,
                     help="With --simulate: simulate's link grading [default: simulate's]."),
        click.option("--start", type=click.Choice(["mass", "links"]), default=None,
                     help="With --simulate: simulate's start model [default: simulate's]."),
        click.option("--workers", type=click.IntRange(min=1), default=None,
                     show_default="one per core",
                     help="With --simulate: worker processes (1: in this process)."),
        click.option("--scheduler", metavar="ADDRESS", default=None,
                     help="With --simulate: run the kinks on this running Dask scheduler "
                          "(tcp://host:8786) instead; needs Dask (pip install "
                          "'.[dask]' in a checkout)."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def check_usage(ctx: click.Context, o: dict[str, Any], precision: str) -> None:
    """Refuse simulate's options without --simulate, and --simulate with what it cannot
    do; with --simulate, one BLAS thread per process (set before numpy loads)."""
    from .config import given

    if not o["simulate"]:
        stray = [flag for name, flag in SIMULATE_ONLY.items() if given(ctx, name)]
        if stray:
            raise click.UsageError(f"{stray[0]} applies to --simulate only.")
        return
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # the processes are the parallelism
    if precision != "double":
        raise click.UsageError("--simulate runs in double precision: leave out --precision.")
    if o["frames"] % 2 == 0:
        raise click.UsageError(f"--frames must be odd with --simulate (t = 0 is the middle "
                               f"frame), got {o['frames']}.")
    _check_extra(o)
    if o["workers"] is not None and o["scheduler"] is not None:
        raise click.UsageError("--workers and --scheduler are exclusive: the scheduler's "
                               "cluster decides how many workers run.")
    if o["scheduler"] is not None:
        _check_address(o["scheduler"])


def _check_extra(o: dict[str, Any]) -> None:
    """A usage error for an option this stringsplice's simulate_model does not have."""
    extra = [k for k in EXTRA_OPTIONS if o.get(k) is not None]
    if extra:
        import inspect

        from stringsplice.simulate import simulate_model

        known = inspect.signature(simulate_model).parameters
        missing = [SIMULATE_ONLY[k] for k in extra if k not in known]
        if missing:
            raise click.UsageError(f"{missing[0]}: this stringsplice's simulate has no such "
                                   "option.")
