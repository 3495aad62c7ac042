"""Output paths: the checks made before any work, and atomic replacement.

Light on purpose (no numpy, no h5py): the command line refuses a bad ``-o`` at once.
``atomic_path`` yields a temporary path in the target directory and moves it into place
(fsync, ``os.replace``) only if the block succeeds; any exception, KeyboardInterrupt
included, removes it and leaves an existing file untouched.

Interrupts are also remembered, not only raised. A signal handler's exception can be lost:
Python runs the handler wherever the main thread happens to be, and when that is a
callback whose exceptions Python discards (h5py closes objects in weakref callbacks and
``__dealloc__``), the KeyboardInterrupt or SystemExit vanishes and the write would go on
and replace the file. :func:`install_signal_handlers` (the ``stringsplice`` executable
calls it) makes SIGINT and SIGTERM also set a flag; :func:`check_interrupted`, called by
``atomic_path`` before ``os.replace`` and by the writers between chunks, raises the
interrupt again, so a swallowed one still leaves no file.
"""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from types import FrameType
from typing import Any

from ..errors import StringspliceError

__all__ = ["OutputPathError", "OutputWriteError", "atomic_path", "check_interrupted",
           "check_output_dir", "check_output_path", "install_signal_handlers",
           "interrupt_exit_code"]

# ---------------------------------------------------------------------------- interrupts

#: Signals received since start (or since clear_interrupts): the first one decides.
_RECEIVED: list[int] = []


def _interrupt(signum: int) -> BaseException:
    """What an interrupt raises: KeyboardInterrupt for SIGINT (click prints "Aborted!" and
    exits 1), SystemExit(128 + signum) for the rest (143 for SIGTERM, as a shell reports)."""
    if signum == signal.SIGINT:
        return KeyboardInterrupt()
    return SystemExit(128 + signum)


def on_signal(signum: int, frame: FrameType | None) -> None:
    """Signal handler: remember the signal, then unwind as Ctrl-C does (so temporary files
    are removed on the way out). If the exception is discarded, the flag remains."""
    _RECEIVED.append(signum)
    raise _interrupt(signum)


def check_interrupted() -> None:
    """Raise the interrupt received earlier, if any (see the module docstring)."""
    if _RECEIVED:
        raise _interrupt(_RECEIVED[0])


def interrupt_exit_code() -> int | None:
    """The exit code of the interrupt received, or None: 1 for SIGINT (click's "Aborted!"),
    128 + signum otherwise."""
    if not _RECEIVED:
        return None
    return 1 if _RECEIVED[0] == signal.SIGINT else 128 + _RECEIVED[0]


def clear_interrupts() -> None:
    """Forget received interrupts (for tests and long-lived callers)."""
    _RECEIVED.clear()


def _quiet_lost_interrupts(hook: Any) -> Any:
    def unraisable(info: Any) -> None:
        # an interrupt raised inside a callback whose exceptions Python discards: the flag
        # carries it on, so do not print a traceback for it
        if _RECEIVED and isinstance(info.exc_value, (KeyboardInterrupt, SystemExit)):
            return
        hook(info)

    unraisable.stringsplice = True  # type: ignore[attr-defined]
    return unraisable


def install_signal_handlers() -> None:
    """SIGINT and SIGTERM set the flag and raise (KeyboardInterrupt, SystemExit(143)); an
    interrupt lost in a discarded callback prints nothing there and is raised again at the
    next :func:`check_interrupted`."""
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    if not getattr(sys.unraisablehook, "stringsplice", False):
        sys.unraisablehook = _quiet_lost_interrupts(sys.unraisablehook)


class OutputPathError(StringspliceError, ValueError):
    """An output path that cannot be used: its directory is missing or not writable, it
    is a symbolic link or not a regular file, or the file exists and ``force`` was not
    given."""


class OutputWriteError(StringspliceError, OSError):
    """Writing an output failed (a full disk, a quota, an I/O error). The message is one
    line naming the target, never the temporary file; ``errno`` is the OS's error number.
    Nothing was written at the target."""

    def __init__(self, target: str | os.PathLike[str], error: OSError) -> None:
        why = error.strerror or str(error).splitlines()[0] or type(error).__name__
        super().__init__(f"cannot write {str(target)!r}: {why}")
        self.errno = error.errno
        self.target = str(target)

    def __str__(self) -> str:
        return str(self.args[0])


# ---------------------------------------------------------------------------- output paths


def _refuse_special(p: Path) -> bool:
    """Raise OutputPathError if ``p`` is a symbolic link or exists and is not a regular
    file; return whether it exists.

    Only regular files are ever replaced. A symbolic link is refused rather than followed
    or replaced: ``os.replace`` would turn the link itself into a regular file (its target
    left stale), and following it would replace a file somewhere else than named. A FIFO,
    a device or a socket is never a place for an output file.
    """
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        return False
    except OSError:  # e.g. a parent that is not a directory: reported by the caller
        return False
    if stat.S_ISLNK(st.st_mode):
        raise OutputPathError(
            f"{str(p)!r} is a symbolic link (to {os.readlink(p)!r}); stringsplice replaces "
            "only regular files: give the path of the file itself"
        )
    if stat.S_ISDIR(st.st_mode):
        raise OutputPathError(f"{str(p)!r} is a directory, not a file name")
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(f"{str(p)!r} exists and is not a regular file; "
                              "stringsplice replaces only regular files")
    return True


def check_output_path(path: str | os.PathLike[str], force: bool = False) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` can be written (or replaced, with
    ``force``; only a regular file is ever replaced, never a symbolic link, a FIFO or a
    device). Returns it as a Path."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    exists = _refuse_special(p)
    if not parent.is_dir():
        raise OutputPathError(f"directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"directory {str(parent)!r} cannot be written")
    if exists and not force:
        raise OutputPathError(f"{str(p)!r} exists; pass --force to replace it")
    return p


def check_output_dir(path: str | os.PathLike[str]) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` is an existing, writable directory."""
    p = Path(path)
    if not p.is_dir():
        what = "is not a directory" if p.exists() else "does not exist"
        raise OutputPathError(f"output directory {str(p)!r} {what}")
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputPathError(f"output directory {str(p)!r} cannot be written")
    return p


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], force: bool = False,
                suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path next to ``path``; move it into place if the block succeeds.

    ``suffix`` ends the temporary name (some writers pick the format from it: ".tmp.gif").

    The temporary file is fsynced before ``os.replace`` and the directory after it. An
    OSError in the block (or in the fsync or the rename) becomes :class:`OutputWriteError`
    naming ``path``. On any exception, KeyboardInterrupt included, the temporary file is
    removed and nothing at ``path`` changes; so too after an interrupt whose exception was
    lost inside the block (:func:`check_interrupted`).
    """
    target = check_output_path(path, force)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=suffix)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        check_interrupted()  # an interrupt lost inside the block still stops the replace
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        # mkstemp makes the file 0600; give it the mode a plain open() would have
        os.chmod(tmp, 0o666 & ~_umask())
        # what is at the target may have changed while we were writing
        if _refuse_special(target) and not force:
            raise OutputPathError(f"{str(target)!r} exists; pass --force to replace it")
        check_interrupted()
        os.replace(tmp, target)
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        if isinstance(e, OSError) and not isinstance(e, OutputWriteError):
            # a full disk while writing, fsyncing or renaming: one line naming the target
            raise OutputWriteError(target, e) from e
        raise
    _fsync_dir(target.parent)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _fsync_dir(directory: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system lets a directory be fsynced
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
