"""Conservation laws over whole runs.

Tolerances: linear momentum is a linear invariant of the modal equations when the mass
matrix is constant (axial scenes), which Runge–Kutta methods keep to round-off; in the
free beam it depends on θ and q, so it is kept to the integrator's rtol (1e-10) times
the number of steps. Energy is kept to ~rtol·steps; 1e-6 leaves two to three decades.
"""

import numpy as np
import pytest

from fem_impact.results.history import history
from fem_impact.results.restitution import kinetic_energy_loss, rigid_impulse, rigid_model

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


@pytest.mark.parametrize("scene", ("axial-free", "axial-rigid", "free-beam"))
def test_rigid_impulse_reproduces_flexible_run(run_scene, scene):
    """With the e the flexible run produced, the rigid model (paper Eqs. 10–14) gives that
    run's rigid-body-equivalent post-impact velocities, and its energy loss (Eq. 19) is
    the energy that went into vibration. With two bodies this is momentum conservation
    seen through the rigid model; the pendulums have one rigid coordinate (θ), where it
    would only restate the definition of e: their test is the impulse, below.

    Tolerance 1e-6 relative: the rigid model is exact for these scenes up to the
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


@pytest.mark.parametrize("scene", ELASTIC)
def test_contact_impulse_is_the_rigid_models_impulse(run_scene, scene):
    """∫F dt over the contact intervals of the flexible run, from its force history,
    equals the rigid model's impulse I = −(1+e) m̂ nᵀBq̇⁻ (paper Eq. 12) with the e the run
    reports. The force history and e are computed independently (e from the
    rigid-body-equivalent velocities, Part I), so a wrong rigid-equivalent velocity, a
    wrong effective mass or a wrong inertia fails here; for the pendulums (a stop, no
    second body) it is the only momentum check of e.

    Tolerance 5e-6 relative: the trapezoid sum on 2000 points per interval samples the
    run's dense output, a cubic Hermite interpolant between steps, whose error in F is
    ~1e-6 on the axial scenes' 60-step contacts (measured 6.6e-7; ≤ 4e-8 elsewhere);
    the lever arm of the pendulum's force changes by O(θ²) ≈ 1e-7 during contact."""
    result = run_scene(scene)
    c = result.contacts["impact"]
    impulse = 0.0
    for start, end in c["intervals"]:
        t = np.linspace(start, end, 2001)
        force = history(result, t).force["impact"]
        impulse += float(np.sum(np.diff(t) * 0.5 * (force[1:] + force[:-1])))
    system = result.system
    model = rigid_model(system, 0, system.full(result.trajectory.states[0])[0])
    _, rigid = rigid_impulse(model.mass_matrix, model.incidence, model.normal,
                             c["rigid_model"]["velocity_before"], result.e)
    assert impulse == pytest.approx(rigid, rel=5e-6)
