"""Every built-in scene against stored golden values (tests/validation/golden.json).

The goldens are e and every body's post-impact rigid-body-equivalent [V_x, V_y, ω] at the
scene's default settings, computed once by DOP853 at rtol 1e-12 (`python tools/make_golden.py`
writes the file and records the command and commit). Unlike the live kernel-against-DOP853
checks (tests/validation/test_kernel.py), which share fem_impact/model/equations.py with their
reference, a frozen value also catches a slip that moves both methods alike: any change of
the physics shows here, and the file must then be regenerated on purpose.

The goldens' own error: DOP853 at rtol 1e-12 against 1e-13, e within 2.8e-11 and V, ω
within 5.8e-11 (relative to their scale, below) on every scene (measured 2026-12-16).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from fem_impact.scene.text import builtin_scenes

pytestmark = pytest.mark.validation
GOLDEN = json.loads((Path(__file__).parent / "golden.json").read_text(encoding="utf-8"))
SCENES = sorted(GOLDEN["scenes"])
DOCUMENTED_ACCURACY = 1e-8      # |Δe| at the default rtol, docs/kernel.md §3
TIGHT_VELOCITY_FLOOR = {"transverse-rigid": 5e-9}    # the clamped frame's re-split's round-off (below)


def test_every_builtin_scene_has_a_golden_made_by_dop853_at_1e_12():
    assert SCENES == sorted(builtin_scenes())
    assert GOLDEN["overrides"] == ['solver.method="DOP853"', "solver.rtol=1e-12"]
    for golden in GOLDEN["scenes"].values():
        assert golden["solver"] == {"method": "DOP853", "rtol": 1e-12, "steps": golden["solver"]["steps"],
                                    "end_reason": "separated for good"}


def velocity_errors(result, golden):
    """Largest |ΔV| over bodies and components, relative to the largest |V| of the golden
    (m/s), and the same for ω (rad/s; 0 when nothing turns and the run agrees exactly)."""
    after = golden["velocity_after"]
    got = np.array([result.bodies[b]["velocity_after"] for b in after])
    ref = np.array(list(after.values()))
    out = []
    for cols in (slice(0, 2), slice(2, 3)):
        scale = np.abs(ref[:, cols]).max()
        diff = np.abs(got[:, cols] - ref[:, cols]).max()
        out.append(diff / scale if scale > 0 else diff)
    return out


@pytest.mark.parametrize("scene", SCENES)
def test_default_method_matches_the_golden(run_scene, scene):
    """The default method (modal-collocation at its default rtol 1e-6) to the documented
    accuracy of e, 1e-8 (docs/kernel.md §3).

    Measured against the goldens: |Δe| = 1.8e-9 (axial-free), 2.5e-10 (axial-rigid),
    7.3e-9 (free-beam), 2.2e-10 (transverse-free), 5.7e-10 (transverse-rigid); the default
    is the loosest rtol that meets 1e-8 on every scene and on the clamped frame's
    variants (benchmarks/rtol_calibration.py: at 2e-6 transverse-rigid at 40 modes is
    1.8e-8 off). The margin over free-beam is 1.4, and the error is the integrator's, the
    same on any BLAS to its round-off (~1e-12; the clamped frame's eigen-solve at each
    split moves its step decisions with the BLAS's threads, ~2e-10 in e): a change that
    makes the default less accurate fails here. V and ω relative to their scale: ≤ 1.8e-8
    except transverse-rigid's V_x (1.5e-7 m/s on a scale of 0.93 m/s, 1.6e-7: the clamped
    frame's component along the beam, which the kernel's default steps resolve least
    well), so 1e-6 for velocities (margin 6 there, ≥ 50 elsewhere). The rtol-1e-8 test below
    holds the velocities to 2e-9."""
    result, golden = run_scene(scene), GOLDEN["scenes"][scene]
    assert result.solver["method"] == "modal-collocation"
    assert result.main_contact["intervals_count"] == golden["intervals_count"]
    assert result.e == pytest.approx(golden["e"], abs=DOCUMENTED_ACCURACY)
    v_error, w_error = velocity_errors(result, golden)
    assert v_error < 1e-6 and w_error < 1e-6


@pytest.mark.parametrize("scene", SCENES)
def test_tight_kernel_matches_the_golden(run_scene, scene):
    """The kernel at rtol 1e-8: e to 1e-9, V and ω to 2e-9 of their scale, but
    transverse-rigid's V to 5e-9 (`TIGHT_VELOCITY_FLOOR`).

    Measured: |Δe| ≤ 6.2e-11 (axial-free the largest), velocities ≤ 1.2e-10 relative
    (axial-free's striker) but transverse-rigid's: margins ≥ 16, and the goldens' own error
    (2.8e-11, 5.8e-11) is below both. transverse-rigid's V_x along the beam (6e-3 m/s on a
    scale of 0.93) has a floor of ~1e-9 relative from its re-splits (docs/kernel.md §5:
    each split's modes of the nearly singular M(x), S/I_O = 1.5e-6): 4.0e-8, 1.6e-10,
    1.8e-9, 2.1e-9 at rtol 1e-7 … 1e-10 (the larger of the interpreted and compiled runs)
    while e is exact to 5e-12 from rtol 1e-8, hence 5e-9 for it (margin 30 at rtol 1e-8,
    2.4 over the floor). Each run takes ≤ 2 s."""
    result, golden = run_scene(scene, ("solver.rtol=1e-8",)), GOLDEN["scenes"][scene]
    assert result.main_contact["intervals_count"] == golden["intervals_count"]
    assert result.e == pytest.approx(golden["e"], abs=1e-9)
    v_error, w_error = velocity_errors(result, golden)
    assert v_error < TIGHT_VELOCITY_FLOOR.get(scene, 2e-9) and w_error < 2e-9
