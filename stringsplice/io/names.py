"""Names, meanings and units of every quantity stringsplice prints or writes to a file: the
one table, for tables, files and figures alike.

Units are the string's own units (the model is scale-free): L is whatever unit the length
was given in, M the mass unit in which mu is given per L (mu in M L^-1), and ``tau`` the time
unit they imply through mu_tilde (in tau^2 L^(-3/2)). The time unit is ``tau``, never "T",
which is the half window T_half. Every units string parses with pint once those three base
units are defined (:data:`UNIT_DEFINITIONS`; docs/hdf5-format.md): products by spaces,
powers by ``^``, a fractional power in parentheses (``tau^(-4/3)``), "1" for a pure number.
"""

from __future__ import annotations

from ..integrators.registry import INTEGRATORS, integrator_settings, owner_text
from ..measure_table import TABLE as MEASURE_TABLE
from ..options import CHAIN, chain_settings


def setting_rows() -> tuple[dict[str, tuple[str, str]], dict[str, tuple[str, str]]]:
    """The declared settings' rows (``stringsplice.settings``): the chain's (by name) and
    every integrator's, each meaning prefixed with the integrators that own it."""
    chain = {s.name: (s.meaning or s.help, s.unit) for s in chain_settings()}
    own = {s.name: (f"{owner_text(s.owners)}: {s.meaning or s.help}", s.unit)
           for s in integrator_settings().values() if s.owners != (CHAIN,)}
    return chain, own


def integrator_row() -> tuple[str, str]:
    """The ``integrator`` row: each registered one's brief."""
    briefs = {n: str(getattr(c, "brief", "")) for n, c in INTEGRATORS.items()}
    said = "; ".join(f"{n}: {b}" if b else n for n, b in briefs.items())
    return f"time stepper ({said})", ""


_CHAIN, _OWN = setting_rows()

#: The pint definitions under which every units string here parses (docs/hdf5-format.md):
#: ``ureg = pint.UnitRegistry(None)``, then ``ureg.define(d)`` for each.
UNIT_DEFINITIONS = ("L = [length]", "M = [mass]", "tau = [time]", "rad = []")

#: What each field means and its units (L = length, T = time, M = mass), for files and plots.
FIELD_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "tau"),
    "s": ("arc length from the free end", "L"),
    "x": ("position X", "L"),
    "y": ("position Y", "L"),
    "phi": ("tangent angle", "rad"),
    "sigma": ("stress (tension)", "M L tau^-2"),
    "kappa": ("curvature", "L^-1"),
    "vx": ("velocity dX/dt at fixed s", "L tau^-1"),
    "vy": ("velocity dY/dt at fixed s", "L tau^-1"),
    "ax": ("acceleration d2X/dt2 at fixed s", "L tau^-2"),
    "ay": ("acceleration d2Y/dt2 at fixed s", "L tau^-2"),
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
    "accel_prefactor": ("P in |mu d^2X^e/dt^2| = P |t|^(-2/3)", "M tau^(-4/3)"),
    "half_window": ("T_half, the half window: s_m reaches the towed end s = L at "
                    "t = +-T_half", "tau"),
    "c2": ("straight splice constant c^2: s_m = c^2 |t|^(1/2) / mu (Appendix B, eq. sm2)",
           "M tau^(-1/2)"),
}

#: The string's parameters.
PARAMETER_INFO: dict[str, tuple[str, str]] = {
    "mu": ("mass per unit length", "M L^-1"),
    "mu_tilde": ("bulk constant mu_tilde = 4 mu (2/(3B))^(3/2)", "tau^2 L^(-3/2)"),
    "length": ("length of the string (towed end at s = L)", "L"),
}

#: Everything, for files and plots.
INFO: dict[str, tuple[str, str]] = {**FIELD_INFO, **CONSTANT_INFO, **PARAMETER_INFO}

