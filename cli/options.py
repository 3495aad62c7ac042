"""The options several commands share, each defined once (rio's ``options.py``).

Decorators only: the types they use are in types.py, ``--config`` in config.py. A new
command takes its kink, scene, string parameters and output from here, e.g.::

    @click.command()
    @kink_opt
    @scene_opt
    @string_opts          # --mu, --mu-tilde, --length
    @json_opt
    @output_opt
    @force_opt
    @config_opt
    @click.pass_context
    @handle_errors
    def compare(ctx, kink, scene, mu, mu_tilde, length, as_json, output, force): ...

The lists the options offer are the engine's: the scenes are stringsplice.pseudosolution's
SCENES and mu_tilde's default is stringsplice.params' MU_TILDE_PAPER. pseudosolution imports
numpy, which ``--help`` must not pay for, so SCENES is copied here and
tests/test_layout.py asserts the copy equals the engine's; params is light and imported.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import click

from stringsplice.params import MU_TILDE_PAPER_FRACTION

from .config import config_opt
from .types import NUMBER, POSITIVE, TimeList

F = TypeVar("F", bound=Callable[..., Any])

#: stringsplice.pseudosolution.SCENES (a copy: see the module docstring).
SCENES = ("sym", "pull", "none")
#: The paper's mu_tilde as the text of its exact fraction: --precision high takes it so.
MU_TILDE_TEXT = "{}/{}".format(*MU_TILDE_PAPER_FRACTION)

__all__ = [
    "chain_options", "config_opt", "digits_opt", "force_opt", "json_opt", "kink_opt",
    "length_opt", "mu_opt", "mu_tilde_opt", "output_opt", "precision_opt", "scene_opt",
    "string_opts", "times_opt",
]

output_opt = click.option(
    "-o", "--output", type=click.Path(dir_okay=False), default=None,
    help="Write an HDF5 file here (written to a temporary file and moved into place).")
force_opt = click.option(
    "--force", is_flag=True, default=False, help="Replace an existing output file.")
json_opt = click.option(
    "--json", "as_json", is_flag=True, default=False,
    help="Print one strict JSON object (sorted keys) instead of the table.")
kink_opt = click.option(
    "--kink", type=NUMBER, default=None,
    help="Jump in tangent angle at the splice, rad, 0 <= kink < pi/2 "
         "(expressions allowed: 4/9, pi/2 - 1). 0 is continuous tangents.")
scene_opt = click.option(
    "--scene", type=click.Choice(SCENES), default="sym", show_default=True,
    help="Uniform velocity of the scene: sym = eq. fisheq (Figure 2), pull = eq. pulleq "
         "(Figure 3), none = the bare pseudosolution.")
mu_opt = click.option(
    "--mu", type=POSITIVE, default=1.0, show_default=True,
    help="Mass per unit length mu; stresses are in units where mu = 1 unless given.")
mu_tilde_opt = click.option(
    # the default as text: --precision high takes it as the exact fraction
    "--mu-tilde", type=POSITIVE, default=MU_TILDE_TEXT, show_default=MU_TILDE_TEXT,
    help=f"The bulk constant mu_tilde (the paper uses {MU_TILDE_TEXT}).")
length_opt = click.option(
    "--length", type=POSITIVE, default=1.0, show_default=True,
    help="Length L of the string (the towed end is s = L).")
precision_opt = click.option(
    "--precision", type=click.Choice(["double", "high"]), default="double",
    show_default=True,
    help="double: float64, a few ulps. high: mpmath at --digits significant digits; "
         "values are then printed as decimal strings.")
digits_opt = click.option(
    "--digits", type=click.IntRange(15, 10000), default=40, show_default=True,
    help="Significant digits for --precision high.")


times_opt = click.option(
    "--times", type=TimeList(), default=None,
    help="Explicit instants instead of --frames, as t/T_half (in units of the half "
         "window T_half, not tau; -1 to 1), comma-separated: --times -1,-0.5,0.2.")


def string_opts(f: F) -> F:
    """--mu, --mu-tilde and --length: the string's parameters (StringParams)."""
    return mu_opt(mu_tilde_opt(length_opt(f)))


# ------------------------------------------------------------------ the chain's options

#: stringsplice.integrators.INTEGRATORS: each integrator's name and its settings with their
#: defaults, and the chain's other defaults and choices (stringsplice.simulate's DEFAULT_*,
#: stringsplice.chain's STARTS and END_MASSES): copies, because --help imports no numpy;
#: tests/test_layout.py asserts each equals the engine's.
INTEGRATOR_SETTINGS: dict[str, dict[str, float]] = {
    "rattle": {"courant": 0.5, "max_turn": 0.1},
    "dop853": {"rtol": 1e-8, "atol": 1e-8},
}
CHAIN_DEFAULTS = {"n": 400, "integrator": "rattle", "grading": 0.0, "start": "mass",
                  "end_mass": "half"}
