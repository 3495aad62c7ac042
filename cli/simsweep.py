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
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import click

from stringsplice.measure_table import TABLE as MEASURE_TABLE

from .chainopts import ChainArgs
from .types import SweepArgs

#: Columns of the simulated sweep's table, CSV and JSON rows, in order.
SPLICE_COLUMNS = ("kink", "c", "d2", "phi_e", "E")


@dataclass(frozen=True)
class SimArgs:
    """sweep's --simulate options: the string and scene, the frames, where the kinks run,
    and the chain's options (``settings``)."""

    simulate: bool
    num: int
    scene: str
    mu: float
    mu_tilde: float
    length: float
    frames: int
    workers: int | None
    scheduler: str | None
    scheduler_timeout: float | None
    settings: ChainArgs

    @property
    def refine(self) -> int:
        return self.settings.refine or 1


@dataclass(frozen=True)
class Plan:
    """What --simulate runs at each kink, checked before any work (``plan``): the chain's
    options and --accuracy's setting (None without it)."""

    options: Any
    accuracy: Any = None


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
def executor(workers: int, scheduler: str | None,
             scheduler_timeout: float | None = None) -> Iterator[Any]:
    """None (in this process) for one worker, a process pool, or a Dask cluster's
    executor for ``scheduler`` (which must answer within ``scheduler_timeout`` s)."""
    if scheduler is not None:
        from .scheduler import DEFAULT_TIMEOUT
        from .scheduler import client as dask_client

        client = dask_client(scheduler, scheduler_timeout or DEFAULT_TIMEOUT)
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
    _start_forkserver()
    lifeline, keep = ctx.Pipe(duplex=False)
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init,
                               initargs=(lifeline,))
    try:
        _first_worker(pool)
        yield pool
    except BaseException:
        _stop(pool)
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        keep.close()  # the workers are done (or stopped): nothing to keep alive
        lifeline.close()


def _start_forkserver() -> None:
    """Start the forkserver with SIGINT ignored: an ignored signal stays ignored through
    fork and exec (a handled one does not), so neither the server (importing the
    simulation code, a second or more, before it ignores SIGINT itself) nor a worker it
    forks (until ``_worker_init`` runs) turns a Ctrl-C into a KeyboardInterrupt traceback
    of its own. Here SIGINT is also blocked meanwhile (milliseconds): a Ctrl-C then stays
    pending (Linux never discards a blocked signal) and is delivered to the restored
    handler once unblocked, interrupting the sweep as always."""
    from multiprocessing import forkserver

    if not hasattr(signal, "pthread_sigmask"):
        forkserver.ensure_running()
        return
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _first_worker(pool: Any) -> None:
    """Start a worker now, with SIGINT and SIGTERM deferred until it has started (the
    forkserver's import of the simulation code, a second or two). Interrupted while the
    parent waits for the server to fork it, the worker was not yet the pool's, so not
    stopped: it started after this process had exited and printed a FileNotFoundError
    traceback (the pool's queue gone). Once the server is warm, a worker starts in
    milliseconds."""
    from stringsplice.io.atomic import check_interrupted, deferred

    with deferred():
        pool.submit(int)  # a task that does nothing: the pool starts a worker for it
    check_interrupted()


#: The protocols a distributed scheduler listens on (distributed.comm's registry).
SCHEDULER_PROTOCOLS = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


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
        if scheme not in SCHEDULER_PROTOCOLS:
            raise ValueError(f"unknown protocol {scheme!r}; dask's are "
                             f"{', '.join(SCHEDULER_PROTOCOLS)}")
        if scheme != "inproc":
            parse_host_port(location)
    except ValueError as e:
        raise click.BadParameter(f"{address!r} is not a scheduler address ({e}); write "
                                 "tcp://HOST:PORT", param_hint="'--scheduler'") from None


def _stop(pool: Any) -> None:
    """Cancel what has not started and end the running workers at once (an interrupt: their
    kinks are lost anyway, and shutdown would wait for them). ProcessPoolExecutor has no
    public way to end its workers, so its process table is used if it is there."""
    procs = dict(getattr(pool, "_processes", None) or {})
    _quiet_broken_pool_thread()
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs.values():
        with contextlib.suppress(Exception):
            proc.terminate()


