"""``simulate --tow PATH --shape SHAPE --gravity G``: the chain towed along any path.

``simulate`` hands over to ``run_towed`` when a path, a shape or gravity is given; its own
checks (bounds, the output path) have run. With --kink the run is compared with that
pseudosolution as ``simulate`` does (the same table, JSON and file); without, the chain's
own numbers are printed and ``-o`` writes a ``kind = "tow"`` file (stringsplice.io.tow).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from stringsplice.options import SimulateOptions

from .config import config_relative, given, where
from .output import BENT_COMPRESSION, command_line, dumps, energy_line, format_value, table
from .simulate_args import PSEUDO, SimulateArgs

SHAPE_HELP = "a file s,x,y[,vx,vy] or straight:THETA, hanging, hanging:K:A"
#: --tow none: nothing holds the towed end (module stringsplice.loads).
FREE = "none"


def _bad(ctx: click.Context, name: str, e: Exception) -> click.BadParameter:
    return click.BadParameter(str(e), param_hint=where(ctx, name))


def _tow(ctx: click.Context, text: str, ps: Any) -> Any:
    """The towed end's motion: the pseudosolution's, or a path file's (refused in one line)."""
    from stringsplice.errors import DataError

    if text == PSEUDO:
        from stringsplice.simulate import PseudosolutionTow

        return PseudosolutionTow(ps)
    if text == FREE:
        from stringsplice.loads import FreeEnd

        return FreeEnd()
    from stringsplice.io.paths import read_tow

    try:
        return read_tow(text)
    except (DataError, FileNotFoundError) as e:
        raise _bad(ctx, "tow", e) from None


def _shape(ctx: click.Context, text: str | None, length: float) -> Any:
    """None (the pseudosolution's start), a built-in shape (``straight:THETA``, ``hanging``,
    ``hanging:K:A``: always the built-in, even where a file of that name exists; ``./hanging``
    names the file), or a shape file's."""
    if text is None:
        return None
    from stringsplice.errors import DataError, ParameterError
    from stringsplice.shapes import BUILTINS, builtin_shape, is_builtin

    try:
        if is_builtin(text):
            return builtin_shape(text)
        if not (Path(text).exists() or Path(text).is_symlink()):
            raise DataError(f"shape {text!r} is not a file or one of {', '.join(BUILTINS)}")
        from stringsplice.io.paths import read_shape

        shape = read_shape(text)
        shape.check_length(length)
        return shape
    except (DataError, ParameterError, FileNotFoundError) as e:
        raise _bad(ctx, "shape", e) from None


def free_scene(ctx: click.Context, a: SimulateArgs) -> str | None:
    """--tow none or --pull (a free towed end), checked, or None: refused with --kink (a
    free end has no pseudosolution's towed end to follow) and --pull with a --tow path."""
    if a.pull is None and a.tow != FREE:
        return None
    if a.pull is not None and a.tow is not None:
        raise click.UsageError(f"{where(ctx, 'pull')} pulls the towed end instead of "
                               f"{where(ctx, 'tow')}: give one of them")
    if a.kink is not None:
        raise click.UsageError(f"a free or pulled towed end ({where(ctx, 'tow')} none, "
                               f"{where(ctx, 'pull')}) follows no pseudosolution: leave "
                               "out --kink")
    return FREE if a.pull is None else a.pull


def _pull(ctx: click.Context, path: str) -> Any:
    """The pulled end of a force file t,fx,fy (refused in one line)."""
    from stringsplice.errors import DataError, ParameterError
    from stringsplice.io.paths import read_columns
    from stringsplice.loads import FreeEnd
    from stringsplice.tow import MAX_SAMPLES

    try:
        c = read_columns(path, ("t", "fx", "fy"), (), max_rows=MAX_SAMPLES)
        return FreeEnd(c["t"], c["fx"], c["fy"], source=f"pull {path}")
    except (DataError, ParameterError, FileNotFoundError) as e:
        raise _bad(ctx, "pull", e) from None


def with_tip(shape: Any, tip_mass: float, mass: float) -> Any:
    """A hanging mode is the chain's with its tip mass (``shapes.tip_mode``; ``mass``: mu
    L); any other shape as it is."""
    from dataclasses import replace

    from stringsplice.shapes import HangingMode

    if isinstance(shape, HangingMode) and tip_mass > 0:
        return replace(shape, tip=tip_mass / mass)
    return shape


def _window(ctx: click.Context, text: str, a: SimulateArgs, validate: Callable[..., Any]
            ) -> tuple[Any, Any, tuple[float, float], Any]:
    """(pseudosolution or None, the tow, (t0, t1), recorded instants or None)."""
    from stringsplice.errors import DomainError
    from stringsplice.loads import FreeEnd
    from stringsplice.tow import PathTow

    if a.kink is not None:
        ps, window, at = validate(ctx, a.kink, a.scene, a.string, a.t0, a.t1, a.times)
        tow = _tow(ctx, text, ps)
    else:
        if given(ctx, "times"):
            raise click.UsageError(f"{where(ctx, 'times')} are instants as t / T_half, which "
                                   "needs --kink; give --frames (with --t0, --t1) instead")
        tow = _pull(ctx, text) if a.pull is not None else _tow(ctx, text, None)
        t0, t1 = tow.window
        ps, at = None, None
        window = (t0 if a.t0 is None else float(a.t0), t1 if a.t1 is None else float(a.t1))
        if not (math.isfinite(window[0]) and math.isfinite(window[1])
                and window[0] < window[1]):
            raise click.UsageError(f"need t0 < t1, got t0 = {window[0]!r}, t1 = {window[1]!r}")
    if isinstance(tow, (PathTow, FreeEnd)):
        try:
            tow.check_window(*window)
        except DomainError as e:
            raise _bad(ctx, "tow", e) from None
    return ps, tow, window, at


