"""The ``stringsplice`` command: one click group, commands loaded only when used.

Each command lives in its own module of this package and imports what it needs (numpy,
h5py, matplotlib, scipy) inside its body, so ``stringsplice --help``, ``--version`` and
usage errors cost about as much as importing click.

To add a command, add one line to COMMANDS: ``"name": "module:function"``, and its line
of ``stringsplice --help`` to SHORT_HELP (the command's ``short_help``).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import sys
from typing import Any

if os.path.basename(sys.argv[0] if sys.argv else "") == "stringsplice":
    # the executable: take over SIGINT and SIGTERM before the slow imports (click), and
    # only note them until main() runs, so an early Ctrl-C is "Aborted!", not a traceback
    from stringsplice.io import atomic as _atomic

    _atomic.install_signal_handlers()
    _atomic.quiet_interrupts()
    _IMPORTING = True

import click  # noqa: E402

from stringsplice._version import __version__

#: name -> "module of stringsplice.cli:click command". One line per command.
COMMANDS: dict[str, str] = {
    "solve": "solve:solve",
    "sweep": "sweep:sweep",
    "plot": "plot:plot",
    "simulate": "simulate:simulate",
    "compare": "compare:compare",
}
#: Each command's line in ``stringsplice --help`` (its ``short_help``, said here so that
#: the group's help imports no command module, nor the declarations their options come
#: from).
SHORT_HELP: dict[str, str] = {
    "solve": "Solve the splice for one kink; optionally write the scene.",
    "sweep": "Solve a grid of kinks and locate the minimum of E.",
    "plot": "Render the paper's figures (and animations) from stringsplice files.",
    "simulate": "Simulate the real string (a chain) and compare it with the pseudosolution.",
    "compare": "Compare anyone's simulation of the string with the pseudosolution.",
}


#: ctx.meta key under which the group keeps its arguments (see output.command_line).
ARGV_KEY = "stringsplice.argv"


#: The exit status for a closed pipe (``stringsplice sweep --csv | head``): 128 + SIGPIPE,
#: what a shell reports for a program that the signal ended, as ``seq``, ``yes`` and
#: ``cat`` do. Nothing is printed.
BROKEN_PIPE_EXIT = 141


class UsageErrorLine(click.ClickException):
    """A usage error shown as one line, ``Error: ...``, exit 2 (click prints the usage and
    a hint first, three lines in all)."""

    exit_code = 2


#: A quoted value longer than ECHO_CUT (longer than any file name) is cut to ECHO_MAX
#: characters and its length (a 52 MB config value was once printed as one line).
ECHO_MAX = 60
ECHO_CUT = 256


def tidy(message: str) -> str:
    """An error message as printed: its first line, numpy scalars as plain numbers (no
    ``np.float64(...)``), and a quoted value longer than ECHO_CUT or a run of more than
    ECHO_MAX + 20 digits cut to its start and its length."""
    import re

    lines = message.splitlines()
    line = lines[0] if lines else message
    line = re.sub(r"np\.(?:float|int|uint|bool)\w*\(([^()]*)\)", r"\1", line)

    def cut(m: re.Match[str]) -> str:
        q, body = m.group(1), m.group(2)
        return f"{q}{body[:ECHO_MAX]}...{q} ({len(body)} characters)"

    line = re.sub(rf"(['\"])([^'\"]{{{ECHO_CUT},}})\1", cut, line)
    return re.sub(rf"[0-9]{{{ECHO_MAX + 20},}}",
                  lambda m: f"{m.group(0)[:20]}...({len(m.group(0))} digits)", line)


def _one_line(e: click.UsageError) -> UsageErrorLine:
    return UsageErrorLine(tidy(e.format_message()))


def _tidied(e: click.ClickException) -> click.ClickException:
    out = click.ClickException(tidy(e.format_message()))
    out.exit_code = e.exit_code  # type: ignore[misc]
    return out


def silence_stdout() -> None:
    """After a broken pipe: point stdout at the null device, so that the interpreter's
    final flush of what is still buffered fails neither loudly nor with exit 120."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (CliRunner)
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, fd)
    finally:
        os.close(null)


class LazyGroup(click.Group):
    """A group whose subcommands are imported on first use (click's documented pattern).

    It also owns two conventions for every command: a usage error is one line (no usage
    text and hint before it), and a closed stdout pipe ends the command quietly with
    BROKEN_PIPE_EXIT.
    """

    def __init__(self, *args: Any, lazy: dict[str, str], **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.lazy = dict(lazy)

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        # the arguments as given, for the files' provenance (sys.argv is not them when the
        # group is invoked in-process, e.g. by click's CliRunner)
        ctx.meta[ARGV_KEY] = list(args)
        return super().parse_args(ctx, args)

    def make_context(self, info_name: str | None, args: list[str],
                     parent: click.Context | None = None, **extra: Any) -> click.Context:
        try:
            return super().make_context(info_name, args, parent, **extra)
        except click.exceptions.NoArgsIsHelpError:
            raise  # bare `stringsplice`: the help text, as click shows it
        except click.UsageError as e:
            raise _one_line(e) from None

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except click.exceptions.NoArgsIsHelpError:
            raise
        except click.UsageError as e:
            raise _one_line(e) from None
        except UsageErrorLine:
            raise
        except click.ClickException as e:
            raise _tidied(e) from None
        except BrokenPipeError:
            silence_stdout()
            raise click.exceptions.Exit(BROKEN_PIPE_EXIT) from None

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(super().list_commands(ctx)) | set(self.lazy))

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The group's list of commands, from SHORT_HELP: no command module imported."""
        rows = [(name, SHORT_HELP[name]) for name in self.list_commands(ctx)
                if name in SHORT_HELP]
        if len(rows) < len(self.list_commands(ctx)):  # one without a line here: click's way
            return super().format_commands(ctx, formatter)
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name in self.lazy:
            module_name, attr = self.lazy[name].split(":")
            try:  # a command's options may come from plugins' integrators
                module = importlib.import_module(f".{module_name}", __package__)
            except ImportError as e:  # a PluginError (then its registry is loaded)?
                registry = sys.modules.get("stringsplice.integrators.registry")
                if registry is None or not isinstance(e, registry.PluginError):
                    raise
                raise click.ClickException(str(e)) from None
            command: click.Command = getattr(module, attr)
            return command
        return super().get_command(ctx, name)


