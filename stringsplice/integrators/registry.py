"""Every integrator by name, and the plugins that add their own.

``INTEGRATORS`` maps each name to its class: the built-ins here, one line each, and those
of plugins, loaded on the registry's first use from

* the modules named in the environment variable ``STRINGSPLICE_PLUGINS`` (comma-separated,
  importable: on ``PYTHONPATH`` or installed), each registering its classes with
  :func:`register` (``@register`` above the class), and
* the entry points of the group ``stringsplice.integrators`` of installed distributions,
  each naming a class (``mine = "my_integrator:Mine"``, registered) or a module.

An integrator's settings are its declared fields (``stringsplice.settings``): the command
line makes its options from them, files record them (:func:`described`) and read them back
(:func:`recorded`). Light: no numpy at import.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
from collections.abc import Iterator, Mapping
from typing import Any

from ..errors import ParameterError, StringspliceError
from ..settings import Setting, declared, merged, settings_of
from .dop853 import DOP853
from .protocol import Integrator
from .rattle import Rattle

#: The environment variable naming plugin modules (module docstring).
PLUGINS_VARIABLE = "STRINGSPLICE_PLUGINS"
#: The entry-point group of integrators (module docstring).
ENTRY_POINT_GROUP = "stringsplice.integrators"


class PluginError(ImportError, StringspliceError):
    """A plugin that cannot be loaded, or an integrator that cannot be registered."""


class Registry(Mapping[str, type]):
    """Integrator classes by name; the plugins load on the first look-up."""

    def __init__(self, builtins: Mapping[str, type]) -> None:
        self._classes = dict(builtins)
        self._state = "new"  # then "loading", "loaded"

    def _load(self) -> None:
        if self._state == "new":
            self._state = "loading"
            try:
                load_plugins(self)
            finally:
                self._state = "loaded"

    def __getitem__(self, name: str) -> type:
        self._load()
        return self._classes[name]

    def __iter__(self) -> Iterator[str]:
        self._load()
        return iter(dict(self._classes))

    def __len__(self) -> int:
        self._load()
        return len(self._classes)

    def register(self, cls: type) -> type:
        """Add the integrator class ``cls`` under its ``name`` (a decorator: returns it)."""
        name = getattr(cls, "name", None)
        if not (isinstance(name, str) and name.isidentifier()):
            raise PluginError(f"{cls!r}: an integrator needs a class attribute name, an "
                              "identifier (the --integrator choice)")
        if not (dataclasses.is_dataclass(cls) and callable(getattr(cls, "run", None))):
            raise PluginError(f"integrator {name!r}: a frozen dataclass with a run method "
                              "(stringsplice.integrators.protocol.Integrator)")
        old = self._classes.get(name)
        if old is not None and old is not cls and (old.__module__, old.__qualname__) != (
                cls.__module__, cls.__qualname__):
            raise PluginError(f"integrator {name!r} is registered already ({old.__module__}"
                              f".{old.__qualname__}): choose another name")
        self._classes[name] = cls
        return cls


def may_have_entry_points(path: list[str] | None = None) -> bool:
    """Whether a distribution on ``path`` (default sys.path) may declare an entry point of
    ENTRY_POINT_GROUP: its ``*.dist-info`` or ``*.egg-info`` folder's entry_points.txt
    names the group, or an entry is not a plain folder (a zip: not looked into). Reading
    those few files costs a millisecond; importing ``importlib.metadata`` to ask costs 30
    (email, zipfile, csv, ...): the command line's start-up, at every ``--help``."""
    import sys

    header = f"[{ENTRY_POINT_GROUP}]"
    for entry in sys.path if path is None else path:
        folder = entry or "."
        if not os.path.isdir(folder):
            if os.path.exists(folder):  # a zip or an egg file
                return True
            continue
        try:
            names = os.listdir(folder)
        except OSError:
            continue
        for name in names:
            if name.endswith((".dist-info", ".egg-info")):
                try:
                    with open(os.path.join(folder, name, "entry_points.txt")) as f:
                        if header in f.read():
                            return True
                except OSError:
                    continue
    return False


