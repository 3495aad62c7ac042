"""HDF5 inputs read from their own file only: an input's links are checked like the input.

An HDF5 file can point outside itself: an external link (another file's object), a
virtual dataset (mapped from other files' datasets) and a dataset whose values are stored
in external raw files. HDF5 opens each such file with open(2) when the member is reached:
a FIFO there blocked deep in C, deaf to SIGTERM and SIGINT (only SIGKILL ended it), a
file that is not HDF5 was a KeyError traceback, and any other file was read unchecked, past
the checks the input itself had passed (``inputs.check_input``: a regular file, bounded).

So: :func:`open_hdf5` opens a file and looks at every one of its links without following
any (HDF5's own link iteration, which never crosses an external link), refusing an
external or user-defined link, and more than MAX_LINKS links; :func:`check_storage`
refuses a virtual or externally stored dataset before its values are read. Every reader
of HDF5 inputs (``external``, ``paths``, ``reader``) goes through both. A file that needs
them can be made self-contained with ``h5repack`` or ``h5copy``.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Any

import h5py

from ..errors import DataError

#: The most links a file's walk looks at (about 16 us each: 1.6 s at most); a file with
#: more is refused (a stringsplice file has about 60, the layouts compare reads a few).
MAX_LINKS = 100_000
#: How to make such a file self-contained, said in every refusal.
FIX = "copy its data into the file (h5repack, h5copy)"


def _link_text(f: h5py.File, name: str) -> str:
    """What the link ``name`` points to, as a message says it (never followed)."""
    try:
        link = f.get(name, getlink=True)
    except (KeyError, OSError, RuntimeError, TypeError, ValueError):
        return "a user-defined link"
    if isinstance(link, h5py.ExternalLink):
        return f"an external link (to {link.filename}:{link.path})"
    return "a user-defined link"


def check_links(f: h5py.File, where: str) -> None:
    """DataError unless every link in ``f`` is a hard or soft link inside it, and there
    are at most MAX_LINKS of them; no link is followed."""
    from h5py import h5l

    found: list[str] = []
    count = [0]

    def visit(name: bytes, info: Any) -> int | None:
        count[0] += 1
        if count[0] > MAX_LINKS:
            found.append("")
            return 1  # stops the walk
        if info.type not in (h5l.TYPE_HARD, h5l.TYPE_SOFT):
            found.append(name.decode("utf-8", "backslashreplace"))
            return 1
        return None

    f.id.links.visit(visit, info=True)
    if not found:
        return
    if not found[0]:
        raise DataError(f"{where}: holds more than {MAX_LINKS} links (groups and datasets); "
                        "stringsplice reads smaller files: copy the data it needs into one")
    name = found[0]
    raise DataError(f"{where}: {name.rsplit('/', 1)[-1]!r} (/{name}) is {_link_text(f, name)}: "
                    f"stringsplice reads data from the file itself only; {FIX}")


def check_storage(ds: h5py.Dataset, where: str) -> None:
    """DataError if dataset ``ds`` keeps its values outside the file (a virtual dataset,
    or external raw storage), before they are read."""
    name = ds.name.rsplit("/", 1)[-1] if ds.name else "?"
    if ds.is_virtual:
        raise DataError(f"{where}: {name!r} is a virtual dataset (mapped from other files): "
                        f"stringsplice reads data from the file itself only; {FIX}")
    if ds.external:
        raise DataError(f"{where}: {name!r} is stored in another file "
                        f"({ds.external[0][0]!r}): stringsplice reads data from the file "
                        f"itself only; {FIX}")


@contextlib.contextmanager
def open_hdf5(path: str | os.PathLike[str], where: str | None = None) -> Iterator[h5py.File]:
    """``h5py.File(path, "r")``, its links checked (:func:`check_links`) before it is
    yielded; ``where`` names it in messages (default: the path)."""
    with h5py.File(path, "r") as f:
        check_links(f, str(path) if where is None else where)
        yield f
