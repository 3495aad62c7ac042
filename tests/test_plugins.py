"""Integrators from outside the package (issue 26 item 6): docs/architecture.md's example
run exactly as written, the entry-point route with a fake distribution, and a plugin that
cannot be loaded. The proof that the declarations are the only source: a class in the
user's own module gets its settings as options, in files, read back, and refused when
misused, with no line of the package changed."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"
LAUNCH = "from stringsplice.cli.main import main; import sys; sys.argv[0] = 'stringsplice'; main()"


def _blocks() -> tuple[str, str]:
    """The section "Adding an integrator": its first ```python block and the first ```sh
    block after it."""
    section = DOC.read_text().split("### Adding an integrator", 1)[1]
    python = re.search(r"```python\n(.*?)```", section, re.S)
    assert python is not None
    sh = re.search(r"```sh\n(.*?)```", section[python.end():], re.S)
    assert sh is not None
    return python.group(1), sh.group(1)


def _env() -> dict[str, str]:
    """The environment with this Python's stringsplice installed first on PATH, and no
    plugin or PYTHONPATH of the caller's."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "STRINGSPLICE_PLUGINS")}
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    return env


def test_the_guides_example_runs_as_written(tmp_path: Path) -> None:
    """The whole file my_integrator.py and its commands, in a folder holding only it."""
    code, commands = _blocks()
    (tmp_path / "my_integrator.py").write_text(code)
    assert [p.name for p in tmp_path.iterdir()] == ["my_integrator.py"]
    r = subprocess.run(["bash", "-eu", "-o", "pipefail", "-c", commands], cwd=tmp_path,
                       env=_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, (r.stdout, r.stderr)
    # simulate -o: the file records the integrator and its setting, and reads them back
    with h5py.File(tmp_path / "mine.h5") as f:
        assert f.attrs["integrator"] == "mine" and int(f.attrs["mine_steps"]) == 1000
        assert float(f.attrs["max_deviation"]) > 0
    assert "Mine(mine_steps=1000)" in r.stdout
    # compare --chain ran the plugin too, with its own setting
    three = json.loads((tmp_path / "three.json").read_text())
    assert three["chain_integrator"] == "mine" and three["chain_mine_steps"] == 500
    # the misuse: refused in one line, exit 2, naming the integrator that owns it
    assert "refused: exit 2" in r.stdout
    assert ("Error: '--mine-steps' is a setting of the mine integrator, not of rattle"
            in r.stderr)


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_the_guides_integrator_solves_the_chain(tmp_path: Path, monkeypatch) -> None:
    """The example is an integrator, not a stub: RK4 at 2000 steps over the window agrees
    with DOP853 at 1e-10 (N = 12; measured 3.0e-10 L, bound 10x that), and halving the
    steps multiplies the error by 2^4 = 16 (4th order; measured 15.4, bounds 10 and 24)."""
    code, _ = _blocks()
    (tmp_path / "doc_rk4.py").write_text(code.replace('"mine"', '"doc_rk4"'))
    monkeypatch.syspath_prepend(str(tmp_path))
    import importlib

    from stringsplice.integrators import DOP853
    from stringsplice.simulate import simulate

    mod = importlib.import_module("doc_rk4")
    ref = simulate(0.3, n=12, frames=5, integrator=DOP853(1e-10, 1e-10))

    def error(steps: int) -> float:
        run = simulate(0.3, n=12, frames=5, integrator=mod.Mine(mine_steps=steps)).run
        return float(np.max(np.hypot(run.x - ref.run.x, run.y - ref.run.y)))

    fine, coarse = error(2000), error(1000)
    assert fine < 3e-9
    assert 10 < coarse / fine < 24


FAKE = '''
from dataclasses import dataclass
from typing import ClassVar

from stringsplice.integrators import Rattle, check_declared, setting


@dataclass(frozen=True)
class Fake:
    """RATTLE under another name, with its step as a setting of its own."""

    name: ClassVar[str] = "fake"
    fake_courant: float = setting(0.25, low=0.0, high=1.0, low_open=True,
                                  help="RATTLE's courant", meaning="RATTLE's courant")

    def __post_init__(self):
        check_declared(self)

    def run(self, *args):
        return Rattle(courant=self.fake_courant).run(*args)
'''


def _fake_distribution(site: Path, target: str = "fake_plugin:Fake") -> None:
    """A distribution as pip would leave it (a .dist-info folder with entry_points.txt)
    beside its module, on no installer's list: sys.path finds it."""
    (site / "fake_plugin.py").write_text(FAKE)
    info = site / "fake_plugin-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-plugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[stringsplice.integrators]\nfake = {target}\n")


