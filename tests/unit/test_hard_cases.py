"""Hard cases finish quickly or are refused up front with the reason (issue: hangs and
nonsense). Each refusal names the field; nothing here may take more than a few seconds."""

import pytest

import fem_impact
from fem_impact import SceneError


def _run(scene, overrides):
    return fem_impact.simulate(fem_impact.load_scene(scene, overrides))


@pytest.mark.parametrize("position, overlap", [("[0.001, 0.0]", "0.001"), ("[0.1, 0.0]", "0.1")])
def test_bodies_overlapping_at_the_start_are_refused(position, overlap):
    """Today's e = 9.02 and 1783: the initial Hertz energy is counted as impact energy."""
    with pytest.raises(SceneError, match=rf"contacts.impact: the bodies overlap at t = 0 by γ = {overlap} m "
                                         r"\(striker at \[.*\] m, rod's point at x = 0 m at \[0, 0\] m"):
        _run("axial-rigid", [f"bodies.striker.position={position}"])


def test_touching_within_round_off_is_not_an_overlap():
    assert _run("axial-free", ["bodies.striker.position=[1e-14, 0.0]"]).e == pytest.approx(0.58, abs=1e-3)


def test_a_very_soft_contact_finishes_quickly():
    """K_h = 1 N/m^1.5: a quasi-static contact of ~1.4 s; the rod hardly vibrates, e → 1."""
    result = _run("axial-free", ["contacts.impact.stiffness=1"])
    assert result.e == pytest.approx(1.0, abs=1e-6)
    assert result.solver["steps"] < 200


def test_gravity_with_a_gap_takes_no_steps_in_flight():
    """Today 26 861 steps instead of ~115: free flight under gravity is a closed form."""
    touching = _run("axial-free", [])
    result = _run("axial-free", ["bodies.striker.position=[-0.001, 0.0]", "gravity=[9.81, 0.0]"])
    assert result.solver["steps"] <= touching.solver["steps"] + 2
    assert result.e == pytest.approx(touching.e, abs=1e-8)      # both bodies fall alike


@pytest.mark.parametrize("overrides, field", [
    (["bodies.beam.modes.count=500", 'solver.method="DOP853"'], "solver.max_steps"),
    (['solver.method="DOP853"', "solver.max_step=1e-300"], "solver.max_steps"),
    (["bodies.beam.modes.damping_ratio=1e6"], "bodies.beam.modes.damping_ratio"),
    (['solver.max_step=1e-6'], "solver.max_step"),
])
def test_runs_that_would_hang_are_refused_up_front(overrides, field):
    scene = "transverse-rigid" if overrides[0].startswith("bodies.beam.modes.count=") and \
        not overrides[1:2] == ['solver.method="DOP853"'] else "transverse-free"
    with pytest.raises(SceneError, match=field.replace(".", r"\.")) as info:
        _run(scene, overrides)
    assert info.value.field == field


def test_a_diverging_trial_state_is_not_a_traceback():
    """A spinning beam with axial modes at ζ = 0.5 made DOP853's trial states diverge into
    math.cos(inf), a ValueError traceback; a non-finite θ in the equations is now NaN,
    which the integrators reject (and the kernel stops on, with a clear reason)."""
    from fem_impact.model.equations import rotation
    assert all(v != v for v in rotation(float("inf")).ravel())      # NaN, no ValueError
