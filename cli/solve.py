"""``stringsplice solve``: the splice constants of one kink, and optionally the scene's file.

validate (options, before any work) -> compute (the engine's solve) -> emit (the file, then
the table or JSON).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import click

from .config import config_opt, given, typed, where
from .errors import bad_kink, check_kink, check_output, handle_errors, needs
from .main import SHORT_HELP
from .options import (
    digits_opt,
    force_opt,
    json_opt,
    kink_opt,
    output_opt,
    precision_opt,
    scene_opt,
    string_opts,
    times_opt,
)
from .output import command_line, dumps, format_value, table
from .types import DEFAULT_FIELDS, NUMBER, POSITIVE, FieldList, Numeral, PrecisionArgs, written

if TYPE_CHECKING:
    from stringsplice.splice import Precision

#: The string's parameters.
PARAMETERS = ("mu", "mu_tilde", "length")
#: Options that only shape the output file.
FILE_ONLY = ("scene", "frames", "times", "points", "fields")
#: The models --model offers: the paper's pseudosolution, Appendix B's straight splice.
MODELS = ("pseudosolution", "straight")
#: Options of one model only, refused for the other.
PSEUDO_ONLY = ("scene", "mu_tilde", "precision", "digits")
STRAIGHT_ONLY = ("c2", "phi_b")
#: Bounds of the grid. Each frame is one HDF5 chunk, and HDF5's bookkeeping grows with
#: their number (10^6 frames took 3.7 GB of memory and 90 s even at 2 points); a figure
#: draws 11 frames and a GIF a few hundred.
MAX_FRAMES = 100_000
#: One frame's fields are computed at once (10^6 points, every field: 0.4 GB); no figure
#: resolves more.
MAX_POINTS = 1_000_000
#: frames x points: 8 GB per field before compression; `plot` reads a file whole.
MAX_VALUES = 1_000_000_000


@dataclass(frozen=True)
class SolveArgs(PrecisionArgs):
    """The command's options, checked (see :func:`validate`)."""

    kink: Numeral
    scene: str
    mu: Numeral
    mu_tilde: Numeral
    length: Numeral
    frames: int
    points: int
    fields: tuple[str, ...]
    precision: Precision
    digits: int
    as_json: bool
    output: str | None
    force: bool
    model: str = "pseudosolution"
    c2: float | None = None
    phi_b: float | None = None
    times: tuple[float, ...] | None = None


@click.command(short_help=SHORT_HELP["solve"])
@click.option("--model", type=click.Choice(MODELS), default="pseudosolution",
              show_default=True,
              help="pseudosolution: the paper's splice (eqs. fisheq, pulleq). straight: "
                   "Appendix B's exact splice of two straight pieces (--c2, --kink, --phi-b).")
@kink_opt
@click.option("--c2", type=POSITIVE, default=None,
              help="--model straight: the constant c^2 of s_m = c^2 |t|^(1/2) / mu "
                   "(eq. sm2) [default: 1].")
@click.option("--phi-b", type=NUMBER, default=None,
              help="--model straight: the bulk piece's angle, rad [default: 0]; the end "
                   "piece's is phi_b - kink for t > 0, phi_b + kink for t < 0.")
@scene_opt
@string_opts
@click.option("--frames", type=click.IntRange(1, MAX_FRAMES), default=11, show_default=True,
              help="Snapshots evenly spaced over [-T_half, T_half] (with -o); the straight "
                   "splice leaves out the singular t = 0.")
