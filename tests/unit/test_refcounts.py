"""The compiled entries' plain reference counts (fem_impact/solvers/kernel/refcounts.py)."""

import gc

import numpy as np
import pytest

from fem_impact.solvers.kernel import jit

pytestmark = [pytest.mark.timeout(120),
              pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")]


def views_and_temporaries(a, n):
    """Array views passed through a call and temporaries released in a loop: the reference
    counts numba emits for them are the ones the rewrite makes plain."""
    total = 0.0
    for i in range(n):
        b = a[i % a.shape[0]:]
        c = b * 2.0
        total += _summed(c, b)
    return total, a[1:] + 1.0


def _summed(x, y):
    return x.sum() - y.sum()


def test_an_entry_compiled_with_plain_counts_computes_the_same_and_releases_everything():
    """Compiled as an entry is (`optimised_once`), a function that makes views and
    temporaries returns what it returns interpreted, its module calls neither of numba's
    atomic count functions, and every array it allocates is released once dropped (numba's
    allocation statistics: a plain decref that skipped the destructor would leak)."""
    import numba
    from numba.core.runtime import _nrt_python, rtsys
    from numba.extending import register_jitable
    register_jitable(_summed)
    entry = numba.njit(views_and_temporaries)
    a = np.arange(5.0)
    jit.ENTRY_LLVM["views_and_temporaries"] = (jit.LLVM_INLINE_THRESHOLD, False)
    try:
        with jit.optimised_once("views_and_temporaries"):
            total, tail = entry(a, 7)
    finally:
        del jit.ENTRY_LLVM["views_and_temporaries"]
    expected_total, expected_tail = views_and_temporaries(a, 7)
    assert total == expected_total and np.array_equal(tail, expected_tail)
    llvm = entry.inspect_llvm(entry.signatures[0])
    assert "call void @NRT_incref(" not in llvm and "call void @NRT_decref(" not in llvm
    assert "call void @fem_impact_plain_incref(" not in llvm        # inlined
    _nrt_python.memsys_enable_stats()
    gc.collect()
    before = rtsys.get_allocation_stats()
    for _ in range(50):
        entry(a, 7)
    gc.collect()
    after = rtsys.get_allocation_stats()
    allocated, released = after.alloc - before.alloc, after.free - before.free
    assert allocated >= 50 * 7 and released == allocated


def test_a_module_without_numbas_counts_is_left_as_it_is():
    from fem_impact.solvers.kernel.refcounts import plain_refcounts
    module = "define void @f() {\n  ret void\n}\n"
    assert plain_refcounts(module) is module
