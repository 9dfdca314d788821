"""The chunk loop of a batch: local or on Dask, with an optional resumable store and progress.

The runs are split into chunks of ``chunk_size`` consecutive runs. Each chunk is one compiled
parallel call (locally) or one Dask task; as soon as it finishes it is written to the store (if
any) and counted by the progress bar. A campaign started again with the same inputs and store
loads the finished chunks and computes only the others, so an interruption loses at most the
chunks that were running. Results are assembled in run order, so they do not depend on which
chunks were loaded, where they ran, or in which order they finished.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from .. import planning
from .engine import run_part
from .progress import Progress
from .result import BatchResult
from .store import Store

#: Default number of chunks a campaign with a store, a client or a progress bar is cut into.
TARGET_CHUNKS = 64
MIN_CHUNK = 16


def default_chunk_size(n_runs, chunked):
    if not chunked:
        return max(n_runs, 1)
    return max(MIN_CHUNK, math.ceil(n_runs / TARGET_CHUNKS))


def _check_chunk_size(chunk_size):
    if chunk_size is None:
        return None
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) \
            or chunk_size < 1:
        raise ValueError(f"chunk_size: expected a positive integer, got {chunk_size!r}")
    return int(chunk_size)


def run(spec, *, chunk_size=None, client=None, scheduler=None, store=None, progress=None,
        on_chunk=None, threads=None, desc="batch"):
    """Compute every run of ``spec`` and return a :class:`BatchResult` (see module docstring).

    ``client``: a ``distributed.Client``; ``scheduler``: an address to connect one to (fails
    fast if unreachable); neither: run here, without importing Dask. ``store``: a directory for
    a resumable campaign. ``progress``: True / False / None (only on a terminal).
    ``on_chunk(index, start, stop)`` is called after each chunk is stored (for monitoring).
    """
    from .progress import wanted

    chunk_size = _check_chunk_size(chunk_size)
    if threads is not None:
        import numba

        # (ignore: numba.config sets its options at import, by name, unseen by mypy)
        top = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) \
                or not 1 <= threads <= top:
            raise ValueError(f"threads: expected an integer from 1 to {top} (numba's thread "
                             f"pool), got {threads!r}")
    if client is not None and scheduler is not None:
        raise ValueError("scheduler: give a client or a scheduler address, not both")
    own_client = False
    if scheduler is not None:
        from . import _dask
        client = _dask.connect(scheduler)
        own_client = True
    if client is not None:
        model = planning.pack(spec.spacecraft)
        from ..models.wheel import no_torque
        if any(f is not no_torque for f in model.fns[0]):
            raise ValueError("client: compiled torque callables cannot be shipped to Dask "
                             "workers; give the wheel torques as tables of (t, tau)")
        if spec.spacecraft.devices:
            raise ValueError("client: devices of the model interface are compiled in this "
                             "process and cannot be shipped to Dask workers; run the "
                             "campaign without a client (all local cores)")
    t0 = time.perf_counter()
    n = spec.n_runs
    show = wanted(progress)
    chunked = store is not None or client is not None or show
    digest = None
    st = None
    if store is not None:
        digest = spec.digest()
        st = Store.open(store, digest, n, chunk_size, describe(spec),
                        default_chunk=default_chunk_size(n, True))
        chunk_size = st.chunk_size
    elif chunk_size is None:
        chunk_size = default_chunk_size(n, chunked)
    n_chunks = -(-n // chunk_size)
    bounds = [(i * chunk_size, min((i + 1) * chunk_size, n)) for i in range(n_chunks)]
    parts: list[dict[str, np.ndarray] | None] = [None] * n_chunks
    if st is not None:
        for i in range(n_chunks):
            parts[i] = st.load(i)
    loaded = sum(p is not None for p in parts)
    todo = [i for i in range(n_chunks) if parts[i] is None]
    bar = Progress(n, enabled=show, desc=desc,
                   initial=sum(bounds[i][1] - bounds[i][0] for i in range(n_chunks)
                               if parts[i] is not None))

    def done(index, arrays):
        parts[index] = arrays
        if st is not None:
            st.save(index, arrays)
        bar.update(bounds[index][1] - bounds[index][0])
        if on_chunk is not None:
            on_chunk(index, *bounds[index])

    try:
        if client is not None:
            from . import _dask
            name = f"polhode-batch-{(digest or spec.digest())[:16]}"
            _dask.compute(client, [(i, spec.part(*bounds[i])) for i in todo], done,
                          threads=threads, name=name)
        else:
            for i in todo:
                done(i, run_part(spec.part(*bounds[i]), threads))
    except KeyboardInterrupt:
        bar.close()
        if st is not None:
            kept = sum(p is not None for p in parts)
            print(f"\ninterrupted: {kept} of {n_chunks} chunks are stored in {st.root}; run the "
                  "same campaign again to resume", file=sys.stderr)
        raise
    finally:
        if own_client:
            client.close()
    bar.close()

    chunks = [p for p in parts if p is not None]
    assert len(chunks) == n_chunks                  # every chunk is in: run here or loaded
    data = {k: np.concatenate([p[k] for p in chunks]) for k in chunks[0]}
    samples_t = spec.t_out if spec.keep_samples else None
    info = {"method": spec.method, "n_runs": n, "t_final": spec.t_final,
            "rtol": spec.rtol if spec.method == "dop853" else None,
            "atol": spec.atol if spec.method == "dop853" else None,
            "dt": spec.dt if spec.method == "rk4" else None,
            "steps": spec.n_steps if spec.method == "rk4" else None,
            "axis": spec.axis.tolist(), "settle_tol": spec.settle_tol,
            "reduce": list(spec.reduce), "layout": dict(spec.meta["layout"]),
            "varied": list(spec.meta["varied"]), "spacecraft": spec.spacecraft.name,
            "chunk_size": chunk_size, "chunks": n_chunks, "chunks_loaded": loaded,
            "chunks_computed": len(todo), "store": None if st is None else st.root,
            "distributed": client is not None, "wall_time_s": time.perf_counter() - t0}
    return BatchResult(data, samples_t, info)


def describe(spec):
    """A readable summary of a campaign's inputs for the store manifest (with short hashes of
    the arrays), so a mismatch can say what differs."""
    import hashlib

    def sha(a):
        return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:16]

    model = planning.pack(spec.spacecraft)
    return {"method": spec.method, "t_final": spec.t_final, "dt": spec.dt,
            "n_runs": spec.n_runs, "reduce": list(spec.reduce), "settle_tol": spec.settle_tol,
            "axis": spec.axis.tolist(), "rtol": spec.rtol, "atol": spec.atol,
            "keep_samples": spec.keep_samples,
            "shape": int(model.structure),       # the key of stores written before the rename
            "initial_states": sha(spec.y0), "parameters": sha(spec.fpar),
            "model": sha(np.concatenate([model.ipar.astype(float), model.tab]))}
