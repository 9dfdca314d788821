"""Resumable campaigns: a store of atomically written chunks, refused when it is another
campaign's, and resumed after the campaign process is killed (SIGKILL) or interrupted (SIGINT).

Independent truth: the same campaign computed in one uninterrupted, storeless call; the
result after any interruption and resume must be bit-identical to it.
"""
from __future__ import annotations

import json
import os
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from polhode import batch

I_LECTURE = [10.0, 30.0, 20.0]


def omega(n, seed=0):
    return np.random.default_rng(seed).normal(scale=0.5, size=(n, 3))


def assert_same(a, b):
    """Bit for bit (pinned: one kernel on the same inputs, chunks stored as float64 .npz)."""
    assert a.data.keys() == b.data.keys()
    for k in a.data:
        assert np.array_equal(a.data[k], b.data[k], equal_nan=True), k


def test_store_resumes_and_equals_an_uninterrupted_run(tmp_path):
    w = omega(50)
    ref = batch.simulate(I_LECTURE, w, 5.0, dt=0.01)
    store = tmp_path / "camp"
    first = batch.simulate(I_LECTURE, w, 5.0, dt=0.01, store=store, chunk_size=8)
    assert first.info["chunks"] == 7 and first.info["chunks_computed"] == 7
    names = sorted(os.listdir(store))
    assert names == ["chunk-%06d.npz" % i for i in range(7)] + ["manifest.json"]
    man = json.loads((store / "manifest.json").read_text())
    assert man["n_runs"] == 50 and man["chunk_size"] == 8 and len(man["campaign"]) == 64
    assert_same(first, ref)
    again = batch.simulate(I_LECTURE, w, 5.0, dt=0.01, store=store)     # chunk size from store
    assert again.info["chunks_loaded"] == 7 and again.info["chunks_computed"] == 0
    assert_same(again, ref)
    # lose two chunks, corrupt a third: exactly those three are recomputed
    os.remove(store / "chunk-000002.npz")
    os.remove(store / "chunk-000006.npz")
    (store / "chunk-000004.npz").write_bytes(b"not an npz file")
    part = batch.simulate(I_LECTURE, w, 5.0, dt=0.01, store=store, chunk_size=8)
    assert part.info["chunks_loaded"] == 4 and part.info["chunks_computed"] == 3
    assert_same(part, ref)
    assert not [n for n in os.listdir(store) if n.startswith(".tmp")]


def test_a_store_of_another_campaign_is_refused(tmp_path):
    w = omega(12)
    store = tmp_path / "camp"
    batch.simulate(I_LECTURE, w, 2.0, dt=0.01, store=store, chunk_size=4)
    with pytest.raises(ValueError, match=r"store: .* holds a different campaign .*t_final"):
        batch.simulate(I_LECTURE, w, 3.0, dt=0.01, store=store)
    with pytest.raises(ValueError, match="holds a different campaign .*initial_states"):
        batch.simulate(I_LECTURE, w + 1e-12, 2.0, dt=0.01, store=store)
    with pytest.raises(ValueError, match="different campaign"):
        batch.simulate([10.0, 30.0, 21.0], w, 2.0, dt=0.01, store=store)
    with pytest.raises(ValueError, match="was made with chunk_size=4"):
        batch.simulate(I_LECTURE, w, 2.0, dt=0.01, store=store, chunk_size=5)
    loose = tmp_path / "loose"
    loose.mkdir()
    (loose / "chunk-000000.npz").write_bytes(b"x")
    with pytest.raises(ValueError, match="has chunk files but no manifest.json"):
        batch.simulate(I_LECTURE, w, 2.0, dt=0.01, store=loose)
    afile = tmp_path / "file"
    afile.write_text("x")
    with pytest.raises(ValueError, match="exists and is not a directory"):
        batch.simulate(I_LECTURE, w, 2.0, dt=0.01, store=afile)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "manifest.json").write_text("{not json")
    with pytest.raises(ValueError, match="not a polhode campaign store"):
        batch.simulate(I_LECTURE, w, 2.0, dt=0.01, store=tmp_path / "bad")


CAMPAIGN = textwrap.dedent("""
    import sys
    import numpy as np
    from polhode import batch
    w = np.random.default_rng(0).normal(scale=0.5, size=(160, 3))
    def tick(i, start, stop):
        print("chunk", i, flush=True)
    batch.simulate([10.0, 30.0, 20.0], w, 1200.0, dt=0.01, store=sys.argv[1], chunk_size=16,
                   threads=1, on_chunk=tick)
    print("done", flush=True)
""")


