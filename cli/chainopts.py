"""The chain's options (``options.chain_options``) checked and turned into the library's
``SimulateOptions``, the same way for ``simulate``, ``compare --chain`` and
``sweep --simulate``: an option of another integrator is refused naming the integrator it
belongs to, and counts, tolerances and scales beyond their bounds are refused before any
work (exit 2, the bound in the message)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import click

from .config import given, where
from .options import INTEGRATOR_SETTINGS, setting_flags

#: Bounds, checked before any work. A run costs O(N^2) (steps grow like N, each costs N):
#: N = 1600 takes about 1.5 s, start-up included, 10^4 about 15 s (RATTLE; DOP853 30 to
#: 50 times longer).
MAX_N = 10_000
#: The frames are recorded whole: 11 (t, s) arrays of frames x (N + 1) float64.
MAX_FRAMES = 100_000
MAX_VALUES = 10_000_000
#: DOP853's cost grows like tol^(-1/8) down to here; scipy raises rtol to 100 eps anyway.
TOLERANCE_BOUNDS = {"rtol": (100 * 2.220446049250313e-16, "100*eps"),
                    "atol": (1e-14, "1e-14")}
TOL_MAX = 0.1
#: The tolerances are absolute in the units of L and T: the string's scales stay near 1.
SCALE_MIN, SCALE_MAX = 1e-6, 1e6


#: The chain's parameters by name, as simulate and compare --chain take them (sweep renames
#: dop853's tolerances).
CHAIN_PARAMS = ("n", "integrator", "courant", "max_turn", "rtol", "atol", "grading", "start",
                "end_mass", "bending", "towed_end", "clamp_angle", "stretch")


def chain_values(ctx: click.Context, *extra: str) -> dict[str, Any]:
    """The chain's parameters (CHAIN_PARAMS, and ``extra``) as the command received them."""
    return {k: ctx.params[k] for k in CHAIN_PARAMS + extra}


def _param(name: str, sweep: bool) -> str:
    """The click parameter of integrator setting ``name``."""
    return setting_flags(sweep)[name].replace("-", "_")


def refuse_foreign(ctx: click.Context, integrator: str, sweep: bool = False) -> None:
    """A usage error for a setting of another integrator than ``integrator``."""
    for other, settings in INTEGRATOR_SETTINGS.items():
        if other == integrator:
            continue
        for name in settings:
            if given(ctx, _param(name, sweep)):
                raise click.UsageError(
                    f"{where(ctx, _param(name, sweep))} is a setting of the {other} "
                    f"integrator, not of {integrator}: add --integrator {other} or leave "
                    "it out.")


def check_counts(ctx: click.Context, n: int, frames: int | None,
                 frames_name: str | None = "frames") -> None:
    """Refuse, before any work, more links, frames or recorded values than the bounds."""
    if n > MAX_N:
        raise click.BadParameter(
            f"{n} links is more than 10^4: a run costs O(N^2) (N = 1600 takes about 1.5 s, "
            "10^4 about 15 s, dop853 30-50 times longer)", param_hint=where(ctx, "n"))
    if frames is None:
        return
    what = where(ctx, frames_name) if frames_name else "the data's frames"
    if frames > MAX_FRAMES:
        raise click.BadParameter(f"{frames} is more than 10^5 frames (each is recorded "
                                 "whole)", param_hint=what)
    if frames * (n + 1) > MAX_VALUES:
        raise click.UsageError(
            f"{what} x ({where(ctx, 'n')} + 1) = {frames * (n + 1):.3g} values per recorded "
            "field, more than 10^7 (11 such fields are kept in memory and written): ask for "
            "fewer frames or links")


def check_scales(ctx: click.Context, scales: Mapping[str, float]) -> None:
    """Refuse string scales (mu, mu_tilde, L) outside [1e-6, 1e6]."""
    for name, value in scales.items():
        if not SCALE_MIN <= value <= SCALE_MAX:
            raise click.BadParameter(
                f"{float(value):.3g} is outside [1e-6, 1e6]: the integrator's tolerances "
                "are absolute, in units where the string's scales are near 1",
                param_hint=where(ctx, name))


