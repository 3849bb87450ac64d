"""Let `kill` and a closed terminal stop a writer cleanly.

By default SIGTERM and SIGHUP end a Python process at once, with no `finally` run, so a
writer that builds its output in a temporary folder leaves that folder behind.
"""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def stop_signals_raise():
    """While inside, SIGTERM and SIGHUP raise SystemExit(128 + signal number) instead of
    killing the process outright, so a writer stopped by `kill` or a closed terminal
    still removes its temporary file or folder. Only signals left at their default action are
    taken over (an ignored SIGHUP under nohup stays ignored), and only in the main thread
    (the only one Python lets set handlers); the previous handlers come back on exit."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        number = getattr(signal, name, None)
        if number is not None and signal.getsignal(number) is signal.SIG_DFL:
            previous[number] = signal.signal(number, stop)
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
