"""Reading stringsplice files back: :func:`read` gives a file's :class:`Contents`, and a
file that is not one, or is damaged, raises :class:`NotAStringspliceFile` naming it."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import KINK_RANGE, DataError, StringspliceError
from .atomic import check_interrupted, deferred
from .h5input import check_storage, open_hdf5
from .hdf5 import FORMAT, FORMAT_VERSION
from .inputs import check_input


class NotAStringspliceFile(StringspliceError, ValueError):
    """An input that is not HDF5, or an HDF5 file that stringsplice did not write."""


class MalformedFile(NotAStringspliceFile):
    """A file tagged ``format = "stringsplice"`` that lacks a group, dataset or attribute
    its kind needs (a hand-made or damaged file)."""


class _Required(dict):  # type: ignore[type-arg]
    """A dict whose missing keys are reported as a malformed file, not a KeyError.
    ``get`` and ``in`` behave as for any dict."""

    def __init__(self, data: Mapping[str, Any], path: Path, what: str) -> None:
        super().__init__(data)
        self._path = path
        self._what = what  # "root attribute", "group", "dataset 'snapshots/"

    def __missing__(self, key: str) -> Any:
        name = f"{self._what}{key}'" if self._what.endswith("/") else f"{self._what} {key!r}"
        raise MalformedFile(f"malformed stringsplice file {str(self._path)!r}: missing {name}")



@dataclass
class Contents:
    """What a stringsplice file holds, read whole: root ``attrs``, and per group its
    datasets (``groups[g][name]``, numpy arrays) and their attributes (``info[g][name]``)."""

    path: Path
    kind: str
    attrs: dict[str, Any]
    groups: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    info: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)

    def __contains__(self, group: str) -> bool:
        return group in self.groups


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bytes):
        return v.decode(errors="replace")
    return v


# ---------------------------------------------------------------------------- the layout

#: Root attributes each kind needs, and what each must be: the one schema of everything a
#: command (``plot``) reads from a file's root (docs/hdf5-format.md). Kinds (``KINDS``):
#: "number" a finite int or float, "positive" a finite normal one > 0 (not 0, a negative
#: or a subnormal: the plots divide by them), "nonnegative", "kink" in [0, pi/2), "int",
#: "count" an integer >= 1, "str" any text, "scene" one of SCENE_NAMES.
_SPLICE = {**dict.fromkeys(("phi_e", "phi_b", "phase_shift", "accel_prefactor"), "number"),
           "kink": "kink", "c": "nonnegative", "d2": "nonnegative", "E": "positive",
           **dict.fromkeys(("half_window", "mu", "mu_tilde", "length"), "positive")}
ROOT: dict[str, dict[str, str]] = {
    "solve": {**_SPLICE, "scene": "scene"},
    "sweep": {"minimum_kink": "kink", "minimum_E": "positive", "minimum_c": "nonnegative",
              "minimum_d2": "nonnegative", "minimum_phi_e": "number",
              "minimum_rtol": "positive", "minimum_in_range": "int", "kink_from": "kink",
              "kink_to": "kink", "num": "count"},
    "simulate": {**_SPLICE, "scene": "scene", "n": "count"},
    "tow": {"n": "count", "mu": "positive", "length": "positive", "gravity": "nonnegative"},
    "compare": {**_SPLICE, "scene": "scene", "source": "str"},
}
#: The scenes a file may name (``pseudosolution.SCENES`` and a custom velocity's).
SCENE_NAMES = ("sym", "pull", "none", "custom")
#: A solve file of Appendix B's straight splice (root attribute ``model = "straight"``) has
#: its own constants in place of the pseudosolution's.
STRAIGHT_ROOT: dict[str, str] = {
    **dict.fromkeys(("c2", "phi_b", "phi_e"), "number"), "kink": "kink",
    **dict.fromkeys(("half_window", "mu", "length"), "positive"), "scene": "scene"}
#: Per kind: group -> (required?, {dataset: its dimensions}); each dimension is the 1-D
#: dataset (dimension scale) of that name in the group. Optional datasets end in "?", a
#: scale that may be empty in "*" (compare's acceleration: no frame compared).
_FIELDS = {f"{n}?": ("t", "s") for n in ("sigma", "kappa", "phi", "vx", "vy", "ax", "ay")}
#: The towed end's force on the handle and the drag's power (issue 30), in files since then.
_HANDLE = {f"{n}?": ("t",) for n in ("fx_handle", "fy_handle", "handle_power", "drag_power")}
GROUPS: dict[str, dict[str, tuple[bool, dict[str, tuple[str, ...]]]]] = {
    "solve": {
        "snapshots": (False, {"t": ("t",), "s": ("s",), "s_m": ("t",), "x?": ("t", "s"),
                              "y?": ("t", "s"), **_FIELDS}),
        "splice": (False, {"t": ("t",), "s_m": ("t",), "x": ("t",), "y": ("t",)}),
    },
    "sweep": {"sweep": (True, {n: ("kink",) for n in ("kink", "c", "d2", "phi_e", "E")})},
    "simulate": {
        "nodes": (True, {"t": ("t",), "s": ("s",), **{n: ("t", "s") for n in (
            "x", "y", "vx", "vy", "x_pseudo", "y_pseudo", "vx_pseudo", "vy_pseudo")}}),
        "links": (True, {"t": ("t",), "s": ("s",), **{n: ("t", "s") for n in (
            "tension", "sigma_pseudo", "theta")}}),
        "frames": (True, {"t": ("t",), **{n: ("t",) for n in (
            "x_free", "y_free", "x_free_pseudo", "y_free_pseudo", "free_end_acceleration_error",
            "s_m", "deviation", "free_end_distance", "kinetic", "work", "kinetic_pseudo",
            "work_pseudo", "ax_free", "ay_free", "ax_free_pseudo", "ay_free_pseudo",
            "min_tension", "energy_residual")}, **_HANDLE}),
    },
    "compare": {
        "nodes": (True, {"t": ("t",), "s": ("s",), **{n: ("t", "s") for n in (
            "x", "y", "x_pseudo", "y_pseudo")}, "x_chain?": ("t", "s"),
            "y_chain?": ("t", "s")}),
        "frames": (True, {"t": ("t",), **{n: ("t",) for n in (
            "deviation", "length_error", "free_end_distance")}, **{f"{n}?": ("t",) for n in (
                "tension_error", "chain_deviation", "data_chain_deviation")}}),
        "acceleration": (True, {"t*": ("t",), **{n: ("t",) for n in (
            "ax_free", "ay_free", "ax_free_pseudo", "ay_free_pseudo",
            "free_end_acceleration_error")}}),
        "sigma": (False, {"t": ("t",), "s": ("s",), "sigma": ("t", "s"),
                          "sigma_pseudo": ("t", "s")}),
    },
    "tow": {
        "nodes": (True, {"t": ("t",), "s": ("s",), **{n: ("t", "s") for n in (
            "x", "y", "vx", "vy")}}),
        "links": (True, {"t": ("t",), "s": ("s",), "tension": ("t", "s"),
                         "theta": ("t", "s")}),
        "frames": (True, {"t": ("t",), **{n: ("t",) for n in (
            "x_free", "y_free", "ax_free", "ay_free", "x_tow", "y_tow", "min_tension",
            "kinetic", "potential", "work", "energy_residual")}, **_HANDLE}),
    },
}
#: At most this many values are read (2 GB of float64): a larger file is refused, not
#: read until memory runs out.
MAX_VALUES = 250_000_000


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 and "\n" not in text else f"a {type(v).__name__}"


def _malformed(p: Path, what: str) -> MalformedFile:
    return MalformedFile(f"malformed stringsplice file {str(p)!r}: {what}")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and bool(np.isfinite(v))


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


#: What each kind of root attribute accepts, and how a message says it.
KINDS: dict[str, tuple[Any, str]] = {
    "number": (_is_number, "a finite number"),
    "positive": (lambda v: _is_number(v) and v >= np.finfo(np.float64).tiny,
                 "a finite number > 0 (not subnormal)"),
    "nonnegative": (lambda v: _is_number(v) and v >= 0, "a finite number >= 0"),
    "kink": (lambda v: _is_number(v) and KINK_RANGE[0] <= v < KINK_RANGE[1],
             "a kink in [0, pi/2)"),
    "int": (_is_int, "an integer"),
    "count": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "str": (lambda v: isinstance(v, str), "a string"),
    "scene": (lambda v: v in SCENE_NAMES, f"one of {', '.join(SCENE_NAMES)}"),
}
#: A dataset's ``units`` as stringsplice writes them (``io.names``): "1", or base units
#: with integer or fractional powers, "M L^2 tau^-2", "tau^(-1/2)" (pint reads these).
UNITS = re.compile(r"(|1|rad|[A-Za-z]+(\^(-?\d+|\(-?\d+(/\d+)?\)))?"
                   r"( [A-Za-z]+(\^(-?\d+|\(-?\d+(/\d+)?\)))?)*)")


def _check_attr(p: Path, attrs: Mapping[str, Any], name: str, kind: str) -> None:
    if name not in attrs:
        raise _malformed(p, f"missing root attribute {name!r}")
    v = attrs[name]
    test, want = KINDS[kind]
    if not test(v):
        raise _malformed(p, f"root attribute {name!r} must be {want}, not {_short(v)}")


def _checked_info(p: Path, where: str, attrs: Mapping[str, Any]) -> dict[str, Any]:
    """A dataset's text attributes the plots draw (units, long_name, description), each
    checked: units in the names table's grammar (UNITS), the others plain text (no "$":
    matplotlib would read it as TeX, and a bad one was a ParseFatalException)."""
    out = {k: _plain(v) for k, v in attrs.items()
           if k in ("units", "long_name", "description") and isinstance(_plain(v), str)}
    units = out.get("units")
    if units is not None and not UNITS.fullmatch(units):
        raise _malformed(p, f"{where} has units {_short(units)}, not units as stringsplice "
                            "writes them (such as 'M L tau^-2')")
    for k in ("long_name", "description"):
        if "$" in out.get(k, ""):
            raise _malformed(p, f"{where} has a {k} with '$' in it ({_short(out[k])}): "
                                "not one stringsplice writes")
    return out


def _check_group(p: Path, f: h5py.File, gname: str,
                 spec: dict[str, tuple[str, ...]]) -> dict[str, int]:
    """Check one group's datasets against ``spec``; return its dimension sizes."""
    g = f[gname]
    if not isinstance(g, h5py.Group):
        raise _malformed(p, f"{gname!r} is not a group")
    sizes: dict[str, int] = {}
    for key, dims in sorted(spec.items(), key=lambda kv: len(kv[1])):  # the scales first
        name = key.rstrip("?*")
        where = f"dataset '{gname}/{name}'"
        if name not in g:
            if key.endswith("?"):
                continue
            raise _malformed(p, f"missing {where}")
        ds = g[name]
        if not isinstance(ds, h5py.Dataset):
            raise _malformed(p, f"{where} is not a dataset")
        if ds.dtype.kind != "f":
            raise _malformed(p, f"{where} holds {ds.dtype} values, not floating point")
        if dims == (name,):
            if len(ds.shape) != 1:
                raise _malformed(p, f"{where} has shape {ds.shape}: a dimension scale is 1-D")
            if ds.shape[0] < 1 and not key.endswith("*"):
                raise _malformed(p, f"{where} is empty")
            sizes[name] = ds.shape[0]
        want = tuple(sizes.get(d, -1) for d in dims)
        if ds.shape != want:
            raise _malformed(p, f"{where} has shape {ds.shape}, not {want} ({', '.join(dims)})")
    return sizes