def _quiet_broken_pool_thread() -> None:
    """Ending the workers breaks the pool, and its manager thread then sets the error on
    every pending future; on CPython 3.11 one already cancelled raises InvalidStateError
    there, printed as a thread's traceback after "Aborted!" (seen once under load). That
    thread's InvalidStateError is ignored; every other thread error is printed as before."""
    import threading
    from concurrent.futures import InvalidStateError

    previous = threading.excepthook

    def hook(args: Any) -> None:
        if not issubclass(args.exc_type, InvalidStateError):
            previous(args)

    threading.excepthook = hook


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
        from stringsplice.errors import plain

        self.done += 1
        head = f"sweep: {self.done}/{self.total} kinks, {time.perf_counter() - self.start:.1f} s"
        if hasattr(result, "error"):
            click.echo(f"{head}; error: kink {plain(result.kink)} (index {result.index}): "
                       f"{result.error}", err=True)
        else:
            said = ", ".join(f"{m.progress or m.label} {getattr(result, m.name):.4g}"
                             for m in MEASURE_TABLE if m.headline)
            click.echo(f"{head}; kink {plain(result.kink)}: {said} (E = {result.E:.4g})",
                       err=True)
        sys.stderr.flush()


def result_row(result: Any) -> dict[str, Any]:
    """A finished kink as the sidecar keeps it: index, kink, E and the simulated columns."""
    return {"index": result.index, "kink": result.kink, "E": result.E, **result.row()}


def run(tasks: Sequence[Any], *, workers: int, scheduler: str | None, output: str | None,
        force: bool, header: dict[str, Any], scheduler_timeout: float | None = None
        ) -> tuple[dict[int, dict[str, Any]], list[Any]]:
    """Run the tasks not finished already (with -o: those not in the sidecar); return every
    finished row by grid index, and the failures."""
    from stringsplice.io.partial import PartialBusy, PartialMismatch, PartialSweep
    from stringsplice.kinksweep import checked_row, sweep_kinks

    with contextlib.ExitStack() as stack:
        partial = None
        if output is not None:
            try:
                partial = stack.enter_context(PartialSweep(
                    output, header, force, check=lambda row: checked_row(row, tasks)))
            except PartialMismatch as e:
                raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None
            except PartialBusy as e:
                raise click.ClickException(str(e)) from None
        rows: dict[int, dict[str, Any]] = dict(partial.rows) if partial else {}
        # the larger kinks first: their runs take longest (about twice the steps at 1.2
        # rad as at 0), so starting them early leaves no long task alone at the end; the
        # grid increases, so that is the tasks from the last, made as they are submitted
        todo = (tasks[i] for i in reversed(range(len(tasks))) if i not in rows)
        left = len(tasks) - sum(1 for i in rows if 0 <= i < len(tasks))
        report = Progress(len(tasks), len(tasks) - left)
        pool = stack.enter_context(executor(min(workers, max(1, left)), scheduler,
                                            scheduler_timeout))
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


def table_rows(kinks: Any, rows: dict[int, dict[str, Any]], refine: int = 1,
               accuracy: bool = False) -> list[dict[str, Any]]:
    """Every kink's row in grid order: the splice constants (solved here, cheap) and the
    simulated columns (NaN for a kink that failed), with --refine (--accuracy) their
    bars."""
    import math

    from stringsplice.kinksweep import SIMULATED_COLUMNS, refined_columns
    from stringsplice.splice import solve

    simulated = (*SIMULATED_COLUMNS, *refined_columns(refine, accuracy))

    sp = solve(kinks)
    out = []
    for i, k in enumerate(kinks.tolist()):
        row = {"kink": k, **{n: float(getattr(sp, n)[i]) for n in SPLICE_COLUMNS[1:]}}
        done = rows.get(i, {})
        row.update({n: float(done.get(n, math.nan)) for n in simulated})
        out.append(row)
    return out


def columns(refine: int = 1, accuracy: bool = False) -> tuple[str, ...]:
    from stringsplice.kinksweep import SIMULATED_COLUMNS, refined_columns

    return SPLICE_COLUMNS + SIMULATED_COLUMNS + refined_columns(refine, accuracy)