@click.group(name="stringsplice", cls=LazyGroup, lazy=COMMANDS,
             context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="stringsplice",
                      message="%(prog)s %(version)s", help="Show the version and exit.")
def cli() -> None:
    """Free-end pseudosolutions of a moving inextensible string (Hanna & Santangelo,
    "At the end of a moving string"): solve the splice, sweep the kink, plot the paper's
    figures.

    \b
    Examples:
      stringsplice solve --kink 0.44
      stringsplice solve --kink 4/9 -o kinked.h5 && stringsplice plot kinked.h5 -o figures
      stringsplice sweep --from 0 --to 1.5 --num 1000000 -o sweep.h5
      stringsplice solve --help
    """


class _Lost(io.RawIOBase):
    """Where text for a closed stream goes: nowhere, but counted."""

    def __init__(self) -> None:
        super().__init__()
        self.count = 0

    def writable(self) -> bool:
        return True

    def write(self, data: Any) -> int:
        n = len(memoryview(data).cast("B"))
        self.count += n
        return n


#: stdout's and stderr's stand-ins when they were closed at start (``>&-``, ``2>&-``).
LOST: dict[str, _Lost] = {}


def guard_streams() -> None:
    """Make closed standard streams harmless: a closed file descriptor 0, 1 or 2 gets
    the null device (otherwise the next file opened, an HDF5 output, would take its
    number, and a message would land in it), and a closed stdout or stderr becomes a
    stream that drops (and counts) what is written to it. Errors never go to stdout."""
    for fd, name in ((0, "stdin"), (1, "stdout"), (2, "stderr")):
        try:
            os.fstat(fd)
            stream = getattr(sys, name)
            if fd == 1 and getattr(stream, "errors", None) == "strict":
                # a file name that is not text in the locale (PEP 383's surrogates) is
                # printed as its own bytes, as ls prints it, not a UnicodeEncodeError
                with contextlib.suppress(AttributeError, ValueError):
                    stream.reconfigure(errors="surrogateescape")
            continue
        except OSError:
            pass
        null = os.open(os.devnull, os.O_RDONLY if fd == 0 else os.O_WRONLY)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)
        if fd:
            LOST[name] = _Lost()
            setattr(sys, name, io.TextIOWrapper(LOST[name], encoding="utf-8",  # type: ignore[arg-type]
                                                errors="replace", write_through=True))


def _exit_code(code: Any) -> Any:
    """The final exit code: flush stdout (a closed pipe is 141, unless the command's files
    are in place), then a lost interrupt, then output lost to a closed stdout."""
    from stringsplice.io.atomic import interrupt_exit_code, written

    try:
        sys.stdout.flush()  # here, not at interpreter exit, so a closed pipe is caught
    except (BrokenPipeError, OSError, ValueError) as e:
        silence_stdout()
        if code in (0, None) and not written():
            code = BROKEN_PIPE_EXIT if isinstance(e, BrokenPipeError) else 1
    if code == BROKEN_PIPE_EXIT and written():
        code = 0  # the files are the product; only the report was lost (docs/cli.md)
    lost = interrupt_exit_code()
    if lost is not None and code in (0, None):
        # the interrupt's exception was lost and nothing raised it again: still report it
        if lost == 1:
            _say("Aborted!")
        code = lost
    out = LOST.get("stdout")
    if out is not None and out.count and code in (0, None) and not written():
        _say("Error: stdout is closed: the output could not be written")
        code = 1
    return code


def _say(line: str) -> None:
    with contextlib.suppress(OSError, ValueError):
        print(line, file=sys.stderr, flush=True)


def main() -> None:
    """Entry point of the ``stringsplice`` executable."""
    from stringsplice.io.atomic import (
        install_signal_handlers,
        interrupt_exit_code,
        loud_interrupts,
        quiet_interrupts,
    )

    # SIGINT and SIGTERM unwind (temporary files are removed on the way out) and are also
    # remembered; inside h5py they only set the flag (stringsplice/io/atomic.py)
    install_signal_handlers()
    guard_streams()
    code: Any = 0
    try:
        if globals().get("_IMPORTING"):  # signals were only noted while click imported
            globals()["_IMPORTING"] = False
            loud_interrupts()
        if interrupt_exit_code() is None:
            cli(prog_name="stringsplice")
    except SystemExit as e:
        code = e.code
    quiet_interrupts()  # from here on a signal only sets the flag: no traceback mid-exit
    code = _exit_code(code)
    with contextlib.suppress(OSError, ValueError):
        sys.stderr.flush()
    sys.exit(code)
