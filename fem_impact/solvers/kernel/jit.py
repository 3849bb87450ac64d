"""Compiled or interpreted: the same kernel source, run by numba or by Python.

The kernel's functions are plain Python on arrays and numbers. numba compiles two entries
from them (`register_jitable`: callable from compiled code, unchanged from Python), each
cached on disk so that later processes load it instead of compiling (docs/kernel.md §6):

* "linear": `linear.run_linear`, the whole run of a linear scene (the compiled core):
  numba-shaped scalar loops, so it compiles in seconds;
* "nonlinear": `driver.run_kernel`, the time loop of scenes with turning bodies: plain
  arrays in and work arrays allocated once per run like the core, but it calls the scene's
  equations (`fem_impact.model.motion`, numpy-shaped: SciPy's right-hand side runs them
  interpreted) through five levels of the loop: its cold compile takes most of a minute
  of CPU (`COMPILE_SECONDS`; docs/kernel.md §6 says where it goes). While an entry
  compiles, LLVM optimises its code once, in the entry (`optimised_once`). Right after
  it, the results' loops over a run's states (`STATE_LOOPS`: energy totals and momenta
  on the Layout) compile too, and the cache holds the three together.

Each compiled function a run calls from Python (the two entries, `PIECES`, `STATE_LOOPS`)
is built ahead of time into extension modules (`aot`, one per set of argument types),
which load in a hundredth of a second without importing numba; numba's cached dispatcher
runs it where that build fails, or with FEM_IMPACT_AOT=0.

`use_compiled` decides per run: `solver.jit = true | false` forces either (true needs
numba); "auto" (default) runs a linear scene compiled wherever numba is installed,
compiling it on first use with one line on stderr, and a nonlinear one compiled only when
the process asked for it (`enable()`: sweeps, reports and benchmarks, which run many
simulations) or that entry is already in the cache (loading it costs a fresh process no
more than its first interpreted run): a nonlinear run takes a few hundred steps at any
mode count (a clamped frame's too, `relinearised`), so a single run never starts a
compile of a minute by surprise (`fem-impact compile --nonlinear` compiles both).

The cache lives under the user's cache directory, in a folder named by a hash of the
kernel's sources, so editing any of them never loads stale machine code. Its index sits
directly in that folder, not (as numba's own locator puts it) in a subfolder named after
the checkout's path: a second clone, a CI checkout or a copy of the same sources loads the
same compiled code, and `cache_is_warm` tells the truth about what a run will load.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import os
from pathlib import Path

from fem_impact.solvers.kernel import notices
from fem_impact.solvers.kernel.compiling import (  # noqa: F401 - how numba compiles, re-exported for callers of jit
    ENTRY_LLVM, LLVM_INLINE_THRESHOLD, _matmul_loop, defer_blas_probe, optimised_once)

MODULES = ("fem_impact.model.equations", "fem_impact.contact.hertz", "fem_impact.model.motion",
           "fem_impact.contact.viscous", "fem_impact.contact.thornton", "fem_impact.contact.dispatch",
           "fem_impact.solvers.kernel.oscillators", "fem_impact.solvers.kernel.form", "fem_impact.solvers.kernel.basis",
           "fem_impact.solvers.kernel.control", "fem_impact.solvers.kernel.collocation", "fem_impact.solvers.kernel.flight",
           "fem_impact.solvers.kernel.record", "fem_impact.solvers.kernel.events", "fem_impact.solvers.kernel.linear",
           "fem_impact.solvers.kernel.driver", "fem_impact.solvers.kernel.arrowhead")
ENTRIES = {"linear": ("fem_impact.solvers.kernel.linear", "run_linear"),
           "nonlinear": ("fem_impact.solvers.kernel.driver", "run_kernel")}
# compiled pieces called from Python, cached alike: the per-length basis (for the nonlinear
# loop run interpreted) and a clamped frame's split modes (`arrowhead`; `fem-impact compile
# --nonlinear` compiles it); beside the compiled nonlinear loop, its results' loops over
# the states (fem_impact.results.diagnostics), which a warm "nonlinear" cache holds too
CLAMPED_MODES = ("fem_impact.solvers.kernel.arrowhead", "clamped_modes")
PIECES = (("fem_impact.solvers.kernel.basis", "fill_slot"), CLAMPED_MODES)
STATE_LOOPS = (("fem_impact.model.motion", "energy_rows"), ("fem_impact.model.motion", "momentum_rows"))
# what a cold compile costs (s of CPU, each entry alone in a fresh process with an empty
# cache: benchmarks/kernel_speed.py's process costs; measured on this shared 2-core machine:
# the linear core 16 s, the nonlinear loop 47-52 s, 97 s before its rework, docs/kernel.md
# §6; rounded up to the minute that sweeps and the convergence study print)
COMPILE_SECONDS = {"linear": 20, "nonlinear": 60}
# and a piece (`PIECES`, `STATE_LOOPS`) built ahead alone: basis.fill_slot and
# arrowhead.clamped_modes took 3.4 and 3.0 s of CPU plus gcc's (2026-12-25, fresh cache)
PIECE_SECONDS = 5
_COMPILED = {}
_ENABLED = []
_WARM = set()


@functools.lru_cache(maxsize=1)
def numba_available() -> bool:
    """Whether numba is installed; asked once a process (a linear run's core, built ahead,
    does not import numba, so the question would search sys.path at every run)."""
    try:
        import importlib.util
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):
        return False


def enable() -> bool:
    """Run nonlinear scenes compiled too from now on in this process (one about to run many
    simulations); False if numba is not installed."""
    if not numba_available():
        return False
    _ENABLED.append(True)
    return True


def use_compiled(setting, linear: bool) -> bool:
    """Whether a run is compiled: `setting` is True, False or "auto"; FEM_IMPACT_JIT=0 in
    the environment runs everything interpreted, and so does "auto" where the entry is not
    in the cache and the cache folder cannot be written (`cache_unwritable`; True is then
    refused, naming solver.jit)."""
    if setting is False or not numba_available() or os.environ.get("FEM_IMPACT_JIT") == "0":
        return False
    if not (setting is True or linear or _ENABLED):
        return cache_is_warm("nonlinear")
    why = _cannot_compile("linear" if linear else "nonlinear", os.environ.get("XDG_CACHE_HOME"))
    if why and setting is True:
        from fem_impact.errors import SceneError
        raise SceneError("solver.jit", f"= true compiles the kernel into its cache folder, {why}; set "
                         "XDG_CACHE_HOME to a writable folder, or solver.jit = \"auto\" (which runs "
                         "the kernel interpreted here)")
    if why:
        notices.note_interpreted(why)
    return not why


@functools.lru_cache(maxsize=None)
def _cannot_compile(kind, cache_home):
    """Why entry `kind` cannot be compiled ("" if it can): it is not in the cache and the
    cache folder cannot be written. Asked once a process (per cache home: tests change
    it), as a linear run asks at every call."""
    return "" if cache_is_warm(kind) else _unwritable(cache_home)


@functools.lru_cache(maxsize=None)
def _unwritable(cache_home):
    """`cache_unwritable()`, once a process per cache home."""
    return cache_unwritable()


def cache_unwritable() -> str:
    """Why `cache_dir()` cannot be made or written ("" if it can be)."""
    from fem_impact.solvers.kernel.cache_versions import unwritable
    return unwritable(cache_dir())


@functools.lru_cache(maxsize=1)
def source_stamp() -> str:
    """A hash of the kernel's sources and numpy's version, read once per process."""
    digest = hashlib.sha256()
    # and how the modules built ahead are stored (`aot`: a change there starts a new folder)
    for name in MODULES + ("fem_impact.solvers.kernel.refcounts", "fem_impact.solvers.kernel.aot",
                           "fem_impact.solvers.kernel.compiling"):
        digest.update(Path(importlib.import_module(name).__file__).read_bytes())
    import numpy
    digest.update(numpy.__version__.encode())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "fem-impact" / "numba" / source_stamp()


def compiled_entry(kind: str = "linear"):
    """The compiled entry `kind` ("linear" or "nonlinear"), compiled or loaded from the disk
    cache on its first call in the process; a cold cache is announced on stderr."""
    if kind in _COMPILED:
        return _COMPILED[kind]
    module, name = ENTRIES[kind]
    entry = getattr(importlib.import_module(module), name)
    if ahead_of_time(entry):
        _COMPILED[kind] = _BuiltAhead(entry, kind)
        return _COMPILED[kind]
    func = _dispatched(kind)
    _COMPILED[kind] = _Announced(func, kind) if not cache_is_warm(kind) else func
    return _COMPILED[kind]


def ahead_of_time(func=None) -> bool:
    """Whether `func` (default: the linear core) runs as extension modules built ahead of
    time (`aot`): unless FEM_IMPACT_AOT=0 is set or building its module failed here;
    numba's cached dispatcher otherwise."""
    from fem_impact.solvers.kernel import aot
    if func is None:
        from fem_impact.solvers.kernel.linear import run_linear as func
    return os.environ.get("FEM_IMPACT_AOT") != "0" and not aot.failed(cache_dir(), func)


