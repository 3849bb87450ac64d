"""Compiled or interpreted: the same kernel source, run by numba or by numpy.

The kernel's functions are plain numpy code. `compiled_entry()` registers each of them with
numba (`register_jitable`: callable from compiled code, unchanged from Python) and compiles
the time loop, caching machine code on disk so that later processes load it instead of
compiling (cold: once per installed version; warm: milliseconds). Importing numba costs
~0.3 s, more than a typical 30-mode run interpreted, so `use_compiled` decides per run
(docs/kernel.md §6):

* `solver.jit = true | false` forces either;
* `"auto"` (default) compiles when numba is installed and the process asked for it with
  `enable()` (sweeps, reports and benchmarks, which run many simulations), or when the run is
  large (many modes) and the compiled kernel is already in the disk cache: a single run
  never starts a surprise compile of a few minutes (`python -m fem_impact.kernel.jit`
  compiles it ahead).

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
from pathlib import Path

MODULES = ("fem_impact.equations", "fem_impact.contact", "fem_impact.motion",
           "fem_impact.laws.viscous", "fem_impact.laws.thornton", "fem_impact.laws.dispatch",
           "fem_impact.kernel.oscillators", "fem_impact.kernel.form", "fem_impact.kernel.basis",
           "fem_impact.kernel.collocation", "fem_impact.kernel.flight", "fem_impact.kernel.record",
           "fem_impact.kernel.events", "fem_impact.kernel.driver")
LARGE_RUN_MODES = 150          # "auto" compiles from this many modes on
ENTRY_NAME = "run_kernel"      # the compiled entry, fem_impact.kernel.driver.run_kernel
_ENTRY = {}
_ENABLED = []


def numba_available() -> bool:
    try:
        import importlib.util
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):
        return False


def enable() -> bool:
    """Import numba now (a process about to run many simulations); False if not installed."""
    if not numba_available():
        return False
    _ENABLED.append(True)
    return True


def use_compiled(setting, modes: int) -> bool:
    """Whether a run compiles: `setting` is True, False or "auto"."""
    if setting is True or setting is False:
        return setting and numba_available()
    if _ENABLED:
        return True
    return modes >= LARGE_RUN_MODES and numba_available() and cache_is_warm()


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


def compiled_entry():
    """The compiled `driver.run_kernel` (compiled or loaded from the disk cache once per
    process)."""
    if "run" in _ENTRY:
        return _ENTRY["run"]
    import numba
    from numba.extending import register_jitable
    for name in MODULES:
        module = importlib.import_module(name)
        for obj in vars(module).values():
            if inspect.isfunction(obj) and obj.__module__ == name and not getattr(obj, "_jit_registered", False):
                register_jitable(obj)
                obj._jit_registered = True
    from fem_impact.kernel import driver
    from fem_impact.kernel.cache_heal import heal_on_load
    _install_locator()
    _ENTRY["run"] = heal_on_load(numba.njit(cache=True)(driver.run_kernel))   # a damaged cache: rebuilt
    return _ENTRY["run"]


def _install_locator():
    """Put numba's cache of the kernel entry in `cache_dir()`, keyed by `source_stamp()`."""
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
            if py_func.__module__ == "fem_impact.kernel.driver" and py_func.__name__ == ENTRY_NAME:
                return cls(py_file)
            return None

    if not any(c.__name__ == "KernelLocator" for c in impl._locator_classes):
        impl._locator_classes.insert(0, KernelLocator)


def call(entry, *args):
    """Call the compiled kernel; its first call compiles (or loads from the disk cache),
    when numba's performance hints (non-contiguous slices) must not become errors."""
    import warnings
    from numba.core.errors import NumbaPerformanceWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPerformanceWarning)
        return entry(*args)


def cache_is_warm() -> bool:
    """True when this version's compiled kernel is in the disk cache."""
    folder = cache_dir()
    return folder.is_dir() and any(folder.glob(f"driver.{ENTRY_NAME}-kernel.*.nbi"))


def warm_up():
    """Compile the kernel (or load it from the disk cache) with a small run: for both a
    linear and a nonlinear scene, whose argument types are the same."""
    import fem_impact
    for name in ("axial-free",):
        fem_impact.simulate(fem_impact.load_scene(name, ["bodies.rod.modes.count=2", "solver.jit=true"]))


def main():
    """`python -m fem_impact.kernel.jit`: compile the kernel now and say how long it took."""
    import time
    cold = not cache_is_warm()
    start = time.process_time()
    warm_up()
    print(f"modal kernel {'compiled' if cold else 'loaded from the cache'} in "
          f"{time.process_time() - start:.1f} s CPU ({cache_dir()})")


if __name__ == "__main__":
    main()
