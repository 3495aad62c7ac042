"""``stringsplice simulate``: the real string, as a chain, towed like the pseudosolution."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import click

from stringsplice.options import SimulateOptions, runs_under

from .chainopts import ChainArgs, check_counts, check_scales
from .config import config_opt, given, where
from .errors import check_output, handle_errors
from .main import SHORT_HELP
from .options import (
    chain_options,
    collected,
    force_opt,
    json_opt,
    kink_opt,
    output_opt,
    scene_opt,
    string_opts,
    times_opt,
)
from .output import BENT_COMPRESSION, command_line, dumps, energy_line, table
from .refine import accuracy_setting, accuracy_values, max_links, refine_levels, run_levels
from .simulate_args import SimulateArgs
from .types import NAME, NUMBER, Numeral

if TYPE_CHECKING:  # the engine's types, for mypy only (the command line loads no numpy)
    from numpy.typing import NDArray

    from stringsplice.accuracy import Accuracy
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import Simulation

#: Times in the summary, shown also as t / T_half (the one convention for time).
SUMMARY_TIMES = ("t0", "t1", "free_end_acceleration_from", "min_tension_t",
                 "max_energy_jump_t0", "max_energy_jump_t1")


@click.command(short_help=SHORT_HELP["simulate"])
@click.option("--model", type=click.Choice(["pseudosolution", "straight"]),
              default="pseudosolution", show_default=True,
              help="The motion that tows the chain; only the pseudosolution is supported "
                   "(straight is refused, saying why).")
@kink_opt
@scene_opt
@string_opts
@chain_options(command="simulate")
@click.option("--t0", type=NUMBER, default=None,
              help="Start, in tau (the time unit; not t/T_half as --times), inside "
                   "(-T_half, T_half) [default: t = -0.846 T_half, when s_m = 0.8 L].")
@click.option("--t1", type=NUMBER, default=None,
              help="End, in tau (the time unit; not t/T_half as --times), t0 < t1 < "
                   "T_half [default: t = +0.846 T_half].")
@click.option("--frames", type=click.IntRange(min=2), default=101, show_default=True,
              help="Instants evenly spaced over [t0, t1] at which the chain and the "
                   "pseudosolution are recorded and compared.")
@times_opt
@click.option("--tow", type=NAME, default=None, metavar="PATH",
              help="What moves the towed end s = L: pseudosolution (the default with --kink) "
                   "or a path file, CSV t,x,y[,vx,vy,ax,ay] or those columns in HDF5/netCDF "
                   "(docs/towing.md); --t0, --t1 default to its span without --kink; none: "
                   "nothing holds it (a free chain, --t0 0 --t1 1 by default).")
@click.option("--pull", type=NAME, default=None, metavar="PATH",
              help="Instead of --tow: a force on the towed node, CSV t,fx,fy (or those "
                   "columns in HDF5/netCDF), linear between samples; the node is free and "
                   "moves with its own mass (docs/towing.md).")
@click.option("--shape", type=NAME, default=None, metavar="SHAPE",
              help="The start, at rest unless the file gives vx,vy: a file s,x,y[,vx,vy] (s "
                   "from the free end), or straight:THETA, hanging, hanging:K:A "
                   "[default: the pseudosolution at t0, with --kink].")
@click.option("--gravity", type=NUMBER, default=0.0, show_default=True,
              help="g, pulling every node along -y (potential energy joins the balance).")
@json_opt
@output_opt
@force_opt
@config_opt
@click.pass_context
@handle_errors
@collected(SimulateArgs)
def simulate(ctx: click.Context, a: SimulateArgs, settings: ChainArgs) -> None:
    """Integrate the string itself, as a chain of --n rigid links, and compare its motion
    with the pseudosolution of KINK.

    The towed end s = L moves exactly as in the pseudosolution (the bulk there, plus the
    scene's velocity); the chain starts from the pseudosolution's shape and velocity at t0,
    projected onto its links, and is free at s = 0. Prints how far the two motions end up
    apart, the least tension (compression is flagged) and both energy balances. With -o,
    writes both motions on the same (t, s) frames to HDF5 (see docs/simulation.md); plot it
    with `stringsplice plot`. Progress (simulated time) goes to stderr on a terminal.

    \b
    Examples:
      stringsplice simulate --kink 0
      stringsplice simulate --kink 4/9 --n 800 --grading 0.5 -o kinked-sim.h5
      stringsplice simulate --kink 4/9 --integrator dop853 --rtol 1e-10 --atol 1e-10
      stringsplice simulate --kink 0 --scene pull --t0 -0.5 --t1 0.5 --json
      stringsplice simulate --kink 0 --times -0.8,-0.4,0,0.4,0.8 -o five.h5
      stringsplice simulate --kink 0.3 --n 100 --refine 3 --json
      stringsplice simulate --kink 0 --accuracy 1e-4 --json
      stringsplice plot kinked-sim.h5 -o figures --animate
      stringsplice simulate --tow wand.csv --shape hanging --gravity 1 -o wand.h5
    """
    one_blas_thread()
    if a.kink is None and not a.towing:
        raise click.UsageError("Missing option '--kink' (or a 'kink' key in --config).")
    _refuse_combinations(ctx, a.model)
    refuse_ignored(ctx, a.kink is not None, a.path)
    settings.check(ctx)  # another integrator's settings refused, every bound (no numpy)
    levels = refine_levels(ctx, settings.n, settings.refine, settings.accuracy)
    check_counts(ctx, levels[-1], a.frames)
    acc = accuracy_setting(ctx, settings.accuracy, settings.accuracy_of, settings.budget,
                           max_links(a.frames if a.times is None else len(a.times)))
    check_scales(ctx, {"mu": a.mu, "mu_tilde": a.mu_tilde, "length": a.length})
    opts = settings.options(ctx, a.frames)
    check_output(a.output, a.force)
    if a.towing or a.kink is None:  # any path, shape or gravity (docs/towing.md)
        if acc is not None:
            raise click.UsageError("--accuracy refines the pseudosolution's true error: it "
                                   "needs --kink, not --tow, --shape or --gravity.")
        return _towed(ctx, a, opts, levels)
    ps, window, at = validate(ctx, a.kink, a.scene, a.string, a.t0, a.t1, a.times)
    sims, extra = _runs(ps, window, at, opts, levels, acc)
    emit(sims, ps, a.as_json, a.output, a.force, accuracy=extra)


def one_blas_thread() -> None:
    """One BLAS thread unless the user chose otherwise (numpy is not loaded yet when run as
    a command): DOP853's stage products on (13, 2N) arrays gain nothing from threads and
    ran 5x slower at N = 6400 with OpenBLAS threads competing for two busy cores."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def _runs(ps: Pseudosolution, window: tuple[float, float], at: NDArray[Any] | None,
          opts: SimulateOptions, levels: list[int], acc: Accuracy | None
          ) -> tuple[list[Simulation], dict[str, Any] | None]:
    """The chains of ``levels`` (--refine: the same settings at N, 2N, ...) or as
    --accuracy (``acc``) decides, and --accuracy's summary (None without it)."""
    from stringsplice.measures import of_simulation
    from stringsplice.simulate import simulate_model

    def run(links: int) -> Simulation:
        with progress(*window) as report, _numerics_refused():
            return simulate_model(ps, **{**opts.kwargs(), "times": at, "n": links},
                                  t0=window[0], t1=window[1], progress=report)

    sims, outcome = run_levels(levels, acc, run, lambda s: of_simulation(ps, s).values())
    return sims, None if outcome is None or acc is None else accuracy_values(outcome, acc, sims)


