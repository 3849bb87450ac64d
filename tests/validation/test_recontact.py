"""Re-contacts: a pendulum struck near its tip chatters against the stop.

The modal run (20 pinned–free modes) and the full FE model (no modal truncation, 50
Hermite elements, trapezoidal steps of Δt = 5e-8 s) must see the same number of contact
intervals, nearly the same e and the same contact history.

Tolerances: e within 3e-4, the 20-mode truncation (20 against 40 modes: 0.9e-4 at 0.24 m,
1.2e-4 at 0.15 m; the FE mesh error, 50 against 100 elements, is ≤ 2e-6). Peak force
within 1e-3 (measured 3.4e-4 and 2.4e-4: truncation again). Durations: the FE run knows
contact only at its steps, so its last separation and its time in contact are uncertain
by one step per contact edge, 2·Δt·intervals, on top of the truncation (measured
differences ≤ 1.3e-4 relative).
"""

import dataclasses

import numpy as np
import pytest

from fem_impact.compare.references.direct_fe import direct_fe_transverse
from fem_impact.compare.references.problems import PendulumImpact

pytestmark = pytest.mark.validation
TIME_STEP = 5e-8


@pytest.mark.parametrize("position, intervals", [(0.24, 3), (0.15, 2)])
def test_recontacts_counted_like_the_full_fe_model(run_scene, position, intervals):
    modal = run_scene("transverse-free", (f"contacts.impact.position={position}",
                                          "bodies.beam.modes.count=20"))
    fe = direct_fe_transverse(elements=50, time_step=TIME_STEP,
                              parameters=dataclasses.replace(PendulumImpact(), contact_position=position))
    contact = modal.contacts["impact"]
    assert contact["intervals_count"] == fe.contact_intervals == intervals
    assert modal.e == pytest.approx(fe.e, abs=3e-4)
    assert modal.energy_error < 1e-6
    assert contact["peak_force_N"] == pytest.approx(fe.peak_force, rel=1e-3)
    resolution = 2 * TIME_STEP * intervals
    assert abs(contact["duration_s"] - fe.contact_duration) <= 1e-3 * fe.contact_duration + resolution
    fe_time_in_contact = TIME_STEP * np.count_nonzero(fe.force > 0.0)
    assert abs(contact["time_in_contact_s"] - fe_time_in_contact) <= \
        1e-3 * fe_time_in_contact + resolution


@pytest.mark.parametrize("position, intervals", [(0.24, 3), (0.15, 2)])
def test_scipy_methods_see_the_same_recontacts(run_scene, position, intervals):
    """DOP853 has its own "separated for good" test (a Cauchy–Schwarz bound on the
    vibration, fem_impact/solvers/separation.py): it must not end the run before a re-contact.
    Same intervals as the kernel, e within 1e-7 (both at their default tolerances: the
    kernel within ≤ 1e-8 of DOP853 at 1e-12 on the built-in scenes, DOP853 at 1e-9 likewise)."""
    overrides = (f"contacts.impact.position={position}", "bodies.beam.modes.count=20")
    kernel = run_scene("transverse-free", overrides)
    scipy = run_scene("transverse-free", overrides + ('solver.method="DOP853"',))
    assert scipy.contacts["impact"]["intervals_count"] == kernel.contacts["impact"]["intervals_count"] == intervals
    assert scipy.e == pytest.approx(kernel.e, abs=1e-7)
    assert scipy.solver["end_reason"] == "separated for good"
