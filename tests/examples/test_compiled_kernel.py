"""The modal kernel compiled by numba computes what it computes interpreted (same source).

The runs are made in a subprocess with a hard timeout, so a compile that stalls (numba
swallows pytest's own timeout inside its compiler) fails the test instead of hanging the
suite; tests/conftest.py has compiled the core before the session (~20 s of CPU once), so
here it loads from the disk cache. Compiled and interpreted arithmetic differ in the order of operations (fused
multiply-adds, reductions): results agree to round-off, not bit for bit — e within 1e-12,
step counts within a few steps (a step-size decision at a round-off tie may differ).
"""

import json
import os
import subprocess
import sys

import pytest

from fem_impact.solvers.kernel import jit

pytestmark = pytest.mark.example

FEW = ["bodies.rod.modes.count=8"]     # the interpreted runs cost seconds each at 30 modes
# linear scenes only (the compiled core; a nonlinear scene's loop takes minutes to compile):
# a free attachment keeps modal damping proportional, so the damped case stays linear
CASES = [("axial-free", []), ("axial-free", FEW + ["bodies.rod.modes.damping_ratio=0.02"]),
         ("axial-rigid", FEW),
         ("axial-free", FEW + ["gravity=[-9.81, 0]"]),
         ("axial-free", FEW + ['contacts.impact={bodies=["striker", "rod"], normal=[1.0, 0.0], '
                         'position=0.0, radius=0.015, law="thornton", yield_pressure=1.41e9}',
                         "bodies.striker.youngs_modulus=210e9"]),
         ("axial-free", FEW + ['contacts.impact.law="hunt-crossley"', "contacts.impact.restitution=0.6"])]
CHILD = """
import ctypes, gc, json, sys
import fem_impact
from fem_impact.solvers.kernel import driver, jit, linear as linear_core
from numba.core.runtime import _nrt_python, rtsys
_nrt_python.memsys_enable_stats()


class MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in
                ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
                 "fordblks", "keepcost")]


def heap_in_use():
    # bytes malloc has handed out and not had back (glibc); None elsewhere
    try:
        info = ctypes.CDLL(None).mallinfo2
    except (AttributeError, OSError):
        return None
    info.restype = MallInfo2
    got = info()
    return got.uordblks + got.hblkhd


def unreleased(run, linear):
    # numba's arrays allocated by more compiled runs and not released once they are
    # dropped: the entries' plain reference counts (solvers/kernel/refcounts.py) must
    # release every array, as numba's atomic ones do. An entry built ahead of time
    # (solvers/kernel/aot.py) has numba's runtime compiled into it, whose counts this
    # process cannot read: there the heap in use after 200 more runs is compared (with the
    # plain decref made never to release, 0.42 MB a run at 30 modes; released, 0-1 bytes)
    if jit.ahead_of_time(linear_core.run_linear if linear else driver.run_kernel):
        for _ in range(20):
            run()
        gc.collect()
        before = heap_in_use()
        for _ in range(200):
            run()
        gc.collect()
        after = heap_in_use()
        return "heap bytes a run", 0 if before is None else max(after - before, 0) // 200
    gc.collect()
    before = rtsys.get_allocation_stats()
    for _ in range(2):
        run()
    gc.collect()
    after = rtsys.get_allocation_stats()
    assert after.alloc > before.alloc, "numba allocated nothing: not the compiled entry"
    return "arrays", (after.alloc - before.alloc) - (after.free - before.free)


out, lazy = [], []
for scene, overrides in json.loads(sys.argv[1]):
    plain = fem_impact.simulate(fem_impact.load_scene(scene, overrides + ["solver.jit=false"]))
    fast = fem_impact.simulate(fem_impact.load_scene(scene, overrides + ["solver.jit=true"]))
    lazy.append("scipy.linalg" not in sys.modules)     # numba's BLAS probe deferred (jit.py)
    out.append([scene, plain.e, fast.e, int(plain.trajectory.record.active.any(axis=1).sum()),
                int(fast.trajectory.record.active.any(axis=1).sum()),
                plain.trajectory.compiled, fast.trajectory.compiled, fast.energy_error,
                bool(fast.trajectory.form.linear), plain.energy_error, plain.conservation,
                fast.conservation, unreleased(lambda: fem_impact.simulate(
                    fem_impact.load_scene(scene, overrides + ["solver.jit=true"])), fast.trajectory.form.linear)])
print(json.dumps({"cases": out, "no_scipy_linalg": lazy}))
"""
COMPILE_TIMEOUT = 600        # s of wall time: a compile the session's warm-up did not do
HEAP_SLACK = 2048            # bytes a run


