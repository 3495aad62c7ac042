"""Names, meanings and units of every quantity stringsplice prints or writes to a file.

Units are dimensions (L length, T time, M mass): the model is scale-free, so L is whatever
unit the length was given in, and sigma is in units where mu = 1 unless --mu says otherwise.
"""

from __future__ import annotations

from .fields import FIELD_INFO

#: The solved constants of one kink (stringsplice.Splice), in the order tables list them.
CONSTANT_INFO: dict[str, tuple[str, str]] = {
    "kink": ("jump in tangent angle at the splice, phi_b - phi_e", "rad"),
    "c": ("splice constant c: s_m^(3/2) = (c^2 + 1) t^2 / mu_tilde (eq. sm)", "1"),
    "d2": ("splice constant d^2: A(t) = (4/9) mu d^2 s_m / t^2 (eq. slope)", "1"),
    "phi_e": ("end-segment tangent angle, t > 0", "rad"),
    "phi_b": ("bulk tangent angle at the splice, t > 0", "rad"),
    "E": ("relative error of the end segment (eq. properr)", "1"),
    "phase_shift": ("angle the end turns through at t = 0, 2 phi_e", "rad"),
    "accel_prefactor": ("P in |mu d^2X^e/dt^2| = P |t|^(-2/3)", "M T^-4/3"),
    "half_window": ("T: the time at which s_m reaches the towed end s = L", "T"),
}

#: The string's parameters.
PARAMETER_INFO: dict[str, tuple[str, str]] = {
    "mu": ("mass per unit length", "M L^-1"),
    "mu_tilde": ("bulk constant mu_tilde = 4 mu (2/(3B))^(3/2)", "T^2 L^-3/2"),
    "length": ("length of the string (towed end at s = L)", "L"),
}

#: Everything, for files and plots.
INFO: dict[str, tuple[str, str]] = {**FIELD_INFO, **CONSTANT_INFO, **PARAMETER_INFO,
                                    "s_m": ("splice point s_m(t) (eq. sm)", "L")}