def best_kinks(tasks: Sequence[Any], table: list[dict[str, Any]], sim: SimArgs
               ) -> dict[str, Any]:
    """For each measure, its least kink located between the grid's points by running the
    chain at new kinks (``stringsplice.bestkink``), on the sweep's executor."""
    import dataclasses

    from stringsplice.bestkink import locate
    from stringsplice.kinksweep import KinkFailure, sweep_kinks
    from stringsplice.measure_table import JUDGED

    grid = [r["kink"] for r in table]
    rows: dict[float, Any] = {r["kink"]: r for r in table}
    count = [len(tasks)]
    workers = sim.workers or default_workers()

    with executor(workers, sim.scheduler, sim.scheduler_timeout) as pool:  # all rounds

        def evaluate(kinks: list[float]) -> dict[float, Any]:
            new = []
            for k in kinks:
                new.append(dataclasses.replace(tasks[0], index=count[0], kink=k))
                count[0] += 1
            out = {}
            for r in sweep_kinks(new, pool, in_flight=2 * max(1, workers)):
                if isinstance(r, KinkFailure):
                    raise click.ClickException(f"kink {r.kink!r}, run to locate the best "
                                               f"kink: {r.error}")
                out[r.kink] = {**r.row(), "kink": r.kink}
            return out

        found = {m: locate(grid, rows, m, evaluate) for m in JUDGED}
    return {m: b.as_dict() for m, b in found.items() if b is not None}


def emit(table: list[dict[str, Any]], header: dict[str, Any], how: str) -> None:
    """Print the rows: "json" (one object, the header's keys and "rows"), "csv" or a table."""
    from .output import dumps

    cols = columns(header.get("refine", 1), "accuracy" in header)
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

    refined = tuple(c for c in table[0] if c.endswith(("_uncertainty", "_converged", "_order",
                                                          "_richardson")) or
                    c.startswith("accuracy_")) if table else ()
    extra = (*SIMULATED_COLUMNS, *refined)
    with SweepWriter(output, len(table), attrs, force=force, extra=extra) as w:
        w.write(0, solve(kinks))
        w.write_columns(0, {n: np.array([r[n] for r in table]) for n in extra})
    discard(output)


def summary_line(header: dict[str, Any]) -> str:
    """One line: the grid, E's minimum, and where the true errors are least."""
    from stringsplice.errors import plain

    g, m = header["grid"], header["minimum"]
    parts = [f"{g['num']} kinks from {plain(g['from'])} to {plain(g['to'])}; E is least, "
             f"{m['E']:.6g}, at kink {m['kink']:.6g}"]
    parts += [f"{name} is least, {v['value']:.4g}, at grid kink {v['kink']:.6g}"
              for name, v in header["least"].items()]
    parts += [f"best {name}: {b['value']:.4g}"
              + (f" ± {b['uncertainty']:.2g}" if b["uncertainty"] == b["uncertainty"] else "")
              + f" at kink {b['kink']:.4g} (in [{b['interval'][0]:.4g}, "
              f"{b['interval'][1]:.4g}])" for name, b in header.get("best", {}).items()]
    return "; ".join(parts)


def least(table: list[dict[str, Any]]) -> dict[str, Any]:
    """For each headline measure (``measure_table.HEADLINE``), the grid kink where it is
    least (and the value)."""
    import math

    from stringsplice.measure_table import HEADLINE

    out = {}
    for n in HEADLINE:
        ok = [r for r in table if math.isfinite(r[n])]
        if ok:
            best = min(ok, key=lambda r: r[n])
            out[n] = {"kink": best["kink"], "value": best[n]}
    return out


def plan(ctx: click.Context, sim: SimArgs) -> Plan:
    """The chain's options (every value checked with its option named) and --accuracy's
    setting, and the string, checked before any kink runs."""
    from .chainopts import check_counts, check_scales
    from .refine import accuracy_setting, max_links, refine_levels

    c = sim.settings
    check_counts(ctx, refine_levels(ctx, c.n, c.refine, c.accuracy)[-1], sim.frames)
    acc = accuracy_setting(ctx, c.accuracy, c.accuracy_of, c.budget, max_links(sim.frames))
    check_scales(ctx, {"mu": float(sim.mu), "mu_tilde": float(sim.mu_tilde),
                       "length": float(sim.length)})
    return Plan(c.options(ctx, sim.frames), acc)


