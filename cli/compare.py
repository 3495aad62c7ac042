"""``stringsplice compare``: anyone's simulation of the string against the pseudosolution."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import click

from stringsplice.measure_table import TABLE as MEASURE_TABLE

from .chainopts import ChainArgs, check_counts, check_scales
from .config import config_opt, given, where
from .errors import check_output, handle_errors
from .fitopts import FitArgs, fit_options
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
)
from .output import command_line, dumps, format_value
from .refine import accuracy_setting, max_links, refine_levels, with_uncertainty

if TYPE_CHECKING:  # the engine's types, for mypy only (the command line loads no numpy)
    from stringsplice.accuracy import Accuracy
    from stringsplice.compare import ChainComparison, Comparison, Motion
    from stringsplice.fit import Fit, Points
    from stringsplice.options import SimulateOptions
    from stringsplice.pseudosolution import Pseudosolution
    from stringsplice.simulate import Simulation

#: What the summary reports, in order, with units (the names simulate uses where they
#: match; the measures' rows from their declarations, ``stringsplice.measure_table``).
SUMMARY: tuple[tuple[str, str, str], ...] = (
    ("kink", "rad", "jump in tangent angle at the splice"),
    ("E", "1", "the pseudosolution's relative error (eq. properr)"),
    ("frames", "1", "frames in the data"),
    ("points", "1", "arc lengths s in the data"),
    ("t0", "tau", "first frame"),
    ("t1", "tau", "last frame"),
    *((m.name, m.unit, m.data) for m in MEASURE_TABLE if m.data),
    ("max_free_end_distance", "L", "max over frames of |X(0) - X_pseudo(0)| (needs s = 0)"),
    ("max_free_end_acceleration_error", "1",
     "max |a - a_pseudo| / |a_pseudo| at s = 0, second differences in t (the crack's)"),
    ("acceleration_frames", "1", "frames where that was compared"),
    ("max_tension_error", "1", "max |sigma - sigma_pseudo| / max sigma_pseudo (needs sigma)"),
    ("max_length_error", "1", "max |polygon length - arc span| / L (inextensibility)"),
)
CHAIN_SUMMARY: tuple[tuple[str, str, str], ...] = (
    ("n", "1", "links in our chain (--chain)"),
    *((f"chain_{m.name}", m.unit, m.meaning) for m in MEASURE_TABLE if m.kind == "measure"),
    ("data_chain_max_deviation", "1", "max over frames and s of |X - X_chain| / L"),
)
#: At most this many frames in the printed per-frame table (evenly chosen).
TABLE_FRAMES = 21
#: The defaults a simulate file's own attributes replace (unless given).
FROM_FILE = ("kink", "scene", "mu", "mu_tilde", "length")


@dataclass(frozen=True)
class CompareArgs:
    """compare's own options, with a simulate file's kink, scene and string where the
    command line does not give them (``_with_file_defaults``)."""

    data: str
    group: str | None
    kink: float | None
    scene: str
    mu: float
    mu_tilde: float
    length: float
    fitting: FitArgs
    chain: bool
    as_json: bool
    output: str | None
    force: bool

    @property
    def do_fit(self) -> bool:
        """--fit."""
        return self.fitting.fit

    def string(self) -> Any:
        """The string's ``StringParams``."""
        from stringsplice.params import StringParams

        return StringParams(float(self.mu), float(self.mu_tilde), float(self.length))


@dataclass(frozen=True)
class ChainOutcome:
    """--chain's run beside the data: the comparison of the three motions
    (``compare.compare_chain``), the options as they ran (N the finest), and its measures
    as ``chain_<name>`` (with --refine their bars, with --accuracy its outcome)."""

    comparison: ChainComparison
    options: SimulateOptions
    measures: dict[str, Any]


@click.command(short_help=SHORT_HELP["compare"])
@click.argument("data", type=click.Path(exists=True))
@click.option("--group", default=None,
              help="HDF5 (or netCDF) group holding t, s, x, y [, sigma] (default: the root).")