@times_opt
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
def solve(ctx: click.Context, model: str, kink: Numeral | None, c2: Numeral | None,
          phi_b: Numeral | None, scene: str, mu: Numeral, mu_tilde: Numeral,
          length: Numeral, frames: int, times: tuple[float, ...] | None, points: int,
          fields: tuple[str, ...], precision: Precision, digits: int, as_json: bool,
          output: str | None, force: bool) -> None:
    """Solve the jump conditions for one kink (--kink): print c, d^2, phi_e, phi_b, E, the
    phase shift, the acceleration prefactor P and the half window T_half.

    With -o, also write the motion (the paper's pseudosolution plus the scene's velocity) to
    an HDF5 file: snapshots at --frames instants over [-T_half, T_half] (or at --times) on
    --points points in s, and the splice point's trajectory. Plot it with
    `stringsplice plot`. --model straight writes Appendix B's straight splice instead
    (constants --c2, --kink, --phi-b; t = 0, where it is singular, is left out).

    \b
    Examples:
      stringsplice solve --kink 0.44
      stringsplice solve --kink 4/9 --json
      stringsplice solve --kink 0 --scene pull -o pull.h5
      stringsplice solve --config configs/fig12-kinked.toml -o kinked.h5
      stringsplice solve --kink 1.5 --precision high --digits 50 --json
      stringsplice solve --kink 4/9 --times -1,-0.5,0.2 -o three.h5
      stringsplice solve --model straight --c2 1 --kink 0.5 -o st.h5
    """
    if kink is None:
        raise click.UsageError("Missing option '--kink' (or a 'kink' key in --config).")
    args = SolveArgs(kink, scene, mu, mu_tilde, length, frames, points, fields, precision,
                     digits, as_json, output, force, model, c2, phi_b, times)
    validate(ctx, args)
    if model == "straight":
        from .straight import emit_straight

        emit_straight(ctx, args)
        return
    emit(ctx, args, compute(ctx, args))


def _check_model_options(ctx: click.Context, a: SolveArgs) -> None:
    """Each model's own options, refused for the other; --frames or --times, not both."""
    wrong, other = ((PSEUDO_ONLY, "the pseudosolution (the default --model)")
                    if a.model == "straight" else (STRAIGHT_ONLY, "--model straight"))
    for name in wrong:
        if given(ctx, name):
            raise click.UsageError(f"{where(ctx, name)} is an option of {other} only.")
    if given(ctx, "frames") and given(ctx, "times"):
        raise click.UsageError(f"give {where(ctx, 'frames')} or {where(ctx, 'times')}, "
                               "not both.")


def validate(ctx: click.Context, a: SolveArgs) -> None:
    """Refuse inconsistent options before any work (usage errors, exit 2)."""
    _check_model_options(ctx, a)
    if a.model == "straight":
        if a.output is None:
            for name in ("frames", "times", "points", "fields"):
                if typed(ctx, name):
                    raise click.UsageError(f"'--{name}' shapes the output file: give -o too.")
        check_output(a.output, a.force)
        return
    if a.output is None:
        for name in FILE_ONLY:
            if typed(ctx, name):
                raise click.UsageError(f"'--{name}' shapes the output file: give -o too.")
    needs(ctx, "digits", a.high, "needs --precision high.")
    if not a.high:  # high precision may take more digits than float64: the engine checks
        check_kink(ctx, "kink", a.kink)
    if a.output is not None and a.frames * a.points > MAX_VALUES:
        raise click.UsageError(
            f"{where(ctx, 'frames')} x {where(ctx, 'points')} = "
            f"{a.frames * a.points:.3g} values per field, more than 10^9 (8 GB per "
            "field before compression; plot reads a file whole): ask for fewer."
        )
    check_output(a.output, a.force)


def compute(ctx: click.Context, a: SolveArgs) -> Any:
    """The engine's Splice for the kink (float64, or mpmath at --digits)."""
    from stringsplice.errors import KinkOutOfRange, ParameterError
    from stringsplice.params import StringParams
    from stringsplice.splice import solve as solve_splice

    params = StringParams(a.mu, a.mu_tilde, a.length)
    kink: Any = a.kink
    exact: dict[str, str] | None = None
    if a.high:
        # the text as written ("4/9"), which the engine reads at its working precision:
        # all the digits the user wrote, not float64's (a decimal expansion of it at
        # --digits 990 was longer than numerals.MAX_LENGTH and refused as no number)
        kink = written(a.kink)
        # the parameters as written too ("16/9", not its float64), for T and P
        exact = {n: written(getattr(a, n)) for n in PARAMETERS}
    try:
        sp = solve_splice(kink, params, precision=a.precision, digits=a.digits,
                          exact_params=exact)
    except KinkOutOfRange as e:
        raise bad_kink(ctx, "kink", e, a.kink, a.high) from None
    except ParameterError:  # the engine's check: T or P does not fit float64
        raise too_extreme(ctx, a, "the half window T_half or the acceleration prefactor P is not a "
                          "positive finite float64") from None
    if a.high and a.output is not None:  # the file holds float64
        _check_fits_float64(ctx, a, sp)
    return sp


