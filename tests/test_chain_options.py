"""One set of chain options for simulate, compare --chain and sweep --simulate (issue 18):
the same names and defaults, another integrator's option refused naming its integrator,
and the same bounds before any work."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import pytest
from cli_support import invoke, strict_json

from stringsplice.cli.main import cli

#: The chain's options by name, and sweep's names for dop853's tolerances (its --rtol is
#: the E minimum's).
CHAIN = ("n", "integrator", "courant", "max_turn", "rtol", "atol", "grading", "start",
         "end_mass")
SWEEP_NAMES = {"rtol": "sim_rtol", "atol": "sim_atol"}


def _chain_params(command: str) -> dict[str, tuple[Any, ...]]:
    ctx = cli.make_context("stringsplice", ["--help"], resilient_parsing=True)
    cmd = cli.get_command(ctx, command)
    assert cmd is not None
    params = {p.name: p for p in cmd.params}
    out = {}
    for name in CHAIN:
        p = params[SWEEP_NAMES.get(name, name) if command == "sweep" else name]
        assert isinstance(p, click.Option)
        choices = tuple(p.type.choices) if isinstance(p.type, click.Choice) else None
        out[name] = (tuple(p.opts), float(p.default) if isinstance(p.default, float) else p.default,
                     choices, type(p.type).__name__)
    return out


def test_the_three_commands_share_the_chain_options() -> None:
    simulate, compare, sweep = (_chain_params(c) for c in ("simulate", "compare", "sweep"))
    assert simulate == compare
    renamed = {k: (tuple(o.replace("--rtol", "--sim-rtol").replace("--atol", "--sim-atol")
                         for o in v[0]), *v[1:]) for k, v in simulate.items()}
    assert sweep == renamed
    assert simulate["n"][1] == 400 and simulate["integrator"][2][:2] == ("rattle", "dop853")


def _option_blocks(help_text: str) -> dict[str, str]:
    """--help's Options section: each option's first flag -> its whole entry (one line)."""
    blocks: dict[str, str] = {}
    flag = None
    for line in help_text.split("Options:", 1)[1].splitlines():
        stripped = line.strip()
        if line.startswith("  -") and not line.startswith("    "):
            flag = stripped.split()[0].rstrip(",")
            blocks[flag] = stripped
        elif flag is not None:
            blocks[flag] += " " + stripped
    return blocks


@pytest.mark.parametrize("command", ["simulate", "compare", "sweep"])
def test_help_lists_the_chain_options_with_their_defaults(command: str) -> None:
    blocks = _option_blocks(invoke(command, "--help").output)
    tol = "--sim-" if command == "sweep" else "--"
    for flag, default in (("--n", "400"), ("--integrator", "rattle"), ("--courant", "0.5"),
                          ("--max-turn", "0.1"), ("--grading", "0.0"), ("--start", "mass"),
                          ("--end-mass", "half"), (tol + "rtol", "1e-08"),
                          (tol + "atol", "1e-08")):
        # dop853's tolerances: "1e-08", or "dop853: 1e-08, ..." beside another owner's
        words = ("[default: ", "[default: (dop853: ") if tol in flag else ("[default: ",)
        assert any(w + default in blocks[flag] for w in words), (command, flag, blocks[flag])


def _refused(*args: str) -> str:
    r = invoke(*args, ok=False)
    assert r.exit_code == 2, (args, r.output)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    return lines[0]


@pytest.mark.parametrize("args,words", [
    (("simulate", "--kink", "4/9", "--rtol", "1e-3"), "'--rtol' is a setting of the dop853"),
    (("simulate", "--kink", "0", "--integrator", "dop853", "--courant", "0.3"),
     "'--courant' is a setting of the rattle"),
    (("sweep", "--simulate", "--num", "2", "--sim-rtol", "1e-3"),
     "'--sim-rtol' is a setting of the dop853"),
    (("sweep", "--simulate", "--num", "2", "--n", "1000000"), "10^4"),
    (("sweep", "--simulate", "--num", "2", "--frames", "10000001"), "10^5"),
    (("sweep", "--simulate", "--num", "2", "--n", "10000", "--frames", "10001"), "10^7"),
    (("sweep", "--simulate", "--num", "2", "--integrator", "dop853", "--sim-rtol",
      "1e-300"), "100*eps"),
    (("sweep", "--simulate", "--num", "2", "--length", "1e300"), "[1e-6, 1e6]"),
    (("sweep", "--simulate", "--num", "2", "--grading", "2"), "grading must be in [0, 1]"),
    (("sweep", "--simulate", "--num", "2", "--n", "5", "--grading", "0.5"),
     "too short for grading"),
    (("sweep", "--simulate", "--num", "2", "--courant", "3"), "courant must be in (0, 1]"),
    (("sweep", "--num", "2", "--courant", "0.3"), "--simulate only"),
])
def test_refused_up_front(args: tuple[str, ...], words: str) -> None:
    assert words in _refused(*args)


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("chain") / "sim.h5"
    invoke("simulate", "--kink", "4/9", "--n", "10", "--frames", "9", "-o", path)
    return path


@pytest.mark.parametrize("args,words", [
    (("--chain", "--n", "1000000"), "10^4"),
    (("--chain", "--rtol", "1e-3"), "'--rtol' is a setting of the dop853"),
    (("--chain", "--integrator", "dop853", "--rtol", "1e-300"), "100*eps"),
    (("--chain", "--grading", "2"), "grading must be in [0, 1]"),
    (("--integrator", "dop853"), "applies to --chain only"),
])
def test_compare_chain_refused_up_front(data: Path, args: tuple[str, ...], words: str) -> None:
    assert words in _refused("compare", str(data), *args)


def test_compare_chain_takes_every_chain_option(data: Path) -> None:
    from stringsplice.integrators import DOP853
    from stringsplice.io import read
    from stringsplice.simulate import simulate_model

    out = strict_json(invoke("compare", data, "--chain", "--n", "20", "--integrator",
                             "dop853", "--rtol", "1e-6", "--atol", "1e-6", "--grading", "0.5",
                             "--start", "links", "--json").stdout)
    c = read(data)
    sim = simulate_model(_model(c), n=20, t0=c.attrs["t0"], t1=c.attrs["t1"], frames=9,
                         integrator=DOP853(1e-6, 1e-6), grading=0.5, start="links")
    assert out["n"] == 20
    assert {k: v for k, v in out.items() if k.startswith("chain_") and "deviation" not in k
            and "acceleration" not in k and "extent" not in k  # the chain's measures
            } == {"chain_n": 20, "chain_frames": 9, "chain_integrator": "dop853",
                  "chain_rtol": 1e-6, "chain_atol": 1e-6, "chain_grading": 0.5,
                  "chain_start": "links", "chain_end_mass": "half"}
    assert out["chain_max_deviation"] == pytest.approx(float(sim.deviation.max()), rel=1e-12)


def _model(c: Any) -> Any:
    import stringsplice as ss

    return ss.Pseudosolution.from_kink(float(c.attrs["kink"]))


def test_old_files_still_read_and_give_their_integrator(tmp_path: Path) -> None:
    """A simulate file from before issue 18 held rtol, atol and nfev under rattle too."""
    import h5py

    from stringsplice.integrators import DOP853, Rattle
    from stringsplice.io import read
    from stringsplice.io.simulate import recorded_integrator

    path = tmp_path / "old.h5"
    invoke("simulate", "--kink", "0", "--n", "10", "--frames", "5", "-o", path)
    with h5py.File(path, "a") as f:
        assert (f.attrs["courant"], f.attrs["max_turn"]) == (0.5, 0.1)
        assert "rtol" not in f.attrs and "atol" not in f.attrs
        del f.attrs["courant"], f.attrs["max_turn"]
        f.attrs["rtol"], f.attrs["atol"], f.attrs["nfev"] = 1e-8, 1e-8, 100
        del f.attrs["nsolves"]
    c = read(path)
    assert recorded_integrator(c.attrs) == Rattle()
    assert recorded_integrator({"integrator": "dop853", "rtol": 1e-6, "atol": 1e-7}) == \
        DOP853(1e-6, 1e-7)
    assert strict_json(invoke("compare", path, "--json").stdout)["kink"] == 0.0


def test_refusals_import_nothing_heavy(tmp_path: Path) -> None:
    """The chain options' refusals are pure Python, before numpy (as simulate's bounds
    were): quick, whatever the load."""
    import subprocess
    import sys

    cases = [["simulate", "--kink", "0", "--rtol", "1e-3"],
             ["simulate", "--kink", "0", "--integrator", "dop853", "--rtol", "1e-300"],
             ["sweep", "--simulate", "--num", "2", "--n", "1000000"],
             ["sweep", "--simulate", "--num", "2", "--integrator", "dop853", "--sim-rtol",
              "1e-300"]]
    code = ("import sys\nfrom click.testing import CliRunner\n"
            "from stringsplice.cli.main import cli\n"
            f"codes = [CliRunner().invoke(cli, a).exit_code for a in {cases!r}]\n"
            "print(codes, [m for m in ('numpy', 'scipy', 'numba', 'h5py') "
            "if m in sys.modules])\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60)
    assert out.stdout.strip() == "[2, 2, 2, 2] []", out.stderr


def test_the_docs_option_table_is_the_declarations() -> None:
    """docs/cli.md's table of the chain's options is made from the declarations (issue 26):
    regenerate it with stringsplice.cli.chainopts.option_table() when a setting changes."""
    from stringsplice.cli.chainopts import option_table

    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    start = "<!-- option table: generated by stringsplice.cli.chainopts.option_table() -->\n"
    block = text.split(start, 1)[1].split("\n<!-- end of option table -->", 1)[0]
    assert block == option_table(), "docs/cli.md's option table is stale:\n" + option_table()
    assert "| `--courant` | rattle | 0.5 | (0, 1] | 1 |" in block  # the table says something
