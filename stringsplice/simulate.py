"""The real string, simulated: a chain towed by the pseudosolution's own towed end.

The towed end s = L follows the pseudosolution's motion of that point, which for |t| < T lies
on the exact bulk solution (module ``bulk``: position, velocity and acceleration in closed
form, plus the scene's uniform velocity). The chain (module ``chain``) starts at t0 from the
pseudosolution's shape and velocity there, projected onto its constraints, and its motion is
compared with the pseudosolution on the same frames: the nodes s_j = j L/N for positions, the
link midpoints for tensions.

The simulation's parts, one focus each: the window (``window``), the tow
(``pseudotow.PseudosolutionTow``), the pseudosolution's energy (``pseudo_energy``), the
result (``simulation.Simulation``), its numbers by name (``summary.run_summary``) and the
options (``options.SimulateOptions``); this module holds the start (``start_data``) and
the two entry points, ``simulate_model`` and ``simulate``, and names the parts again for
their callers. The module is callable: ``stringsplice.simulate(...)`` calls ``simulate``.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import STARTS, Chain, EndMass, SimulationFailed, StartModel, TowedEnd
from .errors import DomainError, ParameterError, plain
from .integrators import (
    DEFAULT_INTEGRATOR,
    Integrator,
    as_integrator,
    integrator_named,
    owners,
    run_chain,
)
from .model import evenly_spaced
from .options import (
    DEFAULT_END_MASS,
    DEFAULT_FRAMES,
    DEFAULT_GRADING,
    DEFAULT_N,
    DEFAULT_START,
    SimulateOptions,
    check_frames,
)
from .params import StringParams
from .pseudo_energy import pseudo_energy
from .pseudosolution import Pseudosolution
from .pseudotow import PseudosolutionTow
from .simulation import Simulation, compared
from .summary import run_summary
from .window import (
    DEFAULT_START_SPLICE,
    DEFAULT_WINDOW_FRACTION,
    check_time,
    check_window,
    default_window,
)

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT_END_MASS", "DEFAULT_FRAMES", "DEFAULT_GRADING", "DEFAULT_INTEGRATOR",
    "DEFAULT_START", "DEFAULT_N", "DEFAULT_START_SPLICE",
    "DEFAULT_WINDOW_FRACTION",
    "PseudosolutionTow", "Simulation", "SimulateOptions", "SimulationFailed", "check_time",
    "check_window", "compared", "default_window",
    "pseudo_energy", "run_summary", "simulate", "simulate_model", "start_data", "SPLICE_NODE_TOL",
]


#: A node closer to the splice point than this (times L) sits on it: further than the few
#: ulps by which s_m(t0) misses its exact value, nearer than any link's length.
SPLICE_NODE_TOL = 64 * float(np.finfo(np.float64).eps)


def start_data(model: Pseudosolution, s: FloatArray, t0: float) -> dict[str, FloatArray]:
    """The pseudosolution's x, y, vx, vy at the nodes s at t0, the chain's starting data.

    The velocity jumps at the splice point (by (1 - cos kink) ds_m/dt along the tangent and
    more across it). A node that sits on s_m(t0), to within SPLICE_NODE_TOL L, takes the
    mean of the end piece's and the bulk's velocities there. Which side it took before
    depended on the last bits of s_m(t0). The default window puts s_m(t0) = 0.8 L on a node
    whenever N is a multiple of 5, and there kink 0.9 and the float below it started
    differently (docs/simulation.md, "The start").
    """
    f0 = model.evaluate(s, t0, ("x", "y", "vx", "vy"))
    sm = float(model.splice_point(t0))
    on = np.abs(s - sm) <= SPLICE_NODE_TOL * model.params.length
    if t0 != 0 and on.any():
        sj = s[on]
        end = model.evaluate(sj, t0, ("vx", "vy"), piece="end")
        bulk = model.evaluate(sj, t0, ("vx", "vy"), piece="bulk")
        for name in ("vx", "vy"):
            f0[name][on] = 0.5 * (end[name] + bulk[name])
    return f0


def simulate_model(
    model: Pseudosolution,
    *,
    n: int = DEFAULT_N,
    t0: float | None = None,
    t1: float | None = None,
    frames: int = DEFAULT_FRAMES,
    integrator: Integrator | str = DEFAULT_INTEGRATOR,
    grading: float = DEFAULT_GRADING,
    start: StartModel = DEFAULT_START,
    end_mass: EndMass = DEFAULT_END_MASS,
    progress: Callable[[float], None] | None = None,
    times: ArrayLike | None = None,
    bending: float = 0.0,
    towed_end: TowedEnd = "hinge",
    clamp_angle: float | None = None,
    stretch: float | None = None,
    **loads: Any,
) -> Simulation:
    """Simulate an N-link chain towed by ``model``'s towed end from t0 to t1.

    ``t0``/``t1`` default to ``default_window(model)``; ``frames`` evenly spaced instants in
    [t0, t1] (both included) are recorded, or the increasing instants ``times`` (inside
    [t0, t1]; then ``frames`` is ignored). ``integrator`` ``Rattle()`` (default) or
    ``DOP853(rtol, atol)`` (module ``integrators``; a name gives its defaults);
    ``grading`` in [0, 1] (``Chain``); ``start`` "mass" or "links" (``Chain.project``);
    ``bending``, ``towed_end``, ``clamp_angle``, ``stretch``: the elastic rod (``Chain``);
    ``loads``: ``tip_mass``, ``drag_normal``, ``drag_tangent``, ``drag_law``, ``flow``
    (``Chain``, module ``loads``). ``SimulateOptions(...).kwargs()`` gives these, checked.
    Raises ParameterError or DomainError before any work, and SimulationFailed if the
    integrator cannot go on.
    """
    if not isinstance(model, Pseudosolution):  # e.g. Appendix B's StraightSplice
        raise ParameterError(
            f"simulate tows a chain by a Pseudosolution's bulk at s = L, not by a "
            f"{type(model).__name__}: Appendix B's straight splice is not supported (its "
            "motion is singular at t = 0, velocity ~ |t|^(-1/2), which a run across the "
            "window crosses)")
    p = model.params
    chain = Chain(n, p.mu, p.length, end_mass, grading, 0.0, bending, towed_end,
                  clamp_angle, stretch, **loads)
    d0, d1 = default_window(model)
    t0, t1 = check_window(model, d0 if t0 is None else t0, d1 if t1 is None else t1)
    check_frames(frames)
    integrator = as_integrator(integrator)
    if start not in STARTS:
        raise ParameterError(f"start must be one of {STARTS}, got {start!r}")
    tow = PseudosolutionTow(model)
    times = _recorded(t0, t1, frames, times)

    f0 = start_data(model, chain.s, t0)
    st = chain.start(f0["x"], f0["y"], f0["vx"], f0["vy"], start, tow(t0)[1])
    run = run_chain(chain, tow, st.theta, st.omega, t0, t1, t_eval=times,
                    integrator=integrator, progress=progress)
    return compared(model, run, times, st.energy, start, t0)


def _recorded(t0: float, t1: float, frames: int, times: ArrayLike | None) -> FloatArray:
    """The recorded instants: ``frames`` evenly spaced over [t0, t1] (``evenly_spaced``:
    t = 0 exact, where the free end's acceleration error is NaN, not 1 beside it), or
    ``times``."""
    if times is None:
        return evenly_spaced(t0, t1, int(frames))
    at = np.array(times, dtype=np.float64).reshape(-1)
    if at.size < 1 or not np.all(np.isfinite(at)) or np.any(np.diff(at) <= 0):
        raise ParameterError("times must be finite and increasing")
    if at[0] < t0 or at[-1] > t1:
        raise DomainError(f"times must lie in [t0, t1] = [{plain(t0)}, {plain(t1)}]")
    return at


def simulate(
    kink: float = 0.0,
    params: StringParams | None = None,
    scene: str | tuple[float, float] = "sym",
    options: SimulateOptions | None = None,
    **settings: Any,
) -> Simulation:
    """``simulate_model(Pseudosolution.from_kink(kink, params, scene), ...)`` with
    ``options`` (default ``SimulateOptions(**settings)``: n, frames, integrator, grading,
    start, end_mass, times), checked before any work.

    >>> sim = simulate(0.0, n=40, frames=5, integrator=DOP853(1e-6, 1e-6))  # doctest: +SKIP
    """
    if options is None:
        stray = [k for k in settings if owners(k)]
        if stray:
            first = owners(stray[0])[0]
            raise ParameterError(
                f"{stray[0]} is a setting of the {first} integrator: pass "
                f"integrator={type(integrator_named(first)).__name__}({stray[0]}=...)")
        options = SimulateOptions(**settings)
    elif settings:
        raise ParameterError("give options or keyword settings, not both")
    return simulate_model(Pseudosolution.from_kink(kink, params, scene), **options.kwargs())


class _CallableModule(types.ModuleType):
    """This module, callable: ``stringsplice.simulate(...)`` is :func:`simulate` (the
    package's public name for it is the module's own)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Simulation:
        return simulate(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
