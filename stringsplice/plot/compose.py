"""The paper's figures as the paper composes them, from several solve files.

* :func:`figure1` — Figure 1: a 2 x 2 grid, stress (top) over curvature (bottom), the
  continuous-tangent file (left) against the kinked one (right), each at its own
  t = T_half/5 (the caption's t = sqrt(mu_tilde/(c^2+1))/5 for L = 1).
* :func:`figure2` — Figure 2: four panels, snapshots and splice-point trajectory of the
  continuous file (top) and of the kinked one (bottom), all on one scale ("all images
  have the same scale": the four axes share both limits, at equal aspect).
* :func:`figure3` — Figure 3: snapshots and trajectory of the pulled file, one scale.

``COMPOSED[name] = (function, number of files)``; the CLI's ``plot --figure`` uses it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.figure import Figure

from ..io.reader import Contents
from .solve import (
    MissingInstant,
    figure1_frame,
    instant_text,
    pieces_legend,
    profile_panel,
    require_figure1_instant,
    snapshots_figure,
    snapshots_panel,
    time_colorbar,
    time_norm,
    trajectory_panel,
)
from .style import (
    HALF,
    PANEL_WIDTH,
    fit_to_aspect,
    half_text,
    label,
    params_text,
    style,
    units,
)


class CompositionError(MissingInstant):
    """Files that cannot make the figure asked for (wrong kind, fields or count)."""


def _need(files: Sequence[Contents], n: int, figure: str, groups: dict[str, tuple[str, ...]],
          what: str) -> None:
    if len(files) != n:
        raise CompositionError(f"{figure} takes {n} solve file(s) ({what}), got {len(files)}")
    for c in files:
        if c.kind != "solve":
            raise CompositionError(f"{figure}: {c.path.name} is a {c.kind!r} file, not solve")
        for g, names in groups.items():
            lacking = [n_ for n_ in names if n_ not in c.groups.get(g, {})]
            if lacking:
                raise CompositionError(
                    f"{figure}: {c.path.name} lacks {g}/{', '.join(lacking)} (write it with "
                    "stringsplice solve --fields snapshots,splice,stress,curvature)")


def _row_title(c: Contents) -> tuple[str, str]:
    """(``continuous tangents`` or ``kink 0.4444 rad``, then c, d^2, E and any
    non-default mu, mu_tilde, L): two lines of a panel title."""
    kink = float(c.attrs["kink"])
    kind = "continuous tangents" if kink == 0 else f"kink {kink:.4g} rad"
    rest = params_text(c).split(", ", 1)[1]  # params_text starts with the kink
    return kind, rest


def figure1(files: Sequence[Contents], numbered: bool = False) -> Figure:
    """Figure 1 from [continuous, kinked]: (a) sigma and (c) kappa of the first, (b) sigma
    and (d) kappa of the second, each at its own t = T_half/5 (MissingInstant if a file
    has no snapshot there). A journal numbers its figures and sets the caption: the
    image says "Figure 1: ..." above the panels only if ``numbered``."""
    _need(files, 2, "figure1", {"snapshots": ("sigma", "kappa")},
          "continuous tangents first, then kinked")
    for c in files:
        require_figure1_instant(c)
    with style():
        fig = Figure(figsize=(2 * PANEL_WIDTH + 0.8, 5.6), layout="constrained")
        axes = fig.subplots(2, 2, sharex=True)
        for col, c in enumerate(files):
            i = figure1_frame(c)
            for row, name in enumerate(("sigma", "kappa")):
                letter = "abcd"[2 * row + col]
                # the row's file and instant once, above the stress; the curvature below
                # needs only its letter (its y label names it)
                kind, rest = _row_title(c)
                head = (f"({letter}) {kind}, {instant_text(c, i)}\n{rest}" if row == 0
                        else f"({letter})")
                profile_panel(axes[row, col], c, name, i, head)
            axes[1, col].set_xlabel(label("s", units(c, "snapshots", "s")))
        # lower right: the stress rises to the right, so the corner under it is empty
        axes[0, 0].legend(loc="lower right", frameon=False)
        if numbered:
            fig.suptitle(rf"Figure 1: stress $\sigma$ and curvature $\kappa$ at "
                         rf"$t = {HALF}/5$, continuous tangents (left) and kinked (right)")
    return fig


def _shared_limits(files: Sequence[Contents]) -> tuple[float, float, float, float]:
    xs = np.concatenate([np.ravel(c.groups["snapshots"]["x"]) for c in files]
                        + [c.groups["splice"]["x"] for c in files])
    ys = np.concatenate([np.ravel(c.groups["snapshots"]["y"]) for c in files]
                        + [c.groups["splice"]["y"] for c in files])
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    pad = 0.04 * max(float(np.ptp(xs)), float(np.ptp(ys)), 1e-12)
    return (float(xs.min()) - pad, float(xs.max()) + pad,
            float(ys.min()) - pad, float(ys.max()) + pad)


def figure2(files: Sequence[Contents], numbered: bool = False) -> Figure:
    """Figure 2 from [continuous, kinked]: (a) snapshots and (b) trajectory of the first,
    (c) and (d) of the second; all four panels on one scale, coloured by t/T_half
    ("Figure 2: ..." above them only if ``numbered``)."""
    _need(files, 2, "figure2", {"snapshots": ("x", "y"), "splice": ("x", "y")},
          "continuous tangents first, then kinked")
    x0, x1, y0, y1 = _shared_limits(files)
    box = (y1 - y0) / (x1 - x0)
    w = PANEL_WIDTH - 0.5
    with style():
        fig = Figure(figsize=(2 * w + 1.6, 2 * w * box + 1.9), layout="constrained")
        axes = fig.subplots(2, 2, sharex=True, sharey=True)
        for row, c in enumerate(files):
            a, b = axes[row]
            idx = snapshots_panel(a, c, time_norm(c))
            t = c.groups["snapshots"]["t"]
            trajectory_panel(b, c, time_norm(c), t[idx], "trajectory")
            T = float(c.attrs["half_window"])
            kind, rest = _row_title(c)
            # two lines in every panel, so both rows' titles and boxes line up
            a.set_title(f"({'ac'[row]}) {kind}, {idx.size} snapshots\n{rest}", loc="left")
            b.set_title(f"({'bd'[row]}) splice-point trajectory (clockwise)\n"
                        f"{half_text(T)}", loc="left")
            a.set_ylabel(label("y", units(c, "snapshots", "y")))
        # under the panels, in one row: the snapshots leave no corner free of them
        pieces_legend(fig, loc="outside lower center", ncols=3)
        for ax in axes.ravel():
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_aspect("equal", adjustable="box")
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.tick_params(labelbottom=True)  # the top row's x ticks read too
        for ax in axes[1]:
            ax.set_xlabel(label("x", units(files[1], "snapshots", "x")))
        time_colorbar(fig, list(axes.ravel()), shrink=0.6)
        if numbered:
            fig.suptitle(rf"Figure 2: snapshots over $-{HALF} \leq t \leq {HALF}$ and the "
                         "splice point's path,\ncontinuous (top) and kinked (bottom), all "
                         "four panels on one scale")
        fit_to_aspect(fig)  # no empty band between the rows
    return fig


def figure3(files: Sequence[Contents], numbered: bool = False) -> Figure:
    """Figure 3 from [pulled]: snapshots and trajectory on one scale (and the stretch where
    the splice point turns back, enlarged); the title starts "Figure 3:" only if
    ``numbered``."""
    _need(files, 1, "figure3", {"snapshots": ("x", "y"), "splice": ("x", "y")},
          "the pulled scene")
    fig = snapshots_figure(files[0])
    if numbered:
        with style():
            fig.suptitle("Figure 3: " + str(fig.get_suptitle()))
    return fig


#: name -> (function, number of files it takes, the scenes it takes them from).
COMPOSED: dict[str, tuple[Callable[[Sequence[Contents], bool], Figure], int,
                          tuple[str, ...]]] = {
    "figure1": (figure1, 2, ("sym", "none", "custom")),
    "figure2": (figure2, 2, ("sym", "none", "custom")),
    "figure3": (figure3, 1, ("pull",)),
}


def inputs(name: str, files: Sequence[Contents]) -> list[Contents]:
    """The files figure ``name`` is drawn from, in the order given: all of them if they are
    as many as it takes, else those of its scenes (Figures 1 and 2 the symmetric ones,
    Figure 3 the pulled one), so that one list of inputs makes all three figures."""
    _, count, scenes = COMPOSED[name]
    if len(files) == count:
        return list(files)
    return [c for c in files if c.kind == "solve" and c.attrs.get("scene") in scenes]


def off_scene(name: str, files: Sequence[Contents]) -> list[Contents]:
    """The files figure ``name`` would draw that are not of its scenes (a ``sym`` file as
    Figure 3, the pulled scene's): drawn as they are, but the figure is not the paper's."""
    scenes = COMPOSED[name][2]
    return [c for c in inputs(name, files) if c.attrs.get("scene") not in scenes]


def compose(name: str, files: Sequence[Contents], numbered: bool = False) -> Figure:
    """Figure ``name`` from :func:`inputs` ``(name, files)``. ``numbered``: the image says
    "Figure N: ..." (by default it does not: a journal numbers its figures and sets the
    caption itself)."""
    return COMPOSED[name][0](inputs(name, files), numbered)