def _dispatched(kind):
    """The entry `kind` as numba's cached dispatcher."""
    defer_blas_probe()
    _register_jitable()
    _install_locator()
    module, name = ENTRIES[kind]
    return _dispatcher(getattr(importlib.import_module(module), name))


class _BuiltAhead:
    """`func` (an entry of kind `kind`, or a piece: None) as the modules built ahead of time
    (`aot`), one for each set of argument types its calls bring (`aot.argument_types`:
    pycc's wrapper reads arguments as its signature's types without checking them); a
    set's first call loads its module, or builds it (an entry's build announced), or where
    that fails runs numba's dispatcher."""

    def __init__(self, func, kind=None):
        self.func, self.kind, self.functions = func, kind, {}

    def __call__(self, *args):
        from fem_impact.solvers.kernel import aot
        types = aot.argument_types(args)
        compiled = self.functions.get(types)
        if compiled is not None:
            return call(compiled, *args)
        compiled, built = self._load_or_build(types, args)
        self.functions[types] = compiled
        out = call(compiled, *args)
        if built and self.kind == "nonlinear":
            _compile_state_loops(args)      # as numba's dispatcher of the loop does (`_Announced`)
        return out

    def _load_or_build(self, types, args):
        """(the function for `types`: loaded, built now, or numba's dispatcher; whether it
        was built now)."""
        from fem_impact.solvers.kernel import aot
        folder = cache_dir()
        compiled = aot.load(folder, self.func, types)
        if compiled is not None:
            return compiled, False
        if not aot.failed(folder, self.func):
            notices.announce(self.kind) if self.kind else notices.announce_piece(self.func)
            compiled = aot.build(self.func, args, folder, types)
            if compiled is not None:
                return compiled, True
        return self._dispatcher(), False

    def _dispatcher(self):
        if self.kind is None:
            return _piece_dispatcher(self.func)
        dispatcher = _dispatched(self.kind)
        return dispatcher if cache_is_warm(self.kind) else _Announced(dispatcher, self.kind)