def check_layout(p: Path, f: h5py.File, kind: str, attrs: Mapping[str, Any]) -> None:
    """Check the file against its kind's layout before reading any data: root attribute
    types, required groups and datasets, dtypes and shapes, the total size; raise
    :class:`MalformedFile` naming the first member that is wrong."""
    straight = kind == "solve" and attrs.get("model") == "straight"
    for name, want in (STRAIGHT_ROOT if straight else ROOT.get(kind, {})).items():
        _check_attr(p, attrs, name, want)
    sizes: dict[str, dict[str, int]] = {}
    for gname, (required, spec) in GROUPS.get(kind, {}).items():
        if gname not in f:
            if required:
                raise _malformed(p, f"missing group {gname!r}")
            continue
        sizes[gname] = _check_group(p, f, gname, spec)
    if kind == "solve" and "snapshots" in f:
        g = f["snapshots"]
        if ("x" in g) != ("y" in g):
            raise _malformed(p, "dataset 'snapshots/x' or 'snapshots/y' without the other")
    shared = {"simulate": ("nodes", "links", "frames"), "tow": ("nodes", "links", "frames"),
              "compare": ("nodes", "frames", "sigma")}.get(kind, ())
    if len({sizes[g]["t"] for g in shared if g in sizes}) > 1:
        raise _malformed(p, f"groups {', '.join(map(repr, shared))} have different t")
    total = sum(ds.size for g in f.values() if isinstance(g, h5py.Group)
                for ds in g.values() if isinstance(ds, h5py.Dataset))
    if total > MAX_VALUES:
        raise NotAStringspliceFile(
            f"{str(p)!r} holds {total:.3g} values, more than the {MAX_VALUES:.3g} (2 GB) "
            "that are read at once")


