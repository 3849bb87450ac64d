"""Where batches run: this process, local worker processes, or a Dask cluster.

Each backend is a concurrent.futures executor (Dask's through `Client.get_executor`), so
one loop submits batches and stores what comes back. `slots` batches are kept in flight,
two per worker, so a worker never waits while the parent writes rows.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field

from fem_impact.errors import SceneError

CONNECT_S = 10.0           # how long --scheduler ADDRESS tries to reach the scheduler
WORKER_WAIT_S = 60.0       # and then waits for its first worker


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                 # pragma: no cover - not on Linux
        return os.cpu_count() or 1


class InlineExecutor(Executor):
    """Runs each submission at once, in this process (--jobs 1: no pickling, no pool)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


@dataclass
class Backend:
    executor: Executor
    slots: int
    description: str
    closers: list = field(default_factory=list)

    def close(self, cancel: bool = False):
        """Shut down (at once, dropping the batches in flight, when `cancel`)."""
        stop = getattr(self.executor, "stop", None)
        if cancel and stop is not None:
            stop()
        self.executor.shutdown(wait=not cancel)
        with quiet_worker_shutdown():
            for closer in reversed(self.closers):
                closer()


# Closing a LocalCluster on a loaded machine makes its nannies log "Worker process still
# alive after N s, killing" (distributed.nanny, WARNING) although every point is stored
# by then: at shutdown that is no news, so it is held back there and only there.
SHUTDOWN_LOGGERS = ("distributed.nanny",)


@contextlib.contextmanager
def quiet_worker_shutdown():
    """Dask's nanny warnings below ERROR suppressed while the cluster closes."""
    loggers = [logging.getLogger(name) for name in SHUTDOWN_LOGGERS]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


def _ignore_sigint():
    # Ctrl-C reaches the whole process group; the parent alone handles it (it stops the
    # workers), so workers print no tracebacks of their own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored while worker processes start (an ignored signal stays ignored in a
    spawned child). Only the main thread may change signal handlers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class LocalPool:
    """A ProcessPoolExecutor of spawned workers that can be stopped mid-batch."""

    def __init__(self, jobs: int):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        self.pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                                        initializer=_ignore_sigint)

    def submit(self, fn, /, *args, **kwargs):
        return self.pool.submit(fn, *args, **kwargs)

    def stop(self):
        terminate = getattr(self.pool, "terminate_workers", None)     # Python ≥ 3.14
        if terminate is not None:
            terminate()
            return
        for process in list((self.pool._processes or {}).values()):  # the pool's own workers
            process.terminate()

    def shutdown(self, wait=True):
        self.pool.shutdown(wait=True, cancel_futures=not wait)


def local_backend(jobs: int | None, points: int) -> Backend:
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise SceneError("--jobs", f"must be a whole number ≥ 1, got {jobs!r}")
    jobs = max(1, min(jobs, points))
    if jobs == 1:
        return Backend(InlineExecutor(), 1, "1 process (this one)")
    return Backend(LocalPool(jobs), 2 * jobs, f"{jobs} local processes")


def dask_backend(scheduler: str, jobs: int | None) -> Backend:
    """A Dask client on `scheduler` ("local": a LocalCluster of --jobs processes with one
    thread each, on 127.0.0.1)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SceneError("--scheduler", "needs Dask: pip install 'fem-impact[dask]'") from None
    closers = []
    if scheduler == "local":
        jobs = default_jobs() if jobs is None else jobs
        with _sigint_ignored():         # the workers inherit it: Ctrl-C stops the parent only
            cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
        closers.append(cluster.close)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout=CONNECT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SceneError("--scheduler", f"cannot reach a Dask scheduler at {scheduler!r} "
                             f"({exc}); give its address, e.g. tcp://10.0.0.5:8786, "
                             "or 'local'") from None
    closers.append(client.close)
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except TimeoutError:
        with quiet_worker_shutdown():
            for closer in reversed(closers):
                closer()
        raise SceneError("--scheduler", f"no Dask worker joined {scheduler!r} within "
                         f"{WORKER_WAIT_S:.0f} s; start one with `dask worker ADDRESS`") from None
    threads = sum(client.nthreads().values())
    return Backend(client.get_executor(pure=False), 2 * threads,
                   f"Dask at {client.scheduler.address} ({threads} worker threads)", closers)


def open_backend(jobs, scheduler, points) -> Backend:
    return local_backend(jobs, points) if scheduler is None else dask_backend(scheduler, jobs)
