"""Shared fixtures: the checked-in 40-digit reference table and the live mpmath module;
the bounds' margins (``--margins FILE``, tests/bounds.py) and the shaking stage's switch."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import pytest

# The suite's own tree (the package, the tests) keeps its bytecode caches even where
# PYTHONDONTWRITEBYTECODE is set (as on the project's CI machines): the suite starts about
# 100 subprocesses of the executable, and each would compile the package's modules again,
# 23 s of the default suite's 86 s in a fresh clone here (docs/testing.md, "How long").
# Python only reads caches that match their sources; __pycache__ is ignored by git.
sys.dont_write_bytecode = False


def _plain_asserts_in(*packages: str) -> None:
    """Leave these installed packages' asserts as they are. pytest marks every module of a
    plugin's distribution for assertion rewriting: hypothesis's 78 modules cost 2 s of CPU
    in every pytest process (each xdist worker) wherever the rewritten files are not cached
    (PYTHONDONTWRITEBYTECODE, a read-only site-packages, a fresh venv), and the tests never
    need hypothesis's own asserts explained."""
    for hook in sys.meta_path:
        marked = getattr(hook, "_must_rewrite", None)
        if isinstance(marked, set):
            marked.difference_update({m for m in marked if m.split(".")[0] in packages})


_plain_asserts_in("hypothesis", "_hypothesis_pytestplugin", "_hypothesis_globals")

import bounds  # noqa: E402
from hypothesis import settings  # noqa: E402

REFERENCE_DIR = Path(__file__).parent / "reference"
GOLDEN_DIR = Path(__file__).parent / "golden"
sys.path.insert(0, str(REFERENCE_DIR))
sys.path.insert(0, str(GOLDEN_DIR))

# Solver tests must not be flaky on slow machines; CI gets hypothesis's own "ci" profile.
settings.register_profile("dev", deadline=None, max_examples=100)
settings.register_profile("ci", deadline=None, max_examples=100, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """tests/reference/splice_reference.json, made by tests/reference/make_reference.py."""
    with open(REFERENCE_DIR / "splice_reference.json") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def config_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Each configs/ scene written once per session, ``<command> --config configs/<stem>.toml
    -o <stem>.h5``, each in a directory of its own: test_configs plots them, test_golden
    fingerprints them. Read them; do not change them."""
    from capture import RUNS, write

    out = {}
    for stem in RUNS:
        path = tmp_path_factory.mktemp(stem) / f"{stem}.h5"
        write(stem, path)
        out[stem] = path
    return out


def pytest_configure(config: pytest.Config) -> None:
    """Before xdist starts its workers, compile (or load) the RATTLE step once: in a fresh
    clone every worker would compile it at the same moment, 10 s of CPU each here."""
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        import numpy as np

        from stringsplice.chain import Chain
        from stringsplice.integrators import Rattle, run_chain

        run_chain(Chain(4), lambda t: np.zeros((3, 2)), np.zeros(4), np.ones(4), 0.0, 0.01,
                  integrator=Rattle())


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--margins", metavar="FILE", default=None,
                     help="write every bound check's value / bound (tests/bounds.py) to FILE "
                          "as JSON (or set STRINGSPLICE_MARGINS=FILE); python "
                          "tests/bounds.py FILE prints the tightest")


def _keep_records(item: pytest.Item) -> None:
    if item.path.name != "test_bounds.py":  # the helper's own tests fail checks on purpose
        item.user_properties.extend(("margin", r) for r in bounds.records)
    bounds.records.clear()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item: pytest.Item) -> Any:
    bounds.start_test(item.nodeid, item.get_closest_marker("numeric") is not None)
    yield
    _keep_records(item)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Any:
    yield
    _keep_records(item)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item: pytest.Item) -> Any:
    yield
    _keep_records(item)


_MARGINS: list[dict[str, Any]] = []


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """On the controller (or the one process): the teardown report carries all of a test's
    records, from xdist workers too."""
    if report.when == "teardown":
        _MARGINS.extend({**r, "test": report.nodeid}
                        for name, r in report.user_properties if name == "margin")


def pytest_sessionfinish(session: pytest.Session) -> None:
    path = session.config.getoption("margins") or os.environ.get(bounds.MARGINS_ENV)
    if path and not hasattr(session.config, "workerinput"):
        bounds.write(path, _MARGINS)
