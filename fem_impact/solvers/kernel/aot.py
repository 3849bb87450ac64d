"""The compiled core built ahead of time: an extension module that loads without numba.

A core loaded from numba's own cache costs every fresh process numba's start-up: its
import, its CPU target's registries and the cache's LLVM bitcode, 0.38–0.57 s of CPU of a
warm load, nine tenths of it numba's and the same for one entry or several (docs/kernel.md
§6). So the linear core (`linear.run_linear`, the same source) is compiled once by
`numba.pycc` into an extension module in the kernel's cache folder (`jit.cache_dir()`),
through the same LLVM pipeline as the cached entry (`jit.optimised_once`: its reference
counts plain, `refcounts`), for this host's CPU; later processes import that module like
any other, and numba is not imported by a linear run at all.

The module's name says which CPU it was built for (`host_cpu`), so a cache folder shared
by machines of different CPUs (a home directory on a cluster) never runs code built for
another's instructions. Building needs a C compiler and setuptools (numba.pycc compiles its
runtime's C sources beside the kernel). Where it fails (no compiler, a numba without
`pycc`), `build` says why in one line on stderr and leaves a note (`FAILED`) so that the
process and later ones use numba's cached dispatcher instead, as before;
`fem-impact compile` tries again. A module that cannot be imported (damaged, or built by
another Python) is removed and rebuilt.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

MODULE = "fem_impact_linear_core"
FAILED = MODULE + ".failed"


@functools.lru_cache(maxsize=1)
def host_cpu() -> str:
    """A short hash of this host's CPU model and instruction-set flags."""
    text = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as info:
            seen = {}
            for line in info:
                key = line.split(":", 1)[0].strip()
                if key in ("model name", "flags", "Features", "CPU part", "CPU implementer") and key not in seen:
                    seen[key] = line.strip()
            text = "\n".join(seen[k] for k in sorted(seen))
    except OSError:
        pass
    if not text:
        import llvmlite.binding as llvm
        text = llvm.get_host_cpu_name() + llvm.get_host_cpu_features().flatten()
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def module_path(folder: Path) -> Path:
    """Where the module built for this host lives in `folder`."""
    return Path(folder) / f"{MODULE}-{host_cpu()}{importlib.machinery.EXTENSION_SUFFIXES[0]}"


def failed(folder: Path) -> bool:
    """True when building the module failed here for this version (numba's dispatcher runs
    the core instead)."""
    return (Path(folder) / FAILED).is_file()


def forget_failure(folder: Path) -> None:
    """Let the next run try to build the module again."""
    note = Path(folder) / FAILED
    if note.is_file():
        note.unlink()


def load(folder: Path):
    """The module's `run_linear` from `folder`, or None where it is not there; a module
    that cannot be imported is removed (the next build replaces it)."""
    path = module_path(folder)
    if not path.is_file():
        return None
    try:
        spec = importlib.util.spec_from_file_location(MODULE, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module.run_linear
    except (ImportError, OSError, AttributeError) as error:
        print(f"fem-impact: the compiled core {path} could not be loaded ({error}); it is "
              "removed and built again", file=sys.stderr, flush=True)
        if path.is_file() and not path.is_symlink():
            path.unlink()
        return None


def build(args, folder: Path):
    """Build the module for the types of `args` (`linear.run_linear`'s arguments) into
    `folder` and return its `run_linear`; None where it cannot be built here (the reason
    on stderr and in `FAILED`). Ctrl-C takes effect when the build ends."""
    from fem_impact.solvers.kernel.interrupts import deferred_interrupt
    folder = Path(folder)
    with deferred_interrupt():
        try:
            folder.mkdir(parents=True, exist_ok=True)
            _compile_into(args, folder)
            reason = None
        except Exception as error:  # noqa: BLE001 - any failure of the build hands the core to numba's dispatcher
            reason = _one_line(error)
    if reason is not None:
        _note_failure(folder, reason)
        return None
    return load(folder)


def _compile_into(args, folder: Path) -> None:
    """numba.pycc's build of the module, in a folder of its own, then renamed into place
    (never over anything but a regular file: a half-built module is never loaded)."""
    import numba
    from numba.core import typing
    from numba.core.errors import NumbaPendingDeprecationWarning

    from fem_impact.solvers.kernel import jit
    from fem_impact.solvers.kernel.linear import run_linear
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPendingDeprecationWarning)   # pycc's notice
        from numba.pycc import CC
    target = module_path(folder)
    if os.path.lexists(target) and (target.is_symlink() or not target.is_file()):
        raise FileExistsError(f"{target} is not a regular file")
    jit.defer_blas_probe()
    jit._register_jitable()
    work = Path(tempfile.mkdtemp(prefix=".build-", dir=folder))
    try:
        cc = CC(MODULE)
        cc.output_dir, cc.verbose, cc.target_cpu = str(work), False, "host"
        if os.name == "posix":      # numba's C runtime beside the kernel: no debug info, -O2
            cc._extra_cflags = {os.name: ["-g0", "-O2"]}     # (0.6 of its 2 s of gcc)
        cc.export("run_linear", typing.signature(None, *(numba.typeof(a) for a in args)))(run_linear)
        with jit.optimised_once(MODULE), _temporary_files_in(work):
            cc.compile()
        built = next(work.glob(MODULE + "*"))
        os.replace(built, target)
    finally:
        shutil.rmtree(work, ignore_errors=True)


@contextlib.contextmanager
def _temporary_files_in(folder: Path):
    """numba.pycc's own build folder inside `folder`, so that a failed build leaves nothing
    behind in the system's temporary folder."""
    previous, tempfile.tempdir = tempfile.tempdir, str(folder)
    try:
        yield
    finally:
        tempfile.tempdir = previous


def _one_line(error) -> str:
    """An error as its type and its first sentence (numba.pycc's "... without the compiler
    ... present", before its conda hint; distutils' "command 'gcc' failed ...")."""
    lines = str(error).strip().splitlines()
    return f"{type(error).__name__}: {lines[0].split('. ')[0] if lines else ''}"


def _note_failure(folder: Path, reason: str) -> None:
    print(f"fem-impact: the compiled core could not be built as an extension module here "
          f"({reason}); numba's cached dispatcher runs it instead (a fresh process then loads "
          f"numba, about 0.5 s of CPU). `fem-impact compile` tries again.", file=sys.stderr, flush=True)
    try:
        (folder / FAILED).write_text(reason + "\n", encoding="utf-8")
    except OSError:
        pass