def run_and_stop(store, sig, after_chunks):
    """Start the campaign in a child process; send ``sig`` once ``after_chunks`` are stored."""
    proc = subprocess.Popen([sys.executable, "-c", CAMPAIGN, str(store)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    seen = 0
    deadline = time.monotonic() + 120
    while seen < after_chunks and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen += line.startswith("chunk")
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, seen, out, err


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_campaign_process_resumes_without_losing_chunks(tmp_path, sig):
    store = tmp_path / "camp"
    rc, seen, out, err = run_and_stop(store, sig, after_chunks=2)
    assert seen == 2 and "done" not in out and rc != 0
    if sig == signal.SIGINT:
        assert "interrupted:" in err and "chunks are stored in" in err
    stored = sorted(n for n in os.listdir(store) if n.startswith("chunk-"))
    assert 2 <= len(stored) < 10                 # nothing already computed is lost
    assert not [n for n in os.listdir(store) if n.startswith(".tmp")]
    w = np.random.default_rng(0).normal(scale=0.5, size=(160, 3))
    resumed = batch.simulate(I_LECTURE, w, 1200.0, dt=0.01, store=store, chunk_size=16)
    assert resumed.info["chunks_loaded"] == len(stored)
    assert resumed.info["chunks_computed"] == 10 - len(stored)
    ref = batch.simulate(I_LECTURE, w, 1200.0, dt=0.01)
    assert_same(resumed, ref)


def test_without_a_client_dask_is_not_imported():
    code = ("import sys\nfrom polhode import batch\n"
            "batch.simulate([10.0, 30.0, 20.0], [[0.0, 0.1, 1.0]] * 4, 1.0, dt=0.01, "
            "chunk_size=2)\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.strip() == "[]"


def _line_queue(proc):
    """The child's stdout lines, read on a thread into a queue (``None`` at its end), so that
    the test waits for them against a deadline; and the thread."""
    lines = queue.Queue()

    def pump():
        for line in proc.stdout:
            lines.put(line)
        lines.put(None)

    reader = threading.Thread(target=pump, daemon=True)
    reader.start()
    return lines, reader


@pytest.mark.slow
def test_campaign_killed_at_random_points_resumes_to_the_same_result(tmp_path):
    """SIGKILL at random moments (inside a chunk, while writing one, between chunks), resumed
    each time from the same store, until the campaign completes: equal to an uninterrupted run.

    The moments are drawn in the campaign's own time, so that they fall inside it on a fast
    machine as on a slow one (fixed wall-clock moments let a fast machine finish first): once
    1-3 more chunks are stored (their ticks), after a delay of 0-1.2 times a chunk's computing
    time, measured here first. Only a kill of a running campaign counts."""
    store = tmp_path / "camp"
    rng = np.random.default_rng(20261213)
    campaign = CAMPAIGN.replace("1200.0", "4800.0")            # ~4x longer than the others
    w = np.random.default_rng(0).normal(scale=0.5, size=(160, 3))
    batch.simulate(I_LECTURE, w[:16], 1.0, dt=0.01, threads=1)          # compiled
    t0 = time.perf_counter()
    batch.simulate(I_LECTURE, w[:16], 4800.0, dt=0.01, threads=1)       # one chunk's work
    chunk_s = time.perf_counter() - t0
    kills = 0
    for attempt in range(20):
        ticks, delay = int(rng.integers(1, 4)), float(rng.uniform(0.0, 1.2)) * chunk_s
        err = tmp_path / f"stderr-{attempt}.txt"
        with open(err, "w") as err_file:
            proc = subprocess.Popen([sys.executable, "-c", campaign, str(store)],
                                    stdout=subprocess.PIPE, stderr=err_file, text=True)
        (lines, reader), seen, ended = _line_queue(proc), [], False
        try:
            while not ended and sum(x.startswith("chunk") for x in seen) < ticks:
                try:
                    line = lines.get(timeout=120)
                except queue.Empty:
                    pytest.fail(f"the campaign printed nothing for 120 s: {err.read_text()}")
                ended = line is None
                seen += [] if ended else [line]
            if not ended:
                time.sleep(delay)
            if proc.poll() is None:             # still running: killed mid-campaign
                proc.kill()
                kills += 1
                continue
            while not ended:
                line = lines.get(timeout=60)
                ended = line is None
                seen += [] if ended else [line]
            if any(x.startswith("done") for x in seen):
                break
            pytest.fail(f"the campaign ended without completing (exit {proc.returncode}): "
                        f"{err.read_text()}")
        finally:
            if proc.poll() is None:
                proc.kill()
            proc.wait(timeout=60)
            reader.join(timeout=60)         # it has read the pipe to its end
            proc.stdout.close()
    else:
        pytest.fail("the campaign did not complete after 20 attempts")
    print(f"SIGKILLs of the running campaign before completion: {kills} (a chunk: {chunk_s:.2f} s)")
    assert kills >= 1
    resumed = batch.simulate(I_LECTURE, w, 4800.0, dt=0.01, store=store, chunk_size=16)
    assert resumed.info["chunks_computed"] == 0
    assert_same(resumed, batch.simulate(I_LECTURE, w, 4800.0, dt=0.01))
