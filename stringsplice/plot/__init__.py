"""Figures of stringsplice files, with matplotlib's Figure API (no pyplot).

One module per kind of file, each with ``figures(contents) -> {name: Figure}``:
:mod:`.solve` (the paper's Figures 1-3), :mod:`.sweep` (E, c, d^2 against the kink) and
:mod:`.simulate` (the chain over the pseudosolution); :mod:`.animate` makes a GIF;
:mod:`.style` holds the look they share and :func:`save`.

A new file kind plugs in with ``RENDERERS[kind] = function(contents) -> {name: Figure}``.
"""

from __future__ import annotations

from collections.abc import Callable

from matplotlib.figure import Figure

from ..io.reader import Contents
from . import compare, simulate, solve, sweep
from .animate import GHOSTS, animate, can_animate
from .solve import (
    arrow_positions,
    figure1_frame,
    reversals,
    snapshots_figure,
    stress_curvature_figure,
    trajectory_figure,
)
from .style import CMAP, FORMATS, label, save, snapshot_indices, style, units_tex
from .sweep import closeup_mask, sweep_figure

#: kind -> function returning {figure name: Figure}.
RENDERERS: dict[str, Callable[[Contents], dict[str, Figure]]] = {
    "solve": solve.figures,
    "sweep": sweep.figures,
    "simulate": simulate.figures,
    "compare": compare.figures,
}

__all__ = [
    "CMAP", "FORMATS", "GHOSTS", "RENDERERS", "animate", "arrow_positions", "can_animate",
    "closeup_mask", "figure1_frame", "label", "reversals", "save", "snapshot_indices",
    "snapshots_figure", "stress_curvature_figure", "style", "sweep_figure",
    "trajectory_figure", "units_tex",
]