@kink_opt
@scene_opt
@string_opts
@fit_options
@click.option("--chain", is_flag=True, default=False,
              help="Also run our chain on the data's frames (evenly spaced) and compare all "
                   "three motions.")
@chain_options("With --chain: ", command="compare")
@json_opt
@output_opt
@force_opt
@config_opt
@click.pass_context
@handle_errors
@collected(CompareArgs)
def compare(ctx: click.Context, a: CompareArgs, settings: ChainArgs) -> None:
    """Compare the motion of the string in DATA with the pseudosolution of --kink at the
    same (t, s) points: the deviation max_s |X - X_pseudo| / L against t, at the free end
    too, the free end's acceleration error beside E, and the tension error if DATA holds
    sigma (docs/compare.md).

    DATA is HDF5 with datasets t (nt), s (ns), x, y (nt, ns) and optionally sigma (nt, ns)
    at the root or in --group; a CSV with columns t,s,x,y[,sigma], one row per point; a
    tracked CSV t,x,y (no s: each frame's points in order from the free end, any number,
    each point's s its projection onto the pseudosolution); or anything xarray opens with
    those names. --fit finds the kink, the clock's offset and the camera's frame instead
    (--fix holds what is known); --scale and --flip-y take image coordinates. A file
    written by `stringsplice simulate -o` is read as its chain, with its kink, scene and
    string as the defaults. Times are in tau (not t/T_half).

    \b
    Examples:
      stringsplice simulate --kink 4/9 --n 100 -o sim.h5 && stringsplice compare sim.h5
      stringsplice compare theirs.h5 --group run3 --kink 0.3 --json
      stringsplice compare theirs.csv --kink 0 --chain --n 200 -o cmp.h5
      stringsplice compare tracked.csv --fit --json
      stringsplice compare video.csv --fit --scale 480px --flip-y --fix rotation=0
      stringsplice plot cmp.h5 -o figures
    """
    from .simulate import one_blas_thread

    one_blas_thread()  # as simulate: one BLAS thread for the chain
    _check_chain_usage(ctx, a.chain, settings)
    if a.do_fit and given(ctx, "kink"):
        raise click.UsageError(f"{where(ctx, 'kink')} and --fit: the fit finds the kink; "
                               "leave out --kink.")
    check_output(a.output, a.force)
    a = _with_file_defaults(ctx, a)
    model = None if a.do_fit else _model(ctx, a)
    options = None
    if a.chain:
        check_scales(ctx, {"mu": float(a.mu), "mu_tilde": float(a.mu_tilde),
                           "length": float(a.length)})
        options = settings.options(ctx, 2)
    _report(*_compared(ctx, a, settings, model, options), a)


def _compared(ctx: click.Context, a: CompareArgs, settings: ChainArgs,
              model: Pseudosolution | None, options: SimulateOptions | None
              ) -> tuple[Comparison, ChainOutcome | None, Pseudosolution, Fit | None]:
    """The data read (and with --fit aligned, ``model`` then the fit's), compared with the
    pseudosolution, and with --chain our chain's run beside it (``options``)."""
    from stringsplice.errors import DataError, ParameterError

    try:
        motion, points = _read(a)
        fit = None
        if model is None:
            fit, model = _fit(points, a)
        result = _comparison(model, motion, points, fit, a.data)
        acc = _chain_levels(ctx, settings, int(result.t.size)) if a.chain else None
        ours = (None if options is None
                else _chain(model, result.motion, settings, options, acc))
    except DataError as e:
        raise click.BadParameter(str(e), param_hint="'DATA'") from None
    except ParameterError as e:  # a --fix the library refuses
        raise click.BadParameter(str(e), param_hint="'--fix'") from None
    return result, ours, model, fit


def _check_chain_usage(ctx: click.Context, chain: bool, settings: ChainArgs) -> None:
    """The chain's options only with --chain, each of the integrator's own, within bounds."""
    chain_only = settings.given(ctx)
    if chain_only and not chain:
        raise click.UsageError(f"{where(ctx, chain_only[0])} applies to --chain only.")
    if chain:
        settings.check(ctx)  # --refine: the finest, 2N or 4N
        check_counts(ctx, refine_levels(ctx, settings.n, settings.refine,
                                        settings.accuracy)[-1], None)


