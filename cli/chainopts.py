"""The chain's options, made from the declarations (``stringsplice.settings``) and handed
to a command as one typed object, :class:`ChainArgs`, the same way for ``simulate``,
``compare --chain`` and ``sweep --simulate``.

``chain_options()`` makes, from the chain's declared settings
(``stringsplice.options.SimulateOptions``) and every registered integrator's
(``stringsplice.integrators.INTEGRATORS``, plugins included): --n, --refine, --accuracy,
--accuracy-of, --budget, --integrator, each integrator's settings (one option per name: a
name two integrators share is one option whose default is the chosen integrator's own),
then the chain's other settings. The command receives ``settings: ChainArgs`` instead of
those parameters. An option of another integrator is refused naming the integrators it
belongs to, and every value beyond its declared bounds is refused before any work (exit
2, the bound in the message). Light: the declarations import no numpy.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import click

from stringsplice.errors import DataError, ParameterError
from stringsplice.integrators import DEFAULT_INTEGRATOR, INTEGRATORS, integrator_settings
from stringsplice.integrators.registry import default_of, owner_text
from stringsplice.options import CHAIN, SimulateOptions, chain_settings
from stringsplice.settings import Setting, defaults_text

from .config import given, where
from .types import NUMBER, POSITIVE

F = TypeVar("F", bound=Callable[..., Any])

#: Bounds, checked before any work. A run costs O(N^2) (steps grow like N, each costs N):
#: N = 1600 takes about 1.5 s, start-up included, 10^4 about 15 s (RATTLE; DOP853 30 to
#: 50 times longer).
MAX_N = 10_000
#: The frames are recorded whole: 11 (t, s) arrays of frames x (N + 1) float64.
MAX_FRAMES = 100_000
MAX_VALUES = 10_000_000
#: The tolerances are absolute in the units of L and T: the string's scales stay near 1.
SCALE_MIN, SCALE_MAX = 1e-6, 1e6
#: The refinement's options, besides the declared settings (cli/refine.py reads them).
REFINEMENT = ("refine", "accuracy", "accuracy_of", "budget")


def flag_of(s: Setting, sweep: bool) -> str:
    """A setting's flag without the dashes: sweep's own where it has one (``sim-rtol``:
    sweep's --rtol is the E minimum's)."""
    return s.sweep_flag if sweep and s.sweep_flag else s.cli_flag


def param_of(s: Setting, sweep: bool) -> str:
    """The click parameter of setting ``s``."""
    return flag_of(s, sweep).replace("-", "_")


def offered(command: str) -> list[Setting]:
    """The declared settings ``command`` offers, in order: the chain's (n first), then
    every integrator's."""
    chain = [s for s in chain_settings() if not s.commands or command in s.commands]
    return [chain[0], *integrator_settings().values(), *chain[1:]]


def _type(s: Setting) -> click.ParamType:
    if s.kind == "choice":
        return click.Choice(s.choices)
    if s.kind == "int":
        return click.IntRange(min=None if s.low is None else int(s.low),
                              max=None if s.high is None else int(s.high),
                              min_open=s.low_open, max_open=s.high_open)
    if s.kind == "text":
        return click.STRING
    return NUMBER


def setting_option(s: Setting, when: str, sweep: bool) -> Callable[[F], F]:
    """The click option of one declared setting: a chain setting's with its default; an
    integrator's with its owner's default, or None where owners differ (each shown): the
    value reaches the integrator only where given (``chain_options``), so the chosen
    integrator's own default applies."""
    if s.owners == (CHAIN,):
        return click.option(f"--{flag_of(s, sweep)}", param_of(s, sweep), type=_type(s),
                            default=s.default, show_default=True, help=when + s.help,
                            metavar=s.metavar or None)
    bounds = f", in {s.interval}" if s.interval and s.interval[0] in "[(" else (
        f", {s.interval}" if s.interval else "")
    shown = defaults_text(s, lambda o: default_of(o, s.name))
    one = len({repr(default_of(o, s.name)) for o in s.owners}) == 1
    return click.option(f"--{flag_of(s, sweep)}", param_of(s, sweep), type=_type(s),
                        default=default_of(s.owners[0], s.name) if one else None,
                        show_default=True if one else shown,
                        help=f"{when}{owner_text(s.owners)}: {s.help}{bounds}.",
                        metavar=s.metavar or None)


def integrator_option(when: str) -> Callable[[F], F]:
    """--integrator, its choices and help from the registry."""
    names = tuple(INTEGRATORS)
    said = "; ".join(f"{n}: {getattr(INTEGRATORS[n], 'summary', n)}" for n in names)
    return click.option("--integrator", type=click.Choice(names),
                        default=DEFAULT_INTEGRATOR.name, show_default=True,
                        help=f"{when}{said}. Each takes only its own settings below.")


