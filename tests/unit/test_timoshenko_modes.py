"""Analytic Timoshenko modes: boundary conditions, field equations, orthogonality in the
Timoshenko mass, both spectra, and the shear coefficients (docs/timoshenko.md)."""

import numpy as np
import pytest

from fem_impact.modal import analytic_modes, fe_modes
from fem_impact.modal.modeset import TIMOSHENKO_FAMILIES, gauss_rule
from fem_impact.modal.timoshenko import (EULER_BERNOULLI_TWIN, max_wavenumber, shear_coefficient,
                                         timoshenko_modes)

L = 0.8
NU = 0.3
E_KG = 2 * (1 + NU) / shear_coefficient("rectangle", NU)     # E/(κG) of a steel rectangle
ENDS = {"timoshenko-pinned-free": ("w", "moment"), "timoshenko-cantilever": ("w", "psi"),
        "timoshenko-free-free": ("moment", "shear")}


def _grams(modes):
    """(translational + rotary) mass and stiffness Gram matrices by quadrature (m)."""
    r = modes.radius_of_gyration
    x, w = gauss_rule(L, max_wavenumber(modes.wavenumbers, r / L, E_KG))
    W, P = modes.shape(x), modes.section_rotation(x)
    dP, dW = modes.section_rotation(x, 1), modes.shape(x, 1)
    mass = (W * w) @ W.T + r ** 2 * (P * w) @ P.T
    stiff = (dP * w) @ dP.T + ((dW - P) * w) @ (dW - P).T / (E_KG * r ** 2)
    return mass, stiff, (W * w) @ W.T


@pytest.mark.validation
@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
@pytest.mark.parametrize("slenderness", [10.0, 100.0])
def test_orthonormal_in_the_timoshenko_mass(family, slenderness):
    # 300 modes at L/r = 10 reach far into the second spectrum
    modes = timoshenko_modes(family, 300, L, L / slenderness, E_KG)
    mass, stiff, translational = _grams(modes)
    assert np.abs(mass / L - np.eye(300)).max() < 1e-9
    k = L * (modes.wavenumbers / L) ** 4
    assert np.abs(stiff / np.sqrt(np.outer(k, k)) - np.eye(300)).max() < 1e-8
    # the rotary part matters: the deflections alone are not orthogonal
    off = translational - np.diag(np.diag(translational))
    assert np.abs(off).max() / L > 1e-4


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_boundary_conditions(family):
    r = L / 10
    modes = timoshenko_modes(family, 40, L, r, E_KG)
    ends = {}
    for name, x in (("left", 0.0), ("right", L)):
        w, dw = modes.shape([x])[:, 0], modes.shape([x], 1)[:, 0]
        psi, dpsi = modes.section_rotation([x])[:, 0], modes.section_rotation([x], 1)[:, 0]
        ends[name] = {"w": w, "psi": psi * r, "moment": dpsi * r * r, "shear": (dw - psi) * r}
    scale = np.abs(modes.shape(np.linspace(0, L, 801))).max(axis=1)
    for key in ENDS[family]:
        assert np.abs(ends["left"][key] / scale).max() < 1e-10, key
    for key in ("moment", "shear"):
        assert np.abs(ends["right"][key] / scale).max() < 1e-10, key
    assert np.all(modes.shape([L])[:, 0] > 0)      # the sign convention: w(L) > 0


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_field_equations_by_finite_differences(family):
    # the second derivatives come from the field equations; the first from the basis:
    # central differences of the first derivatives must agree with them
    modes = timoshenko_modes(family, 12, L, L / 15, E_KG)
    x = np.linspace(0.05, 0.75, 15) * L
    h = 1e-5 * L
    for field in (modes.shape, modes.section_rotation):
        fd = (field(x + h, 1) - field(x - h, 1)) / (2 * h)
        exact = field(x, 2)
        assert np.abs(fd - exact).max() < 1e-6 * np.abs(exact).max()
        fd1 = (field(x + h, 0) - field(x - h, 0)) / (2 * h)
        assert np.abs(fd1 - field(x, 1)).max() < 1e-6 * np.abs(field(x, 1)).max()