def _with_file_defaults(ctx: click.Context, a: CompareArgs) -> CompareArgs:
    """A simulate file's kink, scene and string, for what the command line does not give;
    a kink from one or the other unless --fit finds it."""
    from stringsplice.errors import DataError
    from stringsplice.io.external import file_defaults

    try:
        defaults = file_defaults(a.data)
    except DataError as e:  # not a regular file: a FIFO, a device
        raise click.BadParameter(str(e), param_hint="'DATA'") from None
    a = dataclasses.replace(a, **{k: v for k, v in defaults.items() if not given(ctx, k)})
    if a.kink is None and not a.do_fit:
        raise click.UsageError("Missing option '--kink' (or a 'kink' key in --config; or "
                               "--fit); only a stringsplice simulate file carries its own.")
    return a


def _read(a: CompareArgs) -> tuple[Motion | None, Points]:
    """The motion on a (t, s) grid and its points; for a tracked CSV (t,x,y) no grid (None)
    and its usable frames' points (their polyline arc lengths, scaled to L, as the guess),
    with a note counting the frames dropped. Coordinates in the string's units (--scale,
    --flip-y)."""
    from stringsplice.fit import Points
    from stringsplice.io.external import read_data
    from stringsplice.tracked import FRAME_LENGTH_BOUND, Track, usable

    k, sign = a.fitting.factor(float(a.length)), -1.0 if a.fitting.flip_y else 1.0
    data = read_data(a.data, a.group)  # formats.sniff says which kind
    if isinstance(data, Track):
        track, dropped = usable(Track(data.t, k * data.x, sign * k * data.y, data.source),
                                float(a.length))
        if dropped:
            click.echo(f"note: {dropped} of {dropped + len(track.frames())} frames dropped "
                       "(fewer than 2 points, or a polyline not L long to "
                       f"{FRAME_LENGTH_BOUND:.0%})", err=True)
        return None, track.points(float(a.length))
    if k != 1.0 or sign != 1.0:  # a grid's s is a length too
        data = dataclasses.replace(data, x=k * data.x, y=sign * k * data.y, s=k * data.s,
                                   s_sigma=None if data.s_sigma is None else k * data.s_sigma)
    return data, Points.from_motion(data)


def _fit(points: Points, a: CompareArgs) -> tuple[Fit, Pseudosolution]:
    """--fit: the fit (--fix, --noise, --bootstrap) and its pseudosolution."""
    from stringsplice.fit import fit_points
    from stringsplice.pseudosolution import Pseudosolution

    params = a.string()
    fixed = a.fitting.fixed_values()
    fit = fit_points(points, params, a.scene, fixed, a.fitting.noise)
    if a.fitting.bootstrap:
        from stringsplice.fit import bootstrap

        fit = dataclasses.replace(fit, bootstrap=bootstrap(points, fit, a.fitting.bootstrap,
                                                           params, a.scene, fixed))
    return fit, Pseudosolution.from_kink(fit.kink, params, a.scene)


def _comparison(model: Pseudosolution, motion: Motion | None, points: Points,
                fit: Fit | None, source: str) -> Comparison:
    """The comparison at the data's points (moved into the fit's frame, with --fit): a grid
    by ``compare_motion``, tracked points (no grid) by ``compare_track``."""
    from stringsplice.compare import compare_motion
    from stringsplice.tracked import compare_track

    if motion is None:
        return compare_track(model, points if fit is None else fit.align_points(points),
                             source=source)
    return compare_motion(model, motion if fit is None else fit.align(motion))


def _model(ctx: click.Context, a: CompareArgs) -> Pseudosolution:
    from stringsplice.errors import KinkOutOfRange
    from stringsplice.pseudosolution import Pseudosolution

    try:
        return Pseudosolution.from_kink(float(a.kink), a.string(), a.scene)  # type: ignore[arg-type]
    except KinkOutOfRange as e:
        hint = where(ctx, "kink") if given(ctx, "kink") else "the file's 'kink'"
        raise click.BadParameter(str(e), param_hint=hint) from None


