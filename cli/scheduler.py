"""``sweep --simulate --scheduler ADDRESS``: a Dask client, only after the address has
answered as a Dask scheduler within ``--scheduler-timeout`` seconds.

Without the probe, an address that accepts a connection and says nothing made the Client
wait forever; one that answers another protocol (HTTP) gave a bogus frame length ("out
of memory: 3.07 EiB") and then a half-made Client's 20 s close and a TimeoutError
traceback at exit. The probe connects with distributed's own comm layer, asks the
"identity" every Dask server answers, and wants ``type`` "Scheduler", all under one
deadline; dask is imported only here.
"""

from __future__ import annotations

import asyncio
from typing import Any

import click

#: Seconds to wait for the scheduler to answer (and for the Client to connect).
DEFAULT_TIMEOUT = 10.0


def _failure(address: str, why: str) -> click.ClickException:
    return click.ClickException(f"cannot reach the Dask scheduler {address!r}: {why}; check "
                                "the address (tcp://HOST:PORT) and that the scheduler runs, "
                                "or raise --scheduler-timeout")


async def _identity(address: str, timeout: float) -> Any:
    from distributed.comm import connect

    comm = await connect(address, timeout=timeout)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def probe(address: str, timeout: float) -> None:
    """Return if ``address`` answers as a Dask scheduler within ``timeout`` seconds, else
    raise a one-line click.ClickException saying what it did instead."""
    try:
        reply = asyncio.run(asyncio.wait_for(_identity(address, timeout), timeout))
    except (TimeoutError, asyncio.TimeoutError):
        raise _failure(address, f"no answer within {timeout:g} s") from None
    except OSError as e:
        raise _failure(address, str(e).splitlines()[0] if str(e) else type(e).__name__
                       ) from None
    except Exception as e:  # noqa: BLE001 - a foreign protocol breaks dask's framing anyhow
        raise _failure(address, f"it answers, but not as a Dask scheduler "
                                f"({type(e).__name__})") from None
    kind = reply.get("type") if isinstance(reply, dict) else None
    if kind != "Scheduler":
        raise _failure(address, f"it answers, but as {kind!r}, not a Dask scheduler"
                       if isinstance(kind, str) else "it answers, but not as a Dask scheduler")


def client(address: str, timeout: float) -> Any:
    """A distributed.Client of the scheduler at ``address`` (probed first)."""
    try:
        from distributed import Client
    except ModuleNotFoundError:
        raise click.UsageError("--scheduler needs Dask: pip install "
                               "'dask[distributed]' (the extra: pip install '.[dask]' "
                               "in a checkout)") from None
    probe(address, timeout)
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise _failure(address, str(e).splitlines()[0] if str(e) else type(e).__name__
                       ) from None