def identity(args: SweepArgs, sim: SimArgs, planned: Plan) -> dict[str, Any]:
    """What makes two simulated sweeps the same sweep (the sidecar's header)."""
    return {"grid": {"from": float(args.kink_from), "to": float(args.kink_to),
                     "num": args.num},
            "scene": sim.scene, "mu": float(sim.mu), "mu_tilde": float(sim.mu_tilde),
            "length": float(sim.length), "simulate": planned.options.described(),
            **({"refine": sim.settings.refine} if sim.settings.refine else {}),
            **({"accuracy": _accuracy_identity(planned.accuracy)} if planned.accuracy
               else {})}


def _accuracy_identity(acc: Any) -> dict[str, Any]:
    """--accuracy's settings, as the sidecar's header and the JSON record them (the budget
    is per kink)."""
    return {"tolerance": acc.tolerance, "of": list(acc.names), "n_max": acc.n_max,
            "budget": acc.budget}


def simulated_sweep(args: SweepArgs, sim: SimArgs, kinks: Any, header: dict[str, Any],
                    minimum_attrs: dict[str, Any], planned: Plan) -> None:
    """The body of ``sweep --simulate`` once the grid (``args``, a SweepArgs; the
    kinks), E's minimum and the plan (``plan``) are known: ``header`` is the plain sweep's
    JSON header, ``minimum_attrs`` its file attributes for the minimum."""
    from stringsplice.kinksweep import KinkTasks, preflight

    tasks = KinkTasks(kinks, string_of(sim), sim.scene, planned.options,
                      refine=sim.refine, accuracy=planned.accuracy)  # made as run
    preflight(tasks[-1])  # the largest kink, the costliest run: refused before any runs
    ident = identity(args, sim, planned)
    rows, failures = run(tasks, workers=sim.workers or default_workers(),
                         scheduler=sim.scheduler, output=args.output, force=args.force,
                         header=ident, scheduler_timeout=sim.scheduler_timeout)
    table = table_rows(kinks, rows, sim.refine, planned.accuracy is not None)
    header = {**header, **{k: v for k, v in ident.items() if k != "grid"},
              "simulate": planned.options.described(), "least": least(table),
              "failed": [f.kink for f in failures]}
    if not failures:
        header["best"] = best_kinks(tasks, table, sim)
    if failures and args.output is not None:
        from stringsplice.io.partial import sidecar_path

        raise click.ClickException(
            f"{len(failures)} of {len(tasks)} kinks failed (on stderr above); the "
            f"{len(rows)} finished are kept in {str(sidecar_path(args.output))!r}: rerun "
            "the same command to retry the others")
    if args.output is not None:
        best = {f"best_{m}_{k}": b[k] for m, b in header.get("best", {}).items()
                for k in ("kink", "value", "uncertainty")}
        write_file(args.output, table, kinks,
                   {**file_attrs(args, sim, planned, minimum_attrs), **best}, args.force)
    how = "json" if args.as_json else "csv" if args.as_csv else "table"
    if args.output is None or how != "table":
        emit(table, header, how)
    else:  # as the plain sweep: a summary line
        click.echo(summary_line(header))
    if args.output is not None:
        click.echo(f"wrote {args.output}", err=True)
    if failures:
        raise click.ClickException(f"{len(failures)} of {len(tasks)} kinks failed "
                                   "(on stderr above; their values are NaN)")


def string_of(sim: SimArgs) -> Any:
    """The string of ``sim`` (``stringsplice.params.StringParams``)."""
    from stringsplice.params import StringParams

    return StringParams(float(sim.mu), float(sim.mu_tilde), float(sim.length))


