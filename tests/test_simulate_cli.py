"""`stringsplice simulate`: the file against the in-memory run, the summary, errors, plots."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from cli_support import invoke, strict_json

import stringsplice as ss
from stringsplice.cli import simulate as simulate_cli
from stringsplice.simulate import simulate_model

FAST = ("--n", "12", "--frames", "5")


@pytest.fixture(scope="module")
def simfile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("sim") / "kinked.h5"
    invoke("simulate", "--kink", "4/9", *FAST, "-o", path)
    return path


def test_help_has_examples() -> None:
    out = invoke("simulate", "--help").output
    assert "Usage: stringsplice simulate" in out and "Examples:" in out


def test_file_holds_the_in_memory_run(simfile: Path) -> None:
    from stringsplice.io import read

    c = read(simfile)
    assert c.kind == "simulate"
    ps = ss.Pseudosolution.from_kink(4 / 9)
    sim = simulate_model(ps, n=12, frames=5)
    nodes, links, frames = c.groups["nodes"], c.groups["links"], c.groups["frames"]
    for name, want in (("x", sim.run.x), ("y", sim.run.y), ("vx", sim.run.vx),
                       ("x_pseudo", sim.pseudo_x), ("vy_pseudo", sim.pseudo_vy)):
        np.testing.assert_array_equal(nodes[name], want, err_msg=name)
    np.testing.assert_array_equal(nodes["s"], sim.run.chain.s)
    np.testing.assert_array_equal(links["s"], sim.run.chain.s_link)
    np.testing.assert_array_equal(links["tension"], sim.run.tension)
    np.testing.assert_array_equal(links["sigma_pseudo"], sim.pseudo_sigma)
    np.testing.assert_array_equal(frames["deviation"], sim.deviation)
    np.testing.assert_array_equal(frames["x_free"], sim.run.x[:, 0])
    np.testing.assert_array_equal(frames["energy_residual"], sim.energy_residual)
    np.testing.assert_array_equal(frames["ax_free"], sim.free_end_acceleration[:, 0])
    np.testing.assert_array_equal(frames["ay_free_pseudo"],
                                  sim.pseudo_free_end_acceleration[:, 1])
    np.testing.assert_array_equal(frames["free_end_acceleration_error"],
                                  sim.free_end_acceleration_error)
    a = c.attrs
    assert a["n"] == 12 and a["end_mass"] == "half" and a["scene"] == "sym"
    assert a["t0"] == sim.t0 and a["t1"] == sim.t1 and a["E"] == sim.E
    assert a["compression"] in (0, 1) and a["min_tension"] == sim.min_tension
    assert "simulate" in a["command_line"]
    assert a["max_relative_energy_residual"] == sim.relative_energy_residual
    assert a["free_end_acceleration_error_t0"] == sim.free_end_acceleration_error[0]
    for g in ("nodes", "links", "frames"):
        for name, info in c.info[g].items():
            assert info.get("units") is not None and info.get("long_name"), (g, name)


@pytest.mark.slow  # xarray, 1.5 s; test_io opens a solve file with it
def test_xarray_reads_every_group(simfile: Path) -> None:
    xr = pytest.importorskip("xarray")
    nodes = xr.open_dataset(simfile, engine="h5netcdf", group="nodes")
    assert dict(nodes.sizes) == {"t": 5, "s": 13}
    links = xr.open_dataset(simfile, engine="h5netcdf", group="links")
    assert dict(links.sizes) == {"t": 5, "s": 12}
    frames = xr.open_dataset(simfile, engine="h5netcdf", group="frames")
    assert frames["deviation"].dims == ("t",)
    assert nodes["x"].attrs["units"] == "L"


def test_json_summary_is_strict_and_agrees_with_the_engine() -> None:
    out = strict_json(invoke("simulate", "--kink", "0", *FAST, "--json").output)
    ps = ss.Pseudosolution.from_kink(0.0)
    sim = simulate_model(ps, n=12, frames=5)
    assert out["max_deviation"] == float(np.max(sim.deviation))
    assert out["n"] == 12 and out["t0"] == sim.t0 and out["E"] == sim.E
    assert out["compression"] is bool(sim.compression)  # a JSON true/false, the engine's
    assert out["min_tension"] == sim.min_tension
    assert out["max_relative_energy_residual"] == sim.relative_energy_residual
    assert out["max_relative_pseudo_energy_residual"] == sim.pseudo_relative_energy_residual
    assert out["free_end_acceleration_error_t0"] == float(sim.free_end_acceleration_error[0])


def test_a_large_E_is_flagged_on_stderr() -> None:
    r = invoke("simulate", "--kink", "1.0", *FAST)
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: E = ")]
    assert len(lines) == 1 and "1.17 > 1" in lines[0], r.stderr
    assert "warning: E" not in invoke("simulate", "--kink", "0", *FAST).stderr


def test_warning_lines() -> None:
    from types import SimpleNamespace

    from stringsplice.chain import Chain
    from stringsplice.integrators import EnergyBalance

    def sim(residual: float, jump: float, chain: Chain | None = None) -> SimpleNamespace:
        # an energy exchanged of 1, the balance's rounding 1e-15
        balance = EnergyBalance(residual, 1.0, 1e-15, jump, 0.25, 0.5)
        return SimpleNamespace(E=0.17, compression=False, energy_balance=balance,
                               run=SimpleNamespace(chain=chain or Chain(4)))

    assert simulate_cli.warning_lines([sim(1e-9, 1e-9)]) == []
    (line,) = simulate_cli.warning_lines([sim(0.02, 0.015)])
    assert "energy balance is off by 0.02 of the energy it exchanged" in line
    assert "0.015 of it between the frames at t = 0.25 and 0.5" in line and "--rtol" in line
    (line,) = simulate_cli.warning_lines([sim(0.02, 0.015, Chain(4, drag_normal=1.0))])
    assert "dop853" not in line and "--courant" in line  # DOP853 refuses drag
    (line,) = simulate_cli.warning_lines([sim(9e-4, 9e-4 * 1.5)])  # a jump, and back
    assert "between the frames at t = 0.25 and 0.5" in line
    assert len(simulate_cli.warning_lines([sim(float("nan"), 0.0)])) == 1


def test_window_options(tmp_path: Path) -> None:
    out = strict_json(invoke("simulate", "--kink", "0.3", *FAST, "--t0", "-0.5", "--t1",
                             "0.25", "--json").output)
    assert out["t0"] == -0.5 and out["t1"] == 0.25


@pytest.mark.parametrize("args, words", [
    (("--n", "1"), "--n"),
    (("--t0", "4/3"), "outside the open window"),
    (("--t1", "-2"), "outside the open window"),
    (("--t0", "0.2", "--t1", "0.1"), "later than t0"),
    (("--integrator", "dop853", "--rtol", "0"), "rtol must be in [100*eps, 0.1]"),
    (("--integrator", "dop853", "--atol", "-1e-9"), "atol must be in [1e-14, 0.1]"),
    (("--integrator", "dop853", "--rtol", "1e-17"), "100*eps"),
    (("--rtol", "1e-3"), "'--rtol' is a setting of the dop853 integrator, not of rattle"),
    (("--atol", "1e-3"), "'--atol' is a setting of the dop853 integrator, not of rattle"),
    (("--integrator", "dop853", "--courant", "0.3"),
     "'--courant' is a setting of the rattle integrator, not of dop853"),
    (("--integrator", "dop853", "--max-turn", "0.3"),
     "'--max-turn' is a setting of the rattle integrator, not of dop853"),
    (("--courant", "1.5"), "courant must be in (0, 1]"),
    (("--max-turn", "2"), "max_turn must be in (0, 1]"),
    (("--frames", "1"), "--frames"),
    (("--kink", "2"), "outside the valid range"),
    (("--integrator", "dop853", "--rtol", "nan"), "not a finite number"),
    (("--integrator", "euler"), "'--integrator'"),
    (("--grading", "1.5"), "grading must be in [0, 1]"),
    (("--grading", "nan"), "not a finite number"),
    (("--grading", "0.5", "--n", "5"), "too short for grading 0.5"),
    (("--start", "energy"), "'--start'"),
])
def test_usage_errors_exit_2_on_one_line(args: tuple[str, ...], words: str) -> None:
    base = ["--kink", "0"] if "--kink" not in args else []
    r = invoke("simulate", *base, *args, ok=False)
    assert r.exit_code == 2, r.output
    assert words in r.stderr
    assert "Traceback" not in r.stderr
    assert r.stdout == ""


def test_t0_error_names_the_option() -> None:
    r = invoke("simulate", "--kink", "0", "--t0", "-1.4", ok=False)
    assert r.exit_code == 2 and "'--t0'" in r.stderr


def test_missing_kink_and_existing_output(tmp_path: Path) -> None:
    assert invoke("simulate", ok=False).exit_code == 2
    target = tmp_path / "x.h5"
    target.write_bytes(b"old")
    r = invoke("simulate", "--kink", "0", *FAST, "-o", target, ok=False)
    assert r.exit_code == 2 and "--force" in r.stderr
    assert target.read_bytes() == b"old"


def test_a_failed_integration_exits_1(monkeypatch: pytest.MonkeyPatch) -> None:
    from stringsplice import simulate as sim_module
    from stringsplice.chain import SimulationFailed

    def fail(*args: object, **kwargs: object) -> None:
        raise SimulationFailed("the integrator stopped at t = 0.1: step size too small", 0.1)

    monkeypatch.setattr(sim_module, "simulate_model", fail)
    r = invoke("simulate", "--kink", "0", *FAST, ok=False)
    assert r.exit_code == 1
    assert r.stderr.strip() == "Error: the integrator stopped at t = 0.1: step size too small"


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_goes_to_stderr_on_a_terminal_only(monkeypatch: pytest.MonkeyPatch) -> None:
    term = _Terminal()
    monkeypatch.setattr(simulate_cli.sys, "stderr", term)
    with simulate_cli.progress(-1.0, 1.0) as report:
        assert report is not None
        report(-1.0)
        report(1.0)
    assert "simulating: t = +1.00000" in term.getvalue()
    pipe = io.StringIO()
    monkeypatch.setattr(simulate_cli.sys, "stderr", pipe)
    with simulate_cli.progress(-1.0, 1.0) as report:
        assert report is None
    assert pipe.getvalue() == ""
    # through the command, stderr is not a terminal: only the "wrote" line
    r = invoke("simulate", "--kink", "0", *FAST)
    assert "simulating" not in r.stderr


@pytest.mark.slow  # draws; test_plot_memory draws a simulation
def test_plot_overlays_the_file_data(simfile: Path, tmp_path: Path) -> None:
    out = invoke("plot", simfile, "-o", tmp_path).output.split()
    assert sorted(Path(p).name for p in out) == ["kinked-diagnostics.png",
                                                 "kinked-error-map.png",
                                                 "kinked-simulation.png"]
    from stringsplice.io import read
    from stringsplice.plot.simulate import diagnostics_figure, overlay_figure

    c = read(simfile)
    lines = {ln.get_gid(): ln for ax in overlay_figure(c).axes for ln in ax.lines}
    g = c.groups["nodes"]
    np.testing.assert_array_equal(lines["chain-snapshot-2"].get_xydata(),
                                  np.column_stack([g["x"][2], g["y"][2]]))
    np.testing.assert_array_equal(lines["pseudo-snapshot-4"].get_xydata(),
                                  np.column_stack([g["x_pseudo"][4], g["y_pseudo"][4]]))
    fr = c.groups["frames"]
    np.testing.assert_array_equal(lines["chain-free-end"].get_xydata(),
                                  np.column_stack([fr["x_free"], fr["y_free"]]))
    axes = diagnostics_figure(c).axes
    lines = {ln.get_gid(): ln for ax in axes for ln in ax.lines}
    np.testing.assert_array_equal(lines["deviation"].get_xydata()[:, 1], fr["deviation"])
    np.testing.assert_array_equal(lines["free-end-acceleration-error"].get_xydata()[:, 1],
                                  fr["free_end_acceleration_error"])
    # E is drawn with the acceleration error it is comparable with, not with the deviation
    assert lines["E"].axes is lines["free-end-acceleration-error"].axes
    assert lines["E"].axes is not lines["deviation"].axes
    np.testing.assert_array_equal(lines["tension-0"].get_xydata()[:, 1],
                                  c.groups["links"]["tension"][0])


#: Each integrator's settings on the command line, and what ran (issue 18).
SETTINGS = {"rattle": (("--courant", "0.4", "--max-turn", "0.05"),
                       {"courant": 0.4, "max_turn": 0.05}),
            "dop853": (("--rtol", "1e-6", "--atol", "1e-7"), {"rtol": 1e-6, "atol": 1e-7})}


@pytest.mark.parametrize("integrator", ["rattle", "dop853"])
def test_json_names_the_integrator_grading_and_start(integrator: str, tmp_path: Path) -> None:
    from stringsplice.integrators import integrator_named

    path = tmp_path / "g.h5"
    flags, settings = SETTINGS[integrator]
    out = strict_json(invoke("simulate", "--kink", "0", *FAST, "--integrator", integrator,
                             *flags, "--grading", "0.5", "--start", "links", "--json", "-o",
                             path).stdout)
    assert (out["integrator"], out["grading"], out["start"]) == (integrator, 0.5, "links")
    for key in ("final_deviation", "max_deviation", "wall_time", "nsolves", "nsteps"):
        assert key in out
    other = {"rattle": ("rtol", "atol"), "dop853": ("courant", "max_turn")}[integrator]
    assert {k: out[k] for k in settings} == settings and not set(other) & set(out)
    ps = ss.Pseudosolution.from_kink(0.0)
    sim = simulate_model(ps, n=12, frames=5, integrator=integrator_named(integrator, **settings),
                         grading=0.5, start="links")
    assert out["max_deviation"] == pytest.approx(float(np.max(sim.deviation)), rel=1e-12)
    import h5py

    with h5py.File(path) as f:
        assert (f.attrs["integrator"], f.attrs["grading"], f.attrs["start"]) == (
            integrator, 0.5, "links")
        # the file records exactly the settings used: rattle's two, and no rtol/atol
        assert {k: float(f.attrs[k]) for k in settings} == settings
        assert not set(other) & set(f.attrs)
        np.testing.assert_array_equal(f["nodes"]["s"][()], sim.run.chain.s)


def test_the_default_integrator_is_rattle() -> None:
    out = strict_json(invoke("simulate", "--kink", "0", *FAST, "--json").output)
    assert (out["integrator"], out["grading"], out["start"]) == ("rattle", 0.0, "mass")


def test_the_error_map_draws_the_file_s_distance_and_splice_point(simfile: Path) -> None:
    from stringsplice.io import read
    from stringsplice.plot.simulate import error_map_figure

    c = read(simfile)
    g, fr = c.groups["nodes"], c.groups["frames"]
    ax = error_map_figure(c).axes[0]
    lines = {ln.get_gid(): ln for ln in ax.lines}
    assert np.asarray(lines["s_m"].get_ydata()).tolist() == fr["s_m"].tolist()
    d = np.hypot(g["x"] - g["x_pseudo"], g["y"] - g["y_pseudo"])
    mesh = next(m for m in ax.collections if m.get_gid() == "error-map")
    top = float(d.max())
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(d.T.shape),
                               np.maximum(d, top * 1e-4).T, rtol=1e-12)
    # the 10% extent: at each frame the largest s where d > 0.1 max_s d (independently)
    ext = np.asarray(lines["extent-0.1"].get_ydata())
    for i in range(1, d.shape[0]):
        want = g["s"][np.nonzero(d[i] > 0.1 * d[i].max())[0].max()]
        assert ext[i] == want
