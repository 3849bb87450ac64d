"""How numba compiles the kernel's source: which Python functions compiled code may call,
numba's BLAS probe deferred, and the LLVM pipeline of an entry (optimised once, its
reference counts plain: docs/kernel.md §6). `jit` decides what is compiled and when, and
where it is cached; this module only how.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import sys

# per entry, LLVM's inlining threshold for its optimisation and whether the plain reference
# counts are folded (docs/kernel.md §6): the linear core inlined at 3000 and folded runs
# about 20 % faster than with plain counts alone, for 2 s more of compile; the nonlinear
# loop, ten times larger, gains nothing from either for 6 s more
LLVM_INLINE_THRESHOLD = 225
ENTRY_LLVM = {"run_linear": (3000, True), "run_kernel": (LLVM_INLINE_THRESHOLD, False),
              "fem_impact_run_linear": (3000, True),         # the entries built ahead (`aot`)
              "fem_impact_run_kernel": (LLVM_INLINE_THRESHOLD, False)}


def defer_blas_probe():
    """Import numba's implementations of numpy's array functions without the BLAS probe
    they run at import; the probe's answer is known (SciPy is a core dependency).

    `numba.np.arraymath` imports `scipy.linalg` when it is imported, to learn whether a
    compiled `np.dot` may call BLAS: about 0.16 s of CPU in every process that loads a
    compiled entry, and the linear core calls no BLAS. Nothing is lost: typing a BLAS call
    still runs the probe, and numba's helpers import SciPy's BLAS or LAPACK at a compiled
    call's first use (the nonlinear loop's `np.linalg.solve`). Where numba is already
    loaded, or does not read as expected, its probe runs as it always did."""
    if "numba.np.arraymath" in sys.modules:
        return
    try:
        import numba.np.linalg as linalg
        probe = linalg.ensure_blas
    except (ImportError, AttributeError):
        return
    linalg.ensure_blas = lambda: None
    try:
        import numba.np.arraymath as arraymath
    finally:
        linalg.ensure_blas = probe
    if getattr(arraymath, "ensure_blas", None) is not None:
        arraymath.ensure_blas = probe


def register_jitable(modules):
    """Make every function of `modules` (names) callable from compiled code;
    `basis.fill`, which from Python calls a compiled `fill_slot`, runs as
    `basis.fill_slot` there, and `equations.matmul` as a loop (`_matmul_loop`)."""
    from numba.extending import overload, register_jitable
    from fem_impact.model import equations
    from fem_impact.solvers.kernel import basis
    for name in modules:
        module = importlib.import_module(name)
        for obj in vars(module).values():
            if inspect.isfunction(obj) and obj.__module__ == name and not getattr(obj, "_jit_registered", False):
                if obj is basis.fill:
                    overload(obj, strict=False)(lambda *args: basis.fill_slot)
                elif obj is equations.matmul:
                    overload(obj)(_matmul_loop)
                else:
                    register_jitable(obj)
                obj._jit_registered = True


def _matmul_loop(a, b):
    """`equations.matmul` compiled: the loop for the operands' dimensions."""
    from fem_impact.model import equations as eq
    return {(1, 1): eq.vector_dot, (2, 1): eq.matrix_vector, (1, 2): eq.vector_matrix,
            (2, 2): eq.matrix_matrix}[(a.ndim, b.ndim)]


@contextlib.contextmanager
def optimised_once(entry):
    """While the entry named `entry` compiles, LLVM optimises its code once, in the entry.

    numba compiles every function into a library that links the code of all it calls and
    runs LLVM's optimisation over the lot, so a function five calls deep (the equations,
    under the nonlinear loop) is optimised again at every level above it: most of the
    loop's compile went there (docs/kernel.md §6). Only the entry runs: everything numba
    compiles on the way (the kernel's other functions, numba's own implementations of numpy
    calls) is compiled only to be linked into it. So here those libraries skip that final
    optimisation, and the entry's, which links them all, gets numba's full pipeline: its
    machine code is optimised as before, once. Where numba's code library does not have
    the method this relies on, nothing changes (the compile is only slower).

    Then the entry's reference counts become plain and inlined (`refcounts`); the linear
    core, small, is also optimised with a higher inlining threshold (`ENTRY_LLVM`)."""
    try:
        from fem_impact.solvers.kernel.refcounts import plain_refcounts
        from numba.core.codegen import CPUCodeLibrary
        full = CPUCodeLibrary._optimize_final_module
    except (ImportError, AttributeError):
        yield
        return

    threshold, fold = ENTRY_LLVM[entry]

    def optimise(library):
        if library.name == entry:
            with _inline_threshold(threshold):
                full(library)
            library._final_module = plain_refcounts(library._final_module, fold)

    CPUCodeLibrary._optimize_final_module = optimise
    try:
        yield
    finally:
        CPUCodeLibrary._optimize_final_module = full


@contextlib.contextmanager
def _inline_threshold(threshold):
    """LLVM's inlining threshold while the block runs (its default, 225, after)."""
    import llvmlite.binding as llvm
    llvm.set_option("", f"-inline-threshold={threshold}")
    try:
        yield
    finally:
        llvm.set_option("", f"-inline-threshold={LLVM_INLINE_THRESHOLD}")
