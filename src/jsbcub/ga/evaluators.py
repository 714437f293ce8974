"""Evaluation backends: where the costs of a population are computed.

The GA only needs one thing: a callable ``evaluate(pop) -> costs`` taking a (n, genes) float
array and returning n costs in row order (:class:`Evaluator`). Any such callable works,
including a vectorised numpy function. The backends here wrap a *per-individual* function
``fn(x: 1-D array) -> float`` so that it can run in this process or in a pool of processes
with the same results:

- :class:`SerialEvaluator`: ``fn`` on each row, in order, in this process;
- :class:`ProcessPoolEvaluator`: the rows spread over worker processes by
  ``ProcessPoolExecutor.map`` (which returns results in submission order);
- :class:`DaskEvaluator`: the rows in chunks, one Dask task per chunk, on a
  ``distributed`` cluster -- an existing scheduler (``scheduler="tcp://HOST:PORT"``) or a
  local cluster of one single-threaded process per worker -- gathered in submission order.

All call the same ``fn`` on rows with the same values, so the costs -- and therefore the
GA run -- are bit-identical whatever the backend, provided ``fn`` is deterministic: no
global random state, no dependence on which worker runs it. Anything random inside an
evaluation (turbulence, noise) must take its seed from the arguments, not from a stream.

``fn`` for the pool must be picklable: a top-level function, a ``functools.partial`` of
one, or an instance of a top-level class with ``__call__``. Expensive per-process set-up
(a JSBSim ``FGFDMExec``, which cannot be pickled: build one per worker) goes in
``initializer(*initargs)``, run once in every worker (and once here, for the serial
backend, so both see the same world).

Pool workers die with their parent: a ``kill -9`` of the process that made the pool leaves
no worker behind (:func:`die_with_parent`: Linux ``prctl(PR_SET_PDEATHSIG)``, and on every
platform a watchdog thread that exits the worker once its parent is gone).

A backend is a class with ``__call__(pop) -> costs`` in row order, ``close()`` and the
context-manager methods (:class:`_Backend`), registered in :data:`EVALUATOR_BACKENDS` under
its name. A backend checks its options and reaches its workers in its constructor, so that
a bad option or an unreachable scheduler fails before the GA has run (or touched a
checkpoint).
"""

from __future__ import annotations

import functools
import gc
import logging
import multiprocessing
import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from types import MappingProxyType
from typing import Any, Protocol, Self, runtime_checkable

import numpy as np

__all__ = [
    "EVALUATOR_BACKENDS",
    "DaskEvaluator",
    "Evaluator",
    "IndividualCost",
    "ProcessPoolEvaluator",
    "SchedulerAddressError",
    "SchedulerConnectionError",
    "SerialEvaluator",
    "die_with_parent",
    "make_evaluator",
]

IndividualCost = Callable[[np.ndarray], float]
MAX_WORKERS = 1024
_TASKS_PER_WORKER = 4        # the pools' default tasks per worker per batch


