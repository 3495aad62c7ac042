"""stringsplice: free-end pseudosolutions of a moving inextensible string.

Reference implementation of J. A. Hanna and C. D. Santangelo, "At the end of a moving
string". The core is pure numerics: no files, no terminal.

>>> import stringsplice as ss
>>> sol = ss.solve(0.0)
>>> float(sol.d2), float(sol.E)
(2.4, 0.16666666666666669)
"""

from __future__ import annotations

from ._version import __version__
from .errors import DomainError, KinkOutOfRange, ParameterError, StringspliceError
from .fields import FIELD_NAMES, Fields
from .optimum import DEFAULT_RTOL, ErrorMinimum, error_minimum
from .params import MU_TILDE_PAPER, StringParams
from .pseudosolution import SCENES, Pseudosolution, Scene, make_scene
from .splice import KINK_MAX, Conditions, Splice, check_kink, conditions, solve
from .straight import StraightSplice

__all__ = [
    "DEFAULT_RTOL", "FIELD_NAMES", "KINK_MAX", "MU_TILDE_PAPER", "SCENES",
    "Conditions", "DomainError", "ErrorMinimum", "Fields", "KinkOutOfRange",
    "ParameterError", "Pseudosolution", "Scene", "Splice", "StringParams",
    "StraightSplice", "StringspliceError", "check_kink", "conditions", "error_minimum",
    "make_scene", "solve",
    "__version__",
]