#: long_name and units of every dataset a simulate file holds (its own names: "x" there is
#: the chain's position).
SIM_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "tau"),
    "s": ("arc length from the free end", "L"),
    "x": ("chain position X", "L"),
    "y": ("chain position Y", "L"),
    "vx": ("chain velocity dX/dt", "L tau^-1"),
    "vy": ("chain velocity dY/dt", "L tau^-1"),
    "x_pseudo": ("pseudosolution position X", "L"),
    "y_pseudo": ("pseudosolution position Y", "L"),
    "vx_pseudo": ("pseudosolution velocity dX/dt at fixed s", "L tau^-1"),
    "vy_pseudo": ("pseudosolution velocity dY/dt at fixed s", "L tau^-1"),
    "tension": ("chain link tension", "M L tau^-2"),
    "sigma_pseudo": ("pseudosolution stress (tension)", "M L tau^-2"),
    "theta": ("chain link angle", "rad"),
    "curvature": ("chain curvature 2 sin(psi_j / 2) / lbar_j at the nodes (with bending)",
                  "L^-1"),
    "bending_moment": ("chain bending moment EI sin(psi_j) / lbar_j at the nodes (with "
                       "bending)", "M L^2 tau^-2"),
    "x_free": ("chain free end X", "L"),
    "y_free": ("chain free end Y", "L"),
    "x_free_pseudo": ("pseudosolution free end X", "L"),
    "y_free_pseudo": ("pseudosolution free end Y", "L"),
    "ax_free": ("chain free end acceleration d2X/dt2", "L tau^-2"),
    "ay_free": ("chain free end acceleration d2Y/dt2", "L tau^-2"),
    "ax_free_pseudo": ("pseudosolution free end acceleration d2X/dt2", "L tau^-2"),
    "ay_free_pseudo": ("pseudosolution free end acceleration d2Y/dt2", "L tau^-2"),
    "free_end_acceleration_error": (
        "instantaneous |a_chain(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)|, a_chain = T_0 e_0 "
        "/ m_0 (the summary's measure is from second differences over the frames)", "1"),
    "s_m": ("splice point s_m(t) (eq. sm)", "L"),
    "deviation": ("max over s of |X_chain - X_pseudo| / L", "1"),
    "free_end_distance": ("|X_chain(0, t) - X_pseudo(0, t)|", "L"),
    "min_tension": ("least chain tension at this frame", "M L tau^-2"),
    "kinetic": ("chain kinetic energy", "M L^2 tau^-2"),
    "work": ("work done by the tow on the chain since t0", "M L^2 tau^-2"),
    "energy_residual": ("chain KE(t) - KE(t0) - work", "M L^2 tau^-2"),
    "kinetic_pseudo": ("pseudosolution kinetic energy", "M L^2 tau^-2"),
    "work_pseudo": ("work done by the pseudosolution's towed end since t0", "M L^2 tau^-2"),
    "fx_handle": ("the chain's force on the handle X, -T e at s = L", "M L tau^-2"),
    "fy_handle": ("the chain's force on the handle Y, -T e at s = L", "M L tau^-2"),
    "handle_power": ("power into the chain through the handle, T e . v at s = L",
                     "M L^2 tau^-3"),
    "drag_power": ("the drag's power on the chain (with drag)", "M L^2 tau^-3"),
}

