"""``stringsplice plot``: the paper's figures from a file written by solve or sweep."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from .config import typed
from .errors import handle_errors
from .options import force_opt


@click.command(short_help="Render the paper's figures from a stringsplice HDF5 file.")
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--output", "outdir", type=click.Path(file_okay=False), default=".",
              show_default=True, help="Existing directory to write the figures into.")
@click.option("--format", "fmt", type=click.Choice(["png", "pdf", "svg"]), default="png",
              show_default=True, help="Image format of the figures.")
@click.option("--animate", is_flag=True, default=False,
              help="Also write a GIF of the motion, one frame per snapshot (solve files).")
@click.option("--dpi", type=click.IntRange(min=20, max=1200), default=150, show_default=True,
              help="Resolution of png figures (and of the GIF, at 100 dpi when not given).")
@click.option("--fps", type=click.IntRange(min=1, max=50), default=5,
              show_default=True, help="Frames per second of the GIF.")
@force_opt
@click.pass_context
@handle_errors
def plot(ctx: click.Context, file: str, outdir: str, fmt: str, animate: bool, dpi: int,
         fps: int, force: bool) -> None:
    """Render what FILE holds, into DIR (-o) as STEM-<figure>.FORMAT:

    \b
    solve files:  STEM-snapshots     snapshots and the splice-point trajectory
                                     (Figure 2 for --scene sym, Figure 3 for pull)
                  STEM-stress-curvature  sigma and kappa at t = T/5 (Figure 1)
                  STEM-motion.gif    with --animate
    sweep files:  STEM-sweep         E, c and d^2 against kink, E's minimum marked

    Each figure appears only if the file holds its data. The paths written are printed,
    one per line. An existing figure is replaced only with --force.

    \b
    Examples:
      stringsplice plot out.h5 -o figures
      stringsplice plot out.h5 -o figures --format pdf --animate
      stringsplice plot sweep.h5
    """
    if not animate and typed(ctx, "fps"):
        raise click.UsageError("'--fps' is the GIF's frame rate: give --animate too.")
    from stringsplice.io.atomic import OutputPathError, check_output_dir

    try:
        directory = check_output_dir(outdir)
    except OutputPathError as e:
        raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None
    from stringsplice.io import read

    if animate:
        check_animate(file)
    contents = read(file)
    figures = render(file, contents, animate)
    targets = plan(file, directory, figures, fmt, animate, force)
    gif_dpi = dpi if typed(ctx, "dpi") else 100  # a GIF's frames are large at 150 dpi
    emit(contents, figures, targets, fmt, dpi, gif_dpi, fps, force)


#: GIF frames at most: each is kept in memory until the GIF is written (0.5 MB at 100 dpi)
#: and costs about 35 ms, so 1000 frames take about 35 s and 0.5 GB.
MAX_GIF_FRAMES = 1000


def check_animate(file: str) -> None:
    """Refuse --animate, before reading any data, for a file with more snapshots than
    MAX_GIF_FRAMES (one GIF frame per snapshot)."""
    from stringsplice.io import shapes

    kind, found = shapes(file)
    nt = found.get("snapshots", {}).get("t", (0,))[0]
    if kind == "solve" and nt > MAX_GIF_FRAMES:
        raise click.UsageError(
            f"--animate draws one GIF frame per snapshot and {file} holds {nt}, more than "
            f"{MAX_GIF_FRAMES} (about 35 s and 0.5 GB): write fewer with solve --frames")


def render(file: str, contents: Any, animate: bool) -> dict[str, Any]:
    """The figures for what the file holds (its kind's renderer), checked non-empty."""
    from stringsplice.plot import RENDERERS, can_animate

    renderer = RENDERERS.get(contents.kind)
    if renderer is None:
        raise click.ClickException(f"{file}: no figures for a {contents.kind!r} file")
    if animate and not can_animate(contents):
        raise click.UsageError(f"--animate needs snapshots (x, y), which {file} does not hold")
    figures: dict[str, Any] = renderer(contents)
    if not figures and not animate:
        raise click.ClickException(f"{file}: holds nothing to plot")
    return figures


def plan(file: str, directory: Path, figures: dict[str, Any], fmt: str, animate: bool,
         force: bool) -> dict[str, Path]:
    """Figure name -> path (``motion``: the GIF), each refused before anything is written
    if it exists and --force was not given."""
    from stringsplice.io.atomic import OutputPathError, check_output_path

    stem = Path(file).stem
    targets = {name: directory / f"{stem}-{name}.{fmt}" for name in figures}
    if animate:
        targets["motion"] = directory / f"{stem}-motion.gif"
    for target in targets.values():
        try:
            check_output_path(target, force)
        except OutputPathError as e:
            raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None
    return targets


def emit(contents: Any, figures: dict[str, Any], targets: dict[str, Path], fmt: str,
         dpi: int, gif_dpi: int, fps: int, force: bool) -> None:
    """Save each figure, then the GIF (with --animate), printing each path as written."""
    from stringsplice.plot import animate as make_gif
    from stringsplice.plot import save

    for name, fig in figures.items():
        save(fig, targets[name], fmt, dpi=dpi, force=force)
        click.echo(str(targets[name]))
    if "motion" in targets:
        make_gif(contents, targets["motion"], fps=fps, dpi=gif_dpi, force=force)
        click.echo(str(targets["motion"]))
