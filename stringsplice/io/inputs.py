"""Input paths checked for what they are before they are opened, and files opened without
following links: a FIFO blocks the first read (forever, if nobody writes), /dev/zero is
read until memory runs out, and a planted symbolic link makes ``open(path, "a")`` create
the link's target wherever it points.

Light on purpose (no numpy, no h5py), like :mod:`.atomic`.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from ..errors import DataError

__all__ = ["check_input", "open_private", "read_bounded"]


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a directory"), (stat.S_ISLNK, "a symbolic link")):
        if test(mode):
            return name
    return "not a regular file"


def check_input(path: str | os.PathLike[str], directory_ok: bool = False) -> os.stat_result:
    """``path``'s stat (links followed): a regular file (or, with ``directory_ok``, a
    directory, as a zarr store is). FileNotFoundError if it is missing, DataError (one
    line) for a FIFO, a device or a socket, before anything opens it."""
    st = os.stat(path)
    if stat.S_ISREG(st.st_mode) or (directory_ok and stat.S_ISDIR(st.st_mode)):
        return st
    raise DataError(f"{str(path)!r} is {_kind(st.st_mode)}, not a regular file: give a file")


def _open_regular(path: Path, flags: int, mode: int = 0o600) -> int:
    """os.open with O_NOFOLLOW and O_NONBLOCK (a FIFO does not block the open), then
    fstat: a descriptor of a regular file, or DataError naming what ``path`` is."""
    flags |= getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) \
        | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags, mode)
    except OSError as e:
        if e.errno == errno.ELOOP:  # O_NOFOLLOW on a symbolic link
            raise DataError(f"{str(path)!r} is a symbolic link, not a regular file: remove "
                            "it") from None
        raise
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        raise DataError(f"{str(path)!r} is {_kind(st.st_mode)}, not a regular file: "
                        "remove it")
    if hasattr(os, "set_blocking"):
        os.set_blocking(fd, True)
    return fd


def open_private(path: str | os.PathLike[str], append: bool = False) -> int:
    """A descriptor open for writing on ``path`` (created 0600 if missing), never through
    a symbolic link and only if it is a regular file (a lock, or a file we append to)."""
    flags = os.O_RDWR | os.O_CREAT | (os.O_APPEND if append else 0)
    return _open_regular(Path(path), flags)


def read_bounded(path: str | os.PathLike[str], max_bytes: int, what: str,
                 follow: bool = False) -> bytes:
    """The bytes of the regular file ``path`` if it holds at most ``max_bytes``; DataError
    (one line, naming ``what`` and the bound) if larger, or if it is not a regular file
    (a FIFO, a device; with ``follow`` false, a symbolic link)."""
    p = Path(path)
    if follow:
        check_input(p)
        p = Path(os.path.realpath(p))
    fd = _open_regular(p, os.O_RDONLY)
    try:
        size = os.fstat(fd).st_size
        if size > max_bytes:
            raise DataError(f"{what} {str(path)!r} holds {size} bytes, more than the "
                            f"{max_bytes} it may hold")
        chunks, total = [], 0
        while total <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    finally:
        os.close(fd)
    if total > max_bytes:  # it grew while we read
        raise DataError(f"{what} {str(path)!r} holds more than the {max_bytes} bytes it may "
                        "hold")
    return b"".join(chunks)
