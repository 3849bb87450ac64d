"""Only the effects a scene calls for are simulated; each can be switched."""

import pytest

import fem_impact
from fem_impact.model.system import build_system


def effects(name, overrides=()):
    return build_system(fem_impact.load_scene(name, list(overrides))).effects


def test_inferred_from_the_scene():
    assert not any(effects("axial-free").values())            # no free θ: linear modal model
    pendulum = effects("transverse-free")
    assert pendulum["quadratic_velocity"] and pendulum["deformation_dependent_inertia"]
    assert not pendulum["rotation_dependent_inertia"]         # the pin holds X and Y
    assert all(effects("free-beam")[k] for k in ("quadratic_velocity", "deformation_dependent_inertia",
                                                 "rotation_dependent_inertia"))
    assert effects("free-beam", ["gravity=[0, -9.81]"])["gravity"]
    assert effects("axial-free", ["bodies.rod.modes.damping_ratio=0.01"])["modal_damping"]


def test_mass_matrix_is_constant_only_without_inertia_effects():
    assert build_system(fem_impact.load_scene("axial-rigid")).constant_mass
    assert not build_system(fem_impact.load_scene("transverse-rigid")).constant_mass


def test_switching_off_is_reported_and_small():
    on = fem_impact.simulate(fem_impact.load_scene("transverse-free", ["bodies.beam.modes.count=8"]))
    off = fem_impact.simulate(fem_impact.load_scene("transverse-free", [
        "bodies.beam.modes.count=8", "effects.quadratic_velocity=false",
        "effects.deformation_dependent_inertia=false"]))
    assert set(off.effects_omitted) == {"quadratic_velocity", "deformation_dependent_inertia"}
    assert off.e == pytest.approx(on.e, abs=1e-5)   # ω·t_c ≈ 1e-3 rad: tiny at this speed


def test_damping_dissipates_and_the_balance_closes():
    result = fem_impact.simulate(fem_impact.load_scene("axial-free", [
        "bodies.rod.modes.count=8", "bodies.rod.modes.damping_ratio=0.02"]))
    assert "modal_damping" in result.effects
    assert result.energy["dissipated"] > 0
    # at the separation, the dissipated work is the loss not held as vibration (the
    # ledger's balance; measured 8e-8 of it at the default rtol)
    assert abs(result.ledger["balance_error"]) < 1e-5 * result.ledger["modal_damping"]
    assert result.energy_error < 1e-6          # dissipated work is part of the balance


def test_gravity_balance_includes_potential():
    result = fem_impact.simulate(fem_impact.load_scene("free-beam", [
        "bodies.beam.modes.count=6", "gravity=[0, -9.81]"]))
    assert "gravity" in result.effects
    assert result.energy_error < 1e-6