def _tasks_of(n: int, chunksize: int | None, workers: int) -> int:
    """Items per task for `n` items: `chunksize`, else ceil(n / (4 workers))."""
    return chunksize or max(1, -(-n // (_TASKS_PER_WORKER * workers)))


@runtime_checkable
class Evaluator(Protocol):
    """Costs of a whole population: (n, genes) array -> (n,) array, row order kept."""

    def __call__(self, pop: np.ndarray) -> np.ndarray: ...


class _Backend:
    """Common context-manager plumbing of the backends."""

    def close(self) -> None:
        """Release the backend's resources (idempotent)."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialEvaluator(_Backend):
    """In-process backend: ``fn(row)`` for every row, in order."""

    def __init__(self, fn: IndividualCost, *, initializer: Callable[..., Any] | None = None,
                 initargs: tuple = ()) -> None:
        if not callable(fn):
            raise ValueError(f"fn must be callable, got {fn!r}")
        self.fn = fn
        if initializer is not None:
            initializer(*initargs)

    def __call__(self, pop: np.ndarray) -> np.ndarray:
        pop = np.asarray(pop, dtype=float)
        return np.array([float(self.fn(row)) for row in pop], dtype=float)

    def map(self, items: Sequence[Any], fn: Callable[[Any], Any] | None = None
            ) -> list[Any]:
        """``fn(item)`` for every item (`fn` default this evaluator's), in order: any
        picklable results (dicts, ...), for callers that need more than one cost per item
        (jsbcub.montecarlo) or another function on the same workers (jsbcub.tuning's
        verification flights)."""
        f = self.fn if fn is None else fn
        return [f(x) for x in items]


_PR_SET_PDEATHSIG = 1          # linux/prctl.h
_WATCHDOG_S = 0.5


def die_with_parent(parent_pid: int, use_prctl: bool = True) -> None:
    """Make this (worker) process exit when the process `parent_pid` that started it dies.

    On Linux with `use_prctl`, the kernel sends SIGKILL at the parent's death
    (``prctl(PR_SET_PDEATHSIG)``; it fires when the *thread* that forked us ends, so the
    pool asks for it only when made from the main thread). Everywhere, a daemon thread
    checks every 0.5 s that ``os.getppid()`` is still `parent_pid` (an orphan is adopted by
    another process) and ends the process otherwise."""
    if use_prctl and sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass                                  # the watchdog below still covers it
    if os.getppid() != parent_pid:                # the parent died before we got here
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(_WATCHDOG_S)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="jsbcub-parent-watchdog", daemon=True).start()


def _pool_worker_init(parent_pid: int, use_prctl: bool,
                      initializer: Callable[..., Any] | None, initargs: tuple) -> None:
    die_with_parent(parent_pid, use_prctl)
    if initializer is not None:
        initializer(*initargs)


class ProcessPoolEvaluator(_Backend):
    """Local process-pool backend (``concurrent.futures.ProcessPoolExecutor``).

    `workers` defaults to ``os.cpu_count()``; `chunksize` (rows per task) defaults to
    ceil(n / (4 workers)): rows of unequal cost, and workers slowed unequally by the
    machine's other load, balance out (one task per worker was a few per cent faster for
    the thesis-sized fuzzy PID tuning on an idle machine, scripts/bench_core.py, and slower
    on a loaded one). The pool lives until :meth:`close` (or the ``with`` block ends) and
    is reused across generations. `mp_context` is the multiprocessing start
    method; "spawn" (default) gives every worker a clean interpreter, which is what a
    simulator library holding global state needs. The workers start here (so that a
    failing initializer fails here) and die with this process (:func:`die_with_parent`).
    """

    def __init__(self, fn: IndividualCost, workers: int | None = None, *,
                 initializer: Callable[..., Any] | None = None, initargs: tuple = (),
                 chunksize: int | None = None, mp_context: str = "spawn") -> None:
        if not callable(fn):
            raise ValueError(f"fn must be callable, got {fn!r}")
        try:
            pickle.dumps(fn)
        except Exception as exc:
            raise ValueError(f"fn {fn!r} cannot be pickled for the worker processes; use a "
                             f"top-level function or class instance ({exc})") from exc
        if workers is None:
            workers = os.cpu_count() or 1
        if not isinstance(workers, int) or isinstance(workers, bool) \
                or not 1 <= workers <= MAX_WORKERS:
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}; valid: "
                             f"1..{MAX_WORKERS}")
        if chunksize is not None and chunksize < 1:
            raise ValueError(f"chunksize must be >= 1, got {chunksize}")
        self.fn = fn
        self.workers = workers
        self.chunksize = chunksize
        # PR_SET_PDEATHSIG follows the thread that starts the workers: only the main
        # thread lives as long as the process (other threads get the watchdog alone)
        use_prctl = threading.current_thread() is threading.main_thread()
        self._pool: ProcessPoolExecutor | None = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context(mp_context),
            initializer=_pool_worker_init,
            initargs=(os.getpid(), use_prctl, initializer, tuple(initargs)))
        try:          # start every worker now, from this thread (see use_prctl)
            for f in [self._pool.submit(os.getpid) for _ in range(workers)]:
                f.result()
        except BaseException:
            self.close()
            raise

    def __call__(self, pop: np.ndarray) -> np.ndarray:
        if self._pool is None:
            raise RuntimeError("ProcessPoolEvaluator is closed")
        pop = np.asarray(pop, dtype=float)
        n = len(pop)
        if n == 0:
            return np.empty(0)
        cs = _tasks_of(n, self.chunksize, self.workers)
        return np.array([float(c) for c in self._pool.map(self.fn, list(pop), chunksize=cs)],
                        dtype=float)

    def map(self, items: Sequence[Any], fn: Callable[[Any], Any] | None = None
            ) -> list[Any]:
        """``fn(item)`` for every item on the pool (`fn` a picklable module-level function,
        default this evaluator's), results in submission order (any picklable results);
        chunks as for a population."""
        if self._pool is None:
            raise RuntimeError("ProcessPoolEvaluator is closed")
        items = list(items)
        cs = _tasks_of(len(items), self.chunksize, self.workers)
        return list(self._pool.map(self.fn if fn is None else fn, items, chunksize=cs))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class SchedulerAddressError(ValueError):
    """A Dask scheduler address that is not of the form ``tcp://HOST:PORT``."""


class SchedulerConnectionError(ConnectionError, ValueError):
    """A Dask scheduler that cannot be reached, or has no workers, within the time allowed.

    Also a ValueError, like every other bad option of a run, so that one handler catches
    them all."""


def _scheduler_address(address: object) -> str:
    """`address` as ``tcp://HOST:PORT`` (a bare ``HOST:PORT`` is taken as tcp)."""
    valid = ("valid: tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786 as printed by "
             "`dask scheduler`; omit the scheduler for a local cluster")
    if not isinstance(address, str) or not address.strip():
        raise SchedulerAddressError(f"Dask scheduler address {address!r} is empty or not a "
                                    f"string; {valid}")
    scheme, sep, rest = address.strip().partition("://")
    if not sep:
        scheme, rest = "tcp", address.strip()
    if scheme != "tcp":
        raise SchedulerAddressError(f"Dask scheduler address {address!r} has scheme "
                                    f"{scheme!r}; {valid}")
    host, colon, port = rest.rpartition(":")
    if (not colon or not host or any(c in host for c in "/ ?#@")
            or not port.isdecimal() or not 0 < int(port) < 65536):
        raise SchedulerAddressError(f"Dask scheduler address {address!r} is not HOST:PORT "
                                    f"with a port in 1..65535; {valid}")
    return f"tcp://{host}:{int(port)}"


# One evaluation at a time per process, whatever the number of threads of a Dask worker:
# a JSBSim FGFDMExec and the initializer's globals are per process, not thread-safe.
_PROCESS_LOCK = threading.Lock()


def _eval_rows(fn: IndividualCost, rows: np.ndarray) -> list[float]:
    with _PROCESS_LOCK:
        return [float(fn(x)) for x in rows]


def _map_items(fn: Callable[[Any], Any], items: list[Any]) -> list[Any]:
    with _PROCESS_LOCK:
        return [fn(x) for x in items]


def _run_initializer(initializer: Callable[..., Any], initargs: tuple) -> None:
    with _PROCESS_LOCK:
        initializer(*initargs)


class DaskEvaluator(_Backend):
    """Dask ``distributed`` backend: ``fn(row)`` for every row, in tasks of `chunksize` rows
    (``client.map`` with ``pure=False``, then ``client.gather``), costs in row order.

    scheduler: the address of a running scheduler, ``tcp://HOST:PORT`` (start one with
    ``dask scheduler`` and workers with ``dask worker tcp://HOST:PORT --nthreads 1``; the
    workers must be able to import ``jsbcub`` and whatever `fn` needs). None: a
    ``LocalCluster`` on 127.0.0.1 of `workers` processes (default ``os.cpu_count()``) with
    one thread each, started here and closed by :meth:`close` -- one process per worker
    because a simulator library such as JSBSim holds global state.

    With a scheduler, `workers` (default 1) is the number of workers to wait for. Reaching
    the scheduler and its workers is bounded by `timeout_s`; a malformed address raises
    :class:`SchedulerAddressError`, an unreachable scheduler (or too few workers)
    :class:`SchedulerConnectionError` -- both ValueErrors, both raised here, before any
    evaluation.

    `chunksize` (rows per task) defaults, as for the process pool, to
    ceil(n / (4 workers)) with the number of workers seen here: a Dask task costs a few
    milliseconds of scheduling (about 3 ms on a loaded 2-core machine), too much for
    millisecond evaluations one row at a time; 1 gives one task per row.

    `initializer(*initargs)` runs once in every worker process, also in workers that join
    (or are restarted) later: it is registered with ``Client.register_worker_callbacks``
    (a worker plugin in the distributed 2026.11 this was written against), which runs it at
    once on the current workers and on every worker that connects afterwards; an error in
    it is raised here.
    It runs in the worker's event-loop thread and `fn` in its task thread, so keep its
    state in module globals, not thread-locals. Whatever a worker's thread count,
    evaluations (and the initializer) run one at a time in each process.

    `fn` and the rows travel by (cloud)pickle; the costs are the floats `fn` returns, so the
    run is bit-identical to the in-process one for a deterministic `fn`. A worker lost in
    the middle of a generation makes the call raise (after Dask's own retries); the
    checkpoint then still holds the last complete generation.
    """

    def __init__(self, fn: IndividualCost, workers: int | None = None, *,
                 scheduler: str | None = None, initializer: Callable[..., Any] | None = None,
                 initargs: tuple = (), timeout_s: float = 10.0,
                 chunksize: int | None = None) -> None:
        if not callable(fn):
            raise ValueError(f"fn must be callable, got {fn!r}")
        if workers is not None and (not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        if chunksize is not None and (not isinstance(chunksize, int) or chunksize < 1):
            raise ValueError(f"chunksize must be an integer >= 1, got {chunksize!r}")
        if not (isinstance(timeout_s, int | float) and timeout_s > 0):
            raise ValueError(f"timeout_s must be a number > 0, got {timeout_s!r}")
        if initializer is not None and not callable(initializer):
            raise ValueError(f"initializer must be callable, got {initializer!r}")
        address = None if scheduler is None else _scheduler_address(scheduler)
        # imported here, not at module level, so that importing jsbcub.ga stays fast
        try:
            import cloudpickle  # a dependency of distributed
            import distributed
        except ImportError as exc:
            raise ImportError(f"the Dask backend needs the distributed package ({exc}); "
                              f"pip install 'dask[distributed]'") from exc
        try:
            cloudpickle.dumps(fn)
        except Exception as exc:
            raise ValueError(f"fn {fn!r} cannot be pickled for the Dask workers ({exc})"
                             ) from exc
        self.fn = fn
        self.scheduler = address
        self.timeout_s = float(timeout_s)
        self.chunksize = chunksize
        self._task = functools.partial(_eval_rows, fn)
        self._cluster: Any = None
        self._client: Any = None
        try:
            if address is None:
                n = workers if workers is not None else (os.cpu_count() or 1)
                # dashboard_address None would still bind the scheduler's HTTP server to
                # 8787, clashing with any other cluster: a free local port instead
                self._cluster = distributed.LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                    dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
                self._client = distributed.Client(self._cluster, set_as_default=False,
                                                  timeout=self.timeout_s)
            else:
                self._client = self._connect(distributed, address)
                self._wait_for_workers(address, workers or 1)
            if initializer is not None:
                self._client.register_worker_callbacks(
                    functools.partial(_run_initializer, initializer, tuple(initargs)))
        except BaseException:
            self.close()
            raise
        self.workers = len(self._client.nthreads())

    def _connect(self, distributed: Any, address: str) -> Any:
        # The failed Client is dropped inside this frame and the error raised outside the
        # except block (no __context__ keeping it alive), so that it is closed now rather
        # than at interpreter exit, where its close() times out with a traceback.
        try:
            return distributed.Client(address, timeout=self.timeout_s, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            reason = str(exc) or type(exc).__name__
        gc.collect()
        raise SchedulerConnectionError(
            f"cannot reach Dask scheduler {address} within {self.timeout_s:g} s ({reason}); "
            f"start one with `dask scheduler` (and workers with `dask worker {address} "
            f"--nthreads 1`), or omit the scheduler for a local cluster")

    def _wait_for_workers(self, address: str, n: int) -> None:
        try:
            self._client.wait_for_workers(n, timeout=self.timeout_s)
        except (OSError, TimeoutError):
            have = len(self._client.nthreads())
        else:
            return
        raise SchedulerConnectionError(
            f"Dask scheduler {address} has {have} worker(s) after {self.timeout_s:g} s, "
            f"{n} needed; start workers with `dask worker {address} --nthreads 1`")

    @property
    def client(self) -> Any:
        """The ``distributed.Client`` (for its dashboard link, ``run``, ...); None once
        closed."""
        return self._client

    def __call__(self, pop: np.ndarray) -> np.ndarray:
        if self._client is None:
            raise RuntimeError("DaskEvaluator is closed")
        pop = np.asarray(pop, dtype=float)
        n = len(pop)
        if n == 0:
            return np.empty(0)
        cs = _tasks_of(n, self.chunksize, self.workers)
        chunks = [pop[i:i + cs] for i in range(0, n, cs)]
        futures = self._client.map(self._task, chunks, pure=False)
        return np.array([c for chunk in self._client.gather(futures) for c in chunk],
                        dtype=float)

    def map(self, items: Sequence[Any], fn: Callable[[Any], Any] | None = None
            ) -> list[Any]:
        """``fn(item)`` for every item on the cluster (`fn` a picklable module-level
        function, default this evaluator's), in tasks of `chunksize` items, results in
        submission order (any picklable results)."""
        if self._client is None:
            raise RuntimeError("DaskEvaluator is closed")
        items = list(items)
        if not items:
            return []
        cs = _tasks_of(len(items), self.chunksize, self.workers)
        chunks = [items[i:i + cs] for i in range(0, len(items), cs)]
        futures = self._client.map(functools.partial(_map_items,
                                                     self.fn if fn is None else fn),
                                   chunks, pure=False)
        return [r for chunk in self._client.gather(futures) for r in chunk]

    def close(self) -> None:
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


EVALUATOR_BACKENDS: Mapping[str, type[_Backend]] = MappingProxyType({
    "serial": SerialEvaluator,
    "process": ProcessPoolEvaluator,
    "dask": DaskEvaluator,
})
"""Backends by name, for :func:`make_evaluator`."""


def make_evaluator(fn: IndividualCost, backend: str = "serial", **options: Any) -> _Backend:
    """The backend `backend` (a key of :data:`EVALUATOR_BACKENDS`) around `fn`."""
    try:
        cls = EVALUATOR_BACKENDS[backend]
    except KeyError:
        raise ValueError(f"unknown evaluation backend {backend!r}; valid: "
                         f"{', '.join(sorted(EVALUATOR_BACKENDS))}") from None
    return cls(fn, **options)
