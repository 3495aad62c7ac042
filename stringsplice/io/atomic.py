"""Output paths: the checks made before any work, atomic claiming and replacement, and
interrupts.

Light on purpose (no numpy, no h5py): the command line refuses a bad ``-o`` at once.
``atomic_path`` yields a temporary path in the target directory, named
``.NAME.~PID-TOKEN.tmp`` (NAME cut to 64 characters), and puts it in place only if the
block succeeds: without ``force`` by a hard link (``os.link`` fails if the name is taken,
so of many concurrent writers exactly one wins and the rest are refused), with ``force``
by ``os.replace`` (the last writer wins; every file stays whole). Any exception,
KeyboardInterrupt included, removes the temporary file and leaves an existing file
untouched. A temporary file of this naming whose process is gone (``kill -9``, a power
cut) is removed by the next write into that directory.

Interrupts. SIGINT and SIGTERM set a flag (:func:`install_signal_handlers`); outside
h5py they also raise at once, but inside :func:`deferred` (the HDF5 writers and the
reader hold it while h5py objects live) they only set the flag, and the code raises it
at safe points, between chunks and before the file is moved into place
(:func:`check_interrupted`). An exception raised inside HDF5's callbacks or h5py's
deallocators is lost or, worse, leaves HDF5 half torn down: freed later it segfaulted
(exit 139) after Ctrl-C.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import signal
import stat
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import FrameType
from typing import Any

from ..errors import StringspliceError

__all__ = ["OutputPathError", "OutputWriteError", "atomic_path", "atomic_paths",
           "check_interrupted",
           "check_output_dir", "check_output_path", "deferred", "install_signal_handlers",
           "interrupt_exit_code", "loud_interrupts", "quiet_interrupts",
           "remove_stale_temporaries", "written"]

# ---------------------------------------------------------------------------- interrupts

#: Signals received since start (or since clear_interrupts): the first one decides.
_RECEIVED: list[int] = []
#: Depth of :func:`deferred` blocks: while > 0 a signal only sets the flag.
_DEFER = [0]
#: Files put in place by :func:`atomic_path` in this process, in order.
_WRITTEN: list[Path] = []


def _interrupt(signum: int) -> BaseException:
    """What an interrupt raises: KeyboardInterrupt for SIGINT (click prints "Aborted!" and
    exits 1), SystemExit(128 + signum) for the rest (143 for SIGTERM, as a shell reports)."""
    if signum == signal.SIGINT:
        return KeyboardInterrupt()
    return SystemExit(128 + signum)


#: Seconds after which a signal that came during an import is delivered again.
IMPORT_RETRY = 0.02


def _importing(frame: FrameType | None) -> bool:
    """Whether ``frame`` runs inside an import (a module being initialized)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib._bootstrap"):
            return True
        frame = frame.f_back
    return False


def on_signal(signum: int, frame: FrameType | None) -> None:
    """Signal handler: remember the signal; unless inside :func:`deferred`, also unwind
    as Ctrl-C does (so temporary files are removed on the way out).

    Not inside an import: an extension module whose initialization an exception cuts
    short fails with another error (h5py's "ImportError: Failed to import
    'zlib.decompress' ... CYTHON_COMPRESS_STRINGS", a traceback, in 1 of about 70 random
    Ctrl-C). There the signal is sent again IMPORT_RETRY s later, until it lands outside."""
    if _DEFER[0] == 0 and not _RECEIVED and _importing(frame):
        import threading

        retry = threading.Timer(IMPORT_RETRY, os.kill, (os.getpid(), signum))
        retry.daemon = True
        retry.start()
        return
    _RECEIVED.append(signum)
    if _DEFER[0] == 0 and len(_RECEIVED) == 1:  # a second one: the first is unwinding
        raise _interrupt(signum)


def quiet_interrupts() -> None:
    """From now on a signal only sets the flag (while the executable imports click, and
    once the command has finished: what is left is reporting, which a traceback must not
    cut short). :func:`loud_interrupts` undoes one call."""
    _DEFER[0] += 1


def loud_interrupts() -> None:
    """Undo one :func:`quiet_interrupts`."""
    _DEFER[0] = max(0, _DEFER[0] - 1)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """A block in which SIGINT and SIGTERM only set the flag (h5py objects are alive: an
    exception raised inside their callbacks can crash HDF5). The block calls
    :func:`check_interrupted` at safe points; leaving it normally raises a pending one."""
    _DEFER[0] += 1
    try:
        yield
    finally:
        _DEFER[0] -= 1
    check_interrupted()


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


