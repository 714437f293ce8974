"""The Dask distributed evaluation backend: the same run as in-process and in a process pool,
workers that join late get the initializer, and a bad scheduler address fails fast and
clearly without touching a checkpoint."""

from __future__ import annotations

import logging
import os
import socket
import time
from pathlib import Path

import numpy as np
import pytest

from jsbcub.ga import (
    CHECKPOINT_NAME,
    DaskEvaluator,
    GAConfig,
    GeneticAlgorithm,
    PIDSurrogate,
    SchedulerAddressError,
    SchedulerConnectionError,
    SerialEvaluator,
    ShiftedSphere,
    make_evaluator,
    resume,
)

distributed = pytest.importorskip("distributed")

CFG = GAConfig(pop_size=24, generations=15, seed=7, objective="itae")


def assert_same_run(a, b) -> None:
    """Bit-for-bit equality of two GA results: best genes and cost, population, history."""
    assert np.array_equal(a.x, b.x) and a.cost == b.cost
    assert np.array_equal(a.population, b.population) and np.array_equal(a.costs, b.costs)
    assert a.n_evaluations == b.n_evaluations and a.rng_state == b.rng_state
    for k in ("generation", "evaluations", "best_cost", "mean_cost", "best_fitness",
              "mean_fitness"):
        assert np.array_equal(getattr(a.history, k), getattr(b.history, k), equal_nan=True), k


@pytest.fixture(scope="module")
def dask_local():
    """One local cluster of 2 single-threaded worker processes for the module."""
    with make_evaluator(PIDSurrogate(), "dask", workers=2) as ev:
        yield ev
    assert ev.client is None


@pytest.fixture
def checkpoint(tmp_path: Path) -> tuple[Path, bytes]:
    """A checkpoint of a short, unfinished run, and its bytes."""
    GeneticAlgorithm(CFG, SerialEvaluator(PIDSurrogate()), checkpoint_dir=tmp_path,
                     progress=False).run(stop_after=2)
    return tmp_path, (tmp_path / CHECKPOINT_NAME).read_bytes()


