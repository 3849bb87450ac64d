"""Hertz law: force, energy and constant."""

import numpy as np
import pytest

from fem_impact.contact.hertz import (effective_modulus, hertz_energy, hertz_force, hertz_force_slope,
                                hertz_stiffness)
from fem_impact.scene.loading import load_scene


def test_force_is_energy_gradient_and_zero_when_apart():
    k, g = 6.4875e9, np.linspace(1e-7, 1e-4, 11)
    h = 1e-12
    numeric = (hertz_energy(g + h, k) - hertz_energy(g - h, k)) / (2 * h)
    assert np.allclose(numeric, hertz_force(g, k), rtol=1e-5)
    assert hertz_force(-1e-6, k) == 0.0 and hertz_energy(-1e-6, k) == 0.0
    assert hertz_force_slope(g, k) == pytest.approx(1.5 * k * np.sqrt(g))


def test_stiffness_formula():
    # steel sphere R = 1 cm on a rigid flat: K = 4/3 E/(1-ν²) √R
    k = hertz_stiffness(0.01, 2e11, 0.3, np.inf, 0.3)
    assert k == pytest.approx(4 / 3 * 2e11 / (1 - 0.09) * 0.1)


# Johnson, Contact Mechanics (1985), §4.2: a sphere of relative radius R pressed into a
# flat, P = (4/3) E* R^(1/2) δ^(3/2), with 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂. By hand for a
# steel ball (E₁ = 210 GPa, ν₁ = 0.30) on aluminium (E₂ = 70 GPa, ν₂ = 0.33), R = 1 cm:
#   1/E* = 0.91/210e9 + 0.8911/70e9 = 4.33333e-12 + 1.27300e-11 = 1.706333e-11 /Pa
#   E*   = 5.86052e10 Pa,   K_h = (4/3) · 5.86052e10 · √0.01 = 7.81403e9 N/m^1.5
# (typed to 6 digits: rel 1e-5; a slip such as 1 − ν for 1 − ν² moves E* by 23 %).
STEEL, ALUMINIUM, RADIUS = (210e9, 0.30), (70e9, 0.33), 0.01
E_STAR_BY_HAND, K_H_BY_HAND = 5.86052e10, 7.81403e9


def test_two_elastic_bodies_match_johnson_by_hand():
    assert effective_modulus(*STEEL, *ALUMINIUM) == pytest.approx(E_STAR_BY_HAND, rel=1e-5)
    assert effective_modulus(*ALUMINIUM, *STEEL) == pytest.approx(E_STAR_BY_HAND, rel=1e-5)
    assert hertz_stiffness(RADIUS, *STEEL, *ALUMINIUM) == pytest.approx(K_H_BY_HAND, rel=1e-5)
    assert hertz_stiffness(RADIUS, *ALUMINIUM, *STEEL) == pytest.approx(K_H_BY_HAND, rel=1e-5)


def test_scene_derives_k_h_from_a_radius_as_johnson(tmp_path):
    """The scene's own route from `radius` and both bodies' E, ν to K_h and E*."""
    path = tmp_path / "steel-on-aluminium.toml"
    path.write_text(f"""
[bodies.ball]
mass = 0.1
youngs_modulus = {STEEL[0]}
poisson_ratio = {STEEL[1]}
velocity = [1.0, 0.0]
[bodies.bar]
length = 1.0
area = 1e-4
density = 2700
youngs_modulus = {ALUMINIUM[0]}
poisson_ratio = {ALUMINIUM[1]}
held = ["y", "theta"]
position = [0.001, 0.0]
modes = {{ family = "bar-free-free", count = 5 }}
[contacts.impact]
bodies = ["ball", "bar"]
position = 0.0
radius = {RADIUS}
""", encoding="utf-8")
    contact = load_scene(str(path)).contacts["impact"]
    assert contact.effective_modulus == pytest.approx(E_STAR_BY_HAND, rel=1e-5)
    assert contact.stiffness == pytest.approx(K_H_BY_HAND, rel=1e-5)
