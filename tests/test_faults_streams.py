"""Closed standard streams (``>&-``, ``2>&-``) on every command: never a traceback, never
an error on stdout; a command whose file is in place exits 0 even if its report could not
be printed, one whose only product is stdout exits 1 (docs/cli.md, "Closed streams")."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from cli_support import executable, files_in


def run(args: list[str], redirect: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run the executable with ``redirect`` (e.g. ``>&-``) applied by the shell."""
    return subprocess.run(["sh", "-c", f'exec "$0" "$@" {redirect}', executable(), *args],
                          cwd=cwd, capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("solved")
    subprocess.run([executable(), "solve", "--kink", "0.3", "--frames", "11", "-o", "s.h5"],
                   cwd=d, check=True, capture_output=True)
    return d / "s.h5"


SIM = ["simulate", "--kink", "0", "--n", "8", "--frames", "3"]


@pytest.mark.parametrize("args,file,code", [
    (["solve", "--kink", "0.3"], None, 1),
    (["solve", "--kink", "0.3", "-o", "f.h5"], "f.h5", 0),
    pytest.param(["sweep", "--csv"], None, 1, marks=pytest.mark.slow),  # a process each:
    pytest.param(["sweep", "--num", "20", "-o", "f.h5"], "f.h5", 0,  # solve's two stay
                 marks=pytest.mark.slow),
    pytest.param(SIM, None, 1, marks=pytest.mark.slow),  # simulate: the compiled step
    pytest.param(SIM + ["-o", "f.h5"], "f.h5", 0, marks=pytest.mark.slow),
])
def test_closed_stdout(tmp_path: Path, args: list[str], file: str | None, code: int) -> None:
    r = run(args, ">&-", tmp_path)
    assert r.returncode == code, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    if file is None:
        assert lines[-1] == "Error: stdout is closed: the output could not be written"
        assert files_in(tmp_path) == []
    else:
        assert lines[-1] == f"wrote {file}" and files_in(tmp_path) == [file]


@pytest.mark.slow  # a process draws; closed stdout of solve stays
def test_closed_stdout_plot(tmp_path: Path, solved: Path) -> None:
    r = run(["plot", str(solved), "-o", str(tmp_path)], ">&-", tmp_path)
    assert r.returncode == 0 and r.stderr == ""
    assert files_in(tmp_path) == ["s-snapshots.png", "s-stress-curvature.png"]


@pytest.mark.parametrize("args,code", [
    (["solve", "--kink", "9"], 2),
    pytest.param(["sweep", "--num", "0"], 2, marks=pytest.mark.slow),  # a process each
    pytest.param(SIM[:-2] + ["--frames", "0"], 2, marks=pytest.mark.slow),
    (["plot", "/dev/null"], 1),
])
def test_closed_stderr_errors_never_reach_stdout(tmp_path: Path, args: list[str],
                                                 code: int) -> None:
    r = run(args, "2>&-", tmp_path)
    assert r.returncode == code
    assert r.stdout == ""
    assert files_in(tmp_path) == []


@pytest.mark.slow  # two processes; errors with 2>&- stay
def test_closed_stderr_success(tmp_path: Path) -> None:
    r = run(["solve", "--kink", "0.3", "--json", "-o", "f.h5"], "2>&-", tmp_path)
    assert r.returncode == 0 and r.stdout.startswith("{") and r.stdout.count("\n") == 1
    assert files_in(tmp_path) == ["f.h5"]
    r = run(["solve", "--kink", "0.3", "-o", "g.h5"], ">&- 2>&-", tmp_path)
    assert r.returncode == 0 and files_in(tmp_path) == ["f.h5", "g.h5"]
