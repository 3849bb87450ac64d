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
    """Make every function of `modules` (names) callable from compiled code, with the
    numba options a function carries as `jit_options` (`arrowhead.VECTORISED`);
    `basis.fill`, which from Python calls a compiled `fill_slot`, runs as
    `basis.fill_slot` there, `equations.matmul` as a loop (`_matmul_loop`) and
    `equations.matmul_pair` as `vector_pair_matrix`."""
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
                elif obj is equations.matmul_pair:
                    overload(obj)(lambda a, b, m: equations.vector_pair_matrix)
                else:       # called from compiled code only: no wrapper for Python or C callers
                    register_jitable(no_cpython_wrapper=True, no_cfunc_wrapper=True,
                                     **getattr(obj, "jit_options", {}))(obj)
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
        with _linked_only(entry):
            yield
    finally:
        CPUCodeLibrary._optimize_final_module = full


@contextlib.contextmanager
def _linked_only(entry):
    """While the entry compiles, the kernel's other functions get no machine code of their
    own: their libraries are only linked into the entry's, which holds all their code.

    numba's JIT emits machine code for every library it finalises, and a library holds a
    copy of everything it calls, so the equations five levels under the nonlinear loop
    were emitted at each level above them. Python never calls these functions compiled
    (they are registered for compiled callers only, `register_jitable`), so their entry
    points are left null, as are their environments, like those of the functions linked
    into a module built ahead (`aot`). Where numba's classes lack what this relies on,
    nothing changes (the compile is only slower)."""
    try:
        from numba import _dynfunc
        from numba.core.codegen import JITCodeLibrary
        from numba.core.cpu import CPUContext
        finalize, executable = JITCodeLibrary._finalize_final_module, CPUContext.get_executable
    except (ImportError, AttributeError):
        yield
        return
    names = _kernel_function_names()

    def finalize_linked_only(library):
        if library.name == entry or library.name not in names:
            return finalize(library)
        library._finalize_dynamic_globals()
        library._verify_declare_only_symbols()
        library._finalized, library._linked_only = True, True

    def linked_only_executable(context, library, fndesc, env):
        library._ensure_finalized()
        if not getattr(library, "_linked_only", False):
            return executable(context, library, fndesc, env)
        return _dynfunc.make_function(fndesc.lookup_module(), fndesc.qualname.split(".")[-1],
                                      "compiled to be linked only", 0, env, (library,))

    JITCodeLibrary._finalize_final_module = finalize_linked_only
    CPUContext.get_executable = linked_only_executable
    try:
        yield
    finally:
        JITCodeLibrary._finalize_final_module, CPUContext.get_executable = finalize, executable


def _kernel_function_names():
    """The names of the functions of the kernel's modules (`jit.MODULES`) but those that
    Python calls compiled (the entries, `jit.PIECES`, `jit.STATE_LOOPS`): their libraries
    keep their machine code, whichever thread compiles them."""
    from fem_impact.solvers.kernel.jit import ENTRIES, MODULES, PIECES, STATE_LOOPS
    names = set()
    for name in MODULES:
        names.update(n for n, obj in vars(importlib.import_module(name)).items()
                     if inspect.isfunction(obj) and obj.__module__ == name)
    return names - {f for _, f in (*ENTRIES.values(), *PIECES, *STATE_LOOPS)}


@contextlib.contextmanager
def _inline_threshold(threshold):
    """LLVM's inlining threshold while the block runs (its default, 225, after)."""
    import llvmlite.binding as llvm
    llvm.set_option("", f"-inline-threshold={threshold}")
    try:
        yield
    finally:
        llvm.set_option("", f"-inline-threshold={LLVM_INLINE_THRESHOLD}")