def test_the_quick_look_for_entry_points_misses_none(tmp_path: Path) -> None:
    """registry.may_have_entry_points: True where a distribution names the group (or a
    path entry is a file it does not look into), False where none does, as
    importlib.metadata's own answer."""
    from importlib.metadata import distributions

    from stringsplice.integrators.registry import ENTRY_POINT_GROUP, may_have_entry_points

    other = tmp_path / "other"
    (other / "tool-1.0.dist-info").mkdir(parents=True)
    (other / "tool-1.0.dist-info" / "entry_points.txt").write_text(
        "[console_scripts]\ntool = tool:main\n")
    ours = tmp_path / "ours"
    ours.mkdir()
    _fake_distribution(ours)
    (tmp_path / "lib.zip").write_bytes(b"")
    for path, want in (([str(other)], False), ([str(ours)], True), ([str(other), str(ours)],
                       True), ([str(tmp_path / "lib.zip")], True), ([str(tmp_path / "no")],
                                                                    False)):
        assert may_have_entry_points(path) is want, path
        if path[-1].endswith(("other", "ours")):  # importlib.metadata agrees
            eps = [e for d in distributions(path=path) for e in d.entry_points
                   if e.group == ENTRY_POINT_GROUP]
            assert bool(eps) is want, path


@pytest.mark.slow  # the default suite under a minute: one of its kind stays (docs/testing.md)
def test_an_entry_point_registers_an_integrator(tmp_path: Path) -> None:
    """Group stringsplice.integrators: its class's setting is an option, runs (bit for bit
    rattle at that courant: it is rattle), and is recorded in the summary."""
    _fake_distribution(tmp_path)
    env = {**_env(), "PYTHONPATH": str(tmp_path)}
    args = ["simulate", "--kink", "0.3", "--n", "10", "--frames", "5", "--json"]
    fake = subprocess.run([sys.executable, "-c", LAUNCH, *args, "--integrator", "fake",
                           "--fake-courant", "0.3"], env=env, capture_output=True,
                          text=True, timeout=120)
    assert fake.returncode == 0, fake.stderr
    rattle = subprocess.run([sys.executable, "-c", LAUNCH, *args, "--courant", "0.3"],
                            env=env, capture_output=True, text=True, timeout=120)
    a, b = json.loads(fake.stdout), json.loads(rattle.stdout)
    assert a["integrator"] == "fake" and a["fake_courant"] == 0.3 and "courant" not in a
    for key in ("max_deviation", "deviation_at_zero", "min_tension", "nsteps"):
        assert a[key] == b[key], key
    help_text = subprocess.run([sys.executable, "-c", LAUNCH, "sweep", "--help"], env=env,
                               capture_output=True, text=True, timeout=120).stdout
    choices = help_text.split("--integrator [", 1)[1].split("]", 1)[0].split("|")
    assert "--fake-courant" in help_text and choices[:2] == ["rattle", "dop853"]
    assert choices[-1] == "fake"  # after the built-ins


def test_a_plugin_that_cannot_load_is_one_line(tmp_path: Path) -> None:
    """An entry point whose module is missing, or a module of STRINGSPLICE_PLUGINS that
    raises: exit 1, the plugin named, no traceback."""
    _fake_distribution(tmp_path, "no_such_module:Fake")
    (tmp_path / "broken.py").write_text("raise RuntimeError('half-written')\n")
    for extra, words in (({}, "no_such_module"),
                         ({"STRINGSPLICE_PLUGINS": "broken"}, "cannot import 'broken'")):
        env = {**_env(), "PYTHONPATH": str(tmp_path), **extra}
        r = subprocess.run([sys.executable, "-c", LAUNCH, "simulate", "--kink", "0"],
                           env=env, capture_output=True, text=True, timeout=120)
        assert r.returncode == 1, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error: ") and words in lines[0], lines


def test_register_refuses_what_is_no_integrator() -> None:
    from dataclasses import dataclass
    from typing import ClassVar

    from stringsplice.integrators import PluginError
    from stringsplice.integrators.registry import Registry

    reg = Registry({})

    @dataclass(frozen=True)
    class NoName:
        def run(self) -> None: ...

    @dataclass(frozen=True)
    class Taken:
        name: ClassVar[str] = "rattle"

        def run(self) -> None: ...

    from stringsplice.integrators import Rattle

    reg.register(Rattle)
    with pytest.raises(PluginError, match="class attribute name"):
        reg.register(NoName)
    with pytest.raises(PluginError, match="registered already"):
        reg.register(Taken)
    with pytest.raises(PluginError, match="frozen dataclass"):
        reg.register(type("Loose", (), {"name": "loose"}))
    assert list(reg) == ["rattle"]


def test_the_doc_block_is_the_file_it_claims() -> None:
    code, commands = _blocks()
    compile(code, "my_integrator.py", "exec")  # a whole module, not an excerpt
    assert "@register" in code and "mine_steps" in code
    assert "stringsplice simulate --kink 0.3 --n 50 --integrator mine" in commands
    assert textwrap.dedent(code) == code
