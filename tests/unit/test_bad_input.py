"""Bad input that used to escape as a traceback, exit 1 or a megabyte-long message: each
is now a SceneError naming the field, exit code 2 and one bounded line."""

import itertools

import pytest

from fem_impact import SceneError, load_scene

from fem_impact.scene import fields
from fem_impact.cli import main
from fem_impact.contact.hertz import hertz_stiffness

LONG = 200_000                                     # elements of an absurd array


def _error(overrides, scene="axial-free"):
    with pytest.raises(SceneError) as info:
        load_scene(scene, overrides)
    return info.value


def test_a_scene_file_that_is_not_utf8(tmp_path, capsys):
    path = tmp_path / "binary.toml"
    path.write_bytes(bytes(range(256)))
    error = _error([], path)
    assert error.field == "scene" and "not UTF-8" in str(error)
    assert main(["run", str(path)]) == 2
    assert "not UTF-8" in capsys.readouterr().err


def test_deeply_nested_arrays_are_bad_input(tmp_path, capsys):
    """tomllib parses arrays recursively: RecursionError, once reported as a failed run."""
    nested = "[" * 3000 + "]" * 3000
    path = tmp_path / "deep.toml"
    path.write_text(f"name = {nested}\n")
    error = _error([], path)
    assert error.field == "scene" and "too deeply" in str(error)
    assert _error([f"bodies.rod.length={nested}"]).field == "--set bodies.rod.length"
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fem-impact: error: scene:") and len(err.splitlines()) == 1


def test_an_integer_beyond_str_conversion_is_bad_input(tmp_path):
    digits = "1" * 5000                            # Python refuses > 4300 digits
    path = tmp_path / "big.toml"
    path.write_text(f"name = {digits}\n")
    assert _error([], path).field == "scene"
    error = _error([f"bodies.rod.modes.count={digits}"])
    assert error.field == "bodies.rod.modes.count" and len(str(error)) < 200


@pytest.mark.parametrize("override", [
    "bodies.rod.length=[" + ", ".join(["1"] * LONG) + "]",
    "bodies.rod.held=[" + ", ".join(['"z"'] * LONG) + "]",
    'bodies.rod.modes.family="' + "x" * LONG + '"',
    "contacts.impact.bodies=[" + ", ".join(['"rod"'] * LONG) + "]",
    "bodies.rod." + "k" * LONG + "=1",
    "bodies." + "r" * LONG + ".length=1",
    "x" * LONG,
    "gravity=[[[[[[[[1]]]]]]]]",
])
def test_messages_echo_a_bounded_value(override):
    """The value is echoed in at most fields.MAX_SHOWN = 80 characters; the longest fixed
    text (the allowed keys of a flexible body) is ~230."""
    message = str(_error([override]))
    assert len(message) < 400, message[:400]


@pytest.mark.parametrize("override, words", [
    ("=5", "the field path before '=' is empty"),
    (" = 5", "the field path before '=' is empty"),
    ("bodies..length=1", "empty name between dots"),
    ("bodies.rod.=1", "empty name between dots"),
])
def test_empty_field_paths(override, words):
    error = _error([override])
    assert error.field == "--set" and words in str(error)


