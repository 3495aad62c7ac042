"""Output paths: the checks made before any work, and atomic replacement.

Light on purpose (no numpy, no h5py): the command line refuses a bad ``-o`` at once.
``atomic_path`` yields a temporary path in the target directory and moves it into place
(fsync, ``os.replace``) only if the block succeeds; any exception, KeyboardInterrupt
included, removes it and leaves an existing file untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import StringspliceError

__all__ = ["OutputPathError", "atomic_path", "check_output_dir", "check_output_path"]


class OutputPathError(StringspliceError, ValueError):
    """An output path that cannot be used: its directory is missing or not writable, or
    the file exists and ``force`` was not given."""


# ---------------------------------------------------------------------------- output paths


def check_output_path(path: str | os.PathLike[str], force: bool = False) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` can be written (or replaced, with
    ``force``). Returns it as a Path."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise OutputPathError(f"{str(p)!r} is a directory, not a file name")
    if not parent.is_dir():
        raise OutputPathError(f"directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"directory {str(parent)!r} cannot be written")
    if p.exists() and not force:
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

    The temporary file is fsynced before ``os.replace`` and the directory after it. On any
    exception, KeyboardInterrupt included, the temporary file is removed and nothing at
    ``path`` changes.
    """
    target = check_output_path(path, force)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=suffix)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        # mkstemp makes the file 0600; give it the mode a plain open() would have
        os.chmod(tmp, 0o666 & ~_umask())
        if target.exists() and not force:  # appeared while we were writing
            raise OutputPathError(f"{str(target)!r} exists; pass --force to replace it")
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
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