def _check_fits_float64(ctx: click.Context, a: SolveArgs, sp: Any) -> None:
    import math

    flt = sp.as_float()
    for n, sym in (("half_window", "T_half"), ("accel_prefactor", "P")):
        v = float(getattr(flt, n))
        if not (math.isfinite(v) and v > 0):
            raise too_extreme(ctx, a, f"{sym} = {format_value(getattr(sp, n), 6)} does not "
                              "fit the file's float64")


def too_extreme(ctx: click.Context, a: SolveArgs, why: str) -> click.UsageError:
    """The one-line error for parameters float64 cannot take, naming the options set."""
    chosen = [n for n in PARAMETERS if given(ctx, n)]
    named = [f"{where(ctx, n)} = {getattr(a, n).text}" for n in chosen]
    if not chosen:  # none given: the kink (with the defaults) is what was asked for
        named = [f"{where(ctx, 'kink')} = {getattr(a.kink, 'text', a.kink)} with the default "
                 "mu, mu_tilde and length"]
    return click.UsageError(f"{', '.join(named)}: too extreme: {why}")


def emit(ctx: click.Context, a: SolveArgs, sp: Any) -> None:
    """Write the file (with -o), then print the values as a table or JSON."""
    from stringsplice.splice import SPLICE_VALUES

    values: dict[str, Any] = {n: getattr(sp, n) for n in SPLICE_VALUES}
    if not a.high:
        values["kink"] = float(a.kink)  # exactly the float64 it was given as
    values.update(mu=sp.params.mu, mu_tilde=sp.params.mu_tilde, length=sp.params.length,
                  precision=a.precision)
    if a.high:
        values["digits"] = a.digits
    if a.output is not None:
        write(ctx, a, sp, a.output)
        values.update(output=a.output, scene=a.scene, points=a.points,
                      fields=list(a.fields))  # what was written
        values.update({"times": list(a.times)} if a.times else {"frames": a.frames})
    digits = a.shown_digits
    click.echo(dumps(values, digits) if a.as_json else table(*_table_rows(values, digits)))
    if a.output is not None:
        click.echo(f"wrote {a.output}", err=True)


def _table_rows(values: dict[str, Any], digits: int | None) -> tuple[str, list[Any]]:
    """solve's table: a head line and (name, value, units, meaning) per constant."""
    from stringsplice.io.names import CONSTANT_INFO, PARAMETER_INFO
    from stringsplice.splice import SPLICE_VALUES

    info = {**CONSTANT_INFO, **PARAMETER_INFO}
    rows = [(n, format_value(values[n], digits), *info[n][::-1])
            for n in (*SPLICE_VALUES, *PARAMETERS)]
    head = f"precision: {values['precision']}"
    if digits is not None:
        head += f" ({digits} significant digits)"
    return head, rows


def write(ctx: click.Context, a: SolveArgs, sp: Any, path: str) -> None:
    """Write the scene's motion (a.fields; "splice": the trajectory) to ``path``."""
    import numpy as np

    from stringsplice.io import write_solve
    from stringsplice.pseudosolution import Pseudosolution

    try:
        # every field is finite or a genuine singularity (an inf from a division by zero);
        # an overflow or a nan means float64 cannot hold this scene
        with np.errstate(over="raise", invalid="raise"):
            from .straight import instants

            ps = Pseudosolution(sp, a.scene)
            write_solve(
                path, ps, t=instants(ctx, ps, a),
                s=np.linspace(0.0, sp.params.length, a.points),
                names=tuple(f for f in a.fields if f != "splice"),
                splice_trajectory="splice" in a.fields, splice=sp, digits=a.shown_digits,
                attrs={"command_line": command_line()}, force=a.force,
            )
    except FloatingPointError as e:
        raise too_extreme(ctx, a, (
            f"the scene's positions or fields overflow float64 ({e})")) from None

