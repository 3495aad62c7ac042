"""The chain's settings, said once: ``SimulateOptions``, what ``simulate_model`` takes
besides the model and the window, each field declared (``stringsplice.settings``).

A chain setting is one declared field here (its default, bounds, choices, unit, help and
meaning) plus its use in the engine: the command line's options of ``simulate``,
``compare --chain`` and ``sweep --simulate``, their checks, the names table's rows, the
summaries and the files' attributes all come from the declaration (docs/architecture.md,
"Adding a setting"). Light: no numpy at import (the command line reads the declarations
while it parses; the chain's own check, that a graded chain is long enough, loads
``stringsplice.chain`` when an object is made).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any, Literal

from .errors import ParameterError, plain
from .integrators.protocol import Integrator
from .integrators.registry import DEFAULT_INTEGRATOR, as_integrator, described
from .settings import check_declared, declared, recorded, setting

EndMass = Literal["half", "full"]
StartModel = Literal["mass", "links"]
TowedEnd = Literal["hinge", "clamped"]
DragLaw = Literal["linear", "quadratic"]
#: Links in the chain, for every command and the library alike.
DEFAULT_N = 400
DEFAULT_FRAMES = 101
#: Uniform links by default (docs/simulation.md measures graded ones).
DEFAULT_GRADING = 0.0
DEFAULT_START: StartModel = "mass"
DEFAULT_END_MASS: EndMass = "half"
#: Who owns the chain's settings (an integrator's are owned by their integrators).
CHAIN = "chain"


def check_frames(frames: object) -> int:
    """``frames`` as an int of at least 2, or ParameterError."""
    if isinstance(frames, bool) or not isinstance(frames, numbers.Integral) or frames < 2:
        raise ParameterError(f"frames must be an integer of at least 2, got {plain(frames)}")
    return int(frames)


@dataclass(frozen=True)
class SimulateOptions:
    """The chain's settings, checked when made (``Chain`` checks a graded chain's length).

    ``n`` links, ``frames`` recorded instants (or the increasing instants ``times``), the
    ``integrator`` with its settings (``Rattle()``, ``DOP853(rtol, atol)``), ``grading``,
    ``start`` ("mass" or "links") and ``end_mass`` ("half" or "full"). The declared fields
    (``chain_settings()``) are the chain's options on the command line.
    """

    n: int = setting(DEFAULT_N, kind="int", low=2, owners=(CHAIN,),
                     help="Links in the chain, at most 10^4 (a run costs O(N^2)).",
                     meaning="links in the chain")
    frames: int = DEFAULT_FRAMES
    integrator: Integrator = DEFAULT_INTEGRATOR
    grading: float = setting(
        DEFAULT_GRADING, low=0.0, high=1.0, owners=(CHAIN,),
        why="0: uniform links; g: links ~ sqrt(s) for s < g L",
        help="Links shrink like sqrt(s) toward the free end over s < GRADING L, "
             "0 <= GRADING <= 1 (0: uniform links).",
        meaning="links ~ sqrt(s) for s < grading L (0: uniform)")
    start: StartModel = setting(
        DEFAULT_START, kind="choice", choices=("mass", "links"), unit="", owners=(CHAIN,),
        help="Make the start's velocity consistent with rigid links by impulsive tensions "
             "(mass: the mass-metric projection) or per link (links: keep each link's "
             "normal relative velocity).",
        meaning="how the start's velocity was made consistent with rigid links")
    end_mass: EndMass = setting(
        DEFAULT_END_MASS, kind="choice", choices=("half", "full"), unit="", owners=(CHAIN,),
        help="Mass of the end nodes: half (mu h / 2, second order) or full (mu h, first "
             "order).",
        meaning="end nodes' masses (half: mu h / 2)")
    times: tuple[float, ...] | None = field(default=None)
    # the elastic rod (issue 29; module ``forces``): by default the flexible, inextensible
    # chain with a hinged towed end, and then recorded nowhere (``recorded``)
    bending: float = setting(
        0.0, low=0.0, owners=(CHAIN,), unit="M L^3 tau^-2", metavar="EI", group="elastic",
        why="0: perfectly flexible",
        help="Bending stiffness EI >= 0, in mu L^3 tau^-2 (0: perfectly flexible). "
             "Explicit: the step shrinks to about h^2 / (4 sqrt(EI/mu)).",
        meaning="bending stiffness EI (0: perfectly flexible)")
    towed_end: TowedEnd = setting(
        "hinge", kind="choice", choices=("hinge", "clamped"), unit="", owners=(CHAIN,),
        group="elastic",
        help="With --bending: hinge (moment-free) or clamped (the last link held toward "
             "--clamp-angle, or the tow's velocity).",
        meaning="the towed end: hinge (moment-free) or clamped")
    clamp_angle: float | None = setting(
        None, unit="rad", owners=(CHAIN,), metavar="RAD", group="elastic",
        help="The clamped end's direction, rad (the chain's tangent toward the towed end; "
             "default: along the tow's velocity).",
        meaning="the clamped end's direction (absent: the tow's velocity)")
    stretch: float | None = setting(
        None, low=0.0, low_open=True, owners=(CHAIN,), unit="M L tau^-2", metavar="EA",
        group="elastic", integrators=("rattle",), why="absent: inextensible",
        help="Axial stiffness EA > 0, in mu L tau^-2 (default: inextensible). Links "
             "become springs, integrated by velocity Verlet (rattle) at steps below "
             "h / sqrt(EA/mu).",
        meaning="axial stiffness EA (absent: inextensible)")
    # the loads (issue 30; module ``loads``): none by default, and then recorded nowhere
    tip_mass: float = setting(
        0.0, low=0.0, owners=(CHAIN,), unit="M", metavar="M", group="loads",
        why="0: none",
        help="A point mass M >= 0 at the free end s = 0, in mass units (M = mu L is the "
             "chain's own; 0: none).",
        meaning="point mass at the free end (0: none)")
    drag_normal: float = setting(
        0.0, low=0.0, owners=(CHAIN,), unit="M L^-1 tau^-1",
        metavar="CN", group="loads", integrators=("rattle",), why="0: none",
        help="Drag across the chain per unit length, -CN |w_n|^p w_n on the velocity "
             "relative to --flow, p = 0 (linear) or 1 (quadratic) (0: none).",
        meaning="normal drag coefficient CN (0: none; its unit is the linear law's, "
                "M L^-2 for quadratic)")
    drag_tangent: float = setting(
        0.0, low=0.0, owners=(CHAIN,), unit="M L^-1 tau^-1",
        metavar="CT", group="loads", integrators=("rattle",), why="0: none",
        help="Drag along the chain per unit length, -CT |w_t|^p w_t (0: none).",
        meaning="tangential drag coefficient CT (0: none; its unit is the linear law's, "
                "M L^-2 for quadratic)")
    drag_law: DragLaw = setting(
        "linear", kind="choice", choices=("linear", "quadratic"), unit="", owners=(CHAIN,),
        group="loads",
        help="With --drag-normal/--drag-tangent: linear (force ~ w) or quadratic "
             "(force ~ |w| w).",
        meaning="drag law: linear or quadratic in the relative velocity")
    flow: str | None = setting(
        None, kind="text", unit="L tau^-1", owners=(CHAIN,), metavar="VX,VY", group="loads",
        help="A uniform flow the drag acts against, VX,VY (default: still air).",
        meaning="uniform flow the drag is relative to (absent: none)")
    density: str | None = setting(
        None, kind="text", unit="", owners=(CHAIN,), metavar="FORM", group="loads",
        help="The line density along the string, s from the free end: linear:M0:M1 "
             "(mu (M0 + (M1 - M0) s/L)), power:A (mu (s/L)^A), or a file of columns s,mu "
             "(s/L from 0 to 1, mu(s)/mu; linear between rows) (default: uniform mu).",
        meaning="line density along the string (absent: uniform)")

    def __post_init__(self) -> None:
        check_declared(self)
        from .chain import Chain

        chain = Chain(self.n, 1.0, 1.0, self.end_mass, self.grading, 0.0, **self.elastic(),
                      **self.loads())
        object.__setattr__(self, "n", chain.n)
        object.__setattr__(self, "grading", chain.grading)
        for k in self.elastic():
            object.__setattr__(self, k, getattr(chain, k))
        object.__setattr__(self, "frames", check_frames(self.frames))
        object.__setattr__(self, "integrator", as_integrator(self.integrator))

    def elastic(self) -> dict[str, Any]:
        """The elastic rod's settings as ``Chain``'s keyword arguments."""
        return {s.name: getattr(self, s.name) for s in chain_settings() if s.group == "elastic"}

    def loads(self) -> dict[str, Any]:
        """The loads' settings (drag, a tip mass) as ``Chain``'s keyword arguments."""
        return {s.name: getattr(self, s.name) for s in chain_settings() if s.group == "loads"}

    def chain_values(self) -> dict[str, Any]:
        """The declared chain settings by name (``chain_settings()``)."""
        return {s.name: getattr(self, s.name) for s in chain_settings()}

    def kwargs(self) -> dict[str, Any]:
        """The keyword arguments of ``simulate_model``."""
        return {**self.chain_values(), "frames": self.frames, "integrator": self.integrator,
                "times": self.times}

    def described(self) -> dict[str, Any]:
        """The settings as plain values, for JSON and file attributes: the integrator as
        its name and its own settings only (``integrators.described``), the elastic rod's
        only where given (``chain_recorded``)."""
        values = chain_recorded(self)
        out: dict[str, Any] = {"n": values.pop("n"), "frames": self.frames,
                               **described(self.integrator), **values}
        if self.times is not None:
            out["times"] = list(self.times)
        return out


def chain_settings() -> tuple[Any, ...]:
    """The chain's declared settings (``stringsplice.settings.Setting``), in order."""
    return declared(SimulateOptions, owner=CHAIN)


