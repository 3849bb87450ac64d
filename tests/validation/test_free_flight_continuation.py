"""A kernel run continued past its end without contact (`kernel.continuation`, the report's
longer histories) against DOP853 at rtol 1e-10 on the same equations, every contact
inactive, from the same end state.

Tolerances: a linear scene's continuation is each mode's free oscillation in closed form,
so it agrees to DOP853's own error: 1e-8 of each quantity's scale, as rtol 1e-10 errs by up
to 3e-9 here (the free rod's rigid-body-equivalent velocity, constant in closed form,
drifts that much in DOP853's steps). A nonlinear one is the kernel's loop at the run's rtol 1e-6,
whose steps keep each step's error near rtol times the impact's scales: over the ten
contact times of flight here its rigid-body-equivalent velocities, reference coordinates
and total energy stay within 1e-5 of their scales (measured at 30 modes, 2026-12-25: 6e-8 to 6e-7 and 3e-8
to 5e-6), where a wrong form, start state or time origin errs by O(1)."""

import dataclasses

import numpy as np
import pytest

import fem_impact
from fem_impact.compare.report.history import extended_history, scipy_free_flight

pytestmark = pytest.mark.timeout(120)

CASES = [("axial-rigid", "rod", 8, 1e-8, ()), ("axial-free", "rod", 8, 1e-8, ()),
         ("axial-free", "rod", 8, 1e-8, ("bodies.rod.modes.damping_ratio=0.01",)),      # closed form
         ("axial-rigid", "rod", 8, 1e-8, ("bodies.rod.modes.damping_ratio=0.01",)),     # the loop
         ("transverse-free", "beam", 6, 1e-5, ()), ("transverse-rigid", "beam", 6, 1e-5, ()),
         ("free-beam", "beam", 6, 1e-5, ())]


@pytest.mark.parametrize("name, body, modes, tol, more", CASES,
                         ids=[c[0] + ("-damped" if c[4] else "") for c in CASES])
def test_the_continued_flight_is_the_free_motion(name, body, modes, tol, more):
    """A damped rod's flight also dissipates, against DOP853's integral of it: the free
    rod's proportional damping in closed form (the fall of the modes' energy), the clamped
    rod's coupled damping by the loop (its frame and modes: not proportional). At the
    flight's end, a step end, to the same tolerance; inside a step the loop's trajectory
    interpolates the dissipated energy linearly (`KernelTrajectory._damping_at`), and the
    flight's steps are long, so there the total energy is held to 1e-4 only."""
    result = fem_impact.simulate(fem_impact.load_scene(name, [f"bodies.{body}.modes.count={modes}", *more]))
    t_end = result.trajectory.t_end + 10.0 * result.main_contact["duration_s"]
    ours = extended_history(result, t_end, 120)
    tight = dataclasses.replace(result, solver={**result.solver, "rtol": 1e-10})
    ref = extended_history(result, t_end, 120, free_flight=scipy_free_flight(tight, t_end))
    after = ours.t > result.trajectory.t_end
    assert after.sum() > 100
    for name_ in result.system.names:
        for field in ("rigid_velocity", "reference"):       # the positions date the motion
            v, v_ref = getattr(ours, field)[name_][after], getattr(ref, field)[name_][after]
            assert np.abs(v - v_ref).max() <= tol * max(np.abs(v_ref).max(), 1e-300), field
    scale = np.abs(ref.energy["total"]).max()
    inside = 1e-4 if more else tol
    assert np.abs(ours.energy["total"][after] - ref.energy["total"][after]).max() <= inside * scale
    assert abs(ours.energy["dissipated"][-1] - ref.energy["dissipated"][-1]) <= tol * scale
    assert (ours.energy["dissipated"][-1] > ours.energy["dissipated"][0]) == bool(more)
