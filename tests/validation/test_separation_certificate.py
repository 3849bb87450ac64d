""""Separated for good" is never declared while a later contact is still possible.

Both methods stop a run with a certificate: SciPy's (fem_impact/solvers/separation.py) once every
gap exceeds 2 × 1.2 × a Cauchy–Schwarz bound B on the vibration's normal deviation while
the rigid-equivalent motion separates (2B: the deviation may swing from +B now to −B later;
1.2: margin); the kernel's (fem_impact/solvers/kernel/flight.py) once γ_rig + B_k < 0.

The scene (tests/validation/scenes/rod-and-follower.toml): axial-free with a follower, a
0.2 kg mass 30 µm beyond the rod's far end moving away at 0.16 m/s, faster than the rod's
rigid 0.150 m/s after the impact. In rigid motion the two separate for good; but the
stress wave's arrival drives the far end ahead, and it catches the follower 0.41 ms
(2.4 contact times; 30 modes: 0.37 ms, 2.0) after the striker has left. Over that gap the far contact's gap
reaches 1.21 B at a DOP853 step end (30 µm, 4 modes; B = 84 µm) and 1.1 B (20 µm, 30
modes): a certificate with threshold B (the factor 2 × 1.2 dropped) fires there and misses
the later contact; the rigorous 2 B does not.

The reference: the same scene integrated by DOP853 (rtol 1e-9) with no certificate at all,
over 10 ms (60 contact times, more than three times as long as the certified runs): its
contact intervals are what both methods must find.
"""

import dataclasses
from pathlib import Path

import pytest

import fem_impact
from fem_impact import simulation
from fem_impact.solvers.scipy_ivp import integrate
from fem_impact.model.system import build_system

pytestmark = pytest.mark.validation
SCENE = Path(__file__).parent / "scenes" / "rod-and-follower.toml"
HORIZON = 10e-3            # s
CASES = [("bodies.rod.modes.count=4",),
         ("bodies.rod.modes.count=30", "bodies.follower.position=[1.50002, 0.0]")]


def reference_intervals(scene) -> dict:
    """Contact intervals per contact of an uncertified DOP853 run to HORIZON."""
    system = build_system(scene)
    speed, duration = simulation.time_scales(system)
    initially, _ = simulation.initial_contacts(system)
    traj = integrate(system.rhs, system.indentations, system.initial_state(), HORIZON,
                     method="DOP853", rtol=1e-9,
                     atol=simulation.absolute_tolerances(system, 1e-9, speed, duration),
                     initially_active=initially, stop=None)
    counts = {c.name: int(a) for c, a in zip(system.contacts, initially)}
    for _, k, direction, _ in traj.events:
        counts[system.contacts[k].name] += direction > 0
    return {name: n for name, n in counts.items() if n}


@pytest.mark.parametrize("overrides", CASES)
def test_both_methods_find_the_contact_after_a_long_gap(overrides):
    scene = fem_impact.load_scene(str(SCENE), list(overrides))
    reference = reference_intervals(scene)
    assert reference == {"impact": 1, "far": 1}
    for method in ("modal-collocation", "DOP853"):
        run = fem_impact.simulate(dataclasses.replace(
            scene, solver=dataclasses.replace(scene.solver, method=method)))
        assert run.solver["end_reason"] == "separated for good"
        assert {k: v["intervals_count"] for k, v in run.contacts.items()} == reference, method
        far_start = run.contacts["far"]["intervals"][0][0]
        impact_end = run.contacts["impact"]["intervals"][0][1]
        # a long gap: the far contact starts ~2 contact times after the impact ends
        assert far_start - impact_end > 1.5 * run.contacts["impact"]["duration_s"]
