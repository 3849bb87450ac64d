"""Output files: only regular files are written, each either complete or absent.

Every file fem-impact writes (run --csv and --plot, a sweep's store and maps, a report's
run cache, VTK files) goes through `atomic_path` (docs/outputs.md):

* a target that exists and is not a regular file (a directory, a device such as
  /dev/full, a FIFO, a socket) is refused with SceneError naming the option, before any
  long computation (`check_output_file`) and again at the write;
* a symbolic link is followed: the file it points at is replaced, the link stays;
* the content goes to a temporary file beside the real target, which is fsync'ed and
  renamed onto it in one step; the replaced file's permission bits (and owner, where
  the process may set it) are kept, a new file gets 0666 & ~umask;
* on any exception, Ctrl-C, SIGTERM and SIGHUP included, the temporary file is removed
  and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from fem_impact.errors import SceneError
from fem_impact.outputs.stop_signals import stop_signals_raise

_KINDS = ((stat.S_ISREG, "a file"), (stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
          (stat.S_ISSOCK, "a socket"))


def follow_link(path) -> Path:
    """`path`, or for a symbolic link the path it finally points at (which may not exist)."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def file_kind(mode: int) -> str:
    """What a stat mode is, in words, for the messages."""
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def _existing(target: Path, path: Path, option: str):
    """os.stat of `target`, None when it does not exist."""
    try:
        return os.stat(target)
    except FileNotFoundError:
        return None
    except OSError as exc:              # a loop of links, a path through a file
        raise SceneError(option, f"cannot write {str(path)!r}: {exc.strerror or exc}") from None


def check_output_file(path, option: str) -> Path:
    """The file an option writes to (a symbolic link followed), refused (SceneError naming
    the option) if it is empty or ends in a separator (a folder's name), exists and is not
    a regular file, or its directory does not exist or is not writable; checked before
    any long computation."""
    if not str(path) or str(path).endswith(("/", os.sep)):
        raise SceneError(option, f"{str(path)!r} is not a file name; give one, e.g. {option} out.csv"
                         if option != "--plot" else f"{str(path)!r} is not a file name; give one, e.g. "
                         "--plot out.png")
    path = Path(path)
    target = follow_link(path)
    old = _existing(target, path, option)
    via = f" (the link {str(path)!r} points at {str(target)!r})" if target != path else ""
    if old is not None and stat.S_ISDIR(old.st_mode):
        raise SceneError(option, f"{str(target)!r} is a directory{via}; give a file name")
    if old is not None and not stat.S_ISREG(old.st_mode):
        raise SceneError(option, f"{str(target)!r} is {file_kind(old.st_mode)}{via}; only "
                         "regular files are written: give another file name")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise SceneError(option, f"the directory {str(parent)!r} does not exist; create it first")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise SceneError(option, f"the directory {str(parent)!r} is not writable")
    return target


def check_output_dir(path, option: str) -> Path:
    """The folder an option writes into (absolute, a symbolic link followed), refused
    (SceneError naming the option) unless it is a directory, or absent with an existing
    parent; either must be writable; an empty name is refused (it would be the current
    folder). Checked before any long computation."""
    if not str(path):
        raise SceneError(option, "is empty; give a folder's name (\".\" for the current folder)")
    target = follow_link(path).absolute()
    old = _existing(target, Path(path), option)
    if old is not None and not stat.S_ISDIR(old.st_mode):
        raise SceneError(option, f"{str(target)!r} exists and is {file_kind(old.st_mode)}, not "
                         "a directory; give a directory (new or existing)")
    if not target.parent.is_dir():
        raise SceneError(option, f"the parent directory {str(target.parent)!r} of "
                         f"{str(target)!r} does not exist; create it first")
    writable = target if old is not None else target.parent
    if not os.access(writable, os.W_OK | os.X_OK):
        raise SceneError(option, f"{str(writable)!r} is not writable")
    return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def temp_dir_beside(target, prefix: str, suffix: str = "") -> Path:
    """A new hidden folder beside the folder `target`, to be filled and renamed onto it:
    with the mode of the folder it replaces, else a new folder's 0777 & ~umask (mkdtemp's
    0700 would make a replaced report or VTK folder private)."""
    target = Path(target)
    tmp = tempfile.mkdtemp(prefix=prefix, suffix=suffix, dir=target.parent)
    old = _existing(target, target, str(target))
    keep = old is not None and stat.S_ISDIR(old.st_mode)
    os.chmod(tmp, stat.S_IMODE(old.st_mode) if keep else 0o777 & ~_umask())
    return Path(tmp)


def _settle(tmp: str, old):
    """On disk, with the mode (and owner) of the file it replaces, or a new file's mode."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    owner = (os.geteuid(), os.getegid()) if hasattr(os, "geteuid") else None   # POSIX only
    if old is not None and owner is not None and (old.st_uid, old.st_gid) != owner:
        with contextlib.suppress(OSError):        # only root may give a file away
            os.chown(tmp, old.st_uid, old.st_gid)
    os.chmod(tmp, stat.S_IMODE(old.st_mode) if old is not None else 0o666 & ~_umask())


@contextlib.contextmanager
def atomic_path(path, option: str | None = None, keep_suffix: bool = False):
    """Yield a temporary file path beside the file `path` names (a link followed); write
    it completely inside the block (`keep_suffix`: the temporary name ends like the
    target's, for writers that take the format from it). When the block completes, the file replaces the target
    in one rename, keeping the target's permission bits; on any exception (Ctrl-C, SIGTERM,
    SIGHUP included) it is removed and the target is left as it was. A target that is not
    a regular file: SceneError naming `option` (default: the path)."""
    option = str(path) if option is None else option
    target = check_output_file(path, option)
    with stop_signals_raise():
        old = _existing(target, Path(path), option)
        suffix = ".tmp" + (target.suffix if keep_suffix else "")
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent)
        os.close(fd)
        try:
            yield Path(tmp)
            _settle(tmp, old)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def write_text(path, text: str, option: str | None = None):
    """`text` (UTF-8, newlines as given) to `path` through `atomic_path`."""
    with atomic_path(path, option) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
