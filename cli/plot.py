"""``stringsplice plot``: the paper's figures from a file written by solve or sweep."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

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
    if not animate and ctx.get_parameter_source("fps") is click.core.ParameterSource.COMMANDLINE:
        raise click.UsageError("'--fps' is the GIF's frame rate: give --animate too.")
    from stringsplice.io.atomic import OutputPathError, check_output_dir, check_output_path

    try:
        directory = check_output_dir(outdir)
    except OutputPathError as e:
        raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None

    from stringsplice.io import read
    from stringsplice.plot import RENDERERS, can_animate, save
    from stringsplice.plot import animate as make_gif

    contents = read(file)
    render = RENDERERS.get(contents.kind)
    if render is None:
        raise click.ClickException(f"{file}: no figures for a {contents.kind!r} file")
    if animate and not can_animate(contents):
        raise click.UsageError(f"--animate needs snapshots (x, y), which {file} does not hold")
    stem = Path(file).stem
    figures = render(contents)
    if not figures and not animate:
        raise click.ClickException(f"{file}: holds nothing to plot")
    targets: dict[str, Any] = {name: directory / f"{stem}-{name}.{fmt}" for name in figures}
    if animate:
        targets["motion"] = directory / f"{stem}-motion.gif"
    for target in targets.values():  # refuse before writing anything
        try:
            check_output_path(target, force)
        except OutputPathError as e:
            raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None
    for name, fig in figures.items():
        save(fig, targets[name], fmt, dpi=dpi, force=force)
        click.echo(str(targets[name]))
    if animate:
        typed = ctx.get_parameter_source("dpi") is click.core.ParameterSource.COMMANDLINE
        gif_dpi = dpi if typed else 100
        make_gif(contents, targets["motion"], fps=fps, dpi=gif_dpi, force=force)
        click.echo(str(targets["motion"]))