def compare_in_a_child(cases, timeout, linear):
    """Run `cases` interpreted and compiled in a subprocess (hard timeout) and check that
    they agree; `linear`: whether they are linear scenes (the compiled core)."""
    done = subprocess.run([sys.executable, "-c", CHILD, json.dumps(cases)], capture_output=True,
                          text=True, timeout=timeout, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert done.returncode == 0, done.stderr[-2000:]
    printed = json.loads(done.stdout)
    if linear:
        # the compiled core loaded without scipy.linalg (jit.defer_blas_probe): nothing in a
        # linear run, interpreted or compiled, imports it
        assert printed["no_scipy_linalg"][0], "a compiled linear run imported scipy.linalg"
    for (scene, plain_e, fast_e, plain_steps, fast_steps, plain_c, fast_c, energy, is_linear,
         plain_energy, plain_kept, fast_kept, (what, unreleased)) in printed["cases"]:
        assert is_linear == linear and fast_c and not plain_c
        # arrays counted by numba: none kept; the heap of the core built ahead: less than
        # HEAP_SLACK a run (malloc's bookkeeping and Python's own objects, a few hundred
        # bytes), against 0.42 MB a run at 30 modes when its counts never release
        assert unreleased <= (HEAP_SLACK if what == "heap bytes a run" else 0), (scene, what, unreleased)
        assert fast_e == pytest.approx(plain_e, abs=1e-12), scene
        # the steps in contact: the same algorithm takes the same steps there (round-off
        # moves an acceptance or two). The flight after the last separation is not compared:
        # its end is the certificate of separation for good, which can read the sign of a
        # round-off gap (docs/kernel.md §6), and the compiled products sum in another order
        # than BLAS (damped axial-rigid: 23 flight steps interpreted, 34 compiled, e equal)
        assert abs(fast_steps - plain_steps) <= 3, scene
        assert energy < 1e-6
        # the diagnostics' loops over the states, compiled beside the nonlinear loop: the
        # same sums over states that agree to ~1e-12, so the drifts (~1e-9) agree to 1e-11
        assert energy == pytest.approx(plain_energy, abs=1e-11), scene
        assert fast_kept.keys() == plain_kept.keys(), scene
        for key, drift in plain_kept.items():
            assert fast_kept[key] == pytest.approx(drift, abs=1e-11), (scene, key)


@pytest.mark.timeout(COMPILE_TIMEOUT + 60)
@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
def test_compiled_core_matches_the_interpreted_one():
    compare_in_a_child(CASES, COMPILE_TIMEOUT, linear=True)
    assert jit.cache_is_warm("linear")


NONLINEAR_CASES = [("transverse-free", ["bodies.beam.modes.count=6"]),
                   ("transverse-rigid", ["bodies.beam.modes.count=6"]),     # one loop call per step
                   ("axial-rigid", FEW + ["bodies.rod.modes.damping_ratio=0.02"]),
                   ("free-beam", ["bodies.beam.modes.count=6", "gravity=[0, -9.81]"]),
                   ("free-beam", ["bodies.beam.modes.count=6"])]          # momenta conserved
NONLINEAR_TIMEOUT = 1800     # s of wall time: the nonlinear loop compiles in ~45 s of CPU


@pytest.mark.timeout(NONLINEAR_TIMEOUT + 60)
@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
@pytest.mark.skipif(os.environ.get("FEM_IMPACT_TEST_NONLINEAR_JIT") != "1" and not jit.cache_is_warm("nonlinear"),
                    reason="the nonlinear loop compiles in minutes: set FEM_IMPACT_TEST_NONLINEAR_JIT=1 "
                           "(CI does) or compile it first (fem-impact compile --nonlinear)")
def test_compiled_nonlinear_loop_matches_the_interpreted_one():
    compare_in_a_child(NONLINEAR_CASES, NONLINEAR_TIMEOUT, linear=False)
    assert jit.cache_is_warm("nonlinear")


LOAD_ONLY = """
import sys
import fem_impact
result = fem_impact.simulate(sys.argv[1])
print(result.trajectory.compiled, "numba" in sys.modules)
"""


@pytest.mark.timeout(COMPILE_TIMEOUT + 60)
@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed")
@pytest.mark.skipif(os.environ.get("FEM_IMPACT_AOT") == "0" or not jit.ahead_of_time(),
                    reason="the linear core is numba's dispatcher here (FEM_IMPACT_AOT=0, or its build failed)")
def test_a_warm_run_is_compiled_without_loading_numba():
    """The entries built ahead of time are extension modules: a fresh process runs a linear
    scene compiled and never imports numba (its start-up was nine tenths of a warm load);
    so does a nonlinear one once its loop is built (CI builds it in the test above)."""
    scenes = ["axial-free"] + (["transverse-free"] if jit.cache_is_warm("nonlinear") else [])
    for scene in scenes:
        done = subprocess.run([sys.executable, "-c", LOAD_ONLY, scene], capture_output=True, text=True,
                              timeout=COMPILE_TIMEOUT, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
        assert done.returncode == 0, done.stderr[-2000:]
        assert done.stdout.split() == ["True", "False"], (scene, done.stdout)
