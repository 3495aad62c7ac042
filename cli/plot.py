"""``stringsplice plot``: the paper's figures from files written by solve, sweep, simulate.

validate (options, the output directory) -> read (the files, or a composition config's
inputs) -> plan (every target, refused before anything is written) -> emit (figures, then
the animation).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from .config import typed
from .errors import handle_errors
from .main import SHORT_HELP
from .options import force_opt

#: The paper's figures composed from several files (stringsplice.plot.compose.COMPOSED).
COMPOSED = ("figure1", "figure2", "figure3")
#: What --only accepts besides the figures' names: the animation.
MOTION = ("motion", "gif", "mp4")
#: Keys of a composition config (configs/paper-figures.toml).
LAYOUT_KEYS = ("figures", "inputs")


class FigureList(click.ParamType):
    """Comma-separated names (``figure1,figure2``)."""

    name = "names"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> tuple[str, ...]:
        if isinstance(value, tuple):
            return value
        items = tuple(v.strip() for v in str(value).split(",") if v.strip())
        if not items:
            self.fail("name at least one", param, ctx)
        return items


@click.command(short_help=SHORT_HELP["plot"])
@click.argument("files", nargs=-1, type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--output", "outdir", type=click.Path(file_okay=False), default=".",
              show_default=True,
              help="Directory to write the figures into (made, with its parents, if missing).")
@click.option("--format", "fmt", type=click.Choice(["png", "pdf", "svg"]), default="png",
              show_default=True, help="Image format of the figures.")
@click.option("--figure", "composed", type=FigureList(), default=None,
              help="Compose the paper's figures from FILES in the paper's order, "
                   "comma-separated: figure1 (2x2 stress over curvature: continuous file, "
                   "then kinked), figure2 (four panels on one scale: the same two files), "
                   "figure3 (the pulled file).")
@click.option("--config", "layout", type=click.Path(exists=True, dir_okay=False),
              default=None,
              help="A composition config (TOML: figures = [...], inputs = [...]), each input "
                   "a solve file or a solve config, solved on the fly; paths relative to it.")
@click.option("--numbered", is_flag=True, default=False,
              help="Write \"Figure N: ...\" above a composed figure (--figure, --config). "
                   "Off by default: a journal numbers figures and sets the caption itself.")
@click.option("--animate", is_flag=True, default=False,
              help="Also animate the motion, one frame per snapshot (solve and simulate "
                   "files).")
@click.option("--only", type=FigureList(), default=None,
              help="Write only these, comma-separated figure names (snapshots, "
                   "stress-curvature, sweep, simulation, diagnostics, figure1, ...) or "
                   "motion/gif (the animation alone; implies --animate).")
@click.option("--movie", type=click.Choice(["gif", "mp4"]), default="gif", show_default=True,
              help="Format of the animation: gif (Pillow, always works) or mp4 (matplotlib's "
                   "ffmpeg writer; needs ffmpeg on PATH).")
@click.option("--dpi", type=click.IntRange(min=20, max=1200), default=150, show_default=True,
              help="Resolution of png figures (and of the animation, 100 dpi when not given).")
@click.option("--fps", type=click.IntRange(min=1, max=50), default=None,
              help="Frames per second of the animation [default: frames / 4 s, 2 to 25].")
@force_opt
@click.pass_context
@handle_errors
def plot(ctx: click.Context, files: tuple[str, ...], outdir: str, fmt: str,
         composed: tuple[str, ...] | None, layout: str | None, numbered: bool, animate: bool,
         only: tuple[str, ...] | None, movie: str, dpi: int, fps: int | None,
         force: bool) -> None:
    """Render what FILES hold, into DIR (-o), as STEM-<figure>.FORMAT per file:

    \b
    solve files:    STEM-snapshots          snapshots and splice-point trajectory
                    STEM-stress-curvature   sigma and kappa at t = T_half/5
                    STEM-motion.gif         with --animate
    sweep files:    STEM-sweep              E, c and d^2 against kink (sweep.h5: sweep)
    simulate files: STEM-simulation, STEM-diagnostics, STEM-motion.gif (--animate)

    With --figure (or --config), the paper's figures composed as the paper lays them out,
    as figure1.FORMAT, figure2.FORMAT, figure3.FORMAT. The paths written are printed, one
    per line. A figure plot drew before (its metadata says "stringsplice plot") is redrawn
    in place, so a figure can be iterated on without --force; any other existing file of
    that name is replaced only with --force. An animation shows its frames' progress on
    stderr.

    \b
    Examples:
      stringsplice plot out.h5 -o figures
      stringsplice plot continuous.h5 kinked.h5 --figure figure1,figure2 -o figures
      stringsplice plot --config configs/paper-figures.toml -o figures
      stringsplice plot sim.h5 --only gif
      stringsplice plot kinked.h5 --animate --movie mp4 --fps 12
    """
    animate = animate or bool(only and set(only) & set(MOTION))
    if numbered and not (composed or layout):
        raise click.UsageError("'--numbered' numbers the composed figures: give --figure "
                               "or --config too.")
    directory = _validate(ctx, files, composed, layout, animate, movie, outdir)
    from stringsplice.io import read

    if animate:
        for f in files:
            check_animate(f)
    if layout is not None:
        composed, contents = _read_layout(layout, composed)
    else:
        contents = [read(f) for f in files]
    figures = render(contents, composed, animate, numbered)
    directory = output_dir(directory)  # made only now: a failed input leaves no empty DIR
    targets = plan(directory, contents, figures, fmt, animate, movie, only, force)
    gif_dpi = dpi if typed(ctx, "dpi") else 100  # an animation's frames are large at 150
    emit(contents, figures, targets, fmt, dpi, gif_dpi, fps, force)


#: GIF frames at most: each is kept in memory until the GIF is written (0.5 MB at 100 dpi)
#: and costs about 35 ms, so 1000 frames take about 35 s and 0.5 GB.
MAX_GIF_FRAMES = 1000


def check_animate(file: str) -> None:
    """Refuse --animate, before reading any data, for a file with more frames than
    MAX_GIF_FRAMES (one GIF frame per snapshot, or per simulate frame)."""
    from stringsplice.io import shapes

    kind, found = shapes(file)
    group = {"solve": "snapshots", "simulate": "nodes", "tow": "nodes"}.get(kind)
    nt = found.get(group, {}).get("t", (0,))[0] if group else 0
    if nt > MAX_GIF_FRAMES:
        fix = "solve --frames" if kind == "solve" else "simulate --frames or --times"
        raise click.UsageError(
            f"--animate draws one GIF frame per snapshot and {file} holds {nt}, more than "
            f"{MAX_GIF_FRAMES} (about 35 s and 0.5 GB): write fewer with {fix}")


def _validate(ctx: click.Context, files: tuple[str, ...], composed: tuple[str, ...] | None,
              layout: str | None, animate: bool, movie: str, outdir: str) -> Path:
    """Refuse inconsistent options before reading anything (usage errors, exit 2)."""
    if not animate and typed(ctx, "fps"):
        raise click.UsageError("'--fps' is the animation's frame rate: give --animate too.")
    if not animate and typed(ctx, "movie"):
        raise click.UsageError("'--movie' is the animation's format: give --animate too.")
    if layout is not None and files:
        raise click.UsageError("give FILES or --config (which names its inputs), not both.")
    if layout is None and not files:
        raise click.UsageError("Missing argument 'FILES...' (or a --config naming them).")
    for name in composed or ():
        if name not in COMPOSED:
            raise click.BadParameter(f"unknown figure {name!r}; choose from "
                                     f"{', '.join(COMPOSED)}", param_hint="'--figure'")
    if animate and movie == "mp4":
        from stringsplice.plot import ffmpeg_available

        if not ffmpeg_available():
            raise click.UsageError("--movie mp4 needs ffmpeg (matplotlib's FFMpegWriter "
                                   "found none on PATH); --movie gif needs nothing.")
    if Path(outdir).exists() or Path(outdir).is_symlink():
        return output_dir(outdir)  # checked now; a missing one is made once the inputs drew
    _check_makeable(Path(outdir))
    return Path(outdir)


def _check_makeable(path: Path) -> None:
    """A usage error now, before any input is read, for a missing output directory that
    cannot be made: one whose nearest existing ancestor is not a directory."""
    parent = path.parent
    while not (parent.exists() or parent.is_symlink()) and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise click.BadParameter(f"output directory {str(path)!r} cannot be made: "
                                 f"{str(parent)!r} is not a directory",
                                 param_hint="'-o' / '--output'")


def output_dir(outdir: str | Path) -> Path:
    """The output directory, made if missing (``mkdir -p``) and checked."""
    from stringsplice.io.atomic import OutputPathError, check_output_dir

    try:
        _make_dir(Path(outdir))
        return check_output_dir(outdir)
    except OutputPathError as e:
        raise click.BadParameter(str(e), param_hint="'-o' / '--output'") from None


def _make_dir(path: Path) -> None:
    """Make a missing output directory (and its missing parents), as ``mkdir -p``: the
    README's ``plot ... -o figures`` then works in a fresh checkout. A path that exists
    is left to check_output_dir (a file there is refused by it)."""
    from stringsplice.io.atomic import OutputPathError

    if path.exists() or path.is_symlink():
        return
    try:
        path.mkdir(parents=True)
    except FileExistsError:  # made meanwhile by another process: as good
        pass
    except OSError as e:
        raise OutputPathError(f"output directory {str(path)!r} cannot be made: "
                              f"{e.strerror}") from None


def _read_layout(path: str, composed: tuple[str, ...] | None) -> tuple[Any, list[Any]]:
    """A composition config: its figures (unless --figure chose) and its inputs, read or,
    for a solve config, solved into a temporary file and read."""
    from .config import load_toml

    data = load_toml(path)
    unknown = sorted(set(data) - set(LAYOUT_KEYS))
    if unknown:
        raise click.UsageError(f"config {path}: unknown key {unknown[0]!r} (valid keys: "
                               f"{', '.join(LAYOUT_KEYS)})")
    for key in LAYOUT_KEYS:
        value = data.get(key)
        if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
            raise click.UsageError(f"config {path}: key {key!r} must be a list of strings")
    for name in data["figures"]:
        if name not in COMPOSED:
            raise click.UsageError(f"config {path}: unknown figure {name!r}; choose from "
                                   f"{', '.join(COMPOSED)}")
    base = Path(path).parent
    contents = [_input(path, base / name) for name in data["inputs"]]
    return composed or tuple(data["figures"]), contents


def _input(config: str, path: Path) -> Any:
    """One input of a composition config: a stringsplice file, or a solve config solved
    now (its table and messages kept off the terminal)."""
    import contextlib
    import io
    import tempfile

    from stringsplice.io import read

    if not path.exists():
        raise click.UsageError(f"config {config}: input {str(path)!r} does not exist")
    if path.suffix != ".toml":
        return read(path)
    from .solve import solve as solve_command

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / f"{path.stem}.h5"
        sink = io.StringIO()
        try:
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
                solve_command.main(["--config", str(path), "-o", str(out)],
                                   prog_name="stringsplice solve", standalone_mode=False)
        except click.ClickException as e:  # a usage error in the input stays one (exit 2)
            kind = click.UsageError if isinstance(e, click.UsageError) else click.ClickException
            raise kind(f"config {config}: input {path.name}: {e.format_message()}") from None
        contents = read(out)
    contents.path = path.with_suffix(".h5")  # named for its config in messages and titles
    return contents


def render(contents: list[Any], composed: tuple[str, ...] | None,
           animate: bool, numbered: bool = False) -> dict[tuple[int, str], Any]:
    """(file index, figure name) -> Figure: each file's own figures, or with --figure the
    composed ones (index -1). A file lacking Figure 1's instant is warned about."""
    from stringsplice.plot import RENDERERS, can_animate, compose, has_figure1_instant
    from stringsplice.plot import missing_instant_message as missing
    from stringsplice.plot.compose import COMPOSED, off_scene

    out: dict[tuple[int, str], Any] = {}
    if composed:
        for name in composed:
            for c in off_scene(name, contents):
                want = " or ".join(repr(s) for s in COMPOSED[name][2])
                click.echo(f"warning: {name} is drawn from the {want} scene and {c.path} is "
                           f"{c.attrs.get('scene')!r}: drawn as it is, not the paper's "
                           f"{name}", err=True)
            out[(-1, name)] = compose(name, contents, numbered)
        return out
    stills = [c for c in contents if not can_animate(c)] if animate else []
    if stills and len(stills) == len(contents):  # nothing to animate at all: a usage error
        raise click.UsageError(f"--animate needs snapshots (solve: snapshots/x, y; "
                               f"simulate: nodes), which {stills[0].path} does not hold")
    for c in stills:  # one of several (a compare file among solve files): skipped
        click.echo(f"note: {c.path}: no animation (a {c.kind} file holds no motion to "
                   "animate); its figures are written", err=True)
    for k, c in enumerate(contents):
        renderer = RENDERERS.get(c.kind)
        if renderer is None:
            raise click.ClickException(f"{c.path}: no figures for a {c.kind!r} file")
        figs = renderer(c)
        if "stress-curvature" in figs and not has_figure1_instant(c):
            click.echo(f"warning: {missing(c)}; drawn at the nearest", err=True)
        if not figs and not animate:
            raise click.ClickException(f"{c.path}: holds nothing to plot")
        out.update({(k, name): fig for name, fig in figs.items()})
    return out


