"""A corpus of damaged copies of stringsplice files, made with h5py: every way the fault
campaign found of breaking a file that `plot` must refuse with one line.

Each damage is (label, function(h5py.File)); :func:`corpus` applies each to a fresh copy.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

import h5py
import numpy as np

Damage = Callable[[h5py.File], None]


def datasets(f: h5py.File) -> list[str]:
    """Every dataset of the file, as 'group/name'."""
    out: list[str] = []
    f.visititems(lambda name, obj: out.append(name) if isinstance(obj, h5py.Dataset) else None)
    return sorted(out)


def _replace(f: h5py.File, name: str, data: np.ndarray) -> None:
    del f[name]
    f.create_dataset(name, data=data)


def cut_short(name: str) -> Damage:
    return lambda f: _replace(f, name, f[name][()][:-1])


def turned_2d(name: str) -> Damage:
    def damage(f: h5py.File) -> None:
        v = f[name][()]
        _replace(f, name, v[..., None] if v.ndim == 1 else v.ravel())
    return damage


def strings(name: str) -> Damage:
    def damage(f: h5py.File) -> None:
        v = f[name][()]
        _replace(f, name, np.full(v.shape, b"1.0", dtype="S8"))
    return damage


def integers(name: str) -> Damage:
    return lambda f: _replace(f, name, np.zeros(f[name].shape, dtype=np.int64))


def emptied(name: str) -> Damage:
    return lambda f: _replace(f, name, np.zeros((0,) + f[name].shape[1:]))


def attr(name: str, value: object) -> Damage:
    def damage(f: h5py.File) -> None:
        f.attrs[name] = value
    return damage


def no_attr(name: str) -> Damage:
    def damage(f: h5py.File) -> None:
        del f.attrs[name]
    return damage


def no_member(name: str) -> Damage:
    def damage(f: h5py.File) -> None:
        del f[name]
    return damage


def units(name: str, text: str) -> Damage:
    def damage(f: h5py.File) -> None:
        f[name].attrs["units"] = text
    return damage


#: The root attributes plot needs, per kind (the layout in docs/hdf5-format.md).
NUMBERS = {
    "solve": ("kink", "c", "d2", "E", "half_window", "mu", "mu_tilde", "length"),
    "sweep": ("minimum_kink", "minimum_E"),
    "simulate": ("kink", "E", "length"),
    "compare": ("kink", "E", "half_window", "length"),
    "tow": ("mu", "length", "gravity"),
}
#: Those of them that must be > 0 and normal (plots divide by them; E is never below 0.15).
POSITIVE = {"solve": ("E", "half_window", "mu", "mu_tilde", "length"), "sweep": ("minimum_E",),
            "simulate": ("E", "half_window", "length"),
            "compare": ("E", "half_window", "length"), "tow": ("mu", "length")}
STRINGS = {"solve": ("scene",), "sweep": (), "simulate": ("scene",), "compare": ("scene",),
           "tow": ()}
REQUIRED_GROUPS = {"solve": (), "sweep": ("sweep",), "simulate": ("nodes", "links", "frames"),
                   "compare": ("nodes", "frames", "acceleration"),
                   "tow": ("nodes", "links", "frames")}


def damages(kind: str, f: h5py.File) -> Iterator[tuple[str, Damage]]:
    """Every damage for a file of ``kind`` (open, to list its members)."""
    for name in datasets(f):
        yield f"{name} cut short", cut_short(name)
        yield f"{name} turned 2-D", turned_2d(name)
        yield f"{name} strings", strings(name)
        yield f"{name} integers", integers(name)
        yield f"{name} emptied", emptied(name)
    for name in NUMBERS[kind]:
        yield f"@{name} a string", attr(name, "0.5")
        yield f"@{name} 2 values", attr(name, np.array([0.5, 0.6]))
        yield f"@{name} nan", attr(name, np.nan)
        yield f"@{name} missing", no_attr(name)
    for name in POSITIVE[kind]:
        for label, value in (("zero", 0.0), ("negative", -1.0), ("subnormal", 5e-324)):
            yield f"@{name} {label}", attr(name, value)
    for name in STRINGS[kind]:
        yield f"@{name} a number", attr(name, 3.0)
        yield f"@{name} TeX", attr(name, "$\\frac{$")
        yield f"@{name} missing", no_attr(name)
    first = next((n for n in datasets(f) if "units" in f[n].attrs), None)
    if first is not None:
        yield f"{first} units TeX", units(first, "$\\frac{1}{$")
    yield "@format_version a string", attr("format_version", "1")
    yield "@kind a number", attr("kind", 7)
    yield "@format 2 values", attr("format", np.array([b"stringsplice", b"x"]))
    for g in REQUIRED_GROUPS[kind]:
        yield f"group {g} cut", no_member(g)
    for name in datasets(f):
        if "/" in name and name.split("/")[1] not in ("t", "s", "kink"):
            yield f"{name} removed", no_member(name)


def corpus(source: Path, kind: str, directory: Path) -> list[tuple[str, Path]]:
    """Damaged copies of ``source`` in ``directory``: (label, path) pairs."""
    with h5py.File(source, "r") as f:
        todo = list(damages(kind, f))
    out = []
    for i, (label, damage) in enumerate(todo):
        path = directory / f"{kind}-{i:03d}.h5"
        shutil.copyfile(source, path)
        with h5py.File(path, "r+") as f:
            damage(f)
        out.append((label, path))
    return out
