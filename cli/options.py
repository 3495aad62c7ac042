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
    @collected(CompareArgs)  # a frozen dataclass: kink, scene, mu, ..., force
    def compare(ctx, a: CompareArgs): ...

The lists the options offer are the engine's: the scenes are stringsplice.pseudosolution's
SCENES and mu_tilde's default is stringsplice.params' MU_TILDE_PAPER. pseudosolution imports
numpy, which ``--help`` must not pay for, so SCENES is copied here and
tests/test_layout.py asserts the copy equals the engine's; params is light and imported.
"""

from __future__ import annotations

import dataclasses
import functools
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
    "chain_options", "collected", "config_opt", "digits_opt", "force_opt", "json_opt", "kink_opt",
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


def chain_options(when: str = "", sweep: bool = False, command: str = "simulate"
                  ) -> Callable[[F], F]:
    """``chainopts.chain_options``, imported when a command uses it: the declarations it
    reads (the integrators, their plugins) are not loaded for the commands that have no
    chain (``solve``'s start-up)."""
    from .chainopts import chain_options as made

    return made(when, sweep, command)


def collected(cls: type[Any], into: str = "a") -> Callable[[F], F]:
    """Hand the decorated command one frozen ``cls`` as the keyword ``into``, made of the
    click parameters named as its fields, instead of a parameter per option (the command's
    options typed from the callback down; tests/test_layout.py checks the names).
    Decorate the function itself, below ``click.pass_context`` and ``handle_errors``."""
    names = tuple(f.name for f in dataclasses.fields(cls))

    def apply(f: F) -> F:
        @functools.wraps(f)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            kwargs[into] = cls(**{n: kwargs.pop(n) for n in names})
            return f(*args, **kwargs)

        wrapper.collected_params = names  # type: ignore[attr-defined]
        wrapper.collected_into = (into, cls.__name__)  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return apply


def string_opts(f: F) -> F:
    """--mu, --mu-tilde and --length: the string's parameters (StringParams)."""
    return mu_opt(mu_tilde_opt(length_opt(f)))