@pytest.fixture
def closed_port():
    """A local TCP port that refuses connections: bound, never listening."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        yield s.getsockname()[1]


def test_same_seed_gives_a_bit_identical_run_on_serial_process_and_dask(dask_local):
    assert dask_local.workers == 2 and dask_local.scheduler is None
    serial = GeneticAlgorithm(CFG, SerialEvaluator(PIDSurrogate()), progress=False).run()
    with make_evaluator(PIDSurrogate(), "process", workers=2) as pool:
        pooled = GeneticAlgorithm(CFG, pool, progress=False).run()
    dasked = GeneticAlgorithm(CFG, dask_local, progress=False).run()
    assert_same_run(pooled, serial)
    assert_same_run(dasked, serial)
    pop = np.random.default_rng(0).uniform(0, 40, (37, 3))
    want = SerialEvaluator(PIDSurrogate())(pop)
    try:
        for chunksize in (None, 1, 7, 100):       # rows per task: default ceil(37 / 8) = 5
            dask_local.chunksize = chunksize
            assert np.array_equal(dask_local(pop), want), chunksize
    finally:
        dask_local.chunksize = None
    assert dask_local(np.empty((0, 3))).shape == (0,)


def test_kill_and_resume_on_dask_is_bit_identical(dask_local, tmp_path):
    full = GeneticAlgorithm(CFG, SerialEvaluator(PIDSurrogate()), progress=False).run()
    GeneticAlgorithm(CFG, dask_local, checkpoint_dir=tmp_path, progress=False).run(stop_after=6)
    assert_same_run(resume(tmp_path, dask_local, CFG, progress=False), full)


def test_unreachable_scheduler_fails_fast_and_leaves_the_checkpoint_intact(checkpoint,
                                                                          closed_port):
    cp_dir, before = checkpoint
    address = f"tcp://127.0.0.1:{closed_port}"
    t0 = time.monotonic()
    with pytest.raises(SchedulerConnectionError,
                       match=rf"cannot reach Dask scheduler {address} within 0.5 s .*"
                             r"start one with `dask scheduler`.*omit the scheduler for a "
                             r"local cluster") as err:
        with make_evaluator(PIDSurrogate(), "dask", scheduler=address, timeout_s=0.5) as ev:
            resume(cp_dir, ev, CFG, progress=False)
    assert time.monotonic() - t0 < 5.0
    assert isinstance(err.value, ConnectionError) and isinstance(err.value, ValueError)
    assert (cp_dir / CHECKPOINT_NAME).read_bytes() == before
    assert [p.name for p in cp_dir.iterdir()] == [CHECKPOINT_NAME]


@pytest.mark.parametrize("address, message", [
    ("localhost:abc", "'localhost:abc' is not HOST:PORT with a port in 1..65535"),
    ("http://x", "'http://x' has scheme 'http'"),
    ("tcp://127.0.0.1", r"'tcp://127.0.0.1' is not HOST:PORT"),
    ("tcp://127.0.0.1:70000", "with a port in 1..65535"),
    ("", "'' is empty"),
])
def test_malformed_scheduler_address_is_refused_before_connecting(address, message,
                                                                   checkpoint):
    cp_dir, before = checkpoint
    t0 = time.monotonic()
    with pytest.raises(SchedulerAddressError,
                       match=message + r".*valid: tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786"):
        with DaskEvaluator(PIDSurrogate(), scheduler=address) as ev:
            resume(cp_dir, ev, CFG, progress=False)
    assert time.monotonic() - t0 < 1.0
    assert (cp_dir / CHECKPOINT_NAME).read_bytes() == before


def test_initializer_runs_on_every_worker_of_a_scheduler_also_those_joining_later(tmp_path):
    with distributed.LocalCluster(n_workers=0, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.ERROR) as cluster:
        address = cluster.scheduler_address
        with pytest.raises(SchedulerConnectionError,
                           match=rf"Dask scheduler {address} has 0 worker\(s\) after 0.5 s, "
                                 r"1 needed; start workers with `dask worker"):
            DaskEvaluator(ShiftedSphere(), scheduler=address, timeout_s=0.5)
        cluster.scale(1)
        # os.chdir: a per-process effect every worker can report back
        ev = DaskEvaluator(ShiftedSphere(), scheduler=address, timeout_s=30,
                           initializer=os.chdir, initargs=(str(tmp_path),))
        with ev:
            assert ev.workers == 1 and ev.scheduler == address
            cluster.scale(2)
            ev.client.wait_for_workers(2, timeout=30)
            cwd = ev.client.run(os.getcwd)
            assert len(cwd) == 2 and set(cwd.values()) == {str(tmp_path)}
            cfg = GAConfig(pop_size=10, generations=4, seed=3)
            assert_same_run(GeneticAlgorithm(cfg, ev, progress=False).run(),
                            GeneticAlgorithm(cfg, ShiftedSphere().batch, progress=False).run())
        ev.close()                                   # idempotent
        with pytest.raises(RuntimeError, match="DaskEvaluator is closed"):
            ev(np.zeros((2, 3)))
        # closing the evaluator leaves a cluster it did not start running
        with distributed.Client(cluster, set_as_default=False) as client:
            assert len(client.nthreads()) == 2


def test_dask_refuses_bad_options_before_starting_anything():
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        DaskEvaluator(ShiftedSphere(), workers=0)
    with pytest.raises(ValueError, match="timeout_s must be a number > 0"):
        DaskEvaluator(ShiftedSphere(), scheduler="tcp://127.0.0.1:8786", timeout_s=0)
    with pytest.raises(ValueError, match="fn must be callable"):
        DaskEvaluator("sphere")
    with pytest.raises(ValueError, match="chunksize must be an integer >= 1, got 0"):
        DaskEvaluator(ShiftedSphere(), chunksize=0)
