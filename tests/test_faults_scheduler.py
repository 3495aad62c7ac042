"""``sweep --simulate --scheduler`` against addresses that are not a Dask scheduler
(cli/scheduler.py): one line, exit 1, within ``--scheduler-timeout``. On 0586305 an
address that accepted and said nothing hung (over 120 s, unbounded), and one speaking HTTP
gave "out of memory: 3.07 EiB" and then a TimeoutError traceback 20 s later. Only
127.0.0.1 is used: a loopback socket that accepts and says nothing, or answers HTTP."""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from cli_support import files_in, invoke, run_exe

pytest.importorskip("distributed")

SWEEP = ("sweep", "--from", "0.2", "--to", "0.3", "--num", "2", "--simulate", "--n", "6",
         "--frames", "5")


def serve(answer: bytes | None) -> Iterator[str]:
    """A loopback server that accepts and then says nothing (``answer`` None) or reads a
    request and sends ``answer``; yields its tcp:// address."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    conns: list[socket.socket] = []

    def loop() -> None:
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            conns.append(c)
            if answer is not None:
                try:
                    c.recv(65536)
                    c.sendall(answer)
                except OSError:
                    pass

    threading.Thread(target=loop, daemon=True).start()
    try:
        yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    finally:
        srv.close()
        for c in conns:
            c.close()


@pytest.fixture
def silent() -> Iterator[str]:
    yield from serve(None)


@pytest.fixture
def http() -> Iterator[str]:
    yield from serve(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello")


def refused(address: str, cwd: Path, *words: str) -> str:
    r = run_exe(*SWEEP, "--scheduler", address, "--scheduler-timeout", "1", "-o", "p.h5",
                cwd=cwd, timeout=60)
    lines = r.stderr.splitlines()
    assert r.returncode == 1 and len(lines) == 1 and lines[0].startswith("Error: "), r.stderr
    assert f"cannot reach the Dask scheduler {address!r}" in lines[0]
    for w in words:
        assert w in lines[0], lines[0]
    assert not (cwd / "p.h5").exists()
    return lines[0]


@pytest.mark.slow  # a process imports dask; the timeout refusals stay
def test_an_address_that_says_nothing(tmp_path: Path, silent: str) -> None:
    refused(silent, tmp_path, "no answer within 1 s", "--scheduler-timeout")


@pytest.mark.slow  # a process imports dask; the silent address stays
def test_an_address_that_speaks_http(tmp_path: Path, http: str) -> None:
    refused(http, tmp_path, "not as a Dask scheduler")


@pytest.mark.slow  # a process imports dask; the silent address stays
def test_a_closed_port(tmp_path: Path) -> None:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    refused(f"tcp://127.0.0.1:{port}", tmp_path)


@pytest.mark.parametrize("value", ["0", "-1", "3601", "x"])
def test_the_timeout_is_bounded(tmp_path: Path, value: str) -> None:
    r = invoke(*SWEEP, "--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", value,
               ok=False)
    assert r.exit_code == 2 and "--scheduler-timeout" in r.stderr, r.stderr
    assert len(r.stderr.splitlines()) == 1 or "Usage" in r.stderr


def test_the_timeout_needs_a_scheduler(tmp_path: Path) -> None:
    r = invoke(*SWEEP, "--scheduler-timeout", "5", "-o", tmp_path / "p.h5", ok=False)
    assert r.exit_code == 2 and "--scheduler-timeout applies to --scheduler only" in r.stderr
    assert files_in(tmp_path) == []
