"""Plain reference counts in the kernel's compiled entries (docs/kernel.md §6).

numba counts references to every array it passes around (`NRT_incref`, `NRT_decref`) with
atomic instructions, so that code releasing the GIL can share arrays between threads. The
kernel's entries hold the GIL for the whole call (`numba.njit`, no `nogil`, no `parallel`):
no other thread can touch their arrays' counts while they run, and an atomic update there
only costs time. It cost much of it: perf put 46 % of a linear run at 2 modes, and 36 % at
30, in those two functions, since a call with thirty array arguments updates sixty counts.

`plain_refcounts` rewrites an entry's optimised module so that its calls go to plain
(non-atomic) copies of the two functions, private to the module and inlined: the same
arithmetic on the same counts, the destructor called at zero as before. numba's own
functions and every other compiled function keep the atomic ones. It runs after LLVM's
reference-count pruning, which recognises the calls by numba's names.
"""

from __future__ import annotations

import re

INCREF, DECREF = "fem_impact_plain_incref", "fem_impact_plain_decref"


def _count(name, operation, at_new):
    """LLVM IR of a plain count function: the count at %p (skipped for null) changed by
    one, then `at_new` (IR ending in a branch to %done) with the new count in %new."""
    return f"""
define internal void @{name}(ptr %p) alwaysinline {{
entry:
  %null = icmp eq ptr %p, null
  br i1 %null, label %done, label %count
count:
  %old = load i64, ptr %p, align 8
  %new = {operation} i64 %old, 1
  store i64 %new, ptr %p, align 8
{at_new}
done:
  ret void
}}
"""


_RELEASE_AT_ZERO = """  %zero = icmp eq i64 %new, 0
  br i1 %zero, label %release, label %done
release:
  tail call void @NRT_MemInfo_call_dtor(ptr nonnull %p)
  br label %done"""
_DEFINITIONS = _count(INCREF, "add", "  br label %done") + _count(DECREF, "sub", _RELEASE_AT_ZERO)
_NRT_DEFINITION = re.compile(r"(?ms)^(; Function Attrs: [^\n]*\n)?define [^\n]*@NRT_(incref|decref)\(.*?^}\n")
_NRT_DECLARATION = re.compile(r"(?m)^declare [^\n]*@NRT_(incref|decref)\(.*\n")


def plain_refcounts(module, fold: bool = False):
    """`module` (an llvmlite ModuleRef, optimised) with its reference counts plain and
    inlined; with `fold`, LLVM then merges the loads and stores of the same counts
    (instcombine, GVN, dead stores: worth it on the small linear core). The module
    unchanged if it does not read as expected (only slower, never different)."""
    import llvmlite.binding as llvm
    text = str(module)
    if "@NRT_incref(" not in text or "@NRT_decref(" not in text:
        return module
    text = _NRT_DECLARATION.sub("", _NRT_DEFINITION.sub("", text))
    text = text.replace("@NRT_incref(", f"@{INCREF}(").replace("@NRT_decref(", f"@{DECREF}(")
    if not re.search(r"(?m)^declare [^\n]*@NRT_MemInfo_call_dtor\(", text):
        text += "\ndeclare void @NRT_MemInfo_call_dtor(ptr)\n"
    try:
        plain = llvm.parse_assembly(text + _DEFINITIONS)
        plain.verify()
    except RuntimeError:
        return module
    plain.name = module.name
    _inline(llvm, plain, fold)
    return plain


def _inline(llvm, module, fold):
    target = llvm.Target.from_default_triple().create_target_machine(opt=3)
    options = llvm.create_pipeline_tuning_options()
    options.speed_level = 0                      # only the passes added here
    builder = llvm.create_pass_builder(target, options)
    passes = builder.getModulePassManager()
    passes.add_always_inliner_pass()
    if fold:
        passes.add_instruction_combine_pass()
        passes.add_new_gvn_pass()
        passes.add_dead_store_elimination_pass()
        passes.add_simplify_cfg_pass()
    passes.run(module, builder)