def read(path: str | os.PathLike[str]) -> Contents:
    """Read a file stringsplice wrote. Raises FileNotFoundError if it is missing, and
    :class:`NotAStringspliceFile` if it is not HDF5, is damaged (truncated) or stringsplice
    did not write it. A group, dataset or root attribute looked up in the result but
    missing from the file raises :class:`MalformedFile` naming it."""
    p = _existing(path)
    try:
        with deferred():  # h5py objects live here: an interrupt is raised between datasets
            return _read(p)
    except NotAStringspliceFile:
        raise
    except DataError as e:  # data kept outside the file (module h5input)
        raise NotAStringspliceFile(str(e)) from None
    except (OSError, RuntimeError, ValueError, TypeError, KeyError) as e:
        # h5py's errors for a truncated or damaged file
        why = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise NotAStringspliceFile(f"{str(p)!r} is a damaged HDF5 file ({why})") from None


def shapes(path: str | os.PathLike[str]) -> tuple[str, dict[str, dict[str, tuple[int, ...]]]]:
    """The kind and the datasets' shapes (``{group: {name: shape}}``) of a stringsplice
    file, its layout checked as by :func:`read` but no data read: for bounds that must be
    checked before the work (``plot --animate`` draws one GIF frame per snapshot)."""
    p = _existing(path)
    try:
        with deferred(), open_hdf5(p, repr(str(p))) as f:
            attrs, kind = _header(p, f)
            return kind, {g: {n: d.shape for n, d in grp.items() if isinstance(d, h5py.Dataset)}
                          for g, grp in f.items() if isinstance(grp, h5py.Group)}
    except NotAStringspliceFile:
        raise
    except DataError as e:
        raise NotAStringspliceFile(str(e)) from None
    except (OSError, RuntimeError, ValueError, TypeError, KeyError) as e:
        why = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise NotAStringspliceFile(f"{str(p)!r} is a damaged HDF5 file ({why})") from None


