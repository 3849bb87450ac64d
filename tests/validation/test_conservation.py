"""Conservation laws over whole runs.

Tolerances: linear momentum is a linear invariant of the modal equations when the mass
matrix is constant (axial scenes), which Runge–Kutta methods keep to round-off; in the
free beam it depends on θ and q, so it is kept to the integrator's rtol (1e-10) times
the number of steps. Energy is kept to ~rtol·steps; 1e-6 leaves two to three decades.
"""

import pytest

from fem_impact.restitution import kinetic_energy_loss, rigid_impulse, rigid_model

pytestmark = pytest.mark.validation
ELASTIC = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid", "free-beam")


@pytest.mark.parametrize("scene", ("axial-free", "axial-rigid", "free-beam"))
def test_linear_momentum(run_scene, scene):
    assert run_scene(scene).conservation["linear_momentum_error"] < 1e-9


def test_angular_momentum_free_beam(run_scene):
    assert run_scene("free-beam").conservation["angular_momentum_error"] < 1e-7


@pytest.mark.parametrize("scene", ELASTIC)
def test_energy(run_scene, scene):
    result = run_scene(scene)
    assert result.energy_error < 1e-6
    assert result.energy["total"] == pytest.approx(result.energy["initial_total"], rel=1e-6)


@pytest.mark.parametrize("scene", ELASTIC)
def test_rigid_impulse_reproduces_flexible_run(run_scene, scene):
    """With the e the flexible run produced, the rigid model (paper Eqs. 10–14) gives that
    run's rigid-body-equivalent post-impact velocities, and its energy loss (Eq. 19) is
    the energy that went into vibration.

    Tolerance 1e-6 relative: the rigid model is exact for the paper scenes up to the
    integrator. In the free beam the beam's face (and so the normal) turns by
    ω·t_c ≈ 3.4 rad/s · 7e-5 s ≈ 2.4e-4 rad during contact, which the instantaneous rigid
    model cannot see: tolerance 2e-4 there."""
    result = run_scene(scene)
    tol = 2e-4 if scene == "free-beam" else 1e-6
    system, c = result.system, result.contacts["impact"]
    q1, _ = system.full(result.trajectory.states[0])
    model = rigid_model(system, 0, q1)
    before = c["rigid_model"]["velocity_before"]
    after = c["rigid_model"]["velocity_after"]
    jump, _ = rigid_impulse(model.mass_matrix, model.incidence, model.normal, before, result.e)
    scale = max(abs(v) for v in before)
    for predicted, simulated in zip([b + j for b, j in zip(before, jump)], after):
        assert predicted == pytest.approx(simulated, abs=tol * scale)
    loss = kinetic_energy_loss(model.mass_matrix, model.incidence, model.normal, before, result.e)
    vibration = result.energy["vibration_kinetic"] + result.energy["strain"]
    assert loss == pytest.approx(vibration, rel=max(tol, 1e-5))