def file_attrs(args: SweepArgs, sim: SimArgs, planned: Plan, minimum_attrs: dict[str, Any]
               ) -> dict[str, Any]:
    """The sweep file's root attributes: the plain sweep's, the string, simulate's options."""
    from .output import command_line

    return {"command_line": command_line(), "precision": "double",
            "kink_from": args.kink_from, "kink_to": args.kink_to, "num": args.num,
            **minimum_attrs, "scene": sim.scene, "mu": float(sim.mu),
            "mu_tilde": float(sim.mu_tilde), "length": float(sim.length),
            **{f"simulate_{k}": v for k, v in planned.options.described().items()}}


#: The most kinks a simulated sweep runs (a chain run each: about 40 minutes on 2 cores at
#: the smallest chains, and each kink's row is kept until the file is written).
MAX_SIMULATED = 100_000
#: Options that mean something only with --simulate, besides the chain's (by name).
SIMULATE_ONLY = ("scene", "mu", "mu_tilde", "length", "frames", "workers", "scheduler",
                 "scheduler_timeout")


def simulate_options(f: Any) -> Any:
    """The options ``sweep`` gains for --simulate: the string's, the chain's (the same as
    simulate's, dop853's tolerances as --sim-rtol, --sim-atol: --rtol is E's minimum's),
    and where the kinks run."""
    from .options import chain_options, length_opt, mu_opt, mu_tilde_opt, scene_opt

    opts = [
        click.option("--simulate", is_flag=True, default=False,
                     help="Also simulate the chain at every kink and record the true error "
                          "(deviation at t = 0, over the window, free-end acceleration "
                          "error) beside E; see docs/kinks.md."),
        scene_opt, mu_opt, mu_tilde_opt, length_opt,
        chain_options("With --simulate: ", sweep=True, command="sweep"),
        click.option("--frames", type=click.IntRange(min=3), default=101, show_default=True,
                     help="With --simulate: frames over each kink's window (odd, so that "
                          "t = 0 is one)."),
        click.option("--workers", type=click.IntRange(min=1), default=None,
                     show_default="one per core",
                     help="With --simulate: worker processes (1: in this process)."),
        click.option("--scheduler", metavar="ADDRESS", default=None,
                     help="With --simulate: run the kinks on this running Dask scheduler "
                          "(tcp://host:8786) instead; needs Dask (pip install "
                          "'.[dask]' in a checkout)."),
        click.option("--scheduler-timeout", type=click.FloatRange(0, 3600, min_open=True),
                     default=None, metavar="SECONDS", show_default="10",
                     help="With --scheduler: how long, in wall-clock seconds (at most 3600), "
                          "the address may take to answer as a Dask scheduler before the "
                          "sweep gives up."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def check_usage(ctx: click.Context, sim: SimArgs, precision: str) -> None:
    """Refuse simulate's options without --simulate, and --simulate with what it cannot
    do; with --simulate, one BLAS thread per process (set before numpy loads)."""
    from .config import given, where

    if not sim.simulate:
        stray = [name for name in (*SIMULATE_ONLY, *sim.settings.params) if given(ctx, name)]
        if stray:
            raise click.UsageError(f"{where(ctx, stray[0])} applies to --simulate only.")
        return
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # the processes are the parallelism
    if precision != "double":
        raise click.UsageError("--simulate runs in double precision: leave out --precision.")
    if sim.frames % 2 == 0:
        raise click.UsageError(f"--frames must be odd with --simulate (t = 0 is the middle "
                               f"frame), got {sim.frames}.")
    if sim.num > MAX_SIMULATED:
        raise click.BadParameter(
            f"{sim.num} kinks with --simulate is more than {MAX_SIMULATED:.0e}: each is a "
            "chain run (the smallest about 0.05 s, a row kept in the sidecar and the "
            "file); sweep fewer, or a narrower --from/--to", param_hint=where(ctx, "num"))
    sim.settings.check(ctx)  # another integrator's settings refused, every bound
    if sim.workers is not None and sim.scheduler is not None:
        raise click.UsageError("--workers and --scheduler are exclusive: the scheduler's "
                               "cluster decides how many workers run.")
    if sim.scheduler is not None:
        _check_address(sim.scheduler)
    elif sim.scheduler_timeout is not None:
        raise click.UsageError("--scheduler-timeout applies to --scheduler only.")
