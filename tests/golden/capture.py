"""Capture what the commands print and write for the configs/ scenes, as values.

``python tests/golden/capture.py`` writes the reference that tests/test_golden.py compares
against, in two files beside this one:

* ``outputs.json``: per run, every HDF5 member's attributes (each as its repr, prefixed with
  its numpy dtype) and each dataset's dtype and shape;
* ``values.npz``: every dataset's values (``"<stem>:<member>"``) and the whole stdout of the
  table and ``--json`` runs (``"<stem>:table"``, ``"<stem>:json"``), as numpy arrays.

Values are kept, not hashes of their bytes, so the test can compare floats with tolerances
that say what they guard (the last bits of sin, cos, power and cbrt differ between CPUs and
library builds). Provenance that changes from run to run (creation time, command line,
history) is left out. Regenerate only on a deliberate change of output, and say so in the
commit message.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from click.testing import CliRunner

from stringsplice.cli.main import cli

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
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


def read_file(path: Path, stem: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One HDF5 file's members (attributes by repr, dtype, shape) and dataset values."""
    members: dict[str, Any] = {}
    values: dict[str, np.ndarray] = {}

    def attrs(obj: Any) -> dict[str, str]:
        return {k: _attr(obj.attrs[k]) for k in sorted(obj.attrs) if k not in VOLATILE}

    with h5py.File(path, "r") as f:
        members["/"] = {"attrs": attrs(f)}

        def visit(name: str, obj: Any) -> None:
            entry: dict[str, Any] = {"attrs": attrs(obj)}
            if isinstance(obj, h5py.Dataset):
                data = np.asarray(obj[()])
                entry.update(dtype=str(data.dtype), shape=list(data.shape))
                values[f"{stem}:{name}"] = data
            members[name] = entry

        f.visititems(visit)
    return members, values


def write(stem: str, h5: Path) -> None:
    """``stringsplice <command> --config configs/<stem>.toml -o h5``."""
    command, cfg = RUNS[stem], str(CONFIGS / f"{stem}.toml")
    r = CliRunner().invoke(cli, [command, "--config", cfg, "-o", str(h5)])
    if r.exit_code != 0:
        raise SystemExit(f"{command} {stem}: exit {r.exit_code}: {r.output}")


def capture(
    files: Mapping[str, Path] | None = None,
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Each run's members (for outputs.json) and values (for values.npz, printed text
    included); ``files`` (stem -> path) are files :func:`write` already made (tests share
    them), else they are written here."""
    runner = CliRunner()
    meta: dict[str, Any] = {}
    values: dict[str, np.ndarray] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for stem, command in RUNS.items():
            cfg = str(CONFIGS / f"{stem}.toml")
            for kind, extra in (("table", []), ("json", ["--json"])):
                r = runner.invoke(cli, [command, "--config", cfg, *extra])
                if r.exit_code != 0:
                    raise SystemExit(f"{command} {stem}: exit {r.exit_code}: {r.output}")
                values[f"{stem}:{kind}"] = np.array(r.stdout)
            h5 = files[stem] if files is not None else Path(tmp) / f"{stem}.h5"
            if files is None:
                write(stem, h5)
            meta[stem], file_values = read_file(h5, stem)
            values.update(file_values)
    return meta, values


if __name__ == "__main__":
    meta, values = capture()
    with open(HERE / "outputs.json", "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)
        f.write("\n")
    np.savez_compressed(HERE / "values.npz", **values)
