"""The compiled step's cache against other users and damage (stringsplice/rattle_step.py):
numba unpickles what it finds there, so a cache folder that another user owns or can write
is not used, whichever setting named it ($NUMBA_CACHE_DIR, $XDG_CACHE_HOME, the temporary
fallback); a damaged cache file is discarded and rebuilt; a bad NUMBA_NUM_THREADS does not
stop a run. The tests run as root, so "another user" is uid 65534 (os.chown)."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
from cli_support import run_exe

from stringsplice import rattle_step as kernel

OTHER = 65534  # nobody
#: Calls the smallest compiled function: numba loads (or compiles) it, so reads its cache.
CALL = ("import numpy as np\n"
        "from stringsplice.rattle_step import solve_tridiagonal as f\n"
        "a = np.zeros(3); b = np.full(3, 2.0); c = np.zeros(3); r = np.array([2.0, 4, 6])\n"
        "x, cf, rf = np.zeros(3), np.zeros(3), np.zeros(3)\n"
        "f(a, b, c, r, x, cf, rf)\nprint(x.tolist())")

needs_root = pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                                reason="chown to another user needs root")


class Planted:
    """A pickle that, loaded, creates ``marker``: what a crafted .nbi could run."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str, str]]:
        return (open, (str(self.marker), "w"))


def index_file(cache: Path) -> Path:
    """Where numba keeps solve_tridiagonal's index under the cache directory ``cache``."""
    from numba import config
    from numba.core.caching import FunctionCache

    old = config.CACHE_DIR
    config.CACHE_DIR = str(cache)
    try:
        c = FunctionCache(kernel.solve_tridiagonal.py_func)
        return Path(c.cache_path) / Path(c._cache_file._index_path).name
    finally:
        config.CACHE_DIR = old


def plant(cache: Path, marker: Path, owner: int | None = OTHER, mode: int = 0o777) -> None:
    """Another user's cache: the crafted index in numba's subfolder, all theirs."""
    nbi = index_file(cache)
    nbi.parent.mkdir(parents=True, exist_ok=True)
    nbi.write_bytes(pickle.dumps(Planted(marker)))
    for p in [cache, *cache.rglob("*")]:
        if owner is not None:
            os.chown(p, owner, owner)
        p.chmod(mode)