#: What a run does not use, and why, by the kind of run: given (typed or in a config) such
#: an option is refused, never accepted and silently ignored. Without --kink there is no
#: pseudosolution (to refine the true error against, or whose scene and mu_tilde these
#: are); a path file, not the model, tows the chain.
IGNORED: dict[str, dict[str, str]] = {
    "without --kink": {
        "refine": "refines the true error against a pseudosolution, and a run without "
                  "--kink has none (run --n N and --n 2N and compare them yourself)",
        "scene": "is the pseudosolution's scene, and a run without --kink has none",
        "mu_tilde": "is the pseudosolution's bulk constant, and a run without --kink has "
                    "none (the chain's string is --mu and --length)",
        "model": "chooses what tows the chain, and --tow does that",
    },
    "along a path": {"model": "chooses what tows the chain, and --tow does that"},
}


def refuse_ignored(ctx: click.Context, kink: bool, path: bool) -> None:
    """A usage error for an option the run would not use (IGNORED): the run has a
    pseudosolution (``kink``) or not, its towed end follows a ``path`` file or not."""
    ignored = {**(IGNORED["without --kink"] if not kink else {}),
               **(IGNORED["along a path"] if path else {})}
    for name, why in ignored.items():
        if given(ctx, name):
            raise click.UsageError(f"{where(ctx, name)} {why}: leave it out.")


def _towed(ctx: click.Context, a: SimulateArgs, opts: SimulateOptions,
           levels: list[int]) -> None:
    """``simulate --tow/--shape/--gravity`` (cli/tow.py), with this module's checks, the
    chain's settings ``opts`` and --refine's ``levels``."""
    from .tow import run_towed

    run_towed(ctx, a, opts, levels, validate=validate, emit=emit, numerics=_numerics_refused,
              progress=progress)