def _relative(ctx: click.Context, a: SimulateArgs) -> SimulateArgs:
    """``a`` with --tow's and --shape's files relative to a scene's config that names them
    (``config.config_relative``), and --pull's; a new object, the parsed values left as
    they were."""
    from stringsplice.shapes import is_builtin

    def moved(name: str, text: str | None) -> str | None:
        if text is None or text in (PSEUDO, FREE) or (name == "shape" and is_builtin(text)):
            return text
        return config_relative(ctx, name, text)

    return dataclasses.replace(a, tow=moved("tow", a.tow), shape=moved("shape", a.shape),
                               pull=moved("pull", a.pull))


def run_towed(ctx: click.Context, a: SimulateArgs, opts: SimulateOptions, levels: list[int],
              *, validate: Callable[..., Any], emit: Callable[..., Any],
              numerics: Callable[[], Any], progress: Callable[..., Any]) -> None:
    """The run ``simulate`` asked for (``a``; the chain's settings ``opts``; --refine's
    ``levels`` of links, with --kink), with ``simulate``'s own ``validate`` (the
    pseudosolution and window), ``emit`` (its outputs), ``numerics`` (numerical warnings as
    one line) and ``progress``."""
    a = _relative(ctx, a)
    text = free_scene(ctx, a) or a.tow or PSEUDO
    if a.kink is None and text == PSEUDO:
        raise click.UsageError("--tow pseudosolution needs --kink: give --kink, or a path "
                               "file to --tow")
    if a.kink is None and a.shape is None:
        raise click.UsageError(f"without --kink, give {where(ctx, 'shape')} to start from "
                               f"({SHAPE_HELP})")
    g = float(a.gravity)
    if not (math.isfinite(g) and g >= 0):
        raise click.BadParameter(f"{g!r} is not a finite number >= 0 (g pulls along -y)",
                                 param_hint=where(ctx, "gravity"))
    ps, tow, window, at = _window(ctx, text, a, validate)
    shape = with_tip(_shape(ctx, a.shape, float(a.length)), opts.tip_mass,
                     float(a.mu) * float(a.length))
    sims = [_run(ctx, a, opts, links, (tow, shape, ps), window, at, (numerics, progress))
            for links in reversed(levels)][::-1]  # the finest first: its work is checked
    if ps is not None:  # before any other level runs
        scene = {"tow": text, "shape": a.shape or "the pseudosolution at t0", "gravity": g}
        emit(sims, ps, a.as_json, a.output, a.force, scene)
    else:
        _emit(sims[-1], a.as_json, a.output, a.force, free=free_scene(ctx, a) is not None)


def _run(ctx: click.Context, a: SimulateArgs, opts: SimulateOptions, links: int,
         scene: tuple[Any, Any, Any], window: tuple[float, float], at: Any,
         hooks: tuple[Callable[..., Any], Callable[..., Any]]) -> Any:
    from stringsplice.chain import Chain
    from stringsplice.errors import DataError, ParameterError
    from stringsplice.model import evenly_spaced
    from stringsplice.tow import simulate_towed

    tow, shape, ps = scene
    chain = Chain(links, float(a.mu), float(a.length), opts.end_mass, opts.grading,
                  float(a.gravity), **opts.elastic(), **opts.loads())
    times = evenly_spaced(*window, opts.frames) if at is None else at
    tow_name = f"pull {a.pull}" if a.pull is not None else (a.tow or PSEUDO)
    names = (tow_name, a.shape or "the pseudosolution at t0")
    numerics, progress = hooks
    with progress(*window) as report, numerics():
        try:
            return simulate_towed(
                chain, tow, shape, window[0], window[1], times, model=ps, start=opts.start,
                names=names, progress=report, integrator=opts.integrator)
        except (DataError, ParameterError) as e:
            if shape is None or "shape" not in str(e):
                raise
            raise _bad(ctx, "shape", e) from None


def _emit(towed: Any, as_json: bool, output: str | None, force: bool, *, free: bool) -> None:
    """Write the tow file (with -o), print the summary (table or JSON), then warnings
    (``free``: a free or pulled towed end, which DOP853 does not run)."""
    from stringsplice.io.names import TOW_SUMMARY_INFO
    from stringsplice.options import runs_under

    values = towed.summary()
    if output is not None:
        from stringsplice.io.tow import write_towed

        write_towed(output, towed, attrs={"command_line": command_line()}, force=force)
        values["output"] = output
    if as_json:
        click.echo(dumps(values))
    else:
        head = (f"chain towed along {values['tow']}, from {values['shape']}, "
                f"g = {values['gravity']!r}, mu = {values['mu']!r}, L = {values['length']!r}")
        rows = [(k, format_value(values[k]), u, m) for k, (m, u) in TOW_SUMMARY_INFO.items()
                if k in values]
        click.echo(table(head, rows))
    if towed.compression and towed.run.chain.bending > 0:
        r = towed.run
        click.echo("warning: " + BENT_COMPRESSION.format(
            f"{r.min_tension:.3g} at t = {r.min_tension_time:.4g}, s = {r.min_tension_s:.4g}"),
            err=True)
    elif towed.compression:
        r = towed.run
        click.echo(f"warning: compression (min tension {r.min_tension:.3g} at "
                   f"t = {r.min_tension_time:.4g}, s = {r.min_tension_s:.4g}): the string "
                   "model breaks down there", err=True)
    line = energy_line(towed.energy_balance,
                       dop853=not free and runs_under(towed.run.chain, "dop853"))
    if line:
        click.echo(f"warning: {line}", err=True)
    if output is not None:
        click.echo(f"wrote {output}", err=True)