def call(env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-W", "error", "-c", CALL], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def clean_env(tmp_path: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "NUMBA_NUM_THREADS")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "mine")  # where a refused cache falls back to
    env["TMPDIR"] = str(tmp_path)
    return env


@needs_root
@pytest.mark.slow  # a subprocess compiles; test_only_trusted_directories stays
@pytest.mark.parametrize("setting", ["NUMBA_CACHE_DIR",
                                     pytest.param("XDG_CACHE_HOME", marks=pytest.mark.slow)])
def test_a_cache_another_user_owns_is_not_loaded(tmp_path: Path, setting: str) -> None:
    marker = tmp_path / "ran"
    env = clean_env(tmp_path)
    shared = tmp_path / "shared"
    env[setting] = str(shared)
    cache = shared if setting == "NUMBA_CACHE_DIR" else shared / "stringsplice" / "numba"
    plant(cache, marker)
    if setting == "XDG_CACHE_HOME":
        for p in (shared, shared / "stringsplice"):
            os.chown(p, OTHER, OTHER)
            p.chmod(0o777)
    out = call(env, tmp_path)
    assert not marker.exists(), "the planted pickle was loaded"
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[1.0, 2.0, 3.0]"


@needs_root
@pytest.mark.slow  # a subprocess compiles; test_only_trusted_directories stays
def test_a_cache_below_a_directory_others_can_write_is_not_loaded(tmp_path: Path) -> None:
    """Ours and 0700, but in a folder anyone can write (not sticky): they can rename ours
    away and put theirs in its place."""
    marker = tmp_path / "ran"
    env = clean_env(tmp_path)
    (tmp_path / "open").mkdir(mode=0o777)
    (tmp_path / "open").chmod(0o777)
    cache = tmp_path / "open" / "cache"
    plant(cache, marker, owner=None, mode=0o700)
    env["NUMBA_CACHE_DIR"] = str(cache)
    assert call(env, tmp_path).returncode == 0
    assert not marker.exists()


@needs_root
@pytest.mark.slow  # a subprocess compiles; test_only_trusted_directories stays
def test_a_foreign_file_in_our_cache_is_not_loaded(tmp_path: Path) -> None:
    """The directory is ours and private, but a file in numba's subfolder is not (left from
    a time it was open): checked when numba is about to load, not only the directory."""
    marker = tmp_path / "ran"
    env = clean_env(tmp_path)
    cache = tmp_path / "cache"
    plant(cache, marker, owner=None, mode=0o700)
    nbi = index_file(cache)
    os.chown(nbi, OTHER, OTHER)
    env["NUMBA_CACHE_DIR"] = str(cache)
    assert call(env, tmp_path).returncode == 0
    assert not marker.exists()


def test_only_trusted_directories(tmp_path: Path) -> None:
    mine = tmp_path / "mine"
    mine.mkdir(mode=0o700)
    assert kernel.trusted_dir(mine)
    mine.chmod(0o770)  # group-writable: not only ours
    assert not kernel.trusted_dir(mine)
    mine.chmod(0o700)
    (tmp_path / "link").symlink_to(mine)
    assert kernel.trusted_dir(tmp_path / "link")  # a link of ours to a directory of ours
    shared = tmp_path / "shared"
    (shared / "ours").mkdir(parents=True, mode=0o700)
    shared.chmod(0o1777)  # as /tmp: anyone may write, nobody may rename what is ours
    assert kernel.trusted_dir(shared / "ours")
    assert not kernel.trusted_dir(shared)
    shared.chmod(0o777)  # not sticky: "ours" could be renamed away and replaced
    assert not kernel.trusted_dir(shared / "ours")


@pytest.mark.parametrize("damage", [
    pytest.param("garbage index", marks=pytest.mark.slow),
    pytest.param("truncated data", marks=pytest.mark.slow),  # each case compiles: 2.5 s
    pytest.param("truncated index", marks=pytest.mark.slow),
    pytest.param("empty data", marks=pytest.mark.slow)])
def test_a_damaged_cache_is_rebuilt(tmp_path: Path, damage: str) -> None:
    """Damaged once, the cache made every later call fail until it was deleted by hand."""
    env = clean_env(tmp_path)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    assert call(env, tmp_path).stdout.strip() == "[1.0, 2.0, 3.0]"
    nbi = index_file(tmp_path / "cache")
    nbc = sorted(nbi.parent.glob(nbi.name.replace(".nbi", "*.nbc")))
    assert nbi.exists() and nbc
    target = nbi if "index" in damage else nbc[0]
    data = target.read_bytes()
    target.write_bytes(os.urandom(64) if damage.startswith("garbage")
                       else b"" if damage.startswith("empty") else data[:len(data) // 2])
    for _ in range(2):  # rebuilt, then loaded again
        out = call(env, tmp_path)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == "[1.0, 2.0, 3.0]"
    if target is nbi:  # written again whole, as it was before the damage
        assert nbi.read_bytes() == data


@pytest.mark.slow  # a subprocess simulates
@pytest.mark.parametrize("value", ["0", pytest.param("abc", marks=pytest.mark.slow),
                                   pytest.param("-1", marks=pytest.mark.slow)])
def test_a_bad_numba_thread_count_does_not_stop_simulate(tmp_path: Path, value: str,
                                                         monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """The step uses no numba threads: NUMBA_NUM_THREADS=0 raised ValueError at import."""
    monkeypatch.setenv("NUMBA_NUM_THREADS", value)
    r = run_exe("simulate", "--kink", "0", "--n", "8", "--frames", "3", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # nothing but, if the step was in no cache yet, the note that it compiles (issue 28)
    assert "Traceback" not in r.stderr
    assert all(ln.startswith("note: compiling") for ln in r.stderr.splitlines())