def _chain_levels(ctx: click.Context, settings: ChainArgs, frames: int
                  ) -> Accuracy | None:
    """The chain's levels within the bounds for the data's frames; --accuracy's setting."""
    check_counts(ctx, refine_levels(ctx, settings.n, settings.refine, settings.accuracy)[-1],
                 frames, None)
    return accuracy_setting(ctx, settings.accuracy, settings.accuracy_of, settings.budget,
                            max_links(frames))


def _chain(model: Pseudosolution, motion: Motion, settings: ChainArgs,
           options: SimulateOptions, acc: Accuracy | None) -> ChainOutcome:
    """--chain: our chain on the data's frames (--refine, --accuracy ``acc``: the same
    settings at N, 2N, ...), beside the data and the pseudosolution."""
    from stringsplice.compare import check_even_frames, compare_chain
    from stringsplice.measures import of_simulation
    from stringsplice.simulate import simulate_model

    from .refine import accuracy_values, measured, run_levels

    frames = int(motion.t.size)
    check_even_frames(motion.t, model.half_window)
    levels = [settings.n * 2**k for k in range(settings.refine or 1)]  # refine_levels'
    opts = dataclasses.replace(options, frames=frames)

    def run(links: int) -> Simulation:
        return simulate_model(model, **{**opts.kwargs(), "n": links}, t0=float(motion.t[0]),
                              t1=float(motion.t[-1]))

    sims, outcome = run_levels(levels, acc, run, lambda s: of_simulation(model, s).values())
    sim = sims[-1]
    measures = {f"chain_{k}": v for k, v in measured(
        [of_simulation(model, x).values() for x in sims], [x.n for x in sims]).items()}
    if outcome is not None and acc is not None:
        measures.update({f"chain_{k}": v for k, v in
                         accuracy_values(outcome, acc, sims).items()})
        click.echo(("" if outcome.met else "warning: ") + outcome.message, err=True)
    r = sim.run
    return ChainOutcome(compare_chain(motion, r.chain.s, r.x, r.y, sim.deviation,
                                      model.params.length),
                        dataclasses.replace(opts, n=sim.n), measures)


def summary(result: Comparison, ours: ChainOutcome | None, model: Pseudosolution,
            fit: Fit | None, a: CompareArgs) -> dict[str, Any]:
    """The numbers the command prints and puts in --json: the summary, the string, and
    per frame the deviation (max over s and at s = 0), tension and acceleration errors."""
    from stringsplice.io.compare import compare_summary

    def listed(v: Any) -> Any:
        return None if v is None else [float(x) for x in v]

    chain: Any = None if ours is None else ours.comparison
    values = {**compare_summary(result, chain, model), **(ours.measures if ours else {})}
    values.update(
        data=a.data, group=a.group, scene=model.scene.name, mu=model.params.mu,
        mu_tilde=model.params.mu_tilde, length=model.params.length,
        half_window=model.half_window,
        frames_t=listed(result.t), deviation=listed(result.deviation),
        free_end_distance=listed(result.free_end_distance),
        tension_error=listed(result.tension_error),
        acceleration_t=listed(result.acceleration_t),
        acceleration_error=listed(result.free_end_acceleration_error),
    )
    if ours is not None:
        values.update(chain_deviation=listed(chain.deviation),
                      data_chain_deviation=listed(chain.data_deviation))
        values.update(chain_settings(ours))
    if fit is not None:
        values["fit"] = fit.as_dict()
    return values


def chain_settings(ours: ChainOutcome) -> dict[str, Any]:
    """With --chain, the chain's options as they ran (``SimulateOptions.described``), each
    as ``chain_<name>``: in --json and the file's root attributes."""
    return {f"chain_{k}": v for k, v in ours.options.described().items()}


