"""stringsplice: free-end pseudosolutions of a moving inextensible string.

Reference implementation of J. A. Hanna and C. D. Santangelo, "At the end of a moving
string". The core is pure numerics: no files, no terminal.

>>> import stringsplice as ss
>>> sol = ss.solve(0.0)
>>> float(sol.d2), float(sol.E)
(2.4, 0.16666666666666669)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from ._version import __version__
from .errors import (
    DomainError,
    KinkOutOfRange,
    NumeralError,
    ParameterError,
    StringspliceError,
)

# The numerical modules load on first use (PEP 562), so that `import stringsplice.cli`, and
# with it `stringsplice --help`, does not pay for numpy: the CLI's start-up budget is
# about that of importing click.
_LAZY = {
    "FIELD_NAMES": "fields", "Fields": "fields",
    "DEFAULT_RTOL": "optimum", "ErrorMinimum": "optimum", "error_minimum": "optimum",
    "MU_TILDE_PAPER": "params", "StringParams": "params",
    "SCENES": "pseudosolution", "Pseudosolution": "pseudosolution", "Scene": "pseudosolution",
    "make_scene": "pseudosolution",
    "KINK_MAX": "splice", "Conditions": "splice", "Splice": "splice",
    "check_kink": "splice", "conditions": "splice", "solve": "splice",
    "StraightSplice": "straight",
}

if TYPE_CHECKING:
    from .fields import FIELD_NAMES, Fields
    from .optimum import DEFAULT_RTOL, ErrorMinimum, error_minimum
    from .params import MU_TILDE_PAPER, StringParams
    from .pseudosolution import SCENES, Pseudosolution, Scene, make_scene
    from .splice import KINK_MAX, Conditions, Splice, check_kink, conditions, solve
    from .straight import StraightSplice


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "DEFAULT_RTOL", "FIELD_NAMES", "KINK_MAX", "MU_TILDE_PAPER", "SCENES",
    "Conditions", "DomainError", "ErrorMinimum", "Fields", "KinkOutOfRange", "NumeralError",
    "ParameterError", "Pseudosolution", "Scene", "Splice", "StringParams",
    "StraightSplice", "StringspliceError", "check_kink", "conditions", "error_minimum",
    "make_scene", "solve",
    "__version__",
]
