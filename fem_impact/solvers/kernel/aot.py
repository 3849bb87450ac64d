"""The compiled core built ahead of time: extension modules that load without numba.

A core loaded from numba's own cache costs every fresh process numba's start-up: its
import, its CPU target's registries and the cache's LLVM bitcode, 0.38–0.57 s of CPU of a
warm load, nine tenths of it numba's and the same for one entry or several (docs/kernel.md
§6). So the linear core (`linear.run_linear`, the same source) is compiled once by
`numba.pycc` into an extension module in the kernel's cache folder (`jit.cache_dir()`),
through the same LLVM pipeline as the cached entry (`compiling.optimised_once`: its reference
counts plain, `refcounts`), for this host's CPU; later processes import that module like
any other, and numba is not imported by a linear run at all. So are, a module each, the
nonlinear loop (`driver.run_kernel`, with `compiling.optimised_once` too) and the results'
loops over its states (`jit.STATE_LOOPS`), and the pieces the loop calls from Python when
it runs interpreted (`jit.PIECES`: the per-length basis, a clamped frame's split modes),
so that no run, compiled or interpreted, imports numba once they are built.

The module's name says which CPU it was built for (`host_cpu`), so a cache folder shared
by machines of different CPUs (a home directory on a cluster) never runs code built for
another's instructions, and for which argument types (`argument_types`): pycc's wrapper
does not check them (an int64 array is read as float64, a 2-D one as 1-D, a float
truncated to an int), so a call whose types differ gets a module of its own, as numba's
dispatcher compiles a signature of its own. Building needs a C compiler and setuptools
(numba.pycc compiles its runtime's C sources beside the kernel). Where it fails (no compiler, a numba without
`pycc`), `build` says why in one line on stderr and leaves a note (`NAME.failed`) so that
the process and later ones use numba's cached dispatcher instead, as before;
`fem-impact compile` tries again. A module whose bytes are not those its build wrote (its
SHA-256 is written beside it: `intact`), or that cannot be imported (built by another
Python), is removed and rebuilt.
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

import numpy as np

PREFIX = "fem_impact_"             # a module is named PREFIX + the function it exports


def module_name(func) -> str:
    return PREFIX + func.__name__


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


def argument_types(args) -> tuple:
    """What numba's typing reads of each argument: an array's dtype, dimensions, layout
    (C, else F, else neither, as `numba.typeof` reads it), whether it is writeable and
    aligned; a scalar's type; a tuple's fields."""
    return tuple(_argument_type(a) for a in args)


def _argument_type(a):
    if isinstance(a, np.ndarray):
        flags = a.flags
        layout = "C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"
        return (a.dtype.str, a.ndim, layout, flags.writeable, flags.aligned)
    if isinstance(a, tuple):
        return _tuple_type(a)
    if isinstance(a, np.generic):
        return a.dtype.str
    return _PYTHON_SCALARS.get(type(a), type(a).__name__)


def _tuple_type(a):
    """A tuple's type, read once per tuple object: the kernel's tuples (the Layout, 42
    fields, passed at every split of a clamped frame) are never changed, and reading its
    fields took 24 µs of a call."""
    seen = _TUPLES.get(id(a))
    if seen is not None and seen[0] is a:
        return seen[1]
    if len(_TUPLES) >= TUPLES_KEPT:
        _TUPLES.clear()
    kind = (type(a).__name__,) + tuple(_argument_type(v) for v in a)
    _TUPLES[id(a)] = (a, kind)       # the tuple held, so its id is not another's
    return kind


_TUPLES = {}
TUPLES_KEPT = 4     # the tuples held (a Layout holds its arrays: 8 MB of gyroscopic terms at 1000 modes)
# numba reads a Python scalar as these (so 0.5 and np.float64(0.5) are one type)
_PYTHON_SCALARS = {bool: "|b1", int: "<i8", float: "<f8", complex: "<c16"}


def module_path(folder: Path, func, types: tuple) -> Path:
    """Where the module of `func` built for this host and these argument types lives in
    `folder`."""
    key = hashlib.sha256(repr(types).encode()).hexdigest()[:10]
    return Path(folder) / f"{module_name(func)}-{host_cpu()}-{key}{importlib.machinery.EXTENSION_SUFFIXES[0]}"


def any_built(folder: Path, func) -> bool:
    """True when a module of `func` for this host is in `folder` (for any argument types)."""
    folder = Path(folder)
    pattern = f"{module_name(func)}-{host_cpu()}-*{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    return folder.is_dir() and any(folder.glob(pattern))


def failed(folder: Path, func) -> bool:
    """True when building `func`'s module failed here for this version (numba's dispatcher
    runs it instead)."""
    return (Path(folder) / (module_name(func) + ".failed")).is_file()


def forget_failure(folder: Path) -> None:
    """Let the next runs try to build the modules again."""
    folder = Path(folder)
    for note in folder.glob(PREFIX + "*.failed") if folder.is_dir() else ():
        if note.is_file():
            note.unlink()


def digest_path(module: Path) -> Path:
    """The file beside a module holding the SHA-256 of its bytes, written by its build."""
    return module.with_name(module.name + ".sha256")


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def intact(module: Path) -> bool:
    """True when the module's bytes are those its build wrote (its `digest_path`): a
    truncated or overwritten shared object is not imported, since the dynamic loader
    maps it and the process dies of SIGBUS or SIGSEGV on the first missing page, with no
    error to catch (0.5 ms of hashing a warm load, for the linear core's 0.7 MB)."""
    sidecar = digest_path(module)
    try:
        return sidecar.is_file() and not sidecar.is_symlink() and \
            sidecar.read_text(encoding="ascii").strip() == _digest(module)
    except (OSError, UnicodeDecodeError):
        return False


def load(folder: Path, func, types: tuple):
    """`func` from its module for `types` in `folder`, or None where it is not there; a
    module that is not `intact` or cannot be imported is removed (the next build replaces
    it)."""
    path = module_path(folder, func, types)
    if not path.is_file():
        return None
    if not intact(path):
        _remove_damaged(path, "its bytes are not those its build wrote")
        return None
    try:
        spec = importlib.util.spec_from_file_location(module_name(func), path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return getattr(module, func.__name__)
    except (ImportError, OSError, AttributeError) as error:
        _remove_damaged(path, str(error))
        return None


def _remove_damaged(path: Path, why: str) -> None:
    print(f"fem-impact: the compiled module {path} could not be loaded ({why}); it is "
          "removed and built again", file=sys.stderr, flush=True)
    for file in (path, digest_path(path)):
        if file.is_file() and not file.is_symlink():
            file.unlink()


def build(func, args, folder: Path, types: tuple):
    """Build `func`'s module for the types of `args` (`types`: their `argument_types`) into
    `folder` and return the function it exports; None where it cannot be built here (the
    reason on stderr and in NAME.failed). Ctrl-C takes effect when the build ends."""
    from fem_impact.solvers.kernel.interrupts import deferred_interrupt
    folder = Path(folder)
    with deferred_interrupt():
        try:
            folder.mkdir(parents=True, exist_ok=True)
            _compile_into(func, args, module_path(folder, func, types))
            reason = None
        except Exception as error:  # noqa: BLE001 - any failure of the build hands the core to numba's dispatcher
            reason = _one_line(error)
    if reason is not None:
        _note_failure(folder, func, reason)
        return None
    return load(folder, func, types)


def _compile_into(func, args, target: Path) -> None:
    """numba.pycc's build of the module into `target`, in a folder of its own beside it,
    then renamed into place (never over anything but a regular file: a half-built module
    is never loaded), its digest beside it first (`intact`)."""
    import numba
    from numba.core import typing
    from numba.core.errors import NumbaPendingDeprecationWarning

    from fem_impact.solvers.kernel import compiling, jit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPendingDeprecationWarning)   # pycc's notice
        from numba.pycc import CC
    for path in (target, digest_path(target)):
        if os.path.lexists(path) and (path.is_symlink() or not path.is_file()):
            raise FileExistsError(f"{path} is not a regular file")
    compiling.defer_blas_probe()
    jit._register_jitable()
    work = Path(tempfile.mkdtemp(prefix=".build-", dir=target.parent))
    try:
        name = module_name(func)
        cc = CC(name)
        cc.output_dir, cc.verbose, cc.target_cpu = str(work), False, "host"
        if os.name == "posix":      # numba's C runtime beside the kernel: no debug info, -O2
            cc._extra_cflags = {os.name: ["-g0", "-O2"]}     # (0.6 of its 2 s of gcc)
        cc.export(func.__name__, typing.signature(None, *(numba.typeof(a) for a in args)))(func)
        # an entry's LLVM pipeline as its cached dispatcher's (`compiling.ENTRY_LLVM`); a piece's, numba's own
        pipeline = compiling.optimised_once(name) if name in compiling.ENTRY_LLVM else contextlib.nullcontext()
        with pipeline, _temporary_files_in(work):
            cc.compile()
        built = next(work.glob(name + "*"))
        sidecar = work / "digest"
        sidecar.write_text(_digest(built) + "\n", encoding="ascii")
        os.replace(sidecar, digest_path(target))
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


def _note_failure(folder: Path, func, reason: str) -> None:
    print(f"fem-impact: the kernel's {func.__name__} could not be built as an extension module "
          f"here ({reason}); numba's cached dispatcher runs it instead (a fresh process then "
          f"loads numba, about 0.5 s of CPU). `fem-impact compile` tries again.", file=sys.stderr, flush=True)
    try:
        (folder / (module_name(func) + ".failed")).write_text(reason + "\n", encoding="utf-8")
    except OSError:
        pass
