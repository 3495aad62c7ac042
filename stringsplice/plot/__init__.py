"""Figures of stringsplice files, with matplotlib's Figure API (no pyplot).

One module per kind of file, each with ``figures(contents) -> {name: Figure}``:
:mod:`.solve` (Figures 1-3 of one file), :mod:`.sweep` (E, c, d^2 against the kink) and
:mod:`.simulate` (the chain over the pseudosolution); :mod:`.compose` lays several files
out as the paper does (Figure 1: 2 x 2; Figure 2: four panels on one scale);
:mod:`.animate` makes a GIF (or an MP4 with ffmpeg) of a solve or simulate file;
:mod:`.style` holds the look they share and :func:`save`.

A new file kind plugs in with ``RENDERERS[kind] = function(contents) -> {name: Figure}``.
:func:`figures` draws a file's contents, or from memory a ``Simulation``, a ``Comparison``
(with its model) or a sweep's contents (``io.memory.sweep_contents``), the same figures.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from matplotlib.figure import Figure

from ..io.reader import Contents
from . import compare, simulate, solve, sweep, tow
from .animate import (
    GHOSTS,
    MOVIE_FORMATS,
    animate,
    can_animate,
    default_fps,
    ffmpeg_available,
    frame_count,
)
from .compose import COMPOSED, CompositionError, compose, figure1, figure2, figure3
from .solve import (
    MissingInstant,
    arrow_positions,
    figure1_frame,
    has_figure1_instant,
    missing_instant_message,
    reversals,
    snapshots_figure,
    stress_curvature_figure,
    trajectory_figure,
)
from .style import (
    CMAP,
    FORMATS,
    HALF,
    MARK,
    drawn_by_plot,
    label,
    save,
    snapshot_indices,
    style,
    units_tex,
)
from .sweep import closeup_mask, sweep_figure

#: kind -> function returning {figure name: Figure}.
RENDERERS: dict[str, Callable[[Contents], dict[str, Figure]]] = {
    "solve": solve.figures,
    "sweep": sweep.figures,
    "simulate": simulate.figures,
    "compare": compare.figures,
    "tow": tow.figures,
}



def figures(obj: Any, model: Any = None, chain: Any = None) -> dict[str, Figure]:
    """{name: Figure} of ``obj``: a file's ``Contents`` (``io.read``), or from memory a
    ``Simulation`` (of ``model``, rebuilt from it if None) or a ``Comparison`` of
    ``model`` (with our ``chain``'s ``ChainComparison``), drawn as their files are."""
    from ..compare import Comparison
    from ..io.compare import compare_contents
    from ..io.simulate import simulation_contents
    from ..simulate import Simulation

    if isinstance(obj, Simulation):
        obj = simulation_contents(obj, model)
    elif isinstance(obj, Comparison):
        if model is None:
            raise TypeError("figures(comparison, model): a Comparison needs its model")
        obj = compare_contents(obj, model, chain)
    if not isinstance(obj, Contents):
        raise TypeError(f"cannot draw a {type(obj).__name__}: give a file's Contents, a "
                        "Simulation or a Comparison")
    return RENDERERS[obj.kind](obj)


__all__ = [
    "CMAP", "COMPOSED", "FORMATS", "GHOSTS", "HALF", "MARK", "MOVIE_FORMATS", "RENDERERS",
    "CompositionError", "MissingInstant", "animate", "arrow_positions", "can_animate",
    "closeup_mask", "compose", "default_fps", "drawn_by_plot", "ffmpeg_available",
    "figure1", "figure1_frame", "figure2", "figure3", "figures", "frame_count",
    "has_figure1_instant", "label",
    "missing_instant_message", "reversals", "save", "snapshot_indices",
    "snapshots_figure", "stress_curvature_figure", "style", "sweep_figure",
    "trajectory_figure", "units_tex",
]