def load_plugins(registry: Registry) -> None:
    """Import the modules of ``STRINGSPLICE_PLUGINS`` and load the entry points of
    ``stringsplice.integrators`` (module docstring); PluginError names the one that fails."""
    for module in filter(None, (m.strip() for m in
                                os.environ.get(PLUGINS_VARIABLE, "").split(","))):
        try:
            importlib.import_module(module)
        except Exception as e:
            raise PluginError(f"{PLUGINS_VARIABLE}: cannot import {module!r}: "
                              f"{type(e).__name__}: {e}") from e
    if not may_have_entry_points():
        return
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
        except Exception as e:
            raise PluginError(f"entry point {ep.name} = {ep.value!r} ({ENTRY_POINT_GROUP}): "
                              f"{type(e).__name__}: {e}") from e
        if isinstance(obj, type):
            registry.register(obj)


#: Every integrator by name: adding one is its class and one line here.
INTEGRATORS = Registry({
    Rattle.name: Rattle,
    DOP853.name: DOP853,
})
register = INTEGRATORS.register
DEFAULT_INTEGRATOR: Integrator = Rattle()


def integrator_settings() -> dict[str, Setting]:
    """Every integrator's settings by name, each owned by the integrators that declare it
    (``settings.merged``), in registry order."""
    return merged([declared(cls) for cls in INTEGRATORS.values()])


def owners(setting: str) -> tuple[str, ...]:
    """The names of the integrators that have ``setting`` (empty if none has)."""
    s = integrator_settings().get(setting)
    return s.owners if s is not None else ()


def owner_text(names: tuple[str, ...]) -> str:
    """``dop853``, ``dop853 and radau``, ``a, b and c``."""
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def default_of(integrator: str, setting: str) -> Any:
    """The default of ``setting`` under ``integrator`` (its own declaration's)."""
    return next(s.default for s in declared(INTEGRATORS[integrator]) if s.name == setting)


def integrator_named(name: str, **settings: Any) -> Integrator:
    """The integrator ``name`` with ``settings`` (the others at their defaults), or
    ParameterError for an unknown name or a setting of another integrator."""
    if name not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {tuple(INTEGRATORS)}, got {name!r}")
    cls = INTEGRATORS[name]
    own = {s.name for s in declared(cls)}
    for k in settings:
        if k not in own:
            other = owners(k)
            where = f"a setting of {owner_text(other)}" if other else "no integrator's setting"
            raise ParameterError(f"{k} is {where}, not of {name}")
    return cls(**settings)  # type: ignore[no-any-return]


def settings_of_integrator(integrator: Integrator) -> dict[str, Any]:
    """An integrator's settings by name: its declared fields (or its ``settings()``, for an
    object that declares none)."""
    out = settings_of(integrator)
    if not out and callable(getattr(integrator, "settings", None)):
        return dict(integrator.settings())  # type: ignore[attr-defined]
    return out


def described(integrator: Integrator) -> dict[str, Any]:
    """``{"integrator": name, **settings}``: what files, tables and JSON record of it."""
    return {"integrator": integrator.name, **settings_of_integrator(integrator)}


def recorded(values: Mapping[str, Any]) -> Integrator:
    """The integrator a file's attributes (or a summary) describe (``described``): its
    name and those of its settings present, each as its declared kind. A file written
    before the settings were recorded gives the defaults for the ones it lacks (rattle's
    courant and max_turn, which no command could change then); another integrator's
    settings (rtol and atol, which such files held under rattle too) are ignored."""
    name = str(values.get("integrator", DEFAULT_INTEGRATOR.name))
    if name not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {tuple(INTEGRATORS)}, got {name!r}")
    own = declared(INTEGRATORS[name])
    return integrator_named(name, **{s.name: _as_kind(s, values[s.name]) for s in own
                                     if s.name in values})


def _as_kind(s: Setting, value: Any) -> Any:
    if s.kind == "float":
        return float(value)
    if s.kind == "int":
        return int(value)
    return value.decode() if isinstance(value, bytes) else value


def as_integrator(integrator: Integrator | str) -> Integrator:
    """An integrator object, or a registered name for that integrator's defaults."""
    if isinstance(integrator, str):
        return integrator_named(integrator)
    if not (callable(getattr(integrator, "run", None))
            and isinstance(getattr(integrator, "name", None), str)):
        raise ParameterError(f"integrator must be one of {tuple(INTEGRATORS)} or an object "
                             f"like stringsplice.integrators.Rattle(), got {integrator!r}")
    return integrator
