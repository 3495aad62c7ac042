"""``stringsplice solve``: the splice constants of one kink, and optionally the scene's file."""

from __future__ import annotations

from typing import Any

import click

from .options import (
    DEFAULT_FIELDS,
    FieldList,
    Numeral,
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
    json_opt,
    kink_message,
    kink_opt,
    length_opt,
    mu_opt,
    mu_tilde_opt,
    output_opt,
    precision_opt,
    scene_opt,
    where,
)

#: What a --config file may set for solve.
CONFIG_KEYS = ("kink", "scene", "mu", "mu_tilde", "length", "frames", "points", "fields",
               "precision", "digits")
#: The string's parameters.
PARAMETERS = ("mu", "mu_tilde", "length")
#: Options that only shape the output file.
FILE_ONLY = ("scene", "frames", "points", "fields")
CONSTANTS = ("kink", "c", "d2", "phi_e", "phi_b", "E", "phase_shift", "accel_prefactor",
             "half_window")
#: Bounds of the grid. Each frame is one HDF5 chunk, and HDF5's bookkeeping grows with
#: their number (10^6 frames took 3.7 GB of memory and 90 s even at 2 points); a figure
#: draws 11 frames and a GIF a few hundred.
MAX_FRAMES = 100_000
#: One frame's fields are computed at once (10^6 points, every field: 0.4 GB); no figure
#: resolves more.
MAX_POINTS = 1_000_000
#: frames x points: 8 GB per field before compression; `plot` reads a file whole.
MAX_VALUES = 1_000_000_000


@click.command(short_help="Solve the splice for one kink; optionally write the scene.")
@kink_opt
@scene_opt
@mu_opt
@mu_tilde_opt
@length_opt
@click.option("--frames", type=click.IntRange(1, MAX_FRAMES), default=11, show_default=True,
              help="Snapshots evenly spaced over [-T, T] (with -o).")
@click.option("--points", type=click.IntRange(2, MAX_POINTS), default=401, show_default=True,
              help="Points along s in [0, L] (with -o; frames x points at most 10^9).")
@click.option("--fields", type=FieldList(), default=DEFAULT_FIELDS, show_default=True,
              help="What to compute and write (with -o), comma-separated: snapshots (x,y), "
                   "splice (trajectory), stress (sigma), curvature (kappa), angle (phi), "
                   "velocity (vx,vy), acceleration (ax,ay), or all.")
