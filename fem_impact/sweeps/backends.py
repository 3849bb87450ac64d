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
HANDSHAKE_S = 5.0          # and then waits for its handshake (a scheduler answers at once)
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
        client = _connect(Client, scheduler)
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


def _handshake(scheduler):
    """Dask's own handshake with `scheduler`, bounded by CONNECT_S + HANDSHAKE_S in all:
    Client() bounds the TCP connection only (OSError after CONNECT_S) and waits forever
    for the handshake of a server that accepts and stays silent. Raises what the
    handshake raised; TimeoutError when no handshake came."""
    import asyncio
    from distributed.comm import connect

    async def shake():
        comm = await asyncio.wait_for(connect(scheduler, timeout=CONNECT_S),
                                      CONNECT_S + HANDSHAKE_S)
        await comm.close()

    outcome = []

    def target():              # a thread of its own: the caller may run an event loop
        try:
            asyncio.run(shake())
        except BaseException as exc:       # noqa: B036 - handed to the caller
            outcome.append(exc)
    thread = threading.Thread(target=target, name="fem-impact-dask-probe", daemon=True)
    thread.start()
    thread.join(CONNECT_S + HANDSHAKE_S + 5.0)
    if thread.is_alive():
        raise TimeoutError
    if outcome:
        raise outcome[0]


def _connect(Client, scheduler):
    """A Client on `scheduler`, or SceneError("--scheduler") saying why not: nothing
    listens there, or something does that is not a Dask scheduler. Plain TCP addresses
    are probed first (`_handshake`); TLS and the others need the security settings that
    only the Client applies."""
    why = _not_a_scheduler(scheduler) if "://" not in scheduler or scheduler.startswith("tcp://") else None
    if why is None:
        try:
            return Client(scheduler, timeout=CONNECT_S)
        except (OSError, TimeoutError) as exc:
            why = f"cannot reach a Dask scheduler at {scheduler!r} ({exc})"
        except ValueError as exc:          # e.g. an unknown protocol in the address
            why = f"{scheduler!r} is not a Dask scheduler address ({exc})"
        except ImportError as exc:         # Dask's word for a scheduler of other versions
            why = f"the Dask scheduler at {scheduler!r} refused this client ({exc})"
        except Exception as exc:           # a handshake, then replies of the wrong shape
            why = _garbled(scheduler, exc)
    raise SceneError("--scheduler", f"{why}; give a Dask scheduler's address, e.g. "
                     "tcp://10.0.0.5:8786 (`dask scheduler` prints it), or 'local'")


def _not_a_scheduler(scheduler):
    """Why `scheduler` is no Dask scheduler, from Dask's own handshake; None if it is one."""
    try:
        _handshake(scheduler)
    except TimeoutError:                   # connected, but no handshake came back
        return (f"something accepts connections at {scheduler!r} but sent no Dask handshake "
                f"within {CONNECT_S + HANDSHAKE_S:g} s: it is not a Dask scheduler (or one too "
                "busy to answer)")
    except OSError as exc:                 # refused, unreachable, reset, or a timed-out connect
        return f"cannot reach a Dask scheduler at {scheduler!r} ({exc})"
    except ValueError as exc:              # a malformed address
        return f"{scheduler!r} is not a Dask scheduler address ({exc})"
    except Exception as exc:               # an answer Dask cannot parse
        return _garbled(scheduler, exc)
    return None


def _garbled(scheduler, exc):
    # a server that speaks another protocol: its first bytes read as a frame length of
    # exabytes (MemoryError), or as messages of the wrong shape (AssertionError: an echo)
    return (f"something answers at {scheduler!r} but it is not a Dask scheduler (its "
            f"replies could not be read as Dask's protocol: {type(exc).__name__})")


def open_backend(jobs, scheduler, points) -> Backend:
    return local_backend(jobs, points) if scheduler is None else dask_backend(scheduler, jobs)