def _attrs(ours: ChainOutcome | None, values: dict[str, Any]) -> dict[str, Any]:
    """The compare file's root attributes: the command line, the chain's settings and
    measures, and --fit's parameters (those determined)."""
    attrs: dict[str, Any] = {"command_line": command_line()}
    if ours is not None:
        from .refine import file_attrs

        refined = file_attrs(ours.measures)
        attrs.update({**chain_settings(ours), **refined,
                      **{k: v for k, v in ours.measures.items() if k not in refined}})
    for k, v in values.get("fit", {}).items():  # fit_kink, fit_translation_x, ...
        if k in ("undetermined", "fixed", "bootstrap"):
            if k == "fixed" and v:
                attrs["fit_fixed"] = ",".join(v)
            if k == "bootstrap" and v:  # fit_bootstrap_n, fit_bootstrap_kink, ...
                attrs.update({f"fit_bootstrap_{n}": w for n, w in v.items() if w is not None})
            continue
        pairs = zip(("_x", "_y"), v, strict=True) if isinstance(v, list) else [("", v)]
        attrs.update({f"fit_{k}{xy}": w for xy, w in pairs if w is not None})
    return attrs


def _report(result: Comparison, ours: ChainOutcome | None, model: Pseudosolution,
            fit: Fit | None, a: CompareArgs) -> None:
    values = summary(result, ours, model, fit, a)
    if a.output is not None:
        from stringsplice.io.compare import write_compare

        write_compare(a.output, result, model, None if ours is None else ours.comparison,
                      attrs=_attrs(ours, values), force=a.force)
        values["output"] = a.output
    click.echo(dumps(values) if a.as_json else table(values))
    _warn_fit(result, fit)
    if result.E > 1.0:
        click.echo(f"warning: E = {result.E:.3g} > 1: the pseudosolution's end piece is "
                   "wrong by more than its own acceleration at this kink", err=True)
    if a.output is not None:
        click.echo(f"wrote {a.output}", err=True)


def _warn_fit(result: Comparison, fit: Fit | None) -> None:
    """With --fit, a note on stderr naming what the data cannot determine; without, a
    warning when the towed end is far from the pseudosolution's (fit.TOWED_END_TOLERANCE)."""
    import numpy as np

    from stringsplice.fit import MISFIT_RATIO, TOWED_END_TOLERANCE, towed_end_distance

    if fit is not None:
        if fit.misfit:
            click.echo(f"warning: the data does not follow a pseudosolution: residual "
                       f"{fit.scatter:.2g} L, noise {fit.noise:.2g} L ("
                       f"{'--noise' if fit.noise_given else 'estimated from the data'}; "
                       f"more than {MISFIT_RATIO:g} times): the uncertainties are too small; "
                       "--fix what is known (rotation, translation, time_offset)", err=True)
        if fit.undetermined:
            click.echo(f"note: the data cannot determine {', '.join(fit.undetermined)} "
                       "(too few frames, or all at one instant): reported as null / n/a",
                       err=True)
        elif fit.kink_uncertainty is None:
            click.echo(f"note: {fit.points} points leave no degrees of freedom to estimate "
                       "the noise: no uncertainties", err=True)
        return
    rms = float(np.sqrt(np.mean(towed_end_distance(result) ** 2)))
    if rms > TOWED_END_TOLERANCE:
        click.echo(f"warning: the data's towed end is {rms:.3g} L (RMS over frames) from the "
                   f"pseudosolution's at kink {result.kink:.6g} (tolerance "
                   f"{TOWED_END_TOLERANCE:g} L): a wrong kink or scene, t not in tau (t/T_half?)"
                   ", or another frame or clock; try --fit", err=True)


