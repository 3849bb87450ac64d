"""The clamped pendulum frame (docs/kernel.md §5): re-split at its own configuration as
the run goes (a split for two steps here), so the steps do not follow the frame's coupled
mode, and e stays exact."""

import sys
from pathlib import Path

import pytest

import fem_impact

pytestmark = pytest.mark.validation
ROOT = Path(__file__).resolve().parents[2]
SCENE = "transverse-rigid"


@pytest.mark.timeout(120)
def test_clamped_frame_is_exact_and_its_steps_do_not_follow_the_frame_mode():
    """10 and 40 cantilever modes (ω_c 1.2e6 → 2.0e7 rad/s, 16×), default rtol 1e-6: e
    within 1e-8 of DOP853 at rtol 1e-10 (the documented accuracy of e at the default,
    docs/kernel.md §3; the reference's own error is ~1e-11; measured 3.2e-10 and 2.5e-9),
    and the steps less than double (measured 134 → 151, the flight to separation for good
    included), where steps that resolve the coupled mode (h ≤ 6.7/ω_c, the kernel before)
    would take 16× more. The energy balance closes to 1e-7 of the energy that moves (rtol
    1e-6; measured 5.5e-10 and 1.5e-8)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from clamped_frame import frame_figures
    steps, frames = [], []
    for modes in (10, 40):
        count = [f"bodies.beam.modes.count={modes}"]
        run = fem_impact.simulate(fem_impact.load_scene(SCENE, count + ["solver.jit=false"]))
        ref = fem_impact.simulate(fem_impact.load_scene(SCENE, count + [
            'solver.method="DOP853"', "solver.rtol=1e-10"]))
        assert run.e == pytest.approx(ref.e, abs=1e-8)
        assert run.energy_error < 1e-7
        steps.append(run.solver["steps"])
        frames.append(frame_figures(modes)[0])
    assert frames[1] > 10 * frames[0]
    assert steps[1] < 2.0 * steps[0]


@pytest.mark.timeout(120)
def test_damped_clamped_frame_matches_dop853():
    """Modal damping ζ = 0.001 on the cantilever modes: each step's form carries its own
    damping (diagonal and off-diagonal parts, docs/kernel.md §5); e within 1e-8 of DOP853
    at rtol 1e-10 (measured 1.6e-9) and the ledger's modal damping closes the balance."""
    damped = ["bodies.beam.modes.damping_ratio=0.001"]
    run = fem_impact.simulate(fem_impact.load_scene(SCENE, damped + ["solver.jit=false"]))
    ref = fem_impact.simulate(fem_impact.load_scene(SCENE, damped + [
        'solver.method="DOP853"', "solver.rtol=1e-10"]))
    assert run.e == pytest.approx(ref.e, abs=1e-8)
    assert run.energy["dissipated"] > 0.0 and run.energy_error < 1e-7


def test_an_overdamped_coupled_mode_is_refused_naming_the_damping():
    """ζ = 0.02 makes the clamped frame's coupled mode overdamped (ζ = 3.4): refused with
    the field and the ways out, not a non-finite state or a LinAlgError (as before)."""
    from fem_impact import SceneError
    with pytest.raises(SceneError, match="overdamped") as info:
        fem_impact.simulate(fem_impact.load_scene(SCENE, ["bodies.beam.modes.damping_ratio=0.02"]))
    assert info.value.field == "bodies.beam.modes.damping_ratio"
    assert "DOP853" in str(info.value)


@pytest.mark.timeout(120)
def test_a_large_clamped_frame_splits_by_its_secular_equation_as_it_did_densely(monkeypatch):
    """From `form.ARROWHEAD_FROM` coordinates a split's modes come from the frame's secular
    equation (O(n²), every ω² to round-off) instead of the dense solve (O(n³), ω² off by
    ε ω_c²: 9e-9 of the lowest at 300 modes). 150 modes: e agrees with the dense splits' run
    to 1e-8 (the documented accuracy of e; measured 2.1e-10, 2.9e-9 at the previous stop),
    and its energy balance closes to 2e-7 of the energy that moves (measured 7.0e-8, 2.5e-8
    at the previous stop, the dense splits' 5.2e-8): a clamped frame's balance at the
    default rtol moves between 1e-8 and 1.3e-7 with the round-off of its splits, which
    shifts the step decisions (docs/kernel.md §5), so 2e-7 bounds that spread."""
    from fem_impact.solvers.kernel import form
    count = ["bodies.beam.modes.count=150", "solver.jit=false"]
    secular = fem_impact.simulate(fem_impact.load_scene(SCENE, count))
    monkeypatch.setattr(form, "ARROWHEAD_FROM", 10 ** 9)
    dense = fem_impact.simulate(fem_impact.load_scene(SCENE, count))
    assert secular.e == pytest.approx(dense.e, abs=1e-8)
    assert secular.energy_error < 2e-7 and secular.e != dense.e
