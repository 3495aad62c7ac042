"""Helpers shared by the CLI, I/O, plot and config tests (not a test module)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

from click.testing import CliRunner, Result

from stringsplice.cli.main import cli

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"


def invoke(*args: Any, ok: bool = True) -> Result:
    """Run the CLI in-process. Fails on any traceback (an exception other than the
    SystemExit that click raises to exit); with ``ok`` also on a non-zero exit."""
    result = CliRunner().invoke(cli, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    if ok:
        assert result.exit_code == 0, (args, result.output, result.stderr)
    return result


def strict_json(text: str) -> Any:
    """Parse JSON, refusing NaN and Infinity (which Python's json accepts by default)."""

    def refuse(name: str) -> Any:
        raise ValueError(f"non-strict JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def executable() -> str:
    """The installed `stringsplice` script of the running interpreter's environment."""
    exe = Path(sys.executable).parent / "stringsplice"
    assert exe.exists(), f"{exe} not installed"
    return str(exe)


def run_exe(*args: Any, cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """Run the installed executable (never from the source tree's directory)."""
    env = {**os.environ, "COLUMNS": "100"}
    return subprocess.run([executable(), *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=env)


def files_in(path: Path) -> list[str]:
    """Every entry of a directory, hidden temporary files included."""
    return sorted(p.name for p in path.iterdir())


def decimal_grid(a: str, b: str, n: int) -> Any:
    """The sweep's grid, computed independently: the float64 nearest each exact
    a + k (b - a)/(n - 1) (Fraction -> float rounds correctly)."""
    from fractions import Fraction

    import numpy as np

    fa, fb = Fraction(a), Fraction(b)
    if n == 1:
        return np.array([float(fa)])
    return np.array([float(fa + k * (fb - fa) / (n - 1)) for k in range(n)])


def colours(pixels: Any) -> int:
    """How many distinct colours an (h, w, 3) image of 8-bit channels holds: each pixel
    packed into one integer (np.unique over rows, axis=0, takes 2 s on a 150-dpi figure)."""
    import numpy as np

    px = np.asarray(pixels).reshape(-1, 3).astype(np.int64)
    return int(np.unique((px[:, 0] << 16) | (px[:, 1] << 8) | px[:, 2]).size)
