"""The study's figures, drawn with matplotlib.figure.Figure (no pyplot state)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .results import Cost, Point

STYLES = {"rattle uniform": ("C0", "o"), "rattle graded 0.5": ("C2", "s"),
          "dop853 uniform": ("C3", "^"), "dop853 graded 0.5": ("C1", "v")}


def work_precision_figure(points: dict[str, list[Point]], path: Path) -> None:
    """Error against wall time, over the window and at t = 0, one column per scene."""
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    axes = fig.subplots(2, len(points), squeeze=False)
    for j, (scene, pts) in enumerate(points.items()):
        for i, (attr, what) in enumerate((("error_window", "over the window"),
                                          ("error_t0", "at t = 0"))):
            ax = axes[i, j]
            for label, (color, marker) in STYLES.items():
                sel = sorted((p for p in pts if p.label == label), key=lambda p: p.n)
                if not sel:
                    continue
                ax.loglog([p.wall_time for p in sel], [getattr(p, attr) for p in sel],
                          color=color, marker=marker, label=label)
                for p in sel:
                    ax.annotate(str(p.n), (p.wall_time, getattr(p, attr)), fontsize=7,
                                xytext=(3, 3), textcoords="offset points")
            ax.set_title(f"{scene}: max_s |X - X_ref| / L {what}")
            ax.set_xlabel("wall time (s)")
            ax.set_ylabel("error")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def cost_figure(costs: dict[str, Cost], path: Path) -> None:
    """RATTLE's wall time and steps against N, with the fitted slopes."""
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    for j, (scene, c) in enumerate(costs.items()):
        ax.loglog(c.ns, c.wall, marker="o", color=f"C{j}",
                  label=f"{scene} wall time, slope {c.wall_slope:.2f}")
        ax.loglog(c.ns, [s / 1e4 for s in c.steps], marker="s", ls="--", color=f"C{j}",
                  label=f"{scene} steps / 1e4, slope {c.steps_slope:.2f}")
    ax.set_xlabel("links N")
    ax.set_ylabel("seconds, or steps / 1e4")
    ax.set_title("RATTLE (uniform chain) over the default window")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)
