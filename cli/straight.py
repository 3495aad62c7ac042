"""``stringsplice solve --model straight``: Appendix B's exact straight-straight splice.

Two straight pieces, s_m = c^2 |t|^(1/2) / mu (eq. sm2), sigma = A s on both with
A = (c^2/4) |t|^(-3/2) (eq. slope2). The file has the layout of a pseudosolution's
(snapshots, splice trajectory, stress and curvature) with root attribute
``model = "straight"``; t = 0, where the motion is singular, is never among its instants.
"""

from __future__ import annotations

from typing import Any

import click

from .config import given, where
from .output import command_line, dumps, format_value, table

#: The values printed, in order (names and units from stringsplice.io.names).
VALUES = ("c2", "kink", "phi_b", "phi_e", "half_window", "mu", "length")


def build(ctx: click.Context, a: Any) -> Any:
    """The StraightSplice of the options (c^2 defaults to 1, phi_b to 0)."""
    import math

    from stringsplice.params import StringParams
    from stringsplice.straight import StraightSplice

    if not math.isfinite(float(a.kink)):
        raise click.BadParameter("the kink must be finite", param_hint=where(ctx, "kink"))
    c2 = 1.0 if a.c2 is None else float(a.c2)
    phi_b = 0.0 if a.phi_b is None else float(a.phi_b)
    params = StringParams(mu=a.mu, length=a.length)
    from stringsplice.errors import ParameterError

    try:
        return StraightSplice(c2=c2, phi_b=phi_b, kink=float(a.kink), params=params)
    except ParameterError as e:
        raise extreme(ctx, a, ("c2", "mu", "length"), str(e)) from None


def extreme(ctx: click.Context, a: Any, names: tuple[str, ...], why: str) -> click.UsageError:
    """The one-line usage error for values float64 cannot take, naming those given."""
    def shown(v: Any) -> str:
        if isinstance(v, tuple):  # --times
            return ",".join(format(x, "g") for x in v)
        return str(getattr(v, "text", v))

    named = [f"{where(ctx, n)} = {shown(getattr(a, n))}" for n in names if given(ctx, n)]
    return click.UsageError(f"{', '.join(named) or 'the defaults'}: too extreme: {why}")


def check_finite(ctx: click.Context, m: Any, a: Any, t: Any) -> None:
    """Refuse, before writing, instants whose fields float64 cannot hold: the largest
    values are at s = L and the smallest |t| (sigma ~ s |t|^(-3/2), a ~ |t|^(-3/2),
    v ~ |t|^(-1/2)), finite in the model but beyond float64 for tiny |t| or extreme c2."""
    import numpy as np

    tmin = float(np.min(np.abs(t)))
    with np.errstate(all="ignore"):
        f = m.evaluate(np.array([m.params.length]), np.array([tmin]),
                       tuple(n for n in a.fields if n != "splice"))
    bad = sorted(n for n, v in f.items() if not np.all(np.isfinite(v)))
    if bad:
        when = "times" if a.times is not None else "frames"
        raise extreme(ctx, a, (when, "c2", "mu", "length"),
                      f"{', '.join(bad)} at s = L, |t| = {tmin:.3g} would not fit "
                      "float64 (the motion is singular at t = 0)")


def emit_straight(ctx: click.Context, a: Any) -> None:
    """Write the file (with -o), then print the constants as a table or JSON."""
    m = build(ctx, a)
    values: dict[str, Any] = {
        "model": "straight", "c2": m.c2, "kink": m.kink, "phi_b": m.phi_b, "phi_e": m.phi_e,
        "half_window": m.half_window, "mu": m.params.mu, "length": m.params.length,
    }
    if a.output is not None:
        t = instants(ctx, m, a)
        check_finite(ctx, m, a, t)
        _write(m, a, t)
        values.update(output=a.output, points=a.points, fields=list(a.fields),
                      frames=int(t.size))
        if a.times is None and a.frames % 2 == 1:
            click.echo(f"note: t = 0 left out of the {a.frames} frames (the straight splice "
                       f"is singular there): {t.size} snapshots", err=True)
    click.echo(dumps(values) if a.as_json else table(*_rows(values)))
    if a.output is not None:
        click.echo(f"wrote {a.output}", err=True)


def _rows(values: dict[str, Any]) -> tuple[str, list[Any]]:
    from stringsplice.io.names import INFO

    rows = [(n, format_value(values[n]), *INFO[n][::-1]) for n in VALUES]
    return "model: straight (Appendix B), exact; singular at t = 0", rows


def _write(m: Any, a: Any, t: Any) -> None:
    import numpy as np

    from stringsplice.io import write_solve

    write_solve(a.output, m, t=t, s=np.linspace(0.0, m.params.length, a.points),
                names=tuple(f for f in a.fields if f != "splice"),
                splice_trajectory="splice" in a.fields,
                attrs={"command_line": command_line()}, force=a.force)


def instants(ctx: click.Context, model: Any, a: Any) -> Any:
    """The file's snapshot times: --times (fractions of T_half) or --frames over the window;
    a time the model refuses (t = 0 for the straight splice) is a usage error naming it."""
    from stringsplice.errors import DomainError

    if a.times is None:
        return model.snapshot_times(a.frames)
    try:
        return model.times_at(a.times)
    except DomainError as e:
        raise click.BadParameter(str(e), param_hint=where(ctx, "times")) from None
