"""Ctrl-C while numba compiles or loads a kernel function takes effect when it is done.

numba's code generation calls back into Python through ctypes (llvmlite's object-cache
notification), and a KeyboardInterrupt raised inside such a callback cannot propagate:
Python prints "Exception ignored on calling ctypes callback" and the compile goes on with
a half-built library. Interrupting `fem-impact run transverse-rigid --set
bodies.beam.modes.count=1000 --set solver.jit=false` with an empty cache (its first split
compiles the secular piece) at seven moments from 0.6 to 3 s after its start gave exit 130
four times, but also a run that went on as if never interrupted, a "no compiled object
yet" failure (exit 1) and a segmentation fault; guarded, all seven exit 130. So while a dispatcher compiles, SIGINT is recorded
and raised as KeyboardInterrupt once the compile has returned: a piece compiles in about
2 s, and an entry's longer compile is announced on stderr before it starts (`jit`), so
the CLI's one line, "fem-impact: interrupted", still says all there is.
"""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def deferred_interrupt():
    """Hold SIGINT for the body, then raise KeyboardInterrupt if one came. Only in the main
    thread with Python's own handler installed (signals go to the main thread; a caller's
    handler of its own is left alone)."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if received:
        raise KeyboardInterrupt


def whole_compiles(dispatcher):
    """`dispatcher` (a numba dispatcher), each of its compiles (a cache load included)
    under `deferred_interrupt`. Returns the same dispatcher."""
    compile_once = dispatcher.compile

    def compile_whole(sig):
        with deferred_interrupt():
            return compile_once(sig)

    dispatcher.compile = compile_whole
    return dispatcher