def plan(directory: Path, contents: list[Any], figures: dict[tuple[int, str], Any],
         fmt: str, animate: bool, movie: str, only: tuple[str, ...] | None,
         force: bool) -> dict[tuple[int, str], Path]:
    """(file index, name) -> path (``motion``: the animation), restricted to --only, each
    refused before anything is written if it exists and --force was not given."""
    from stringsplice.io.atomic import OutputPathError, check_output_path

    def name(k: int, figure: str) -> str:
        # STEM-figure; a figure named like its file (sweep.h5's sweep) is just STEM
        stem = "" if k < 0 else Path(contents[k].path).stem
        return figure if not stem else stem if stem == figure else f"{stem}-{figure}"

    from stringsplice.plot import can_animate

    targets = {key: directory / f"{name(*key)}.{fmt}" for key in figures}
    if animate:
        for k in range(len(contents)):
            if can_animate(contents[k]):  # render() noted the others
                targets[(k, "motion")] = directory / f"{name(k, 'motion')}.{movie}"
    if only is not None:
        wanted = {"motion" if n in MOTION else n for n in only}
        unknown = wanted - {name for _, name in targets}
        if unknown:
            raise click.BadParameter(
                f"nothing called {sorted(unknown)[0]!r} to write; this run writes "
                f"{', '.join(sorted({n for _, n in targets}))}", param_hint="'--only'")
        targets = {key: p for key, p in targets.items() if key[1] in wanted}
    _refuse_collisions(contents, targets)
    for key, target in targets.items():
        try:
            check_output_path(target, may_replace(target, force))
        except OutputPathError as e:
            # a second `plot F --animate` after `plot F`: the figures are redrawn too
            hint = ("; --animate also redraws the figures: --only gif writes the animation "
                    "alone" if animate and only is None and key[1] != "motion" else "")
            raise click.BadParameter(f"{e}{hint}", param_hint="'-o' / '--output'") from None
    return targets


