"""BLAS on one thread while a clamped frame of many coordinates runs (docs/performance.md,
"BLAS threads").

A clamped frame's run rebuilds its modal form every step or two (`kernel.relinearised`):
dense O(n³) calls (a Cholesky factor, products, a symmetric eigen-solve) of its n reduced
coordinates, a few hundred times. OpenBLAS threads a level-3 call above about 64³
multiply-adds, and on a machine of few cores its threads then spin, waking and sleeping
at every call, more than they work: here the 80-mode clamped frame took 2.2 s of wall
time and 4.4 s of CPU with numpy's default two threads, 0.25 s on one
(`python benchmarks/blas_threads.py`, before the splits' secular solve, `arrowhead`, took
their eigen-solve from 64 coordinates on; since, the threads cost those runs nothing, and
the pin serves the dense solve's cases and the step forms). So such a run, of at least `PIN_SIZE` coordinates,
runs with BLAS on one thread (threadpoolctl, a core dependency), as do the rebuilds of its
steps' forms when a state inside a step is read (`relinearised.StepForms`), so that they
are the run's; the caller's threads are restored after each. Nothing else is pinned: a smaller run's calls stay below the
threshold, and the other scenes' few large calls gain from the threads or lose nothing
(the benchmark: axial-rigid at 1000 modes 0.79× the pinned wall time, free beams 1.00×).

BLAS's thread count is the process's, not a thread's: two runs in two threads share it.
So the pin is counted: the first run in sets one thread, the last one out restores the
threads it found, whatever order they end in (a run that ended first must not give the
other its threads back in the middle of its splits).
"""

from __future__ import annotations

import contextlib
import threading

PIN_SIZE = 64            # reduced coordinates from which a clamped frame's BLAS runs on one thread
_CONTROLLER = []
_PIN_LOCK = threading.Lock()
_PINNED = []             # while some context holds the pin: [contexts inside, threadpoolctl's limiter]


def controller():
    """threadpoolctl's view of the BLAS libraries, found once per process (about 1 ms).
    SciPy's own OpenBLAS (whose LAPACK the splits call) is loaded first, since the
    controller only sees the libraries loaded when it is made; benchmarks pin through it
    too (`compare.convergence.cost.pinned_blas`)."""
    if not _CONTROLLER:
        import scipy.linalg  # noqa: F401
        from threadpoolctl import ThreadpoolController
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


@contextlib.contextmanager
def one_thread():
    """A context with every BLAS library of the process on one thread; the threads found by
    the first of overlapping contexts (nested, or in other threads) are restored when the
    last of them ends (about 20 µs to set and restore)."""
    with _PIN_LOCK:
        if _PINNED:
            _PINNED[0] += 1
        else:
            _PINNED[:] = [1, controller().limit(limits=1, user_api="blas")]
    try:
        yield
    finally:
        with _PIN_LOCK:
            _PINNED[0] -= 1
            if _PINNED[0] == 0:
                _PINNED.pop(1).restore_original_limits()
                _PINNED.clear()


def single_threaded_for(size):
    """`one_thread()` when `size` (reduced coordinates) is at least PIN_SIZE, else a
    context that changes nothing."""
    return one_thread() if size >= PIN_SIZE else contextlib.nullcontext()
