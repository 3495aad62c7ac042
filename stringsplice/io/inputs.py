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

__all__ = ["COMPRESSED", "check_input", "compression", "is_csv_name", "open_private",
           "read_bounded", "read_input"]

#: Compressed files read wherever CSV is read (``name.csv.gz``, ...), by suffix: the
#: format's name in messages. Only CSV is read compressed.
COMPRESSED = {".gz": "gzip", ".bz2": "bzip2", ".xz": "xz"}
#: The most bytes a header is looked for in (``read_input(..., head=True)``).
HEAD_BYTES = 1 << 16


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


def compression(path: str | os.PathLike[str]) -> str | None:
    """The compressed format ``path``'s name says (COMPRESSED's value), or None."""
    return COMPRESSED.get(Path(path).suffix.lower())


def is_csv_name(path: str | os.PathLike[str]) -> bool:
    """A name ending in .csv, or in .csv and a COMPRESSED suffix (.csv.gz, ...)."""
    p = Path(path)
    if compression(p) is not None:
        p = p.with_suffix("")
    return p.suffix.lower() == ".csv"


def check_compressed(path: str | os.PathLike[str]) -> None:
    """DataError for a compressed name that is not CSV: only CSV is read compressed (an
    HDF5 or netCDF file must be random-access)."""
    kind = compression(path)
    if kind is not None and not is_csv_name(path):
        raise DataError(f"{str(path)!r} is {kind}-compressed; only CSV is read compressed "
                        f"(a name ending in .csv{Path(path).suffix}): decompress it first")


def read_input(path: str | os.PathLike[str], max_bytes: int, what: str,
               follow: bool = False, head: bool = False) -> bytes:
    """The bytes of the regular file ``path`` (``read_bounded``), decompressed if its name
    ends in a COMPRESSED suffix. Both the file and what it decompresses to may hold at most
    ``max_bytes``: decompression stops there (a small file of gigabytes of zeros is
    refused after ``max_bytes``, never decompressed whole). With ``head``, the first
    HEAD_BYTES at most, of a file of any size (for its header). DataError (one line) for
    a file too large or a damaged or truncated compressed one."""
    kind = compression(path)
    limit = min(HEAD_BYTES, max_bytes) if head else max_bytes
    if kind is None:
        return _head(path, limit, follow) if head else read_bounded(path, max_bytes, what,
                                                                     follow)
    import bz2
    import gzip
    import io
    import lzma
    import zlib

    data = read_bounded(path, max_bytes, f"compressed {what}", follow)
    opener = {"gzip": gzip.open, "bzip2": bz2.open, "xz": lzma.open}[kind]
    try:  # each takes a file object; concatenated members or streams are read on
        with opener(io.BytesIO(data), "rb") as f:  # type: ignore[operator]
            out = f.read(limit + 1)  # decompressed up to this many bytes, no more
    except (OSError, EOFError, ValueError, lzma.LZMAError, zlib.error) as e:
        why = str(e) or type(e).__name__
        raise DataError(f"{what} {str(path)!r} is not a valid {kind} file ({why})") from None
    if head:
        return out[:limit]
    if len(out) > max_bytes:
        raise DataError(f"{what} {str(path)!r} decompresses to more than the {max_bytes} "
                        "bytes it may hold")
    return out


def _head(path: str | os.PathLike[str], limit: int, follow: bool) -> bytes:
    """The first ``limit`` bytes of the regular file ``path`` (any size)."""
    p = Path(path)
    if follow:
        check_input(p)
        p = Path(os.path.realpath(p))
    fd = _open_regular(p, os.O_RDONLY)
    try:
        return os.read(fd, limit)
    finally:
        os.close(fd)