def refinement_options(when: str = "") -> list[Callable[[F], F]]:
    """--refine, --accuracy, --accuracy-of, --budget (``chain_options``)."""
    return [
        click.option("--refine", type=click.IntRange(2, 3), is_flag=False, flag_value=2,
                     default=None, metavar="[LEVELS]",
                     help=when + "Run the chain at N and 2N links (--refine 3: also 4N) with "
                          "the same settings and report each measure at the finest with "
                          "<measure>_uncertainty, the bar of that value (Roache's grid-"
                          "convergence index: three levels give the observed order; a "
                          "measure that does not converge is said to be so, with no bar)."),
        click.option("--accuracy", type=POSITIVE, default=None, metavar="TOL",
                     help=when + "Double N from --n (at least N, 2N, 4N) until the bar of "
                          "every measure asked for (--accuracy-of; default: every converged "
                          "true-error measure) is at most TOL, or until the next N would "
                          "pass 10^4 or --budget; reports the N used, the time and the "
                          "steps."),
        click.option("--accuracy-of", "accuracy_of", multiple=True, metavar="NAME",
                     help=when + "With --accuracy: the measures (or extents) whose bars must "
                          "reach TOL, repeated or comma-separated."),
        click.option("--budget", type=POSITIVE, default=None, metavar="SECONDS",
                     help=when + "With --accuracy: do not start a level that would take the "
                          "wall time past SECONDS (its time estimated from the last two)."),
    ]


def density_form(ctx: click.Context, param: str, text: str | None) -> str | None:
    """--density's value as ``Chain`` takes it: a form (``linear:``, ``power:``,
    ``table:``) as given, anything else a file of columns s,mu (s/L from the free end,
    mu(s)/mu; a config's relative to it) read into its ``table:`` form
    (``chain.density_table``; at most ``MAX_DENSITY_SAMPLES`` rows)."""
    if text is None or text.split(":", 1)[0].strip() in ("linear", "power", "table"):
        return text
    from stringsplice.chain import MAX_DENSITY_SAMPLES, check_density, density_table
    from stringsplice.io.paths import read_columns

    from .config import config_relative

    text = config_relative(ctx, param, text)
    c = read_columns(text, ("s", "mu"), (), max_rows=MAX_DENSITY_SAMPLES)
    if c["s"].size != c["mu"].size:
        raise DataError(f"{text}: columns s and mu must be as long as each other")
    form = density_table(c["s"], c["mu"])
    try:
        check_density(form)
    except ParameterError as e:
        raise DataError(f"{text}: {e}") from None
    return form


@dataclass(frozen=True)
class ChainArgs:
    """The chain's options as parsed: the links ``n``, the refinement (``refine``,
    ``accuracy``, ``accuracy_of``, ``budget``: cli/refine.py), the ``integrator``'s name,
    and every declared setting's value by its name in ``values`` (an integrator's None
    where not given: the chosen integrator's default applies). ``sweep``: sweep's flags
    (``--sim-rtol``). Made by ``chain_options`` and passed to the command."""

    n: int
    refine: int | None
    accuracy: float | None
    accuracy_of: tuple[str, ...]
    budget: float | None
    integrator: str
    values: Mapping[str, Any]
    settings: tuple[Setting, ...]
    sweep: bool = False

    @property
    def params(self) -> list[str]:
        """Every click parameter these options hold, in --help's order."""
        return ["n", *REFINEMENT, "integrator",
                *(param_of(s, self.sweep) for s in self.settings if s.name != "n")]

    def given(self, ctx: click.Context) -> list[str]:
        """The parameters the user gave (typed or in the config file)."""
        return [p for p in self.params if given(ctx, p)]

    def _param(self, name: str) -> str:
        return param_of(next(s for s in self.settings if s.name == name), self.sweep)

    def refuse_foreign(self, ctx: click.Context) -> None:
        """A usage error for a setting the chosen integrator does not own."""
        for s in self.settings:
            if s.owners != (CHAIN,) and self.values[s.name] is not None \
                    and self.integrator not in s.owners:
                raise click.UsageError(
                    f"{where(ctx, param_of(s, self.sweep))} is a setting of the "
                    f"{owner_text(s.owners)} integrator{'s' * (len(s.owners) > 1)}, not of "
                    f"{self.integrator}: add --integrator {s.owners[0]} or leave it out.")

    def _checked(self, ctx: click.Context, s: Setting) -> Any:
        try:
            value = s.check(self.values[s.name])
            if s.name != "density":
                return value
            return density_form(ctx, param_of(s, self.sweep), value)
        except (ParameterError, DataError, FileNotFoundError) as e:
            raise click.BadParameter(str(e), param_hint=where(ctx, param_of(s, self.sweep))
                                     ) from None

    def integrator_object(self, ctx: click.Context) -> Any:
        """The library's integrator: --integrator with the settings given (the others its
        own defaults), each checked with its option named."""
        self.refuse_foreign(ctx)
        own = {s.name: self._checked(ctx, s) for s in self.settings
               if self.integrator in s.owners and self.values[s.name] is not None}
        try:
            return INTEGRATORS[self.integrator](**own)
        except ParameterError as e:  # a check across several settings
            raise click.UsageError(str(e)) from None

    def check(self, ctx: click.Context) -> None:
        """Every setting within its bounds (another integrator's refused, and a chain
        setting the integrator cannot run), before any work and before numpy is imported."""
        self.integrator_object(ctx)
        for s in self.settings:
            if s.owners == (CHAIN,):
                value = self._checked(ctx, s)
                if s.integrators and self.integrator not in s.integrators \
                        and value != s.default:
                    raise click.BadParameter(
                        f"{s.name} runs with --integrator {owner_text(s.integrators)}, not "
                        f"{self.integrator}", param_hint=where(ctx, param_of(s, self.sweep)))

    def options(self, ctx: click.Context, frames: int, times: Any = None) -> SimulateOptions:
        """``stringsplice.options.SimulateOptions`` from these options, every one checked
        with its option named."""
        self.check(ctx)
        integrator = self.integrator_object(ctx)
        chain = {s.name: self._checked(ctx, s) for s in self.settings if s.owners == (CHAIN,)}
        try:
            return SimulateOptions(**chain, frames=frames, integrator=integrator, times=times)
        except ParameterError as e:  # a chain too short for its grading: n and grading
            raise click.UsageError(str(e)) from None


