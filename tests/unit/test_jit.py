"""Where the compiled kernel is cached, and when "auto" compiles (no compiling here)."""

import importlib
import sys

import numpy as np
import pytest

from fem_impact.solvers.kernel import driver, jit, linear


def test_auto_compiles_linear_scenes_and_nonlinear_ones_only_when_asked_or_cached(monkeypatch):
    monkeypatch.setattr(jit, "_ENABLED", [])
    monkeypatch.setattr(jit, "numba_available", lambda: True)
    monkeypatch.setattr(jit, "cache_is_warm", lambda kind="linear": True)
    assert jit.use_compiled("auto", True)                      # the compiled core: always
    assert jit.use_compiled("auto", False)                     # a cached nonlinear loop: loaded
    monkeypatch.setattr(jit, "cache_is_warm", lambda kind="linear": False)
    assert not jit.use_compiled("auto", False)                 # no surprise compile of a minute
    assert jit.use_compiled("auto", True)
    monkeypatch.setattr(jit, "_ENABLED", [True])
    assert jit.use_compiled("auto", False)
    assert jit.use_compiled(True, False) and not jit.use_compiled(False, True)
    monkeypatch.setattr(jit, "numba_available", lambda: False)
    assert not jit.use_compiled(True, True) and not jit.use_compiled("auto", True)


