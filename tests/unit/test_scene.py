"""Scene loading, overrides and the error messages for bad input."""

import pytest

import fem_impact
from fem_impact import SceneError, load_scene
from fem_impact.contact.hertz import hertz_stiffness

BUILTINS = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid", "free-beam")


def test_builtins_listed_and_load():
    assert set(BUILTINS) <= set(fem_impact.builtin_scenes())
    for name in BUILTINS:
        scene = load_scene(name)
        assert "impact" in scene.contacts


def test_derived_quantities_come_from_the_body():
    rod = load_scene("axial-free").bodies["rod"]
    assert rod.mass == pytest.approx(4.0, rel=1e-12)
    beam = load_scene("transverse-free").bodies["beam"]
    assert beam.moment_of_inertia is None          # I_O derived: ρA L³/3
    assert beam.mass_per_length * beam.length**3 / 3 == pytest.approx(0.2 * 0.25**2 / 3)


def test_override_parses_toml_values():
    scene = load_scene("axial-free", ["bodies.rod.modes.count=60", "solver.method=RK45",
                                      'bodies.rod.modes.family="bar-clamped-free"'])
    assert scene.bodies["rod"].modes.count == 60
    assert scene.bodies["rod"].modes.family == "bar-clamped-free"
    assert scene.solver.method == "RK45"


def test_scene_file(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("""
[bodies.ball]
mass = 0.1
youngs_modulus = 2e11
velocity = [1.0, 0.0]
[bodies.bar]
length = 1.0
area = 1e-4
density = 7800
youngs_modulus = 2e11
held = ["y", "theta"]
position = [0.001, 0.0]
modes = { family = "bar-free-free", count = 5 }
[contacts.impact]
bodies = ["ball", "bar"]
position = 0.0
radius = 0.01
""")
    scene = load_scene(str(path))
    assert scene.name == "mine"
    # from E, ν of both sides and R (defaults ν = 0.3)
    assert scene.contacts["impact"].stiffness == hertz_stiffness(0.01, 2e11, 0.3, 2e11, 0.3)
    result = fem_impact.simulate(scene)
    ball, bar = (result.bodies[b] for b in ("ball", "bar"))   # e from V_RB (paper Eq. 28)
    assert result.e == pytest.approx((bar["velocity_after"][0] - ball["velocity_after"][0]) /
                                     (ball["velocity_before"][0] - bar["velocity_before"][0]), rel=1e-12)


@pytest.mark.parametrize("override, field, words", [
    (["bodies.rod.lenght=2"], "bodies.rod.lenght", "did you mean 'length'"),
    (["bodies.rod.length=-1"], "bodies.rod.length", "positive"),
    (["bodies.rod.length='long'"], "bodies.rod.length", "number"),
    (["bodies.striker.mass=0"], "bodies.striker.mass", "positive"),
    (["bodies.rod.youngs_modulus=0"], "bodies.rod.youngs_modulus", "positive"),
    (['bodies.rod.modes.family="bar-pinned"'], "bodies.rod.modes.family", "one of"),
    (['bodies.rod.modes.family="bar-free-fre"'], "bodies.rod.modes.family",
     "did you mean 'bar-free-free'"),
    (["bodies.rod.modes.count=0"], "bodies.rod.modes.count", "at least 1"),
    (["contacts.impact.position=2.0"], "contacts.impact.position", "off the body"),
    (['contacts.impact.bodies=["striker", "wall"]'], "contacts.impact.bodies", "no body"),
    (["contacts.impact.normal=[0, 0]"], "contacts.impact.normal", "non-zero"),
    (["bodies.rod.velocity=[0, 1]"], "bodies.rod.velocity", "held"),
    (['solver.method="Euler"'], "solver.method", "DOP853"),
    (["bodies.rod.modes.count=100000"], "bodies.rod.modes.count", "at most"),
    (["bodies.rod.poisson_ratio=1.0"], "bodies.rod.poisson_ratio", "[0, 0.5)"),
    (["contacts.impact.bodies=[[1], [2]]"], "contacts.impact.bodies", "two different bodies"),
    (["bodies.rdo.modes.count=10"], "--set bodies.rdo.modes.count", "no body 'rdo'"),
    (["contacts.impct.stiffness=1e9"], "--set contacts.impct.stiffness", "no contact 'impct'"),
    (['bodies.rod.modes.source="fe"', 'bodies.rod.modes.mass="lumped"'],
     "bodies.rod.modes.mass", "blended"),
    (['bodies.rod.modes.mass="blended"'], "bodies.rod.modes", 'source = "fe" only'),
])
def test_bad_input_names_the_field(override, field, words):
    with pytest.raises(SceneError) as info:
        load_scene("axial-free", override)
    assert info.value.field == field
    assert words in str(info.value)


def test_a_misspelt_scene_name_gets_the_closest_built_in_and_a_far_one_none():
    with pytest.raises(SceneError) as info:
        load_scene("axial-fre")
    assert info.value.field == "scene" and "(did you mean 'axial-free'?)" in str(info.value)
    with pytest.raises(SceneError) as info:
        load_scene("xyzzy")
    assert "did you mean" not in str(info.value) and "built-ins: axial-free" in str(info.value)


def test_fe_mass_matrix_reaches_the_mode_set():
    scene = load_scene("axial-free", ['bodies.rod.modes.source="fe"',
                                      'bodies.rod.modes.mass="blended"'])
    assert scene.bodies["rod"].modes.mass == "blended"


def test_unknown_scene():
    with pytest.raises(SceneError, match="built-ins"):
        load_scene("no-such-scene")


def test_rounded_inertia_makes_mass_matrix_indefinite():
    """docs/model.md §5: I_O = 4.16e-3 < ρAL³/3 is indefinite with ≥ 3 cantilever modes: the
    Schur complement I_O − Σ m_θf,i²/m_ii is positive only while the sum, which tends to
    ρAL³/3, stays below I_O (4.1475e-3 at two modes, 4.16065e-3 at three)."""
    scene = load_scene("transverse-rigid", ["bodies.beam.moment_of_inertia=4.16e-3"])
    with pytest.raises(SceneError, match="not positive definite") as info:
        fem_impact.simulate(scene)
    assert info.value.field == "bodies.beam.moment_of_inertia"
    # with few modes the same rounded value is still admissible
    few = load_scene("transverse-rigid", ["bodies.beam.moment_of_inertia=4.16e-3",
                                          "bodies.beam.modes.count=2"])
    result = fem_impact.simulate(few)
    beam = result.bodies["beam"]          # a pinned pendulum: e = −ω⁺/ω⁻ (paper Eq. 33)
    assert result.e == pytest.approx(-beam["velocity_after"][2] / beam["velocity_before"][2], rel=1e-12)
    three = load_scene("transverse-rigid", ["bodies.beam.moment_of_inertia=4.16e-3",
                                            "bodies.beam.modes.count=3"])
    with pytest.raises(SceneError, match="not positive definite"):
        fem_impact.simulate(three)


def test_time_limit_before_separation_is_refused():
    scene = load_scene("axial-free", ["solver.time_limit=1e-5"])
    with pytest.raises(SceneError, match="still in contact") as info:
        fem_impact.simulate(scene)
    assert info.value.field == "solver.time_limit"


def test_momentum_error_is_finite_when_total_momentum_is_zero():
    """Striker and rod approach with equal and opposite momenta."""
    result = fem_impact.simulate(load_scene("axial-free", ["bodies.rod.velocity=[-0.1, 0]",
                                                          "bodies.rod.modes.count=6"]))
    assert result.conservation["linear_momentum_error"] < 1e-12