#: What ``stringsplice simulate`` prints, in order: meaning and units (the run's summary).
SUMMARY_INFO: dict[str, tuple[str, str]] = {
    "kink": ("jump in tangent angle at the splice", "rad"),
    "E": ("the pseudosolution's relative error (eq. properr)", "1"),
    "half_window": ("T_half: the pseudosolution exists for |t| <= T_half", "tau"),
    "n": _CHAIN["n"],
    "t0": ("start", "tau"),
    "t1": ("end", "tau"),
    "integrator": integrator_row(),
    **{k: v for k, v in _CHAIN.items() if k != "n"},
    **_OWN,
    "nsteps": ("accepted steps", "1"),
    "nsolves": ("tridiagonal solves (dop853: one per right-hand side)", "1"),
    "wall_time": ("integration time (wall clock, seconds)", "s"),
    **{m.name: (m.meaning, m.unit) for m in MEASURE_TABLE if m.kind == "measure"},
    "max_free_end_distance": ("max over frames of |X_chain(0) - X_pseudo(0)|", "L"),
    "free_end_acceleration_from": (
        "t0 + the start's wave time across the bulk, sqrt(mu / sigma) from s_m(t0) to L",
        "tau"),
    "acceleration_frames": ("frames in that median", "1"),
    "free_end_acceleration_error_t0": (
        "the chain's instantaneous |a - a_pseudo| / |a_pseudo| at t0 alone: the start's "
        "impulse, not the analogue of E", "1"),
    **{m.name: (m.meaning, m.unit) for m in MEASURE_TABLE if m.kind != "measure"},
    "min_tension": ("least link tension (negative: compression)", "M L tau^-2"),
    "min_tension_t": ("when", "tau"),
    "min_tension_s": ("where", "L"),
    "tension_rounding": ("what the tensions are known to: a least tension above minus this "
                         "is no compression", "M L tau^-2"),
    "compression": ("a link was compressed beyond tension_rounding (at the free end's "
                    "links: the grid's; the warning says which)", ""),
    "max_energy_residual": ("max |KE - KE(t0) - tow work|, chain", "M L^2 tau^-2"),
    "energy_scale": ("the energy exchanged: max over frames of |tow work|, |KE - KE(t0)|, "
                     "|PE - PE(t0)| (at least the energies' rounding)", "M L^2 tau^-2"),
    "max_relative_energy_residual": ("max_energy_residual over energy_scale", "1"),
    "max_energy_jump": ("the balance's largest change between two frames", "M L^2 tau^-2"),
    "max_energy_jump_t0": ("from the frame at", "tau"),
    "max_energy_jump_t1": ("to the frame at", "tau"),
    "max_pseudo_energy_residual": ("max |KE - KE(t0) - tow work|, pseudosolution",
                                   "M L^2 tau^-2"),
    "max_relative_pseudo_energy_residual": ("the same over its largest KE", "1"),
    "projection_energy": ("KE(t0) - KE of the start's data, all N+1 nodes: what the start's "
                          "impulse gave (> 0) or took (< 0)", "M L^2 tau^-2"),
    "max_tip_speed": ("the free end's greatest speed, over every step (the crack)",
                      "L tau^-1"),
    "max_tip_speed_t": ("when", "tau"),
}

#: long_name and units of every dataset a compare file holds ("x" there is the data's).
COMPARE_INFO: dict[str, tuple[str, str]] = {
    "t": ("time", "tau"),
    "s": ("arc length from the free end", "L"),
    "x": ("data position X", "L"),
    "y": ("data position Y", "L"),
    "x_pseudo": ("pseudosolution position X", "L"),
    "y_pseudo": ("pseudosolution position Y", "L"),
    "x_chain": ("chain position X, interpolated in s", "L"),
    "y_chain": ("chain position Y, interpolated in s", "L"),
    "sigma": ("data stress (tension)", "M L tau^-2"),
    "sigma_pseudo": ("pseudosolution stress (tension)", "M L tau^-2"),
    "deviation": ("max over s of |X - X_pseudo| / L", "1"),
    "free_end_distance": ("|X(0, t) - X_pseudo(0, t)|", "L"),
    "tension_error": ("max over s of |sigma - sigma_pseudo| / max over s of sigma_pseudo",
                      "1"),
    "length_error": ("(polygon length - arc-length span) / L", "1"),
    "chain_deviation": ("max over s of |X_chain - X_pseudo| / L", "1"),
    "data_chain_deviation": ("max over s of |X - X_chain| / L", "1"),
    "ax_free": ("data free end acceleration d2X/dt2 (second difference)", "L tau^-2"),
    "ay_free": ("data free end acceleration d2Y/dt2 (second difference)", "L tau^-2"),
    "ax_free_pseudo": ("pseudosolution free end d2X/dt2 (same second difference)",
                       "L tau^-2"),
    "ay_free_pseudo": ("pseudosolution free end d2Y/dt2 (same second difference)",
                       "L tau^-2"),
    "free_end_acceleration_error": (
        "|a(0, t) - a_pseudo(0, t)| / |a_pseudo(0, t)|, compare E", "1"),
}