class _Announced:
    """A compiled entry whose first call compiles: says so on stderr (what, why, how long)."""

    def __init__(self, func, kind):
        self.func, self.kind, self.done = func, kind, False

    def __call__(self, *args):
        if self.done:
            return self.func(*args)
        notices.announce(self.kind)
        with optimised_once(ENTRIES[self.kind][1]):
            out = call(self.func, *args)
        if self.kind == "nonlinear":
            _compile_state_loops(args)
        self.done = True
        _COMPILED[self.kind] = self.func
        return out


def _compile_state_loops(args):
    """Compile `STATE_LOOPS` right after the nonlinear loop, on a zero state of the scene
    whose Layout is among `args`: they call the equations the loop has just compiled, so
    here they cost about 5 s of CPU (in a process of their own, some 16 s)."""
    from fem_impact.model import motion
    from fem_impact.model.layout import Layout
    layout = next(a for a in args if isinstance(a, Layout))
    motion.state_loops_probe(layout, *(compiled_loop(getattr(importlib.import_module(m), f))
                                       for m, f in STATE_LOOPS))


def compiled_loop(func):
    """`compiled_function(func)` called through `call` (numba's performance hints silenced)."""
    entry = compiled_function(func)
    return lambda *args: call(entry, *args)


def _register_jitable():
    """Make every kernel function (`MODULES`) callable from compiled code."""
    from fem_impact.solvers.kernel.compiling import register_jitable
    register_jitable(MODULES)


def compiled_function(func):
    """`func` (a kernel function called from Python) compiled by numba and cached like the
    entries, or `func` itself where numba is not installed or FEM_IMPACT_JIT=0."""
    if not numba_available() or os.environ.get("FEM_IMPACT_JIT") == "0":
        return func
    key = (func.__module__, func.__name__)
    if key not in _COMPILED:
        why = "" if piece_is_warm(*key) else _unwritable(os.environ.get("XDG_CACHE_HOME"))
        built_ahead = (key in PIECES or key in STATE_LOOPS) and ahead_of_time(func)
        if why:                             # interpreted: no cache to compile it into
            notices.note_interpreted(why)
            _COMPILED[key] = func
        else:
            _COMPILED[key] = _BuiltAhead(func) if built_ahead else _piece_dispatcher(func)
    return _COMPILED[key]