def check_settings(ctx: click.Context, values: Mapping[str, Any],
                   sweep: bool = False) -> dict[str, float]:
    """--integrator's own settings by name, another integrator's refused and the
    tolerances' bounds checked (pure Python: before numpy is imported)."""
    name = str(values["integrator"])
    refuse_foreign(ctx, name, sweep)
    settings = {k: float(values[_param(k, sweep)]) for k in INTEGRATOR_SETTINGS[name]}
    for k, v in settings.items():
        if k in TOLERANCE_BOUNDS and not TOLERANCE_BOUNDS[k][0] <= v <= TOL_MAX:
            raise click.BadParameter(
                f"{v:.3g} is outside [{TOLERANCE_BOUNDS[k][1]}, {TOL_MAX:g}] (below, the "
                "integrator's steps shrink without end)", param_hint=where(ctx, _param(k, sweep)))
    return settings


def integrator_of(ctx: click.Context, values: Mapping[str, Any], sweep: bool = False) -> Any:
    """The library's integrator object for --integrator and its settings, each setting
    checked with its option named."""
    settings = check_settings(ctx, values, sweep)
    from stringsplice.errors import ParameterError
    from stringsplice.integrators import integrator_named

    name = str(values["integrator"])
    for k, v in settings.items():
        try:
            integrator_named(name, **{k: v})
        except ParameterError as e:
            raise click.BadParameter(str(e), param_hint=where(ctx, _param(k, sweep))) from None
    return integrator_named(name, **settings)


def simulate_options(ctx: click.Context, values: Mapping[str, Any], frames: int,
                     sweep: bool = False, times: Any = None) -> Any:
    """``stringsplice.simulate.SimulateOptions`` from the chain's options (``values``: the
    command's parameters by name), every one checked with its option named."""
    check_settings(ctx, values, sweep)
    from stringsplice.chain import check_grading
    from stringsplice.errors import ParameterError
    from stringsplice.simulate import SimulateOptions

    integrator = integrator_of(ctx, values, sweep)
    try:
        grading = check_grading(float(values["grading"]))
    except ParameterError as e:
        raise click.BadParameter(str(e), param_hint=where(ctx, "grading")) from None
    elastic = elastic_values(ctx, values)
    try:
        return SimulateOptions(n=int(values["n"]), frames=frames, integrator=integrator,
                               grading=grading, start=values["start"],
                               end_mass=values["end_mass"], times=times, **elastic)
    except ParameterError as e:  # a chain too short for its grading: n and grading
        raise click.UsageError(str(e)) from None


def elastic_values(ctx: click.Context, values: Mapping[str, Any]) -> dict[str, Any]:
    """--bending, --towed-end, --clamp-angle, --stretch as ``SimulateOptions``' keywords,
    each checked with its option named (absent from ``values``: the defaults)."""
    from stringsplice.chain import check_stiffness, check_towed_end
    from stringsplice.errors import ParameterError

    out: dict[str, Any] = {"bending": 0.0, "towed_end": "hinge", "clamp_angle": None,
                           "stretch": None}
    checks = (("bending", lambda v: check_stiffness("bending", float(v))),
              ("stretch", lambda v: check_stiffness("stretch", None if v is None
                                                    else float(v), none_ok=True)))
    for name, check in checks:
        if name in values:
            try:
                out[name] = check(values[name])
            except ParameterError as e:
                raise click.BadParameter(str(e), param_hint=where(ctx, name)) from None
    out["towed_end"] = str(values.get("towed_end", "hinge"))
    angle = values.get("clamp_angle")
    try:
        out["clamp_angle"] = check_towed_end(out["towed_end"], None if angle is None
                                             else float(angle))
    except ParameterError as e:
        raise click.BadParameter(str(e), param_hint=where(ctx, "clamp_angle")) from None
    if out["stretch"] is not None and values.get("integrator") == "dop853":
        raise click.BadParameter("an extensible chain runs with --integrator rattle (velocity "
                                 "Verlet on the nodes), not dop853",
                                 param_hint=where(ctx, "stretch"))
    return out