def chain_options(when: str = "", sweep: bool = False, command: str = "simulate"
                  ) -> Callable[[F], F]:
    """The chain's options (module docstring), the same names and defaults in every
    command that runs the chain: the decorated command receives them as one keyword
    argument, ``settings`` (a :class:`ChainArgs`). ``when`` starts each help ("With
    --chain: "); ``sweep`` uses sweep's flags; ``command`` names the command (a setting
    may be offered by some commands only)."""
    decls = tuple(offered(command))
    opts = [setting_option(decls[0], when, sweep), *refinement_options(when),
            integrator_option(when), *(setting_option(s, when, sweep) for s in decls[1:])]
    params = ["n", *REFINEMENT, "integrator", *(param_of(s, sweep) for s in decls[1:])]

    def apply(f: F) -> F:
        @functools.wraps(f)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            ctx = click.get_current_context()
            taken = {p: kwargs.pop(p) for p in params}
            values = {s.name: taken[param_of(s, sweep)] if s.owners == (CHAIN,)
                      or given(ctx, param_of(s, sweep)) else None for s in decls}
            kwargs["settings"] = ChainArgs(
                n=taken["n"], refine=taken["refine"], accuracy=taken["accuracy"],
                accuracy_of=tuple(taken["accuracy_of"]), budget=taken["budget"],
                integrator=taken["integrator"], values=values, settings=decls, sweep=sweep)
            return f(*args, **kwargs)

        wrapper.chain_params = tuple(params)  # type: ignore[attr-defined]
        out: Any = wrapper
        for opt in reversed(opts):
            out = opt(out)
        return out  # type: ignore[no-any-return]

    return apply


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


def option_table(settings: Sequence[Setting] | None = None) -> str:
    """docs/cli.md's table of the chain's declared settings (tests/test_chain_options.py
    checks that the doc holds exactly this): flag, owners, default, bounds, unit, meaning."""
    rows = ["| option | of | default | bounds | unit | meaning |", "|---|---|---|---|---|---|"]
    for s in settings if settings is not None else offered("simulate"):
        flag = f"`--{s.cli_flag}`" + (f" (sweep: `--{s.sweep_flag}`)" if s.sweep_flag else "")
        default = s.shown(s.default) if s.owners == (CHAIN,) else defaults_text(
            s, functools.partial(default_of, setting=s.name))
        bounds = s.interval or (" \\| ".join(s.choices) if s.choices else "")
        rows.append(f"| {flag} | {', '.join(s.owners)} | {default} | {bounds} | "
                    f"{s.unit or '-'} | {s.meaning or s.help} |")
    return "\n".join(rows)


__all__ = ["ChainArgs", "MAX_FRAMES", "MAX_N", "MAX_VALUES", "chain_options",
           "check_counts", "check_scales", "option_table", "refinement_options"]