def _piece_dispatcher(func):
    """numba's cached dispatcher of a kernel function called from Python."""
    defer_blas_probe()
    _register_jitable()
    _install_locator()
    return _dispatcher(func)


def _dispatcher(func):
    """numba's cached dispatcher of `func`: a damaged cache is rebuilt (`cache_heal`), and
    Ctrl-C during a compile or cache load takes effect when it ends (`interrupts`)."""
    import numba
    from fem_impact.solvers.kernel.cache_heal import heal_on_load
    from fem_impact.solvers.kernel.interrupts import whole_compiles
    return whole_compiles(heal_on_load(numba.njit(cache=True)(func)))


def _install_locator():
    """Put numba's cache of the kernel's entries in `cache_dir()`, keyed by `source_stamp()`."""
    from numba.core import caching
    from numba.core.caching import _CacheLocator
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl   # older numba: _CacheImpl

    class KernelLocator(_CacheLocator):
        def __init__(self, py_file):
            self._py_file = py_file

        def get_cache_path(self):
            return str(cache_dir())

        def get_source_stamp(self):
            return source_stamp()

        def get_disambiguator(self):
            return "kernel"

        @classmethod
        def from_function(cls, py_func, py_file):
            key = (py_func.__module__, py_func.__name__)
            if key in ENTRIES.values() or key in PIECES or key in STATE_LOOPS:
                return cls(py_file)
            return None

    if not any(c.__name__ == "KernelLocator" for c in impl._locator_classes):
        impl._locator_classes.insert(0, KernelLocator)


def call(entry, *args):
    """Call a compiled entry; its first call compiles (or loads from the disk cache), when
    numba's performance hints (non-contiguous slices) must not become errors. Once it has
    a signature, a call compiles nothing (the arguments are built C-ordered, of fixed
    types: `linear_arguments`, `driver.nonlinear_arguments`), so it goes straight in: a
    clamped frame calls it once a split (every one or two steps)."""
    if getattr(entry, "overloads", None) or not (isinstance(entry, _Announced) or hasattr(entry, "py_func")):
        return entry(*args)     # compiled, or built ahead (an `_Announced` entry compiles first)
    import warnings
    from numba.core.errors import NumbaPerformanceWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPerformanceWarning)
        return entry(*args)


def index_name(kind: str) -> str:
    """The glob of numba's index file of an entry in `cache_dir()`."""
    return _index_glob(*ENTRIES[kind])


def _index_glob(module, name):
    return f"{module.rsplit('.', 1)[1]}.{name}-kernel.*.nbi"


def piece_is_warm(module: str, name: str) -> bool:
    """True when this version's compiled piece `name` of `module` (`PIECES`) is in the disk
    cache (built ahead, or numba's); a piece compiles on its first call otherwise (a few
    seconds)."""
    from fem_impact.solvers.kernel import aot
    folder = cache_dir()
    func = getattr(importlib.import_module(module), name)
    if ahead_of_time(func):
        return aot.any_built(folder, func)
    return folder.is_dir() and any(folder.glob(_index_glob(module, name)))


def cache_is_warm(kind: str = "linear") -> bool:
    """True when this version's compiled entry `kind` is in the disk cache ("nonlinear":
    with its results' loops over the states, `STATE_LOOPS`). Once true for a folder, it
    stays so for the process (the folder is named by the sources compiled into it)."""
    folder = cache_dir()
    if (kind, folder) in _WARM:
        return True
    entry = getattr(importlib.import_module(ENTRIES[kind][0]), ENTRIES[kind][1])
    if ahead_of_time(entry):
        from fem_impact.solvers.kernel import aot
        needed = [entry] + ([getattr(importlib.import_module(m), f) for m, f in STATE_LOOPS]
                            if kind == "nonlinear" else [])
        if all(aot.any_built(folder, func) for func in needed):
            _WARM.add((kind, folder))
            return True
        return False
    globs = [index_name(kind)] + ([_index_glob(*key) for key in STATE_LOOPS] if kind == "nonlinear" else [])
    warm = folder.is_dir() and all(any(folder.glob(g)) for g in globs)
    if warm:
        _WARM.add((kind, folder))
    return warm
