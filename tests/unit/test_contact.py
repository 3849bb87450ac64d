"""Hertz law: force, energy and constant."""

import numpy as np
import pytest

from fem_impact.contact import hertz_energy, hertz_force, hertz_force_slope, hertz_stiffness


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
