"""One sweep at a time in a store folder: an exclusive lock on DIR/.sweep.lock.

A second sweep on the same --out is refused at once (SceneError naming --out and the
process holding the folder) rather than left waiting: waiting would look like a hang, and
once the first ends the same command resumes from its points anyway. The lock is
fcntl.flock on a file inside the folder, released by the kernel when its holder ends,
however it ends; the file is removed on a normal exit (docs/outputs.md).
"""

from __future__ import annotations

import contextlib
import os
import stat
from pathlib import Path

from fem_impact.errors import SceneError

LOCK = ".sweep.lock"


def _holder(fd: int) -> str:
    text = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
    return f"process {text}" if text.isdigit() else "another process"


def _acquire(folder: Path) -> int:
    """An open descriptor of DIR/.sweep.lock holding its exclusive lock."""
    import fcntl
    path = folder / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
        except OSError as exc:
            raise SceneError("--out", f"cannot lock {str(path)!r}: {exc.strerror or exc}") from None
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise SceneError("--out", f"{str(path)!r} is not a regular file; remove it")
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise SceneError("--out", f"{folder} is in use by another sweep ({holder}); wait "
                             "until it ends and run this command again (it reuses that "
                             "sweep's points), or give another --out") from None
        except BaseException:
            os.close(fd)
            raise
        with contextlib.suppress(FileNotFoundError):
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                return fd
        os.close(fd)          # its last holder removed it meanwhile: lock the new one


@contextlib.contextmanager
def locked(folder):
    """Hold the store folder `folder` (created if missing, removed again if still empty
    at the end) for one sweep. Without fcntl (Windows) there is no lock."""
    folder = Path(folder)
    try:
        import fcntl  # noqa: F401
    except ImportError:          # pragma: no cover - not on POSIX
        yield
        return
    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:                    # what the up-front checks cannot foresee (/proc)
        raise SceneError("--out", f"cannot write the store in {str(folder)!r}: "
                         f"{exc.strerror or exc}; give a folder you can write to") from None
    fd = _acquire(folder)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(folder / LOCK)      # before unlocking: a waiter then sees a new file
        os.close(fd)
        if created:
            with contextlib.suppress(OSError):
                folder.rmdir()
