"""The work-precision figure: time per kink against the largest error, per method."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .baseline import EPS


def work_precision(points: dict[str, tuple[float, float]], path: Path) -> None:
    """Write the figure of ``points`` (name -> (seconds per kink, max relative error))."""
    fig = Figure(figsize=(6, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for name, (t, e) in points.items():
        ax.loglog(t, max(e, 1e-60), "o", ms=8, label=name)
        ax.annotate(name, (t, max(e, 1e-60)), textcoords="offset points", xytext=(6, 4),
                    fontsize=8)
    times = [t for t, _ in points.values()]
    ax.set_xlim(min(times) / 3, max(times) * 300)  # room for the labels on the right
    ax.axhline(EPS, color="0.6", lw=0.8, ls="--")
    ax.text(ax.get_xlim()[1] / 1.5, EPS * 30, "machine epsilon", fontsize=8, color="0.4",
            ha="right")
    ax.set_xlabel("time per kink (s)")
    ax.set_ylabel("max relative error in c, d², φe, E")
    ax.set_title("Work-precision: splice solver", fontsize=10)
    fig.savefig(path, dpi=120)
