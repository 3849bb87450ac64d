"""Results say when to distrust them (fem_impact.results.trust), and --strict turns that into exit 3."""

import json

import pytest

import fem_impact
from fem_impact.cli import main
from fem_impact.model.system import build_system
from fem_impact.results.trust import modes_needed, result_warnings


@pytest.mark.parametrize("scene", ["axial-free", "axial-rigid", "transverse-free", "transverse-rigid",
                                   "free-beam"])
def test_the_built_in_scenes_carry_no_warning(run_scene, scene):
    assert run_scene(scene).warnings == ()


def test_a_stiff_contact_is_not_resolved_by_thirty_modes(run_scene):
    """K_h = 1e13 on the rod: a Hertz contact of ~9 µs against a highest period of 29 µs,
    and 8 % of the vibration energy in the top three modes (the issue's e = 0.060 at 30
    modes against 0.0515 at 300)."""
    result = run_scene("axial-free", ("contacts.impact.stiffness=1e13",))
    (warning,) = result.warnings
    assert "does not resolve this contact" in warning and "highest tenth" in warning
    count = int(warning.rsplit("about ", 1)[1])
    assert 300 < count < 500        # the period criterion: 2.9 µs at 300 modes is still above 9.1/4


def test_modes_needed_follow_the_period_rule():
    system = build_system(fem_impact.load_scene("axial-free"))
    (have, need), = modes_needed(system, 1e-5).values()
    rod = system.models[1]
    # the needed count's highest frequency, from the bar's ω ∝ n: 4 periods in 10 µs
    assert have == 30 and need == pytest.approx(30 * 2 * 3.141592653589793 * 4 / 1e-5 / rod.frequencies[-1], abs=1)


def test_an_energy_error_above_the_tolerance_is_a_warning(run_scene):
    result = run_scene("axial-free")
    form = result.trajectory.form
    y = result.trajectory.states[-1]
    assert result_warnings(result.system, form, y, 1e-9) == ()
    (warning,) = result_warnings(result.system, form, y, 2e-4)     # 100 × rtol 1e-6 is 1e-4
    assert "energy error 0.0002 exceeds" in warning


def test_warnings_in_json_and_strict_exit_code(capsys):
    assert main(["run", "axial-free", "--json", "--set", "bodies.rod.modes.count=5"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"]
    assert main(["run", "axial-free", "--set", "bodies.rod.modes.count=5", "--strict", "-q"]) == 3
    assert "warning: the mode count" in capsys.readouterr().out
    assert main(["run", "axial-free", "--strict", "-q"]) == 0