#: The columns ``sweep --simulate`` adds to a sweep: one chain simulation per kink (the
#: measures' from ``measure_table``), and refinement's for each measure.
SIMULATED_SWEEP_INFO: dict[str, tuple[str, str]] = {
    **{m.name: (m.sweep or m.meaning, m.unit) for m in MEASURE_TABLE},
    "min_tension": ("least chain link tension (negative: compression)", "M L tau^-2"),
    "relative_energy_residual": ("chain max |KE - KE(t0) - work| over the energy "
                                 "exchanged (max |work|, |KE - KE(t0)|)", "1"),
}
for _m in MEASURE_TABLE:
    SIMULATED_SWEEP_INFO[f"{_m.name}_uncertainty"] = (
        f"bar of {_m.name} at the finest N (--refine; grid-convergence index, NaN: not "
        "converged)", _m.unit)
    SIMULATED_SWEEP_INFO[f"{_m.name}_converged"] = (
        f"1 if {_m.name} converged over the levels of --refine, else 0", "1")
    SIMULATED_SWEEP_INFO[f"{_m.name}_order"] = (f"observed order of {_m.name} (--refine 3)",
                                                "1")
    SIMULATED_SWEEP_INFO[f"{_m.name}_richardson"] = (
        f"Richardson estimate of {_m.name} (--refine 3; NaN: not monotone and converged)",
        _m.unit)

#: long_name and units of every dataset a tow file holds (a chain towed along any path,
#: ``kind = "tow"``): a simulate file's own names without the pseudosolution's, and gravity's
#: potential energy.
TOW_INFO: dict[str, tuple[str, str]] = {
    **{k: v for k, v in SIM_INFO.items() if "pseudo" not in k and k not in (
        "s_m", "deviation", "free_end_distance", "free_end_acceleration_error")},
    "x_tow": ("towed end X", "L"),
    "y_tow": ("towed end Y", "L"),
    "potential": ("chain potential energy g sum_j m_j y_j", "M L^2 tau^-2"),
    "energy_residual": ("chain KE(t) - KE(t0) + PE(t) - PE(t0) - work", "M L^2 tau^-2"),
}

#: What ``stringsplice simulate --tow PATH`` prints without a kink, in order.
TOW_SUMMARY_INFO: dict[str, tuple[str, str]] = {
    "tow": ("what moves the towed end s = L (a path file; none: free; pull PATH: a "
            "force)", ""),
    "shape": ("the start (a shape file or a built-in shape)", ""),
    "gravity": ("g, pulling along -y", "L tau^-2"),
    **{k: SUMMARY_INFO[k] for k in ("n", "t0", "t1", "integrator", *_OWN, "nsteps",
                                     "nsolves", "wall_time", "min_tension", "min_tension_t",
                                     "min_tension_s", "tension_rounding", "compression")},
    "max_tip_speed": ("the free end's greatest speed, over every step", "L tau^-1"),
    "max_tip_speed_t": ("when", "tau"),
    "max_energy_residual": ("max |KE + PE - (KE + PE)(t0) - tow work|, chain",
                            "M L^2 tau^-2"),
    **{k: SUMMARY_INFO[k] for k in ("energy_scale", "max_relative_energy_residual",
                                     "max_energy_jump", "max_energy_jump_t0",
                                     "max_energy_jump_t1")},
    "projection_energy": SUMMARY_INFO["projection_energy"],
    "mu": ("line density", "M L^-1"),
    "length": ("string length", "L"),
    "frames": ("recorded instants", "1"),
    **{k: v for k, v in _CHAIN.items() if k != "n"},
}
