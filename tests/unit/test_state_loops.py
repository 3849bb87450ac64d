"""The diagnostics' loops over a run's states (`fem_impact.model.motion.energy_rows`,
`momentum_rows`) against the per-state functions they replace (`energy_balance`,
`linear_momentum`, `angular_momentum`), state by state, interpreted.

Both sides evaluate the same terms in a different order, so they agree to round-off:
1e-12 of the energy that moves (the sums of ~10 terms of that size at 1e-16 each) and of
the largest momentum.
"""

import numpy as np
import pytest

import fem_impact
from fem_impact.results import diagnostics
from fem_impact.results.rigid_equivalent import angular_momentum, energy_balance, linear_momentum

SIX = ["bodies.beam.modes.count=6", "solver.jit=false"]
CASES = {
    "pendulum": ("transverse-free", SIX),
    "free beam in gravity": ("free-beam", SIX + ["gravity=[0, -9.81]"]),
    "free beam": ("free-beam", SIX),
    "viscous law": ("transverse-free", SIX + ['contacts.impact.law="hunt-crossley"',
                                              "contacts.impact.restitution=0.6"]),
}


def _run(name):
    scene, overrides = CASES[name]
    result = fem_impact.simulate(fem_impact.load_scene(scene, overrides))
    return result.system, result.trajectory, result.trajectory.form


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", list(CASES))
def test_energy_loop_is_the_energy_balance_of_every_state(name):
    system, traj, form = _run(name)
    states, ledger = traj.state_array, traj.ledger
    totals, scale = diagnostics.energy_totals(system, form, states, ledger)
    hertz = not form.with_memory and not form.rate_dependent
    expected = [energy_balance(system, y, None if hertz else
                               (form.law, form.law_params, ledger[1][j], ledger[0][j]))["total"]
                for j, y in enumerate(states)]
    assert np.abs(totals - expected).max() <= 1e-12 * scale


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", ["free beam in gravity", "free beam"])
def test_momentum_loop_is_the_momenta_of_every_state(name):
    system, traj, _ = _run(name)
    states = traj.state_array
    totals = diagnostics.momentum_totals(system, states)
    expected = np.array([np.append(linear_momentum(system, *system.full(y)),
                                   angular_momentum(system, *system.full(y))) for y in states])
    assert np.abs(totals - expected).max() <= 1e-12 * np.abs(expected).max()
