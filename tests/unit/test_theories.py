"""`bodies.NAME.theory`: defaults, refusals, the Timoshenko floating-frame invariants, and the
natural frequencies every result lists (docs/timoshenko.md)."""

import json
import math

import numpy as np
import pytest

from fem_impact import SceneError, load_scene, simulate
from fem_impact.model.bodies import flexible_model
from fem_impact.modal.modeset import gauss_rule
from fem_impact.modal.timoshenko import max_wavenumber, shear_coefficient
from fem_impact.scene import theories
def test_defaults_follow_the_mode_family():
    assert load_scene("axial-free").bodies["rod"].theory == "bar"
    assert load_scene("transverse-free").bodies["beam"].theory == "euler-bernoulli"
    beam = load_scene("transverse-free", {"bodies.beam.modes.family": "timoshenko-pinned-free"})
    assert beam.bodies["beam"].theory == "timoshenko"


@pytest.mark.parametrize("scene, override, words", [
    ("axial-free", {"bodies.rod.theory": "timoshenko"}, "needs beam modes"),
    ("transverse-free", {"bodies.beam.theory": "bar"}, "needs a bar family"),
    ("transverse-free", {"bodies.beam.theory": "kirchhoff"}, "must be one of"),
    ("transverse-free", {"bodies.beam.modes.family": "timoshenko-pinned-free",
                         "bodies.beam.theory": "euler-bernoulli"}, "Timoshenko family"),
    ("transverse-free", {"bodies.beam.theory": "timoshenko", "bodies.beam.modes.source": "fe",
                         "bodies.beam.modes.element": "hermite"}, "elements only"),
    ("transverse-free", {"bodies.beam.section": "ellipse"}, "must be one of"),
    ("transverse-free", {"bodies.beam.shear_coefficient": 1.2}, "(0, 1]"),
])
def test_bad_theory_names_the_field(scene, override, words):
    with pytest.raises(SceneError) as info:
        load_scene(scene, override)
    assert words in str(info.value)
    assert info.value.field.startswith("bodies.")


def test_a_theory_without_a_builder_is_refused(monkeypatch):
    monkeypatch.delitem(theories.BUILDERS, "plane-stress")
    with pytest.raises(SceneError, match="not available in this build") as info:
        load_scene("transverse-free", {"bodies.beam.theory": "plane-stress"})
    assert info.value.field == "bodies.beam.theory"


def test_plane_stress_plugs_in_with_one_line():
    from fem_impact.model.plane_stress import plane_stress_model
    scene = load_scene("transverse-free", {"bodies.beam.theory": "plane-stress"})
    assert scene.bodies["beam"].theory == "plane-stress"
    assert theories.builder("plane-stress") is plane_stress_model


def test_shear_inputs_reach_the_shear_ratio():
    base = load_scene("transverse-free").bodies["beam"]
    nu = base.poisson_ratio
    assert base.shear_ratio == pytest.approx(2 * (1 + nu) / shear_coefficient("rectangle", nu))
    body = load_scene("transverse-free", {"bodies.beam.shear_modulus": 26e9,
                                          "bodies.beam.shear_coefficient": 0.8}).bodies["beam"]
    assert body.shear_ratio == pytest.approx(71e9 / (0.8 * 26e9))
    circle = load_scene("transverse-free", {"bodies.beam.section": "circle"}).bodies["beam"]
    assert circle.shear_ratio == pytest.approx(2 * (1 + nu) / shear_coefficient("circle", nu))


@pytest.fixture(scope="module")
def timoshenko_cantilever():
    """The pendulum's beam, clamped at the pin end (so m_θf ≠ 0), under Timoshenko theory."""
    scene = load_scene("transverse-free", {"bodies.beam.theory": "timoshenko",
                                           "bodies.beam.modes.family": "beam-cantilever",
                                           "bodies.beam.modes.count": 12})
    body = scene.bodies["beam"]
    return body, flexible_model(body)


