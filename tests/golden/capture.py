"""Capture what the commands print and write for the configs/ scenes, as a fingerprint.

``python tests/golden/capture.py > tests/golden/outputs.json`` writes the reference that
tests/test_golden.py compares against. Every dataset is fingerprinted by the SHA-256 of its
raw bytes (with dtype and shape), every attribute by its repr, and the stdout of the table
and --json runs is kept whole. Provenance that changes from run to run (creation time,
command line, history) is left out. Regenerate only on a deliberate change of output, and
say so in the commit message.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from click.testing import CliRunner
from stringsplice.cli.main import cli

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
VOLATILE = {"created", "command_line", "history", "DIMENSION_LIST", "REFERENCE_LIST"}
RUNS = {
    "fig12-continuous": "solve",
    "fig12-kinked": "solve",
    "fig3-pulled": "solve",
    "sweep-E": "sweep",
}


def _attr(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"{value.dtype}{value.shape}:{value.tolist()!r}"
    if isinstance(value, np.generic):
        return f"{value.dtype}:{value.item()!r}"
    return repr(value)


def _text(out: str) -> str:
    """Short output whole (so a failing diff is readable), long output by its hash."""
    return out if len(out) <= 8000 else "sha256:" + hashlib.sha256(out.encode()).hexdigest()


def fingerprint(path: Path) -> dict[str, Any]:
    """Datasets by hash of their bytes, attributes by repr, of one HDF5 file."""
    out: dict[str, Any] = {}

    def attrs(obj: Any) -> dict[str, str]:
        return {k: _attr(obj.attrs[k]) for k in sorted(obj.attrs) if k not in VOLATILE}

    with h5py.File(path, "r") as f:
        out["/"] = {"attrs": attrs(f)}

        def visit(name: str, obj: Any) -> None:
            entry: dict[str, Any] = {"attrs": attrs(obj)}
            if isinstance(obj, h5py.Dataset):
                data = np.ascontiguousarray(obj[()])
                entry.update(dtype=str(data.dtype), shape=list(data.shape),
                             sha256=hashlib.sha256(data.tobytes()).hexdigest())
            out[name] = entry

        f.visititems(visit)
    return out


def write(stem: str, h5: Path) -> None:
    """``stringsplice <command> --config configs/<stem>.toml -o h5``."""
    command, cfg = RUNS[stem], str(CONFIGS / f"{stem}.toml")
    r = CliRunner().invoke(cli, [command, "--config", cfg, "-o", str(h5)])
    if r.exit_code != 0:
        raise SystemExit(f"{command} {stem}: exit {r.exit_code}: {r.output}")


def capture(files: Mapping[str, Path] | None = None) -> dict[str, Any]:
    """Each run's table, JSON and file; ``files`` (stem -> path) are files :func:`write`
    already made (tests share them), else they are written here."""
    runner = CliRunner()
    result: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for stem, command in RUNS.items():
            cfg = str(CONFIGS / f"{stem}.toml")
            table = runner.invoke(cli, [command, "--config", cfg])
            js = runner.invoke(cli, [command, "--config", cfg, "--json"])
            for r in (table, js):
                if r.exit_code != 0:
                    raise SystemExit(f"{command} {stem}: exit {r.exit_code}: {r.output}")
            h5 = files[stem] if files is not None else Path(tmp) / f"{stem}.h5"
            if files is None:
                write(stem, h5)
            result[stem] = {"table": _text(table.stdout), "json": _text(js.stdout),
                            "file": fingerprint(h5)}
    return result


if __name__ == "__main__":
    json.dump(capture(), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