STARTS = ("mass", "links")
END_MASSES = ("half", "full")
#: stringsplice.chain.TOWED_ENDS (a copy, as the lists above).
TOWED_ENDS = ("hinge", "clamped")
#: What each integrator setting's option says.
SETTING_HELP = {
    "courant": "rattle: the step as a fraction of the chain's CFL limit, in (0, 1].",
    "max_turn": "rattle: the most a link may turn in one step, rad, in (0, 1].",
    "rtol": "dop853: relative tolerance, in [100 eps, 0.1].",
    "atol": "dop853: absolute tolerance, in [1e-14, 0.1].",
}
#: sweep's --rtol is its E minimum's tolerance: there dop853's are --sim-rtol, --sim-atol.
SWEEP_SETTING_FLAGS = {"rtol": "sim-rtol", "atol": "sim-atol"}


def setting_flags(sweep: bool) -> dict[str, str]:
    """Each integrator setting -> its option's flag name (without the dashes)."""
    names = [k for settings in INTEGRATOR_SETTINGS.values() for k in settings]
    return {k: (SWEEP_SETTING_FLAGS.get(k, k) if sweep else k).replace("_", "-")
            for k in names}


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


def chain_options(when: str = "", sweep: bool = False) -> Callable[[F], F]:
    """The chain's options, the same names and defaults in every command (``simulate``,
    ``compare --chain``, ``sweep --simulate``): --n, --refine, --accuracy, --accuracy-of,
    --budget, --integrator, each integrator's
    settings (--courant, --max-turn for rattle; --rtol, --atol for dop853, --sim-rtol,
    --sim-atol in sweep), --grading, --start, --end-mass. ``when`` starts each help
    ("With --chain: ")."""
    d = CHAIN_DEFAULTS
    opts = [
        click.option("--n", "n", type=click.IntRange(min=2), default=d["n"], show_default=True,
                     help=when + "Links in the chain, at most 10^4 (a run costs O(N^2))."),
        *refinement_options(when),
        click.option("--integrator", type=click.Choice(tuple(INTEGRATOR_SETTINGS)),
                     default=d["integrator"], show_default=True,
                     help=when + "rattle: second order, time-reversible, steps set by the "
                          "chain's wave speed; dop853: scipy's adaptive 8th order. Each "
                          "takes only its own settings below."),
    ]
    for name, flag in setting_flags(sweep).items():
        default = next(s[name] for s in INTEGRATOR_SETTINGS.values() if name in s)
        opts.append(click.option(f"--{flag}", flag.replace("-", "_"), type=POSITIVE,
                                 default=default, show_default=True,
                                 help=when + SETTING_HELP[name]))
    opts += [
        click.option("--grading", type=NUMBER, default=d["grading"], show_default=True,
                     help=when + "Links shrink like sqrt(s) toward the free end over "
                          "s < GRADING L, 0 <= GRADING <= 1 (0: uniform links)."),
        click.option("--start", type=click.Choice(STARTS), default=d["start"],
                     show_default=True,
                     help=when + "Make the start's velocity consistent with rigid links by "
                          "impulsive tensions (mass: the mass-metric projection) or per link "
                          "(links: keep each link's normal relative velocity)."),
        click.option("--end-mass", type=click.Choice(END_MASSES), default=d["end_mass"],
                     show_default=True,
                     help=when + "Mass of the end nodes: half (mu h / 2, second order) or "
                          "full (mu h, first order)."),
        *elastic_options(when),
    ]

    def apply(f: F) -> F:
        for opt in reversed(opts):
            f = opt(f)
        return f

    return apply


def elastic_options(when: str = "") -> list[Callable[[F], F]]:
    """--bending, --towed-end, --clamp-angle, --stretch: the elastic rod (issue 29;
    stringsplice.forces), part of ``chain_options``."""
    return [
        click.option("--bending", type=NUMBER, default=0.0, show_default=True,
                     metavar="EI",
                     help=when + "Bending stiffness EI >= 0, in mu L^3 tau^-2 (0: perfectly "
                          "flexible). Explicit: the step shrinks to about h^2 / "
                          "(4 sqrt(EI/mu))."),
        click.option("--towed-end", type=click.Choice(TOWED_ENDS), default="hinge",
                     show_default=True,
                     help=when + "With --bending: hinge (moment-free) or clamped (the last "
                          "link held toward --clamp-angle, or the tow's velocity)."),
        click.option("--clamp-angle", type=NUMBER, default=None, metavar="RAD",
                     help=when + "The clamped end's direction, rad (the chain's tangent "
                          "toward the towed end; default: along the tow's velocity)."),
        click.option("--stretch", type=NUMBER, default=None, metavar="EA",
                     help=when + "Axial stiffness EA > 0, in mu L tau^-2 (default: "
                          "inextensible). Links become springs, integrated by velocity "
                          "Verlet (rattle) at steps below h / sqrt(EA/mu)."),
    ]