def test_timoshenko_invariants(timoshenko_cantilever):
    body, model = timoshenko_cantilever
    rho_a, L, r = body.mass_per_length, body.length, body.radius_of_gyration
    assert model.inertia_origin == pytest.approx(rho_a * L ** 3 / 3 + rho_a * r * r * L, rel=1e-14)
    assert np.allclose(model.m_diag, body.mass, rtol=1e-12)
    beta = model.modes[0].wavenumbers
    omega = (beta / L) ** 2 * math.sqrt(body.youngs_modulus * body.second_moment_of_area / rho_a)
    assert np.allclose(model.frequencies, omega, rtol=1e-12)
    modes = model.modes[0]
    x, w = gauss_rule(L, max_wavenumber(beta, r / L, body.shear_ratio))
    m_tf = rho_a * (modes.shape(x) * x + r * r * modes.section_rotation(x)) @ w
    assert np.allclose(model.m_theta_f, m_tf, rtol=1e-10)
    assert np.abs(model.m_theta_f - rho_a * (modes.shape(x) * x) @ w).max() > 1e-4 * np.abs(m_tf).max()


def test_timoshenko_kinetic_energy_is_the_integral(timoshenko_cantilever):
    # ½∫ρA|ṙ|² + ½∫ρI(θ̇ + ψ̇)² at q = 0, θ = 0 against the model's ½ q̇ᵀ M q̇
    body, model = timoshenko_cantilever
    rho_a, L, r = body.mass_per_length, body.length, body.radius_of_gyration
    rng = np.random.default_rng(3)
    qd = np.concatenate([[0.4, -0.7, 9.0], 0.2 * rng.standard_normal(model.n)])
    q = np.zeros(3 + model.n)
    modes = model.modes[0]
    x, w = gauss_rule(L, max_wavenumber(modes.wavenumbers, r / L, body.shear_ratio))
    vy = qd[1] + qd[2] * x + qd[3:] @ modes.shape(x)
    spin = qd[2] + qd[3:] @ modes.section_rotation(x)
    exact = 0.5 * rho_a * ((qd[0] ** 2 + vy ** 2) @ w) + 0.5 * rho_a * r * r * (spin ** 2 @ w)
    assert model.kinetic_energy(q, qd) == pytest.approx(exact, rel=1e-12)


def test_frequencies_in_the_json_match_the_bar_closed_form():
    # clamped–free bar: ω_i = (2i − 1)π/(2L)·√(E/ρ)
    scene = load_scene("axial-rigid", {"bodies.rod.modes.count": 6, "solver.jit": False})
    rod = scene.bodies["rod"]
    listed = json.loads(json.dumps(simulate(scene).to_dict()))["modes"]["rod"][0]
    i = np.arange(1, 7)
    closed = (2 * i - 1) * np.pi / (2 * rod.length) * math.sqrt(rod.youngs_modulus / rod.density)
    assert listed["theory"] == "bar"
    assert np.allclose(listed["frequencies_rad_s"], closed, rtol=1e-13)


def test_frequencies_listed_per_mode_set_under_timoshenko():
    scene = load_scene("free-beam", {"bodies.beam.theory": "timoshenko", "bodies.beam.modes.count": 4,
                                     "bodies.beam.axial_modes": {"family": "bar-free-free", "count": 3},
                                     "solver.jit": False})
    body = scene.bodies["beam"]
    model = flexible_model(body)
    bending, axial = model.set_frequencies()
    i = np.arange(1, 4)
    assert np.allclose(axial, i * np.pi / body.length * math.sqrt(body.youngs_modulus / body.density),
                       rtol=1e-13)
    assert len(bending) == 4 and model.modes[0].theory == "timoshenko"


def test_truncated_timoshenko_compliance_is_flagged():
    # 10 modes: the omitted modes hold ~1.7 % of the point compliance (e is 1.5e-2 below e∞)
    result = simulate(load_scene("transverse-free", {"bodies.beam.theory": "timoshenko",
                                                     "bodies.beam.modes.count": 10,
                                                     "solver.jit": False}))
    (warning,) = [w for w in result.warnings if "point compliance" in w]
    assert "1/n" in warning and "beam at x = 0.19 m" in warning
    share = float(warning.split("about ")[1].split(" %")[0])
    assert 0.5 < share < 5.0
