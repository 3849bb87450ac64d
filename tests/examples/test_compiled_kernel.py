"""The modal kernel compiled by numba computes what it computes interpreted (same source).

Compiling takes ~2–3 min of CPU the first time (then it loads from the disk cache), so this
is one test. Compiled and interpreted arithmetic differ in the order of operations (fused
multiply-adds, reductions): results agree to round-off, not bit for bit — e within 1e-12,
step counts within a few steps (a step-size decision at a round-off tie may differ).
"""

import pytest

import fem_impact
from fem_impact.kernel import jit

pytestmark = pytest.mark.example



@pytest.mark.timeout(1200)
@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed (the 'fast' extra)")
def test_compiled_kernel_matches_the_interpreted_one():
    cases = [("axial-free", []), ("axial-rigid", ["bodies.rod.modes.damping_ratio=0.02"]),
             ("transverse-free", []), ("free-beam", ["gravity=[0, -9.81]"]),
             ("axial-free", ['contacts.impact={bodies=["striker", "rod"], normal=[1.0, 0.0], '
                             'position=0.0, radius=0.015, law="thornton", yield_pressure=1.41e9}',
                             "bodies.striker.youngs_modulus=210e9"])]
    for scene, overrides in cases:
        plain = fem_impact.simulate(fem_impact.load_scene(scene, overrides + ["solver.jit=false"]))
        fast = fem_impact.simulate(fem_impact.load_scene(scene, overrides + ["solver.jit=true"]))
        assert fast.trajectory.compiled and not plain.trajectory.compiled
        assert fast.e == pytest.approx(plain.e, abs=1e-12), scene
        assert abs(fast.solver["steps"] - plain.solver["steps"]) <= 3, scene
        assert fast.energy_error < 1e-6
    assert jit.cache_is_warm()
