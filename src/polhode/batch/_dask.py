"""Running chunks of a batch on a Dask cluster (imported only when a client or address is given).

Each chunk is one task (a :class:`~polhode.batch.spec.BatchSpec` part: its runs' arrays and the
model), computed by :func:`polhode.batch.engine.run_part` on a worker and returned to the driver,
which stores it at once. A worker that dies has its tasks rerun elsewhere by the scheduler
(``retries``); results are bit-identical wherever a run is computed.
"""
from __future__ import annotations

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 3.0


def connect(address, timeout=CONNECT_TIMEOUT):
    """A ``distributed.Client`` connected to the scheduler at ``address``.

    Fails within about ``timeout`` seconds with a ``ValueError`` naming the address when nothing
    answers there, and with an ``ImportError`` naming the package when dask is not installed.
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise ImportError("a Dask scheduler needs the optional packages dask and distributed: "
                          "pip install 'dask[distributed]' (or polhode[dask])") from exc
    address = str(address)
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ValueError(f"scheduler: cannot reach the Dask scheduler at {address!r} within "
                         f"{timeout:g} s ({type(exc).__name__}: {exc})") from None


def _work(part, threads):
    from polhode.batch.engine import run_part

    return run_part(part, threads)


def compute(client, parts, on_done, *, threads=None, retries=3, name="polhode-batch"):
    """Submit ``parts`` (a list of ``(index, spec)``) and call ``on_done(index, arrays)`` as each
    finishes (in completion order). Pending tasks are cancelled if the driver stops."""
    from distributed import as_completed

    futures = {}
    try:
        for index, part in parts:
            fut = client.submit(_work, part, threads, key=f"{name}-{index}", pure=False,
                                retries=retries)
            futures[fut] = index
        for fut in as_completed(list(futures)):
            on_done(futures[fut], fut.result())
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending)