def test_both_spectra_present_at_low_slenderness():
    # ω_c = √(κGA/ρI): in β, β_c⁴ = (L/r)⁴ / (E/κG); at L/r = 10 it is ~ 7.6
    r = L / 10
    modes = timoshenko_modes("timoshenko-cantilever", 30, L, r, E_KG)
    beta_c = (L / r) / E_KG ** 0.25
    above = modes.wavenumbers > beta_c
    assert 0 < above.sum() < 30


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_rigid_orthogonality_invariants(family):
    modes = timoshenko_modes(family, 20, L, L / 12, E_KG)
    r = modes.radius_of_gyration
    x, w = gauss_rule(L, max_wavenumber(modes.wavenumbers, r / L, E_KG))
    first = (modes.shape(x) * x + r ** 2 * modes.section_rotation(x)) @ w
    integral = modes.shape(x) @ w
    if family != "timoshenko-cantilever":       # orthogonal to the rotation (w = x, ψ = 1)
        assert np.abs(first).max() < 1e-11 * L ** 2
    else:
        assert np.allclose(modes.invariants.first_moment, first, atol=1e-12, rtol=1e-10)
    if family == "timoshenko-free-free":        # and to the translation (w = 1)
        assert np.abs(integral).max() < 1e-11 * L
    assert np.allclose(modes.invariants.integral, integral, atol=1e-11 * L)


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_euler_bernoulli_limit(family):
    # shear and rotary inertia lower ω by (1 + E/κG)(k r)²/2 to first order (k = β/L the
    # EB wavenumber), β by half that: the wavenumbers approach the EB ones from below
    eb = analytic_modes(EULER_BERNOULLI_TWIN[family], 6, L).wavenumbers
    thick = timoshenko_modes(family, 6, L, L / 30, E_KG).wavenumbers
    thin = timoshenko_modes(family, 6, L, L / 3000, E_KG).wavenumbers
    assert np.all(thick < thin) and np.all(thin < eb)
    predicted = -0.25 * (1 + E_KG) * (eb / 3000) ** 2
    ratio = (thin / eb - 1) / predicted
    # the k² estimate is exact for a hinged span; measured 0.96-1.00 with free and pinned
    # ends, 1.12-1.47 for the cantilever (the clamp adds a boundary-layer term in 1/β)
    assert np.all((ratio > 0.9) & (ratio < 1.5)), ratio


def test_shear_coefficients():
    assert shear_coefficient("rectangle", 0.0) == pytest.approx(10 / 12)
    assert shear_coefficient("circle", 0.0) == pytest.approx(6 / 7)
    assert shear_coefficient("rectangle", 0.3) == pytest.approx(13 / 15.3)
    with pytest.raises(ValueError, match="section"):
        shear_coefficient("ellipse", 0.3)


def test_length_only_constructors_refuse_timoshenko_families():
    for make in (analytic_modes, fe_modes):
        with pytest.raises(ValueError, match="radius of gyration"):
            make("timoshenko-cantilever", 3, L)


def test_vtk_mode_arrays_carry_rotation_and_shear():
    from fem_impact.compare.export.vtk import mode_arrays
    modes = timoshenko_modes("timoshenko-cantilever", 3, L, L / 10, E_KG)
    x = np.linspace(0, L, 11)
    data = mode_arrays(modes, x, 0.1)
    assert np.allclose(data["section_rotation_mode_2"], modes.section_rotation(x)[1])
    assert np.allclose(data["shear_strain_mode_3"],
                       modes.shape(x, 1)[2] - modes.section_rotation(x)[2])
    assert "bending_curvature_mode_1" in data and "curvature_mode_1" in data
