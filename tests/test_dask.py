"""Distributed campaigns on a real Dask cluster (two worker processes), a worker killed
mid-campaign, resumption from the store, and an unreachable scheduler.

Independent truth: the same campaign computed locally without Dask; results must be
bit-identical wherever and however often each chunk was computed.
"""
from __future__ import annotations

import os
import signal
import socket
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from polhode import batch  # noqa: E402
from polhode.batch import Normal, monte_carlo  # noqa: E402

I_LECTURE = [10.0, 30.0, 20.0]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                       dashboard_address=None, worker_dashboard_address=None)
    cl = distributed.Client(cluster)
    cl.wait_for_workers(2, timeout=120)
    yield cl
    cl.close()
    cluster.close()


def omega(n, seed=0):
    return np.random.default_rng(seed).normal(scale=0.5, size=(n, 3))


def assert_same(a, b):
    """Bit for bit (pinned: the workers are processes on this machine, running the same compiled
    kernels on the same inputs)."""
    assert a.data.keys() == b.data.keys()
    for k in a.data:
        assert np.array_equal(a.data[k], b.data[k], equal_nan=True), k


def test_dask_campaign_equals_local_run(client):
    w = omega(40)
    ref = batch.simulate(I_LECTURE, w, 20.0, dt=0.01)
    res = batch.simulate(I_LECTURE, w, 20.0, dt=0.01, client=client, chunk_size=6)
    assert res.info["distributed"] and res.info["chunks"] == 7
    assert_same(res, ref)
    disp = {"omega0": Normal(std=[0.1, 0.1, 0.1])}
    a = monte_carlo(I_LECTURE, [0.0, 1.0, 0.0], 10.0, n=20, seed=4, dispersions=disp, dt=0.01)
    b = monte_carlo(I_LECTURE, [0.0, 1.0, 0.0], 10.0, n=20, seed=4, dispersions=disp, dt=0.01,
                    client=client, chunk_size=3)
    assert_same(a.batch, b.batch)
    assert a.summary == b.summary


def test_killed_worker_mid_campaign_loses_nothing(client, tmp_path):
    w = omega(96, seed=1)
    ref = batch.simulate(I_LECTURE, w, 3000.0, dt=0.01)
    killed = []

    def kill_a_busy_worker(index, start, stop):
        if killed:
            return
        pids = client.run(os.getpid)
        busy = [addr for addr, keys in client.processing().items() if keys]
        victim = busy[0] if busy else next(iter(pids))
        os.kill(pids[victim], signal.SIGKILL)
        killed.append((victim, bool(busy)))

    store = tmp_path / "camp"
    res = batch.simulate(I_LECTURE, w, 3000.0, dt=0.01, client=client, chunk_size=8, store=store,
                         on_chunk=kill_a_busy_worker)
    assert killed and killed[0][1]                    # it died while computing a chunk
    assert_same(res, ref)
    assert len([n for n in os.listdir(store) if n.startswith("chunk-")]) == 12
    client.wait_for_workers(2, timeout=120)           # the nanny restarted the worker
    again = batch.simulate(I_LECTURE, w, 3000.0, dt=0.01, store=store)      # resume: no Dask
    assert again.info["chunks_loaded"] == 12 and again.info["chunks_computed"] == 0
    assert_same(again, ref)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_fails_fast_naming_the_address():
    address = f"tcp://127.0.0.1:{free_port()}"
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=f"cannot reach the Dask scheduler at '{address}'"):
        batch.simulate(I_LECTURE, [0.0, 0.1, 1.0], 1.0, dt=0.01, scheduler=address)
    assert time.perf_counter() - t0 < 15.0


@pytest.mark.slow
def test_cli_scheduler_option(tmp_path, client, capsys):
    import argparse

    from polhode.cli.map import register

    parser = argparse.ArgumentParser(prog="polhode")
    register(parser.add_subparsers(dest="command"))
    address = f"tcp://127.0.0.1:{free_port()}"
    args = parser.parse_args(["map", "dual-spin", "--resolution", "3,2", "--t-final", "2",
                              "--no-plot", "-o", str(tmp_path / "a"), "--scheduler", address])
    with pytest.raises(ValueError, match="cannot reach the Dask scheduler"):
        args.func(args)
    args = parser.parse_args(["map", "dual-spin", "--resolution", "3,2", "--t-final", "2",
                              "--no-plot", "-o", str(tmp_path / "b"), "--scheduler",
                              client.scheduler.address, "-q"])
    assert args.func(args) == 0
    assert (tmp_path / "b" / "dual_spin.npz").exists()
