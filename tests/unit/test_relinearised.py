"""A clamped frame's trajectory rebuilds each step's own modal form (solvers/kernel/relinearised.py)."""

import numpy as np
import pytest

import fem_impact
from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel.form import to_physical


@pytest.mark.timeout(60)
def test_each_step_ends_where_the_next_starts_in_its_rebuilt_form():
    """The dense output of step j at s = 1, from step j's form rebuilt from its split
    configuration (`StepForms`), is the state step j + 1 starts from: to 1e-10 of each
    coordinate's scale (30 modes; measured 3.2e-13, the round-off of transforms whose
    condition grows with the frame's small reference inertia, S/I_O = 1.5e-6; read in the
    form of t = 0 instead, the step ends are off by up to 2.5e2)."""
    result = fem_impact.simulate(fem_impact.load_scene("transverse-rigid", [
        "solver.jit=false"]))
    traj, R = result.trajectory, result.trajectory.record
    states = traj.state_array[:, :-1]
    scale = np.abs(states).max(axis=0) + 1e-300
    assert traj.steps > 50
    for j in range(traj.steps - 1):
        F = traj._form_of(j)
        eta, vel = col.dense(F, R.h[j], R.eta[j], R.vel[j], col.forcing(F, R.rest[j], R.u[j]), 1.0)
        end = np.concatenate([to_physical(F, eta), to_physical(F, vel)])
        assert np.max(np.abs(end - states[j + 1]) / scale) < 1e-10, j
    samples = traj.sample(np.linspace(0.0, traj.t_end, 50))          # histories read these
    assert np.isfinite(samples).all() and samples.shape == (50, states.shape[1] + 1)


@pytest.mark.timeout(60)
def test_a_split_serves_two_steps_above_the_margin_and_one_below():
    """`relinearised.steps_per_split`: consecutive steps share a split two by two while the
    frame's scaled reference inertia beside the modes is at least 1e-7 (30 modes: 1.5e-6),
    and each step has its own below (100 modes: 4.1e-8), where a split serving two steps
    moved e by 1.4e-8 at 300 modes (docs/kernel.md §5). Only the last call may end after
    one step (separation for good); the steps that share a split share its rebuilt form."""
    from fem_impact.solvers.kernel.relinearised import steps_per_split
    for modes, per in ((30, 2), (100, 1)):
        result = fem_impact.simulate(fem_impact.load_scene("transverse-rigid", [
            f"bodies.beam.modes.count={modes}", "solver.jit=false"]))
        assert steps_per_split(result.system) == per
        splits = result.trajectory._step_forms.splits
        distinct = 1 + int(np.any(splits[1:] != splits[:-1], axis=1).sum())
        assert distinct == -(-result.trajectory.steps // per), modes
        shared = result.trajectory._form_of(0) is result.trajectory._form_of(1)
        assert shared == (per == 2)                  # a shared split is rebuilt once