def written() -> list[Path]:
    """The files :func:`atomic_path` has put in place in this process."""
    return list(_WRITTEN)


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
    """SIGINT and SIGTERM set the flag and, outside :func:`deferred`, raise
    (KeyboardInterrupt, SystemExit(143)); an interrupt lost in a discarded callback prints
    nothing there and is raised again at the next :func:`check_interrupted`."""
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
        self.error = error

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
    except OSError:  # missing, or a parent that is not a directory: reported by the caller
        return False
    if stat.S_ISLNK(st.st_mode):
        try:
            to = f" (to {os.readlink(p)!r})"
        except OSError:
            to = ""
        raise OutputPathError(
            f"{str(p)!r} is a symbolic link{to}; stringsplice replaces "
            "only regular files: give the path of the file itself"
        )
    if stat.S_ISDIR(st.st_mode):
        raise OutputPathError(f"{str(p)!r} is a directory, not a file name")
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(f"{str(p)!r} exists and is not a regular file; "
                              "stringsplice replaces only regular files")
    return True


def _name_max(parent: Path) -> int:
    try:
        return int(os.pathconf(parent, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return 255


def check_output_path(path: str | os.PathLike[str], force: bool = False) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` can be written (or replaced, with
    ``force``; only a regular file is ever replaced, never a symbolic link, a FIFO or a
    device). Returns it as a Path."""
    raw = os.fspath(path)
    if isinstance(raw, str) and raw.endswith(("/", os.sep)):  # Path() would drop it
        raise OutputPathError(f"{_cut(raw)!r} ends in '/', a directory; give a file name "
                              "(e.g. DIR/out.h5)")
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not p.name or p.name in (".", ".."):
        raise OutputPathError(f"{str(p)!r} is not a file name")
    exists = _refuse_special(p)
    if not parent.is_dir():
        raise OutputPathError(f"directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"directory {str(parent)!r} cannot be written")
    limit = _name_max(parent)
    if len(os.fsencode(p.name)) > limit:
        raise OutputPathError(f"file name {_cut(p.name)!r} is longer than the "
                              f"{limit} bytes its file system allows")
    if exists and not force:
        raise OutputPathError(f"{str(p)!r} exists; pass --force to replace it")
    return p


def _cut(text: str, n: int = 60) -> str:
    return text if len(text) <= n else text[:n] + "..."


def check_output_dir(path: str | os.PathLike[str]) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` is an existing, writable directory."""
    p = Path(path)
    if not p.is_dir():
        what = "is not a directory" if p.exists() else "does not exist"
        raise OutputPathError(f"output directory {str(p)!r} {what}")
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputPathError(f"output directory {str(p)!r} cannot be written")
    return p


# ---------------------------------------------------------------------------- temporaries

#: Our temporary names: ``.NAME.~PID-TOKEN.tmp`` plus an optional extension (".gif").
_TEMP = re.compile(r"^\..*\.~(?P<pid>[0-9]+)-[0-9a-f]{12}\.tmp(\.[A-Za-z0-9]+)?$")


def _temp_name(target: Path, suffix: str) -> str:
    return f".{target.name[:64]}.~{os.getpid()}-{os.urandom(6).hex()}{suffix}"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # someone else's live process (or unknowable): leave it
    return True


def remove_stale_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files of our naming in ``directory`` whose writing process no
    longer runs (killed with SIGKILL, a crash); return what was removed. Files of live
    processes, and anything not ours, are left alone."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMP.match(entry.name)
        if m is None or _alive(int(m["pid"])):
            continue
        with contextlib.suppress(OSError):
            if entry.is_file(follow_symlinks=False) and entry.stat(
                    follow_symlinks=False).st_uid == os.getuid():
                os.unlink(entry.path)
                removed.append(Path(entry.path))
    return removed


def _create_temp(target: Path, suffix: str) -> Path:
    for _ in range(100):
        tmp = target.parent / _temp_name(target, suffix)
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise OSError(errno.EEXIST, "no free temporary name")  # pragma: no cover


def _claim(tmp: Path, target: Path) -> None:
    """Put ``tmp`` at ``target`` only if the name is free: a hard link, atomic."""
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise OutputPathError(
            f"{str(target)!r} appeared while this command was writing it (another "
            "process?); it was left as it is: pass --force to replace it") from None
    except OSError as e:
        if e.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EMLINK):
            raise
        # no hard links here (some FUSE or FAT file systems): claim the name exclusively
        try:
            os.close(os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        except FileExistsError:
            raise OutputPathError(
                f"{str(target)!r} appeared while this command was writing it; it was "
                "left as it is: pass --force to replace it") from None
        os.replace(tmp, target)
        return
    os.unlink(tmp)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], force: bool = False,
                suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path next to ``path``; put it in place if the block succeeds.

    ``suffix`` ends the temporary name and must start with ".tmp" (some writers pick the
    format from it: ".tmp.gif"). The file is fsynced, then claimed atomically: without
    ``force`` a hard link that fails if ``path`` exists (concurrent writers: exactly one
    wins, the others raise :class:`OutputPathError`), with ``force`` ``os.replace``. An
    OSError in the block (or in the fsync or the rename) becomes :class:`OutputWriteError`
    naming ``path``. On any exception, KeyboardInterrupt included, the temporary file is
    removed and nothing at ``path`` changes; so too after an interrupt whose exception was
    lost inside the block (:func:`check_interrupted`).
    """
    target = check_output_path(path, force)
    remove_stale_temporaries(target.parent)
    quiet_interrupts()  # an interrupt between making the file and the try below: only noted
    try:
        tmp = _create_temp(target, suffix)
    except OSError as e:
        loud_interrupts()
        raise OutputWriteError(target, e) from e
    try:
        loud_interrupts()
        check_interrupted()  # one noted meanwhile is raised here, where tmp is removed
        yield tmp
        with deferred():
            _commit(tmp, target, force)
    except BaseException as e:
        with deferred_quiet():
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        if isinstance(e, OSError) and not isinstance(e, OutputWriteError):
            # a full disk while writing, fsyncing or renaming: one line naming the target
            raise OutputWriteError(target, e) from e
        raise
    _WRITTEN.append(target)
    _fsync_dir(target.parent)


@contextlib.contextmanager
def atomic_paths(paths: Sequence[str | os.PathLike[str]],
                 force: bool | Sequence[bool] = False) -> Iterator[list[Path]]:
    """:func:`atomic_path` for several outputs written as one (a plot's figures): a
    temporary path next to each (ending ".tmp" and the target's extension, which some
    writers read the format from); if the block succeeds all are put in place together,
    every target checked before any is touched and no interrupt raised between them
    (one that comes meanwhile is raised once all are in place); on any exception none is,
    and every temporary file is removed. A full disk or Ctrl-C half-way through leaves
    the old files, never some new ones beside some old."""
    forces = [force] * len(paths) if isinstance(force, bool) else list(force)
    targets = [check_output_path(p, f) for p, f in zip(paths, forces, strict=True)]
    for directory in {t.parent for t in targets}:
        remove_stale_temporaries(directory)
    temps: list[Path] = []
    quiet_interrupts()  # as atomic_path: an interrupt while the temporaries are made is noted
    try:
        try:
            for t in targets:
                temps.append(_create_temp(t, ".tmp" + t.suffix))
        finally:
            loud_interrupts()
        check_interrupted()
        yield list(temps)
        with deferred():
            _commit_all(temps, targets, forces)
    except BaseException as e:
        with deferred_quiet():
            for tmp in temps:
                with contextlib.suppress(FileNotFoundError):
                    tmp.unlink()
        if isinstance(e, OSError) and not isinstance(e, OutputWriteError):
            at = targets[min(len(temps), len(targets) - 1)] if targets else Path(".")
            raise OutputWriteError(at, e) from e
        raise
    _WRITTEN.extend(targets)
    for directory in {t.parent for t in targets}:
        _fsync_dir(directory)


def _commit_all(temps: list[Path], targets: list[Path], forces: list[bool]) -> None:
    """Put every temporary file in place (``_commit``'s steps, each for all files): the
    last interrupt check and every fsync first, every target's check next, then only
    renames, which nothing interrupts."""
    check_interrupted()
    for tmp in temps:
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
    taken = [_refuse_special(t) and not f for t, f in zip(targets, forces, strict=True)]
    if any(taken):
        t = targets[taken.index(True)]
        raise OutputPathError(
            f"{str(t)!r} appeared while this command was writing it (another process?); "
            "it was left as it is, and so was every other: pass --force to replace it")
    for tmp, target, force in zip(temps, targets, forces, strict=True):
        if force:
            os.replace(tmp, target)
        else:
            _claim(tmp, target)


def _commit(tmp: Path, target: Path, force: bool) -> None:
    check_interrupted()  # an interrupt lost inside the block still stops the commit
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    # the temporary file is 0600; give it the mode a plain open() would have
    os.chmod(tmp, 0o666 & ~_umask())
    # what is at the target may have changed while we were writing
    exists = _refuse_special(target)
    check_interrupted()
    if force:
        os.replace(tmp, target)
    elif exists:
        raise OutputPathError(
            f"{str(target)!r} appeared while this command was writing it (another "
            "process?); it was left as it is: pass --force to replace it")
    else:
        _claim(tmp, target)


@contextlib.contextmanager
def deferred_quiet() -> Iterator[None]:
    """Like :func:`deferred`, but never raises on leaving (for clean-up on the way out of
    an exception, which a second Ctrl-C must not cut short)."""
    _DEFER[0] += 1
    try:
        yield
    finally:
        _DEFER[0] -= 1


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