def test_cache_folder_follows_the_sources_not_the_checkout(tmp_path, monkeypatch):
    """numba's index files, where the linear core is numba's dispatcher (FEM_IMPACT_AOT=0);
    the module built ahead of time: test_the_core_built_ahead_is_warm_once_its_module_is_there."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("FEM_IMPACT_AOT", "0")
    folder = jit.cache_dir()
    assert folder.parent == tmp_path / "fem-impact" / "numba"
    assert folder.name == jit.source_stamp() and len(folder.name) == 16
    assert not jit.cache_is_warm("linear") and not jit.cache_is_warm("nonlinear")
    folder.mkdir(parents=True)
    (folder / "elsewhere_0123abcd").mkdir()                 # numba's per-path subfolder layout
    (folder / "elsewhere_0123abcd" / "linear.run_linear-148.py311.nbi").write_bytes(b"")
    assert not jit.cache_is_warm("linear")                  # an index a run would not load
    (folder / "linear.run_linear-kernel.py311.nbi").write_bytes(b"")
    assert jit.cache_is_warm("linear") and not jit.cache_is_warm("nonlinear")
    (folder / "driver.run_kernel-kernel.py311.nbi").write_bytes(b"")
    assert not jit.cache_is_warm("nonlinear")               # its results' loops are not there yet
    (folder / "motion.energy_rows-kernel.py311.nbi").write_bytes(b"")
    (folder / "motion.momentum_rows-kernel.py311.nbi").write_bytes(b"")
    assert jit.cache_is_warm("nonlinear")
    assert not jit.piece_is_warm(*jit.CLAMPED_MODES)       # compiled by its first call
    (folder / "arrowhead.clamped_modes-kernel.py311.nbi").write_bytes(b"")
    assert jit.piece_is_warm(*jit.CLAMPED_MODES)


def test_the_core_built_ahead_is_warm_once_its_module_is_there(tmp_path, monkeypatch):
    from fem_impact.solvers.kernel import aot
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    folder = jit.cache_dir()
    folder.mkdir(parents=True)
    (folder / "linear.run_linear-kernel.py311.nbi").write_bytes(b"")
    assert jit.ahead_of_time() and not jit.cache_is_warm("linear")   # numba's index: not what loads
    aot.module_path(folder, linear.run_linear, aot.argument_types((np.zeros(2),))).write_bytes(b"")
    assert jit.cache_is_warm("linear")
    (folder / "fem_impact_run_linear.failed").write_text("no compiler")
    assert not jit.ahead_of_time()                       # numba's dispatcher from now on
    assert jit.ahead_of_time(driver.run_kernel) and not jit.cache_is_warm("nonlinear")
    kinds = [driver.run_kernel] + [getattr(importlib.import_module(m), f) for m, f in jit.STATE_LOOPS]
    for i, func in enumerate(kinds):
        assert not jit.cache_is_warm("nonlinear")        # the loop and both state loops, or cold
        aot.module_path(folder, func, ("x",)).write_bytes(b"")
    assert jit.cache_is_warm("nonlinear")


@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
def test_the_kernel_locator_files_the_entries_in_the_cache_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    from numba.core import caching
    _CacheImpl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    jit._install_locator()
    jit._install_locator()                                   # once only
    names = [c.__name__ for c in _CacheImpl._locator_classes]
    assert names.count("KernelLocator") == 1 and names[0] == "KernelLocator"
    locator = _CacheImpl._locator_classes[0]
    for module, entry in ((driver, driver.run_kernel), (linear, linear.run_linear)):
        found = locator.from_function(entry, module.__file__)
        assert found.get_cache_path() == str(jit.cache_dir())
        assert found.get_source_stamp() == jit.source_stamp()
    assert locator.from_function(driver.integrate, driver.__file__) is None
    for module, name in jit.PIECES + jit.STATE_LOOPS:         # each names a function that exists
        func = getattr(importlib.import_module(module), name)
        assert locator.from_function(func, sys.modules[module].__file__).get_cache_path() == str(jit.cache_dir())


def test_the_compiled_sources_are_the_kernels_modules():
    """Every module the compiled entries call is hashed into the cache key (an edit to any
    of them must never load stale machine code)."""
    import fem_impact.solvers.kernel.linear as lin
    imported = {v.__module__ for v in vars(lin).values() if callable(v) and hasattr(v, "__module__")}
    imported |= {m.__name__ for m in vars(lin).values() if type(m).__name__ == "module"}
    kernel_modules = {m for m in imported if m.startswith("fem_impact.")}
    assert kernel_modules <= set(jit.MODULES), kernel_modules - set(jit.MODULES)


@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
def test_only_the_entry_gets_the_final_optimisation_while_it_compiles():
    """Inside `optimised_once(entry)` every other library (compiled only to be linked into
    the entry) skips numba's final module optimisation; the entry's gets it, and after the
    compile everything is optimised as usual."""
    from numba.core.codegen import CPUCodeLibrary
    full = CPUCodeLibrary._optimize_final_module
    seen = []
    monkey = pytest.MonkeyPatch()
    monkey.setattr(CPUCodeLibrary, "_optimize_final_module", lambda library: seen.append(library.name))
    try:
        with jit.optimised_once("run_kernel"):
            for name in ("integrate", "run_kernel", "dot_2_impl.<locals>.<lambda>"):
                CPUCodeLibrary._optimize_final_module(type("Library", (), {"name": name,
                                                                       "_final_module": "no counts"})())
        assert seen == ["run_kernel"]
        CPUCodeLibrary._optimize_final_module(type("Library", (), {"name": "integrate"})())
        assert seen == ["run_kernel", "integrate"]
    finally:
        monkey.undo()
    assert CPUCodeLibrary._optimize_final_module is full


@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
def test_only_the_entry_and_what_python_calls_get_machine_code_while_it_compiles():
    """Inside `optimised_once(entry)` the libraries of the kernel's other functions are
    finalised without machine code of their own (`compiling._linked_only`: they are linked
    into the entry's) and get a null entry point, never called; the entry's, a piece's
    (`jit.PIECES`, called from Python) and numba's own functions' are finalised as usual,
    and so is everything after the compile."""
    from numba.core.codegen import JITCodeLibrary
    from numba.core.cpu import CPUContext
    finalize, executable = JITCodeLibrary._finalize_final_module, CPUContext.get_executable
    finalised, executables = [], []
    monkey = pytest.MonkeyPatch()
    monkey.setattr(JITCodeLibrary, "_finalize_final_module", lambda library: finalised.append(library.name))
    monkey.setattr(CPUContext, "get_executable", lambda ctx, library, fndesc, env: executables.append(library.name))

    class Library:
        def __init__(self, name):
            self.name, self._finalized = name, False

        def _ensure_finalized(self):
            if not self._finalized:
                JITCodeLibrary._finalize_final_module(self)
                self._finalized = True

        def _finalize_dynamic_globals(self):
            pass

        def _verify_declare_only_symbols(self):
            pass

    class Descriptor:
        qualname = "integrate"

        @staticmethod
        def lookup_module():
            return jit

    names = ("integrate", "run_kernel", "fill_slot", "dot_2_impl.<locals>.<lambda>")
    from numba.core.environment import Environment
    env = Environment({})
    try:
        with jit.optimised_once("run_kernel"):
            out = {name: CPUContext.get_executable(None, Library(name), Descriptor, env) for name in names}
        assert finalised == ["run_kernel", "fill_slot", "dot_2_impl.<locals>.<lambda>"]
        assert executables == finalised
        assert callable(out["integrate"]) and out["run_kernel"] is None
        CPUContext.get_executable(None, Library("integrate"), Descriptor, env)
        Library("integrate")._ensure_finalized()
        assert finalised[-1] == executables[-1] == "integrate"
    finally:
        monkey.undo()
    assert (JITCodeLibrary._finalize_final_module, CPUContext.get_executable) == (finalize, executable)


@pytest.mark.timeout(30)
@pytest.mark.parametrize("shapes", [((7,), (7,)), ((3, 7), (7,)), ((7,), (7, 3)), ((2, 7), (7, 3))])
def test_compiled_products_are_the_products(shapes):
    """`equations.matmul` runs as `@` from Python; compiled, numba runs the loop `jit` picks
    by the operands' dimensions. Here those loops, run as Python, against `@` (to round-off:
    the sums of 7 products of O(1) terms, each rounded)."""
    rng = np.random.default_rng(16)
    a, b = (rng.standard_normal(s) for s in shapes)
    loop = jit._matmul_loop(a, b)
    assert np.allclose(loop(a, b), a @ b, rtol=0, atol=1e-13)


DEFERRED_PROBE = """
import sys
from fem_impact.solvers.kernel import jit
jit.defer_blas_probe()
import numba.np.arraymath as arraymath, numba.np.linalg as linalg
print(arraymath._HAVE_BLAS, arraymath.ensure_blas is linalg.ensure_blas, "scipy.linalg" in sys.modules)
"""


@pytest.mark.timeout(60)
@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
def test_numba_loads_without_importing_scipy_linalg_and_still_knows_blas():
    # a fresh process (this one has long imported scipy.linalg): numba's array functions
    # are in, they say BLAS is there (SciPy is a core dependency), the probe itself is
    # back in place for typing a BLAS call, and scipy.linalg (0.16 s of CPU) is not loaded
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-c", DEFERRED_PROBE], capture_output=True, text=True,
                          timeout=50, check=True)
    assert done.stdout.split() == ["True", "True", "False"], done.stderr[-2000:]


@pytest.mark.timeout(30)
def test_the_pair_product_is_two_products_in_one_pass():
    """`equations.matmul_pair` is (a @ m, b @ m) from Python; compiled it is
    `vector_pair_matrix`, here run as Python: each of its sums is `vector_matrix`'s, in
    the same order, so the two agree exactly, and `@` to round-off (sums of 7 products)."""
    from fem_impact.model import equations
    rng = np.random.default_rng(17)
    a, b, m = rng.standard_normal(7), rng.standard_normal(7), rng.standard_normal((7, 5))
    pair = equations.vector_pair_matrix(a, b, m)
    assert np.array_equal(pair[0], equations.vector_matrix(a, m))
    assert np.array_equal(pair[1], equations.vector_matrix(b, m))
    for got, want in zip(equations.matmul_pair(a, b, m), (a @ m, b @ m)):
        assert np.allclose(got, want, rtol=0, atol=1e-13)


@pytest.mark.timeout(60)
def test_a_functions_jit_options_reach_numba():
    """`compiling.register_jitable` compiles a kernel function with the numba options it
    carries (`arrowhead.VECTORISED` on the secular solve's sums): with numpy's error model
    a zero gap gives an infinite sum, where the same function compiled with numba's
    default (Python's error model, whose zero check keeps the loop scalar) raises
    ZeroDivisionError."""
    numba = pytest.importorskip("numba")
    from fem_impact.solvers.kernel import arrowhead
    jit._register_jitable()
    d, c, g = np.array([1.0, 3.0]), np.array([2.0, 1.0]), np.empty(2)
    with pytest.raises(ZeroDivisionError):
        numba.njit(arrowhead.pole_sums)(d, c, 1.0, 0.0, g)

    @numba.njit
    def sums(d, c, g):
        return arrowhead.pole_sums(d, c, 1.0, 0.0, g)

    s, ds = sums(d, c, g)
    assert np.isinf(s) and np.isinf(ds) and g[0] == 0.0 and g[1] == 2.0