def table(values: dict[str, Any]) -> str:
    """The summary, then the deviation and the errors at (at most TABLE_FRAMES) frames."""
    def shown(v: Any) -> str:
        return "n/a" if v is None else format_value(v)

    T = values.get("half_window")
    rows = [(n, shown(values.get(n)), u,
             m + (f" (t / T_half = {float(values[n]) / float(T):.4g})"
                  if n in ("t0", "t1") and T and values.get(n) is not None else ""))
            for n, u, m in SUMMARY]
    if "n" in values:
        rows += [(n, with_uncertainty(values, n), u, m) for n, u, m in CHAIN_SUMMARY]
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    head = (f"{values['data']} against the pseudosolution, scene {values['scene']}, "
            f"mu = {values['mu']!r}, mu_tilde = {values['mu_tilde']!r}, "
            f"L = {values['length']!r}")
    lines = [head, *_fit_lines(values.get("fit")),
             *(f"{n:<{w[0]}}  {v:<{w[1]}}  {u:<{w[2]}}  {m}" for n, v, u, m in rows)]
    return "\n".join([*lines, "", *_frame_lines(values)])


def _fit_lines(fit: dict[str, Any] | None) -> list[str]:
    """--fit's parameters with their uncertainties ("n/a" where undetermined)."""
    if fit is None:
        return []

    def pm(v: Any, e: Any) -> str:
        return "n/a" if v is None else format_value(v) + (
            "" if e is None else f" +- {e:.2g}")

    (bx, by), (ex, ey) = fit["translation"], fit["translation_uncertainty"]
    rows = [("fit kink", pm(fit["kink"], fit["kink_uncertainty"]), "rad"),
            ("fit time_offset", pm(fit["time_offset"], fit["time_offset_uncertainty"]), "tau"),
            ("fit rotation", pm(fit["rotation"], fit["rotation_uncertainty"]),
             "rad, counter-clockwise"),
            ("fit translation x", pm(bx, ex), "L"), ("fit translation y", pm(by, ey), "L"),
            ("fit residual", format_value(fit["residual"]), "L, RMS of |X - X_fit|"),
            ("fit scatter", "n/a" if fit["scatter"] is None else format_value(fit["scatter"]),
             "L, per coordinate and degree of freedom"),
            ("fit noise", "n/a" if fit["noise"] is None else format_value(fit["noise"]),
             "L, per coordinate, " + ("--noise" if fit["noise_given"] else
                                      "estimated from the data"))]
    if fit["bootstrap"]:
        b = fit["bootstrap"]
        names = ("kink", "time_offset", "rotation", "translation_x", "translation_y")
        rows.append(("fit bootstrap", ", ".join("n/a" if b[n] is None else f"{b[n]:.2g}"
                                                for n in names),
                     f"spread of {', '.join(names)} over {b['n']} refits"))
    w = [max(len(r[i]) for r in rows) for i in range(2)]
    return [f"{n:<{w[0]}}  {v:<{w[1]}}  {u}" for n, v, u in rows]


def _frame_lines(values: dict[str, Any]) -> list[str]:
    """Per-frame table: t, the deviations and errors (blank where not compared)."""
    t = values["frames_t"]
    pick = sorted({round(i * (len(t) - 1) / (TABLE_FRAMES - 1)) for i in range(TABLE_FRAMES)}
                  ) if len(t) > TABLE_FRAMES else list(range(len(t)))
    acc = dict(zip(values["acceleration_t"], values["acceleration_error"],
                   strict=True))
    cols = [("t [tau]", t), ("deviation", values["deviation"]),
            ("free_end_distance", values["free_end_distance"]),
            ("accel_error", [acc.get(x) for x in t]),
            ("tension_error", values["tension_error"])]
    if "chain_deviation" in values:
        cols += [("chain_deviation", values["chain_deviation"]),
                 ("data_chain_deviation", values["data_chain_deviation"])]
    cols = [(n, v) for n, v in cols if v is not None]
    width = [max(len(n), 12) for n, _ in cols]
    out = ["  ".join(f"{n:>{w}}" for (n, _), w in zip(cols, width, strict=True))]
    for i in pick:
        out.append("  ".join(f"{'' if v[i] is None else f'{v[i]:.6g}':>{w}}"
                             for (_, v), w in zip(cols, width, strict=True)))
    if len(pick) < len(t):
        out.append(f"({len(pick)} of {len(t)} frames; --json or -o for all)")
    return out
