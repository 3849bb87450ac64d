"""Compiled or interpreted: the same kernel source, run by numba or by Python.

The kernel's functions are plain Python on arrays and numbers. numba compiles two entries
from them (`register_jitable`: callable from compiled code, unchanged from Python), each
cached on disk so that later processes load it instead of compiling (docs/kernel.md §6):

* "linear": `linear.run_linear`, the whole run of a linear scene (the compiled core);
* "nonlinear": `driver.run_kernel`, the time loop of scenes with turning bodies.

Both are numba-shaped (plain arrays in, work arrays allocated once per run, scalar loops),
so each compiles in seconds and loads in a fraction of one (`COMPILE_SECONDS`).

`use_compiled` decides per run: `solver.jit = true | false` forces either (true needs
numba); "auto" (default) runs every scene compiled wherever numba is installed, compiling
an entry on its first use with one line on stderr (`python -m fem_impact.kernel.jit`
compiles both ahead). FEM_IMPACT_JIT=0 in the environment runs everything interpreted.

The cache lives under the user's cache directory, in a folder named by a hash of the
kernel's sources, so editing any of them never loads stale machine code. Its index sits
directly in that folder, not (as numba's own locator puts it) in a subfolder named after
the checkout's path: a second clone, a CI checkout or a copy of the same sources loads the
same compiled code, and `cache_is_warm` tells the truth about what a run will load.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import os
import sys
import time
from pathlib import Path

MODULES = ("fem_impact.equations", "fem_impact.contact", "fem_impact.motion",
           "fem_impact.laws.viscous", "fem_impact.laws.thornton", "fem_impact.laws.dispatch",
           "fem_impact.kernel.oscillators", "fem_impact.kernel.form", "fem_impact.kernel.basis",
           "fem_impact.kernel.control", "fem_impact.kernel.collocation", "fem_impact.kernel.flight",
           "fem_impact.kernel.record", "fem_impact.kernel.events", "fem_impact.kernel.linear",
           "fem_impact.kernel.driver")
ENTRIES = {"linear": ("fem_impact.kernel.linear", "run_linear"),
           "nonlinear": ("fem_impact.kernel.driver", "run_kernel")}
# what a cold compile costs (s of CPU on a quiet 2-core machine, each entry alone in a fresh
# process with an empty cache: `python benchmarks/kernel_speed.py --compile`)
COMPILE_SECONDS = {"linear": 20, "nonlinear": 30}
_COMPILED = {}
_ENABLED = []


def numba_available() -> bool:
    try:
        import importlib.util
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):
        return False


def enable() -> bool:
    """Kept for callers about to run many simulations: "auto" already runs every scene
    compiled where numba is installed. False if numba is not installed."""
    if not numba_available():
        return False
    _ENABLED.append(True)
    return True


def use_compiled(setting) -> bool:
    """Whether a run is compiled: `setting` is True, False or "auto" (compiled wherever
    numba is installed); FEM_IMPACT_JIT=0 in the environment runs everything interpreted."""
    return setting is not False and numba_available() and os.environ.get("FEM_IMPACT_JIT") != "0"


def source_stamp() -> str:
    digest = hashlib.sha256()
    for name in MODULES:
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
    import numba
    from fem_impact.kernel.cache_heal import heal_on_load
    _register_jitable()
    _install_locator()
    module, name = ENTRIES[kind]
    func = heal_on_load(numba.njit(cache=True)(getattr(importlib.import_module(module), name)))
    _COMPILED[kind] = _Announced(func, kind) if not cache_is_warm(kind) else func
    return _COMPILED[kind]


class _Announced:
    """A compiled entry whose first call compiles: says so on stderr (what, why, how long)."""

    def __init__(self, func, kind):
        self.func, self.kind, self.done = func, kind, False

    def __call__(self, *args):
        if self.done:
            return self.func(*args)
        print(f"fem-impact: compiling the modal kernel's {self.kind} core with numba, once for this "
              f"version (about {COMPILE_SECONDS[self.kind]} s of CPU; later runs load it from "
              f"{cache_dir()})", file=sys.stderr, flush=True)
        out = self.func(*args)
        self.done = True
        _COMPILED[self.kind] = self.func
        return out


def _register_jitable():
    """Make every kernel function callable from compiled code."""
    from numba.extending import register_jitable
    for name in MODULES:
        module = importlib.import_module(name)
        for obj in vars(module).values():
            if inspect.isfunction(obj) and obj.__module__ == name and not getattr(obj, "_jit_registered", False):
                register_jitable(obj)
                obj._jit_registered = True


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
            if key in ENTRIES.values():
                return cls(py_file)
            return None

    if not any(c.__name__ == "KernelLocator" for c in impl._locator_classes):
        impl._locator_classes.insert(0, KernelLocator)


def call(entry, *args):
    """Call a compiled entry; its first call compiles (or loads from the disk cache), when
    numba's performance hints (non-contiguous slices) must not become errors."""
    import warnings
    from numba.core.errors import NumbaPerformanceWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPerformanceWarning)
        return entry(*args)


def index_name(kind: str) -> str:
    """The glob of numba's index file of an entry in `cache_dir()`."""
    module, name = ENTRIES[kind]
    return f"{module.rsplit('.', 1)[1]}.{name}-kernel.*.nbi"


def cache_is_warm(kind: str = "linear") -> bool:
    """True when this version's compiled entry `kind` is in the disk cache."""
    folder = cache_dir()
    return folder.is_dir() and any(folder.glob(index_name(kind)))


def warm_up(nonlinear: bool = False):
    """Compile the linear core (and with `nonlinear`, the nonlinear time loop) or load them
    from the disk cache, with a small run each."""
    for kind in ("linear", "nonlinear") if nonlinear else ("linear",):
        _small_run(kind)


def _small_run(kind):
    from fem_impact.scene_io import load_scene
    from fem_impact.simulation import simulate
    scene, count = ("axial-free", "rod") if kind == "linear" else ("transverse-free", "beam")
    simulate(load_scene(scene, [f"bodies.{count}.modes.count=2", "solver.jit=true"]))


def main(argv=None):
    """`python -m fem_impact.kernel.jit [--linear]`: compile the kernel's entries now (with
    `--linear` only the linear core) and say how long each took."""
    argv = sys.argv[1:] if argv is None else argv
    for kind in ["linear"] if "--linear" in argv else ["linear", "nonlinear"]:
        cold = not cache_is_warm(kind)
        start = time.process_time()
        _small_run(kind)
        print(f"modal kernel, {kind} core: {'compiled' if cold else 'loaded from the cache'} in "
              f"{time.process_time() - start:.1f} s CPU ({cache_dir()})")


if __name__ == "__main__":
    main()
