"""Names, meanings and units of every quantity stringsplice prints or writes to a file: the
one table, for tables, files and figures alike.

Units are dimensions (L length, T time, M mass): the model is scale-free, so L is whatever
unit the length was given in, and sigma is in units where mu = 1 unless --mu says otherwise.
"""

from __future__ import annotations

#: What each field means and its units (L = length, T = time, M = mass), for files and plots.
FIELD_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "T"),
    "s": ("arc length from the free end", "L"),
    "x": ("position X", "L"),
    "y": ("position Y", "L"),
    "phi": ("tangent angle", "rad"),
    "sigma": ("stress (tension)", "M L T^-2"),
    "kappa": ("curvature", "L^-1"),
    "vx": ("velocity dX/dt at fixed s", "L T^-1"),
    "vy": ("velocity dY/dt at fixed s", "L T^-1"),
    "ax": ("acceleration d2X/dt2 at fixed s", "L T^-2"),
    "ay": ("acceleration d2Y/dt2 at fixed s", "L T^-2"),
    "s_m": ("splice point s_m(t) (eq. sm)", "L"),
}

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
INFO: dict[str, tuple[str, str]] = {**FIELD_INFO, **CONSTANT_INFO, **PARAMETER_INFO}

#: long_name and units of every dataset a simulate file holds (its own names: "x" there is
#: the chain's position).
SIM_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "T"),
    "s": ("arc length from the free end", "L"),
    "x": ("chain position X", "L"),
    "y": ("chain position Y", "L"),
    "vx": ("chain velocity dX/dt", "L T^-1"),
    "vy": ("chain velocity dY/dt", "L T^-1"),
    "x_pseudo": ("pseudosolution position X", "L"),
    "y_pseudo": ("pseudosolution position Y", "L"),
    "vx_pseudo": ("pseudosolution velocity dX/dt at fixed s", "L T^-1"),
    "vy_pseudo": ("pseudosolution velocity dY/dt at fixed s", "L T^-1"),
    "tension": ("chain link tension", "M L T^-2"),
    "sigma_pseudo": ("pseudosolution stress (tension)", "M L T^-2"),
    "theta": ("chain link angle", "rad"),
    "x_free": ("chain free end X", "L"),
    "y_free": ("chain free end Y", "L"),
    "x_free_pseudo": ("pseudosolution free end X", "L"),
    "y_free_pseudo": ("pseudosolution free end Y", "L"),
    "ax_free": ("chain free end acceleration d2X/dt2", "L T^-2"),
    "ay_free": ("chain free end acceleration d2Y/dt2", "L T^-2"),
    "ax_free_pseudo": ("pseudosolution free end acceleration d2X/dt2", "L T^-2"),
    "ay_free_pseudo": ("pseudosolution free end acceleration d2Y/dt2", "L T^-2"),
    "free_end_acceleration_error": (
        "|a_chain(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)|, compare E", "1"),
    "s_m": ("splice point s_m(t) (eq. sm)", "L"),
    "deviation": ("max over s of |X_chain - X_pseudo| / L", "1"),
    "free_end_distance": ("|X_chain(0, t) - X_pseudo(0, t)|", "L"),
    "min_tension": ("least chain tension at this frame", "M L T^-2"),
    "kinetic": ("chain kinetic energy", "M L^2 T^-2"),
    "work": ("work done by the tow on the chain since t0", "M L^2 T^-2"),
    "energy_residual": ("chain KE(t) - KE(t0) - work", "M L^2 T^-2"),
    "kinetic_pseudo": ("pseudosolution kinetic energy", "M L^2 T^-2"),
    "work_pseudo": ("work done by the pseudosolution's towed end since t0", "M L^2 T^-2"),
}

#: long_name and units of every dataset a compare file holds ("x" there is the data's).
COMPARE_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "T"),
    "s": ("arc length from the free end", "L"),
    "x": ("data position X", "L"),
    "y": ("data position Y", "L"),
    "x_pseudo": ("pseudosolution position X", "L"),
    "y_pseudo": ("pseudosolution position Y", "L"),
    "x_chain": ("chain position X, interpolated in s", "L"),
    "y_chain": ("chain position Y, interpolated in s", "L"),
    "sigma": ("data stress (tension)", "M L T^-2"),
    "sigma_pseudo": ("pseudosolution stress (tension)", "M L T^-2"),
    "deviation": ("max over s of |X - X_pseudo| / L", "1"),
    "free_end_distance": ("|X(0, t) - X_pseudo(0, t)|", "L"),
    "tension_error": ("max over s of |sigma - sigma_pseudo| / max over s of sigma_pseudo",
                      "1"),
    "length_error": ("(polygon length - arc-length span) / L", "1"),
    "chain_deviation": ("max over s of |X_chain - X_pseudo| / L", "1"),
    "data_chain_deviation": ("max over s of |X - X_chain| / L", "1"),
    "ax_free": ("data free end acceleration d2X/dt2 (second difference)", "L T^-2"),
    "ay_free": ("data free end acceleration d2Y/dt2 (second difference)", "L T^-2"),
    "ax_free_pseudo": ("pseudosolution free end d2X/dt2 (same second difference)",
                       "L T^-2"),
    "ay_free_pseudo": ("pseudosolution free end d2Y/dt2 (same second difference)",
                       "L T^-2"),
    "free_end_acceleration_error": (
        "|a(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)|, compare E", "1"),
}

#: The columns ``sweep --simulate`` adds to a sweep: one chain simulation per kink.
SIMULATED_SWEEP_INFO: dict[str, tuple[str, str]] = {
    "deviation_at_zero": ("chain against pseudosolution at t = 0, max over s of |dX| / L",
                          "1"),
    "max_deviation": ("max over frames and s of |X_chain - X_pseudo| / L", "1"),
    "free_end_acceleration_error": (
        "median over t0 + 0.05 T <= t < 0 of |a_chain - a_pseudo| / |a_pseudo| at s = 0, "
        "compare E", "1"),
    "min_tension": ("least chain link tension (negative: compression)", "M L T^-2"),
    "relative_energy_residual": ("chain max |KE - KE(t0) - work| / max KE", "1"),
}