def _refuse_collisions(contents: list[Any], targets: dict[tuple[int, str], Path]) -> None:
    """Two inputs of the same stem would write the same figure: refused before any is
    written (the second save would find the first's file and fail half-way)."""
    seen: dict[Path, int] = {}
    for (k, _), path in targets.items():
        if path in seen and seen[path] != k:
            raise click.UsageError(
                f"{contents[seen[path]].path} and {contents[k].path} would both be drawn as "
                f"{path}: plot files of different names, or each into its own directory (-o)")
        seen[path] = k


def emit(contents: list[Any], figures: dict[tuple[int, str], Any],
         targets: dict[tuple[int, str], Path], fmt: str, dpi: int, gif_dpi: int,
         fps: int | None, force: bool) -> None:
    """Save every figure, then every animation, as one (``atomic_paths``: a full disk or
    Ctrl-C half-way through leaves none of them, the old files as they were), then print
    each path written."""
    from stringsplice.io.atomic import OutputWriteError, atomic_paths
    from stringsplice.plot import animate as make_movie
    from stringsplice.plot import default_fps, frame_count, save

    keys = sorted(targets, key=lambda key: key[1] == "motion")  # the figures first
    paths = [targets[key] for key in keys]
    # a figure plot drew before is replaced as with --force; any other was refused in plan
    with atomic_paths(paths, [may_replace(p, force) for p in paths]) as temps:
        for key, tmp in zip(keys, temps, strict=True):
            path = targets[key]
            try:
                if key[1] != "motion":
                    save(figures[key], tmp, fmt, dpi=dpi, force=True)
                    continue
                c = contents[key[0]]
                n = frame_count(c)
                rate = default_fps(n) if fps is None else fps
                if n < 30:
                    click.echo(f"note: {path.name}: {n} frames at {rate} fps, one per "
                               f"snapshot in the file; for a smooth one write it with more "
                               f"({MORE_FRAMES.get(c.kind, MORE_FRAMES['simulate'])})",
                               err=True)
                with frame_progress(path.name, n) as report:
                    make_movie(c, tmp, fps=rate, dpi=gif_dpi, force=True,
                               fmt=path.suffix.lstrip("."), progress=report)
            except OutputWriteError as e:  # named for the file meant, not its temporary
                raise OutputWriteError(path, e.error) from None
    for key in keys:
        click.echo(str(targets[key]))


