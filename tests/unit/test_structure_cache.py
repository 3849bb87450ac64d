"""What a scene's structure alone decides is built once and shared (`System.structural`,
`build_system` keyed on the scene without its velocities): never stale when the scene
changes, never shared with a system whose models or positions were replaced.

Results are compared exactly (==): a cached value is the same computation on the same
inputs, so any difference is a stale value, not round-off. Runs are interpreted
(`solver.jit=false`) with 4 modes, so no compile and well under a second each.
"""

import dataclasses

import numpy as np
import pytest

import fem_impact
from fem_impact.model import system as system_module
from fem_impact.model.system import build_system, structure_key
from fem_impact.results.restitution import RIGID_MODELS_KEPT, rigid_model
from fem_impact.simulation import simulate_system

FAST = ["solver.jit=false", "bodies.rod.modes.count=4"]


def scene(*overrides):
    return fem_impact.load_scene("axial-free", FAST + list(overrides))


def fresh(s):
    """The result of scene s with every structure forgotten (built from nothing)."""
    system_module._STRUCTURES.clear()
    return result_dict(s)


def result_dict(s):
    out = fem_impact.simulate(s).to_dict()
    out.pop("wall_time_s")
    return out


@pytest.mark.timeout(60)
def test_scenes_that_differ_in_velocity_share_a_structure_and_give_their_own_results():
    slow, fast = scene("bodies.striker.velocity.0=1.0"), scene("bodies.striker.velocity.0=3.0")
    a, b = build_system(slow), build_system(fast)
    assert a._structural is b._structural and a.models is b.models
    assert a.qd_base[0] == 1.0 and b.qd_base[0] == 3.0 and a.scene is slow and b.scene is fast
    assert a.layout.qd_base[0] == 1.0 and b.layout.qd_base[0] == 3.0    # the layout's own velocities
    want_fast = fresh(fast)
    result_dict(slow)                          # the structure now built from the slow scene
    assert result_dict(fast) == want_fast
    assert result_dict(slow) == fresh(slow)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("change", ["bodies.rod.length=2.0", "contacts.impact.stiffness=1e10",
                                    "bodies.rod.modes.count=5", "bodies.striker.mass=0.3",
                                    "bodies.striker.position.0=-1e-4"])
def test_a_changed_structure_is_built_anew(change):
    base, changed = scene(), scene(change)
    assert structure_key(base) != structure_key(changed)
    assert build_system(base)._structural is not build_system(changed)._structural
    want = fresh(changed)
    result_dict(base)
    assert result_dict(changed) == want
    assert result_dict(changed) != result_dict(base)


def test_a_replaced_system_starts_an_empty_store():
    system = build_system(scene())
    system.structural("probe", lambda: "of the original")
    moved = dataclasses.replace(system, q_base=system.q_base + 1e-3)
    assert moved.structural("probe", lambda: "rebuilt") == "rebuilt"
    assert system.structural("probe", lambda: "rebuilt") == "of the original"


def test_a_replaced_model_is_simulated_with_it():
    # compare/references/love_rod.py replaces a body's model: its run must use that model
    s = scene()
    system = build_system(s)
    simulate_system(system)                    # fills the original structure's store
    rod = system.models[1]
    stiffer = dataclasses.replace(rod, k_diag=rod.k_diag * 4.0)
    e_stiffer = simulate_system(dataclasses.replace(system, models=(system.models[0], stiffer))).e
    assert e_stiffer != simulate_system(system).e


def test_scenes_that_cannot_be_kept_are_built_each_time():
    fe = fem_impact.load_scene("axial-free", FAST + ['bodies.rod.modes.source="fe"',
                                                     "bodies.rod.modes.elements=8"])
    assert structure_key(fe) is None                 # FE modes: the model is built every time
    assert build_system(fe)._structural is not build_system(fe)._structural


def test_rigid_models_are_kept_per_configuration_and_bounded():
    system = build_system(scene())
    at_rest = rigid_model(system, 0, system.q_base)
    assert rigid_model(system, 0, system.q_base.copy()) is at_rest
    moved = system.q_base.copy()
    moved[0] = -0.01
    other = rigid_model(system, 0, moved)
    assert other is not at_rest
    for j in range(2 * RIGID_MODELS_KEPT):
        q = system.q_base.copy()
        q[0] = -1e-3 * (j + 1)
        rigid_model(system, 0, q)
    assert len(system.structural("rigid_models", dict)) == RIGID_MODELS_KEPT
    np.testing.assert_array_equal(rigid_model(system, 0, system.q_base).incidence, at_rest.incidence)


def test_forms_of_one_structure_share_the_modes_and_take_their_own_scales():
    from fem_impact.solvers.kernel.form import build_form
    system = build_system(scene())
    slow, fast = build_form(system, 1.0, 2e-4), build_form(system, 3.0, 1e-4)
    assert slow.w is fast.w and slow.beta is fast.beta
    assert (slow.speed, slow.duration, fast.speed, fast.duration) == (1.0, 2e-4, 3.0, 1e-4)
    assert fast.force_scale == pytest.approx(6.0 * slow.force_scale, rel=1e-15)
    assert fast.energy_scale == pytest.approx(9.0 * slow.energy_scale, rel=1e-15)


def test_structures_are_kept_within_the_count_and_the_size_budget(monkeypatch):
    system_module._STRUCTURES.clear()
    small, larger = scene(), scene("bodies.rod.modes.count=6")
    monkeypatch.setattr(system_module, "STRUCTURE_BUDGET", build_system(small).nfree ** 2)
    assert build_system(small)._structural is build_system(small)._structural       # kept
    build_system(larger)                       # over the budget with both: the older one goes
    assert list(system_module._STRUCTURES) == [structure_key(larger)]
    monkeypatch.setattr(system_module, "STRUCTURE_BUDGET", 10 ** 9)
    monkeypatch.setattr(system_module, "STRUCTURES_KEPT", 2)
    for count in (3, 5, 7):
        build_system(scene(f"bodies.rod.modes.count={count}"))
    assert len(system_module._STRUCTURES) == 2


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", ["axial-free", "transverse-free"])
def test_a_run_starts_from_its_initial_state_exactly_and_reads_each_state_once(name, monkeypatch):
    """The first state of a kernel run is the state it started from, not its round trip
    through the modes; so the result evaluates the bodies' momenta at three states, each
    once, once its structure is built: t = 0 and the last separation for e, and the end
    for the energy balance when a figure of the whole run is first read."""
    from fem_impact.model.bodies import FlexibleModel
    overrides = ["solver.jit=false", f"bodies.{'rod' if name.startswith('axial') else 'beam'}.modes.count=4"]
    simulate_system(build_system(fem_impact.load_scene(name, overrides)))
    system = build_system(fem_impact.load_scene(name, overrides))
    evaluated = []
    momenta = FlexibleModel.momenta
    monkeypatch.setattr(FlexibleModel, "momenta", lambda self, q, qd: evaluated.append(
        (q.tobytes(), qd.tobytes())) or momenta(self, q, qd))
    result = simulate_system(system)
    assert len(evaluated) == len(set(evaluated)) == 2
    result.to_dict()
    assert np.array_equal(result.trajectory.state_array[0], system.initial_state())
    assert np.array_equal(result.trajectory.sample([0.0])[0], system.initial_state())
    assert len(evaluated) == len(set(evaluated)) == 3