@precision_opt
@digits_opt
@json_opt
@output_opt
@force_opt
@config_opt
@click.pass_context
@handle_errors
def solve(ctx: click.Context, **kwargs: Any) -> None:
    """Solve the jump conditions for one kink (--kink): print c, d^2, phi_e, phi_b, E, the
    phase shift, the acceleration prefactor P and the half window T.

    With -o, also write the motion (the paper's pseudosolution plus the scene's velocity) to
    an HDF5 file: snapshots at --frames instants over [-T, T] on --points points in s, and
    the splice point's trajectory. Plot it with `stringsplice plot`.

    \b
    Examples:
      stringsplice solve --kink 0.44
      stringsplice solve --kink 4/9 --json
      stringsplice solve --kink 0 --scene pull -o pull.h5
      stringsplice solve --config configs/fig12-kinked.toml -o kinked.h5
      stringsplice solve --kink 1.5 --precision high --digits 50 --json
    """
    config = kwargs.pop("config")
    o, typed, configured = apply_config(ctx, kwargs, CONFIG_KEYS, config)
    if o["kink"] is None:
        raise click.UsageError("Missing option '--kink' (or a 'kink' key in --config).")
    if o["output"] is None:
        for name in FILE_ONLY:
            if name in typed:
                raise click.UsageError(f"'--{name}' shapes the output file: give -o too.")
    high = o["precision"] == "high"
    if "digits" in typed | configured and not high:
        raise click.UsageError(f"{where(ctx, 'digits', typed)} needs --precision high.")
    from stringsplice.errors import KinkOutOfRange

    if not high:  # high precision may take more digits than float64: the engine checks
        try:
            check_kink_range(o["kink"])
        except KinkOutOfRange as e:
            raise click.BadParameter(kink_message(e, o["kink"]),
                                     param_hint=where(ctx, "kink", typed)) from None
    if o["output"] is not None and o["frames"] * o["points"] > MAX_VALUES:
        raise click.UsageError(
            f"{where(ctx, 'frames', typed)} x {where(ctx, 'points', typed)} = "
            f"{o['frames'] * o['points']:.3g} values per field, more than 10^9 (8 GB per "
            "field before compression; plot reads a file whole): ask for fewer."
        )
    check_output(o["output"], o["force"])
    from stringsplice.errors import ParameterError
    from stringsplice.params import StringParams
    from stringsplice.splice import solve as solve_splice

    params = StringParams(o["mu"], o["mu_tilde"], o["length"])
    kink = o["kink"]
    exact: dict[str, str] | None = None
    if high:
        if isinstance(kink, Numeral):
            kink = kink.decimal(o["digits"])  # all the digits the user wrote, not float64's
        # the parameters as written too ("16/9", not its float64), for T and P
        exact = {n: o[n].text if isinstance(o[n], Numeral) else repr(float(o[n]))
                 for n in PARAMETERS}
    try:
        sp = solve_splice(kink, params, precision=o["precision"], digits=o["digits"],
                          exact_params=exact)
    except KinkOutOfRange as e:
        raise click.BadParameter(kink_message(e, o["kink"], high),
                                 param_hint=where(ctx, "kink", typed)) from None
    except ParameterError:  # the engine's check: T or P does not fit float64
        raise _too_extreme(ctx, o, typed, configured, "the window T or the acceleration "
                           "prefactor P is not a positive finite float64") from None
    if high and o["output"] is not None:  # the file holds float64
        import math

        flt = sp.as_float()
        for n, sym in (("half_window", "T"), ("accel_prefactor", "P")):
            v = float(getattr(flt, n))
            if not (math.isfinite(v) and v > 0):
                raise _too_extreme(ctx, o, typed, configured, (
                    f"{sym} = {format_value(getattr(sp, n), 6)} does not fit the file's "
                    "float64"))

    digits = o["digits"] if high else None
    values: dict[str, Any] = {n: getattr(sp, n) for n in CONSTANTS}
    if not high:
        values["kink"] = float(o["kink"])  # exactly the float64 it was given as
    values.update(mu=params.mu, mu_tilde=params.mu_tilde, length=params.length,
                  precision=o["precision"])
    if high:
        values["digits"] = o["digits"]

    if o["output"] is not None:
        import numpy as np

        try:
            # every field is finite or a genuine singularity (an inf from a division by
            # zero); an overflow or a nan means float64 cannot hold this scene
            with np.errstate(over="raise", invalid="raise"):
                _write(o, sp, digits)
        except FloatingPointError as e:
            raise _too_extreme(ctx, o, typed, configured, (
                f"the scene's positions or fields overflow float64 ({e})")) from None
        values.update(output=o["output"], scene=o["scene"], frames=o["frames"],
                      points=o["points"], fields=list(o["fields"]))  # what was written
    if o["as_json"]:
        click.echo(dumps(values, digits))
    else:
        click.echo(table(values, digits))
    if o["output"] is not None:
        click.echo(f"wrote {o['output']}", err=True)


def _too_extreme(ctx: click.Context, o: dict[str, Any], typed: set[str],
                 configured: set[str], why: str) -> click.UsageError:
    """The one-line error for parameters float64 cannot take, naming the options set."""
    chosen = [n for n in PARAMETERS if n in typed | configured]
    named = [f"{where(ctx, n, typed)} = {o[n].text if isinstance(o[n], Numeral) else o[n]}"
             for n in chosen or PARAMETERS]
    return click.UsageError(f"{', '.join(named)}: too extreme: {why}")


def _write(o: dict[str, Any], sp: Any, digits: int | None) -> None:
    import numpy as np

    from stringsplice.io import write_solve
    from stringsplice.pseudosolution import Pseudosolution

    ps = Pseudosolution(sp, o["scene"])
    names = tuple(f for f in o["fields"] if f != "splice")
    write_solve(
        o["output"], ps,
        t=ps.snapshot_times(o["frames"]),
        s=np.linspace(0.0, sp.params.length, o["points"]),
        names=names, splice_trajectory="splice" in o["fields"], splice=sp, digits=digits,
        attrs={"command_line": command_line()}, force=o["force"],
    )


def table(values: dict[str, Any], digits: int | None) -> str:
    """The readable table: name, value, units, meaning."""
    from stringsplice.io.names import CONSTANT_INFO, PARAMETER_INFO

    info = {**CONSTANT_INFO, **PARAMETER_INFO}
    rows = [(n, format_value(values[n], digits), *info[n][::-1]) for n in (*CONSTANTS,
            "mu", "mu_tilde", "length")]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    w2 = max(len(r[2]) for r in rows)
    head = f"precision: {values['precision']}"
    if digits is not None:
        head += f" ({digits} significant digits)"
    lines = [f"{n:<{w0}}  {v:<{w1}}  {u:<{w2}}  {m}" for n, v, u, m in rows]
    return "\n".join([head, *lines])