#: How to write a file with more frames, by its kind (a GIF's note).
MORE_FRAMES = {"solve": "stringsplice solve ... --frames 61: about 3 s to render",
               "simulate": "stringsplice simulate ... --frames 61",
               "tow": "stringsplice simulate --tow ... --frames 61"}


def may_replace(path: Path, force: bool) -> bool:
    """Whether ``path`` may be replaced: with --force, or if it is a figure plot drew before
    (figures are derived from the data and redrawn at will; any other file, and every data
    file, is someone's and kept)."""
    from stringsplice.plot import drawn_by_plot

    return force or drawn_by_plot(path)


@contextmanager
def frame_progress(name: str, frames: int) -> Iterator[Callable[[int, int], None]]:
    """The animation's progress on stderr: on a terminal one line, updated at most ten
    times a second and cleared at the end; elsewhere (a log, a pipe) said once."""
    stream = sys.stderr
    if not stream.isatty():
        click.echo(f"drawing {name}: {frames} frames", err=True)
        yield lambda done, total: None
        return
    start, last = time.perf_counter(), [0.0]

    def report(done: int, total: int) -> None:
        now = time.perf_counter()
        if now - last[0] >= 0.1 or done == total:
            last[0] = now
            stream.write(f"\rdrawing {name}: frame {done} of {total}  {now - start:5.1f} s")
            stream.flush()

    try:
        yield report
    finally:
        stream.write("\r\033[K")
        stream.flush()
