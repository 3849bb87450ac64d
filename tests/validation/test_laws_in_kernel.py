"""The contact laws inside the simulator (the modal kernel) against closed forms and the
rigid-mass reference (compare/references/sdof.py, itself checked against the closed forms).

A rigid ball striking the ground is the law alone: e, the peak force and indentation and the
plastic or viscous work must equal the rigid-mass reference. Tolerances: the kernel at rtol
1e-8 (~1e-10 in e on the built-in scenes) against DOP853 at 1e-13: bound 1e-8 on e, 1e-6
relative on the peaks (the kernel's peak is its force cubic's maximum between nodes) and on
the ledger terms.
"""

import math

import numpy as np
import pytest

import fem_impact
from fem_impact.contact import laws
from fem_impact.compare.references.sdof import rigid_impact

pytestmark = pytest.mark.validation
MASS = 0.1


def _ball(law_fields, speed):
    table = {"description": "a rigid ball on a rigid flat",
             "bodies": {"ball": {"mass": MASS, "velocity": [speed, 0.0], "youngs_modulus": 210e9,
                                 "poisson_ratio": 0.3}},
             "contacts": {"impact": {"bodies": ["ball", "ground"], "normal": [1.0, 0.0],
                                     "radius": 0.01, **law_fields}},
             "solver": {"rtol": 1e-8}}
    from fem_impact.scene.loading import scene_from_table
    return scene_from_table(table, "test", "ball")


def _reference(scene, speed):
    code, params = laws.law_parameters(scene.contacts["impact"], speed)
    return code, params, rigid_impact(code, params, MASS, speed)


@pytest.mark.parametrize("ratio", [1.5, 5.0, 20.0, 100.0])
def test_thornton_ball_follows_the_closed_form(ratio):
    probe = _ball({"law": "thornton", "yield_pressure": 1.0e9}, 1.0)
    code, params = laws.law_parameters(probe.contacts["impact"], 1.0)
    speed = ratio * laws.yield_velocity(code, params, MASS)
    scene = _ball({"law": "thornton", "yield_pressure": 1.0e9}, speed)
    result = fem_impact.simulate(scene)
    assert result.e == pytest.approx(laws.rigid_restitution(code, params, MASS, speed), abs=1e-8)
    _, _, ref = _reference(scene, speed)
    d = result.to_dict()
    assert d["peak_force_N"] == pytest.approx(ref.peak_force, rel=1e-6)
    assert d["peak_indentation_m"] == pytest.approx(ref.peak_indentation, rel=1e-6)
    assert result.ledger["plastic_work"] == pytest.approx(ref.plastic_work, rel=1e-6)
    assert result.ledger["share_of_loss"]["plastic_work"] == pytest.approx(1.0, abs=1e-6)
    assert abs(result.ledger["balance_error"]) < 1e-8 * result.ledger["initial"]


@pytest.mark.parametrize("law", ["hunt-crossley", "lankarani-nikravesh"])
@pytest.mark.parametrize("target", [0.5, 0.9])
def test_viscous_ball_matches_the_reference(law, target):
    """The damping comes from a target e through the published relation, which misses the
    target (the laws' own discrepancy, 0.66 for 0.5); the simulator must reproduce what the
    law gives, the reference's e and viscous work."""
    speed = 1.0
    scene = _ball({"law": law, "restitution": target}, speed)
    result = fem_impact.simulate(scene)
    _, _, ref = _reference(scene, speed)
    assert result.e == pytest.approx(ref.e, abs=1e-8)
    assert result.ledger["viscous"] == pytest.approx(ref.viscous_dissipation, rel=1e-6)
    assert result.energy_error < 1e-8


def test_hertz_ball_returns_all_its_energy():
    result = fem_impact.simulate(_ball({}, 1.0))
    assert result.e == pytest.approx(1.0, abs=1e-9)
    assert result.ledger["share_of_loss"] == pytest.approx(
        {"vibration": 0.0, "plastic_work": 0.0, "viscous": 0.0, "modal_damping": 0.0}, abs=1e-6)


def test_thornton_rod_splits_the_loss_between_vibration_and_plasticity():
    """A steel ball on the paper's rod at 2 m/s, yielding: both losses are present and,
    with the rigid kinetic energy left, account for the whole initial energy."""
    result = fem_impact.simulate(fem_impact.load_scene("axial-free", [
        'contacts.impact={bodies=["striker", "rod"], normal=[1.0, 0.0], position=0.0, '
        'radius=0.015, law="thornton", yield_pressure=1.41e9}', "bodies.striker.youngs_modulus=210e9"]))
    shares = result.ledger["share_of_loss"]
    assert shares["vibration"] > 0.05 and shares["plastic_work"] > 0.05
    assert sum(shares.values()) == pytest.approx(1.0, abs=1e-6)
    # the rigid model's loss, paper Eq. 19: ΔT = ½(1 − e²) m̂ v², m̂ = 0.2·4/4.2 kg, T₀ = ½ 0.2 v²
    loss = (result.ledger["initial"] - result.ledger["rigid_kinetic_after"]) / result.ledger["initial"]
    assert loss == pytest.approx((1 - result.e ** 2) * 4.0 / 4.2, rel=1e-8)


@pytest.mark.parametrize("law_fields", [{"law": "thornton", "yield_pressure": 1.6e9},
                                        {"law": "hunt-crossley", "restitution": 0.7}])
def test_history_follows_the_law_not_hertz(law_fields):
    """The time series of a ball's run, sampled densely over its contact: the force's
    impulse equals the momentum change m v (1 + e) and its work ∫F dγ the energy lost
    ½ m v² (1 − e²) (trapezoid rule over 1600 intervals: error ~1e-5 at the force's kinks;
    a Hertz force from the same indentation does no net work with the viscous law, and
    misses it by far with Thornton's), and the energy, with the plastic or viscous work, is
    conserved as the run conserves it (1e-8: the kernel's energy error at rtol 1e-8 is
    ~1e-9)."""
    speed = 2.0
    result = fem_impact.simulate(_ball(law_fields, speed))
    start, end = result.main_contact["intervals"][0]
    hist = fem_impact.history(result, np.linspace(start, end, 1601))
    force, gamma = hist.force["impact"], hist.indentation["impact"]
    momentum = MASS * speed * (1.0 + result.e)
    assert np.trapezoid(force, hist.t) == pytest.approx(momentum, rel=1e-4)
    stiffness = laws.law_parameters(_ball(law_fields, speed).contacts["impact"], speed)[1][0]
    loss = 0.5 * MASS * speed ** 2 * (1.0 - result.e ** 2)
    assert np.trapezoid(force, gamma) == pytest.approx(loss, rel=1e-4)
    hertz = np.trapezoid(stiffness * gamma.clip(0.0) ** 1.5, gamma)
    assert abs(hertz - loss) > 0.3 * loss
    total = hist.energy["total"]
    assert np.max(np.abs(total - total[0])) <= 1e-8 * total[0]


def test_scipy_methods_refuse_laws_with_memory():
    scene = _ball({"law": "thornton", "yield_pressure": 1.0e9}, 1.0)
    from dataclasses import replace
    scene = replace(scene, solver=replace(scene.solver, method="DOP853", rtol=1e-9))
    with pytest.raises(fem_impact.SceneError, match="run with modal-collocation"):
        fem_impact.simulate(scene)
    assert math.isfinite(laws.yield_velocity(*laws.law_parameters(scene.contacts["impact"], 1.0), MASS))