@pytest.mark.parametrize("override, field, words", [
    (["bodies.rod.youngs_modulus=1e300"], "bodies.rod.youngs_modulus", "outside [1000, 1e+13] Pa"),
    (["bodies.rod.youngs_modulus=1e-300"], "bodies.rod.youngs_modulus", "soft gels"),
    (["contacts.impact.stiffness=1e300"], "contacts.impact.stiffness", "K_h = (4/3)E*√R"),
    (["contacts.impact.stiffness=1e-300"], "contacts.impact.stiffness", "outside [0.5, 2e+14]"),
    (["bodies.striker.velocity=[1e300, 0]"], "bodies.striker.velocity", "quasi-static"),
    (["bodies.striker.velocity=[1e-300, 0]"], "bodies.striker.velocity", "too slow"),
    (["bodies.striker.velocity=[400, 0]"], "bodies.striker.velocity",
     "0.1 of the wave speed √(E/ρ) = 3398 m/s of 'rod'"),
    (["bodies.rod.modes.damping_ratio=1e300"], "bodies.rod.modes.damping_ratio",
     "critically or over-damped modal damping is not supported"),
    (["bodies.rod.modes.damping_ratio=1.0"], "bodies.rod.modes.damping_ratio", "[0, 1)"),
    (["bodies.rod.length=1e-300"], "bodies.rod.length", "outside [1e-06, 10000] m"),
    (["bodies.rod.area=1e300"], "bodies.rod.area", "m²"),
    (["bodies.rod.mass=1e-300"], "bodies.rod.mass", "microgram"),
    (["bodies.rod.mass=1e5"], "bodies.rod.mass", "kg/m³"),          # ρ = 2e8 kg/m³
    (["bodies.striker.mass=1e300"], "bodies.striker.mass", "thousand tonnes"),
    (["bodies.striker.moment_of_inertia=1e300"], "bodies.striker.moment_of_inertia", "kg·m²"),
    (["bodies.rod.youngs_modulus=1e5"], "bodies.striker.velocity", "wave speed"),
    (["gravity=[0, -1e300]"], "gravity", "1000 g"),
    (['bodies.rod.modes.source="fe"', "bodies.rod.modes.elements=10000000"],
     "bodies.rod.modes.elements", "at most 200000"),
    (["bodies.rod.modes.count=1000000000"], "bodies.rod.modes.count", "at most 2000"),
])
def test_absurd_magnitudes_are_refused_with_the_range(override, field, words):
    error = _error(override)
    assert error.field == field and words in str(error)


@pytest.mark.parametrize("radius", ["1e-300", "1e300"])
def test_absurd_contact_radius(tmp_path, radius):
    """K_h from the radius and both moduli: the radius range applies (once a hang)."""
    path = tmp_path / "radius.toml"
    path.write_text(_builtin_text("axial-free").replace("stiffness = 6.4875e9", f"radius = {radius}")
                    .replace("[bodies.striker]", "[bodies.striker]\nyoungs_modulus = 2e11"))
    error = _error([], path)
    assert error.field == "contacts.impact.radius" and "asperity" in str(error)


def test_pendulum_tip_speed_counts_the_rotation():
    """|ω|·L is the speed of the beam's tip: 2000 rad/s x 0.25 m = 500 m/s > 0.1 c."""
    error = _error(["bodies.beam.angular_velocity=2000"], "transverse-free")
    assert error.field == "bodies.beam.angular_velocity" and "wave speed" in str(error)


def test_stiffness_range_covers_the_hertz_law_over_the_material_ranges():
    """STIFFNESS_RANGE holds K_h = (4/3)E*√R at every corner of the modulus, radius and
    Poisson ranges, two bodies or one on a rigid flat (E = inf)."""
    low, high = fields.STIFFNESS_RANGE
    values = [hertz_stiffness(r, e1, nu, e2, nu)
              for r in fields.RADIUS_RANGE for nu in (0.0, 0.4999)
              for e1, e2 in itertools.product(fields.MODULUS_RANGE, fields.MODULUS_RANGE + (float("inf"),))]
    assert low <= min(values) and max(values) <= high
    assert min(values) < 2 * low and max(values) > high / 2      # and not much wider


def test_table_names_are_bounded_and_dotless(tmp_path):
    path = tmp_path / "dots.toml"
    path.write_text(_builtin_text("axial-free").replace("[bodies.striker]", '[bodies."st.riker"]')
                    .replace('["striker", "rod"]', '["st.riker", "rod"]'))
    assert _error([], path).field == "bodies.st.riker"


def _builtin_text(name):
    from importlib import resources
    return (resources.files("fem_impact.scene.builtin") / f"{name}.toml").read_text()


@pytest.mark.parametrize("argv, words", [
    (["--length", "inf"], "--length: must be finite"),
    (["--length", "1e-300"], "--length: 1e-300 m is outside [1e-06, 10000] m"),
    (["--count", "1000000000"], "--count: must be at most 2000"),
    (["--elements", "10000000"], "--elements: must be at most 200000"),
])
def test_modes_command_has_the_scene_limits(capsys, argv, words):
    """Once 92 s and out of memory; now refused at once, with the scene fields' message."""
    assert main(["modes", "bar-free-free", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fem-impact modes: error: {words}") and len(err.splitlines()) == 1