def _existing(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{str(p)!r} does not exist")
    try:
        check_input(p, directory_ok=True)  # a FIFO or a device: before HDF5 opens it
    except DataError as e:
        raise NotAStringspliceFile(str(e)) from None
    if p.is_dir() or not h5py.is_hdf5(p):
        raise NotAStringspliceFile(f"{str(p)!r} is not an HDF5 file")
    return p


def _header(p: Path, f: h5py.File) -> tuple[dict[str, Any], str]:
    """The root attributes and the kind, the format and the layout checked."""
    attrs = {k: _plain(v) for k, v in f.attrs.items()}
    if not isinstance(attrs.get("format"), str) or attrs["format"] != FORMAT:
        raise NotAStringspliceFile(
            f"{str(p)!r} is an HDF5 file that stringsplice did not write "
            "(no format = 'stringsplice' attribute)"
        )
    kind = attrs.get("kind")
    version = attrs.get("format_version")
    if not isinstance(kind, str) or not kind:  # other kinds may come from newer commands
        raise _malformed(p, f"root attribute 'kind' must be a string, not {_short(kind)}")
    if not isinstance(version, int) or isinstance(version, bool):
        raise _malformed(p, "root attribute 'format_version' must be an integer, not "
                            f"{_short(version)}")
    if version > FORMAT_VERSION:
        raise NotAStringspliceFile(
            f"{str(p)!r} has format_version {_short(version)}; this stringsplice reads "
            f"up to {FORMAT_VERSION}"
        )
    check_layout(p, f, kind, attrs)
    return attrs, kind


def _read(p: Path) -> Contents:
    with open_hdf5(p, repr(str(p))) as f:
        attrs, kind = _header(p, f)
        out = Contents(path=p, kind=str(kind), attrs=_Required(attrs, p, "root attribute"),
                       groups=_Required({}, p, "group"), info=_Required({}, p, "group"))
        for gname, g in f.items():
            if not isinstance(g, h5py.Group):
                continue
            out.groups[gname] = _Required({}, p, f"dataset '{gname}/")
            out.info[gname] = _Required({}, p, f"dataset '{gname}/")
            for dname, ds in g.items():
                if isinstance(ds, h5py.Dataset):
                    check_interrupted()
                    check_storage(ds, repr(str(p)))
                    out.groups[gname][dname] = ds[()]
                    out.info[gname][dname] = _checked_info(
                        p, f"dataset '{gname}/{dname}'", ds.attrs)
    return out
