"""The install a developer makes with the README's second command serves a user's tools too.

`pip install -e '.[test]' --config-settings editable_mode=strict` links the package's files
into a folder on sys.path (a plain editable install reaches them through an import hook,
which type checkers cannot follow: mypy then finds no `stringsplice`). In that mode a module
added later is not importable until the install is run again; the first test says so.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
from test_layout import MODULES

USER_SCRIPT = """\
import stringsplice as ss
half_window: float = ss.Pseudosolution.from_kink(0.3).half_window
"""


def test_every_module_of_the_tree_is_installed() -> None:
    missing = [name for name in MODULES if importlib.util.find_spec(name) is None]
    assert not missing, (f"{missing} not importable: a module added since the editable "
                         "install? Run the README's install command again")


@pytest.mark.slow  # mypy reads numpy's stubs: about 2 s
def test_mypy_checks_a_users_script(tmp_path: Path) -> None:
    script = tmp_path / "user.py"
    script.write_text(USER_SCRIPT)
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--cache-dir",
                        str(tmp_path / "cache"), "--python-executable", sys.executable,
                        str(script)], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    # and it does check: a wrong type in the same script is found
    script.write_text(USER_SCRIPT.replace("half_window: float", "half_window: str"))
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--cache-dir",
                        str(tmp_path / "cache"), "--python-executable", sys.executable,
                        str(script)], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 1 and "Incompatible types in assignment" in r.stdout, r.stdout


def test_the_xarray_extra_is_what_the_docs_name() -> None:
    """Issue 28: the docs open files with xarray, but `pip install .` brought neither xarray
    nor h5netcdf and there was no user extra. Every doc that calls xarray.open_dataset
    names the extra, and the extra holds both."""
    import tomllib

    root = Path(__file__).resolve().parents[1]
    extras = tomllib.loads((root / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    names = {r.split(">")[0].split("=")[0].strip() for r in extras["xarray"]}
    assert names == {"xarray", "h5netcdf"}
    for doc in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        text = doc.read_text()
        if "xarray.open_dataset" in text or "xr.open_dataset" in text:
            assert "stringsplice[xarray]" in text, doc.name