@contextmanager
def _numerics_refused() -> Iterator[None]:
    """A numerical warning or division by zero (parameters at the edge of float64) is a
    one-line error, not a traceback or a RuntimeWarning on stderr."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            yield
        except (RuntimeWarning, ArithmeticError) as e:
            raise click.ClickException(
                f"the simulation failed numerically ({str(e) or type(e).__name__}): "
                "parameters too extreme for float64") from None


def _refuse_combinations(ctx: click.Context, model: str) -> None:
    """Usage errors of simulate's own: Appendix B's model, --frames with --times."""
    if model == "straight":
        raise click.UsageError(
            "--model straight: simulate tows a chain by a pseudosolution's bulk at s = L; "
            "Appendix B's straight splice is not supported (its motion is singular at "
            "t = 0, velocity ~ |t|^(-1/2), which a run across the window crosses)")
    if given(ctx, "frames") and given(ctx, "times"):
        raise click.UsageError(f"give {where(ctx, 'frames')} or {where(ctx, 'times')}, "
                               "not both.")


def validate(ctx: click.Context, kink: Numeral, scene: str,
             params: tuple[float, float, float], t0: float | None, t1: float | None,
             times: tuple[float, ...] | None
             ) -> tuple[Pseudosolution, tuple[float, float], NDArray[Any] | None]:
    """The pseudosolution to compare with, the window [t0, t1] inside its (-T, T), and
    the recorded instants of --times (None: --frames), which t0 and t1 default to span."""
    import numpy as np

    from stringsplice.errors import DomainError, KinkOutOfRange
    from stringsplice.params import StringParams
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import check_time, check_window, default_window

    try:
        model = Pseudosolution.from_kink(float(kink), StringParams(*params), scene)
    except KinkOutOfRange as e:  # the engine's message as it is (solve's names the typed text)
        raise click.BadParameter(str(e), param_hint=where(ctx, "kink")) from None
    d0, d1 = default_window(model)
    at = None if times is None else model.half_window * np.asarray(times)
    if at is not None:
        d0, d1 = float(at[0]), float(at[-1])
    window = (d0 if t0 is None else float(t0), d1 if t1 is None else float(t1))
    for name, value in zip(("t0", "t1"), window, strict=True):
        try:
            check_time(model, name, value)
        except DomainError as e:
            raise click.BadParameter(str(e), param_hint=where(ctx, name)) from None
    try:
        check_window(model, *window)
    except DomainError as e:
        where_ = "--times spans one instant only: " if at is not None and at.size < 2 else ""
        raise click.UsageError(where_ + str(e)) from None
    if at is not None and (at[0] < window[0] or at[-1] > window[1]):
        raise click.BadParameter("every time must lie in [t0, t1]", param_hint=where(ctx, "times"))
    return model, window, at


def emit(sims: list[Simulation], model: Pseudosolution, as_json: bool, output: str | None,
         force: bool, scene: dict[str, Any] | None = None,
         accuracy: dict[str, Any] | None = None) -> None:
    """Write the file (with -o), print the summary (table or JSON), then the warnings:
    the finest run's, with --refine each measure's bar from all of ``sims``; ``scene`` (a
    towed run's tow, shape and gravity) joins the JSON and the attributes, and so does
    ``accuracy`` (--accuracy's outcome, its message also on stderr)."""
    from stringsplice.measures import of_simulation

    from .refine import file_attrs, measured

    sim = sims[-1]
    values = {**summary(sim, model), **(scene or {})}
    values.update(measured([of_simulation(model, s).values() for s in sims],
                           [s.n for s in sims]))
    values.update(accuracy or {})
    if output is not None:
        from stringsplice.io.simulate import write_simulation

        write_simulation(output, sim, model, attrs={**(scene or {}),
                                                    "command_line": command_line(),
                                                    **file_attrs(values)}, force=force)
        values["output"] = output
    click.echo(dumps(values) if as_json else table(*_table_rows(values)))
    if accuracy is not None:
        click.echo(("" if accuracy["accuracy_met"] else "warning: ")
                   + accuracy["accuracy_message"], err=True)
    for line in warning_lines(sims):
        click.echo(f"warning: {line}", err=True)
    if output is not None:
        click.echo(f"wrote {output}", err=True)


def summary(sim: Simulation, model: Pseudosolution) -> dict[str, Any]:
    """The numbers the command prints (and puts in --json): the run's summary, built once
    in the library (``stringsplice.simulate.run_summary``; the file's attributes too)."""
    from stringsplice.simulate import run_summary

    return run_summary(sim, model)


#: Above this E the pseudosolution's end piece is off by more than its own acceleration.
E_WARN = 1.0


def warning_lines(sims: list[Simulation]) -> list[str]:
    """One line per thing the user should not miss (printed to stderr), once per run: the
    finest of ``sims`` (--refine), the least tension of each."""
    sim = sims[-1]
    lines = []
    if sim.E > E_WARN:
        lines.append(f"E = {sim.E:.3g} > {E_WARN:g}: the pseudosolution's end piece is "
                     "wrong by more than its own acceleration at this kink, so it is no "
                     "approximation to compare the chain with")
    if any(s.compression for s in sims):
        lines.append(compression_line(sims))
    line = energy_line(sim.energy_balance, dop853=runs_under(sim.run.chain, "dop853"))
    if line:
        lines.append(line)
    return lines


def compression_line(sims: list[Simulation]) -> str:
    """The compression warning: where and when, at each N, and whose it is: at the free
    end's links (the chain's tip at the crack, which converges in neither size nor time:
    docs/simulation.md, "Compression") or elsewhere (the string's)."""
    from stringsplice.measures import compression_at_tip

    seen = "; ".join(f"{s.min_tension:.3g} at t = {s.run.min_tension_time:.4g}, "
                     f"s = {s.run.min_tension_s:.3g} (N = {s.n})" for s in sims)
    if all(s.run.chain.bending > 0 for s in sims):
        return BENT_COMPRESSION.format(seen)
    if all(compression_at_tip(s.run) for s in sims if s.compression):
        return (f"compression at the free end's links (min tension {seen}): the chain's tip "
                "after the crack, whose compression grows or shrinks with N and grading "
                "without converging; a property of the grid, not of the string "
                "(docs/simulation.md, \"Compression\")")
    return (f"compression away from the free end (min tension {seen}): the string model "
            "breaks down there")


def _table_rows(values: dict[str, Any]) -> tuple[str, list[tuple[str, str, str, str]]]:
    """simulate's table: a head line naming the scene and string, then SUMMARY's rows."""
    head = (f"chain simulation, scene {values['scene']}, mu = {values['mu']!r}, "
            f"mu_tilde = {values['mu_tilde']!r}, L = {values['length']!r}")
    from stringsplice.io.names import SUMMARY_INFO

    from .refine import with_uncertainty

    T = float(values["half_window"])
    rows = []
    for n, (meaning, units) in SUMMARY_INFO.items():
        if n not in values:  # another integrator's setting
            continue
        if n in SUMMARY_TIMES:
            meaning += f" (t / T_half = {float(values[n]) / T:.4g})"
        rows.append((n, with_uncertainty(values, n), units, meaning))
    return head, rows


#: What compiling the step costs, said before it starts: 4 s on the developers' machine,
#: 8.5 s on a 2-core one (``simulate --kink 0 --n 50`` with an empty NUMBA_CACHE_DIR:
#: 10.1 s, then 1.5 s).
COMPILE_SECONDS = "5-10 s"


def compile_notice(cached: bool) -> None:
    """Say on stderr, once, that the chain's step is being compiled (numba's cache had no
    entry for it): the first simulate on a machine is otherwise several seconds silent."""
    from stringsplice.rattle_step import cache_dir

    where = cache_dir() if cached else ""
    then = (f"cached in {where} for later runs" if where else
            "no cache directory can be written, so every run compiles it")
    if sys.stderr.isatty():
        sys.stderr.write("\r\033[K")  # off the progress line
    click.echo(f"note: compiling the chain's step once (numba), about {COMPILE_SECONDS}; "
               f"{then}", err=True)


@contextmanager
def progress(t0: float, t1: float) -> Iterator[Callable[[float], None] | None]:
    """A progress callback writing the simulated time to stderr, on a terminal only (and,
    on any stderr, a note if the chain's step is compiled first: :func:`compile_notice`)."""
    from stringsplice.rattle_step import on_compile

    on_compile(compile_notice)
    stream = sys.stderr
    if not stream.isatty():
        yield None
        return
    last = [0.0]
    start = time.perf_counter()

    def report(t: float) -> None:
        now = time.perf_counter()
        if now - last[0] < 0.1 and t < t1:
            return
        last[0] = now
        frac = (t - t0) / (t1 - t0)
        stream.write(f"\rsimulating: t = {t:+.5f} of [{t0:+.4f}, {t1:+.4f}]  "
                     f"{100 * frac:5.1f} %  {now - start:6.1f} s")
        stream.flush()

    try:
        yield report
    finally:
        stream.write("\r\033[K")
        stream.flush()