def chain_recorded(obj: object) -> dict[str, Any]:
    """The chain settings of ``obj`` (a ``SimulateOptions`` or a ``chain.Chain``: the
    attributes by name) as summaries and files record them (``settings.recorded``: the
    elastic rod's only where one is given)."""
    decls = [s for s in chain_settings() if hasattr(obj, s.name)]
    return recorded(decls, {s.name: getattr(obj, s.name) for s in decls})


def runs_under(obj: object, integrator: str) -> bool:
    """Whether ``integrator`` can run the chain settings of ``obj`` (a ``SimulateOptions``
    or a ``chain.Chain``): each setting declared for some integrators only (drag, a
    stretch: ``Setting.integrators``) at its default unless ``integrator`` is among them.
    A free or pulled towed end is the tow's, not the chain's (``loads.check_free``)."""
    return all(not s.integrators or integrator in s.integrators
               or getattr(obj, s.name, s.default) == s.default for s in chain_settings())


def elastic_recorded(obj: object) -> dict[str, Any]:
    """Only the elastic rod's settings of ``obj`` as recorded (``chain_recorded``)."""
    return {k: v for k, v in chain_recorded(obj).items()
            if k in {s.name for s in chain_settings() if s.group == "elastic"}}


def loads_recorded(obj: object) -> dict[str, Any]:
    """Only the loads' settings of ``obj`` as recorded (``chain_recorded``: none unless
    one is given; a flow as its text "VX,VY")."""
    out = {k: v for k, v in chain_recorded(obj).items()
           if k in {s.name for s in chain_settings() if s.group == "loads"}}
    if isinstance(out.get("flow"), tuple):
        out["flow"] = ",".join(repr(float(x)) for x in out["flow"])
    return out
