"""Validation of the direct (untruncated) FE references for e (fem_impact.compare.references.direct_fe).

Reduced meshes keep this file at ~15 s; converged figures are in the module report.
"""

import numpy as np
import pytest

from fem_impact.compare.references.direct_fe import (direct_fe_axial, direct_fe_convergence,
                               direct_fe_time_convergence, direct_fe_transverse, richardson)
from fem_impact.compare.references.problems import PendulumImpact
from fem_impact.compare.references.wave import wave_solution

pytestmark = pytest.mark.validation


@pytest.fixture(scope="module")
def wave():
    return wave_solution()


@pytest.fixture(scope="module")
def axial_p2():
    return direct_fe_convergence("axial", [50, 100, 200], 1e-7)


@pytest.fixture(scope="module")
def transverse():
    return direct_fe_convergence("transverse", [25, 50, 100], 5e-8)


def test_axial_p2_agrees_with_the_wave_solution(axial_p2, wave):
    """(A) Independent continuum references agree: |e∞(FE) − e(wave)| within the sum of
    their error estimates (measured 4e-11 against 2.6e-9 + 3.6e-9). Consistent-mass P2
    has h⁴ dispersion error; observed 3.77 on 50/100/200 elements (3.95 on 100/200/400):
    band 3.5–4.5."""
    assert abs(axial_p2.e_extrapolated - wave.e) <= axial_p2.error_estimate + wave.e_error_estimate
    assert 3.5 <= axial_p2.rate <= 4.5
    assert axial_p2.error_estimate < 1e-7


def test_axial_p1_converges_at_second_order_to_the_same_limit(wave):
    """P1 (dispersion error h²): observed rate in 1.9–2.1 and e∞ within its (large,
    conservative) Richardson estimate of the wave value (measured 7e-8 vs 2e-5)."""
    study = direct_fe_convergence("axial", [50, 100, 200], 1e-7, degree=1)
    assert 1.9 <= study.rate <= 2.1
    assert abs(study.e_extrapolated - wave.e) <= study.error_estimate


def test_transverse_converges_with_the_mesh(transverse, run_scene):
    """(B) Hermite cubics: frequency (hence e) error h⁴, observed 4.0 — band 3.5–4.5.
    e∞ is the modal e of the pendulum scene but for its 30-mode truncation, which the
    modal convergence study measures at 3.6e-5 (test_convergence.py extrapolates it
    away): within 1e-4 (paper: 0.592 free, 0.594 rigid attachment, 30 modes), and the
    differences between meshes shrink geometrically (monotone, asymptotic range)."""
    assert 3.5 <= transverse.rate <= 4.5
    assert transverse.e_extrapolated == pytest.approx(run_scene("transverse-free").e, abs=1e-4)
    assert transverse.error_estimate < 1e-7
    steps = np.abs(np.diff(transverse.e))
    assert steps[1] < steps[0] / 8


@pytest.mark.parametrize("problem, elements, steps", [
    ("axial", 50, [4e-7, 2e-7, 1e-7]), ("transverse", 25, [2e-7, 1e-7, 5e-8])])
def test_time_step_convergence_is_second_order(problem, elements, steps):
    """The trapezoidal rule is second order; the Hertz kinks (F ~ γ^{3/2}) only add
    O(Δt^{2.5}) terms. Observed 2.01 and 1.96: band 1.8–2.2. The energy error (Hertz
    work only: the linear part is conserved exactly) also falls as Δt² (ratio 3.5–4.5)."""
    study = direct_fe_time_convergence(problem, elements, steps)
    assert 1.8 <= study.rate <= 2.2
    energy = [r.energy_error for r in study.runs]
    assert 3.5 <= energy[-2] / energy[-1] <= 4.5
    assert energy[-1] < 1e-5


@pytest.mark.parametrize("run", [lambda **kw: direct_fe_axial(50, 1e-7, **kw),
                                 lambda **kw: direct_fe_transverse(25, 5e-8, **kw)],
                         ids=["axial", "transverse"])
def test_separation_for_good_is_final(run):
    """Integrating 3 ms past the stop (10–20 contact durations) brings no new contact and
    leaves e unchanged to 1e-12 (the vibration bound √(2E_vib c) is rigorous)."""
    base, longer = run(), run(linger=3e-3)
    assert longer.contact_intervals == base.contact_intervals
    assert np.all(longer.force[longer.times > base.end_time] == 0.0)
    assert longer.e == pytest.approx(base.e, abs=1e-12)


def test_impulse_and_momentum_views_of_e_agree():
    """e from impulse–momentum and from the final momenta rᵀMv differ only by the
    round-off torque rᵀK u (K r = 0 to ~1e-16 of its entries): 1e-9 (measured 5e-11)."""
    for r in (direct_fe_axial(50, 1e-7), direct_fe_transverse(25, 5e-8)):
        assert abs(r.e - r.e_from_momenta) < 1e-9
    a = direct_fe_axial(50, 1e-7)
    momentum = 0.2 * a.velocities_after["striker"] + 4.0 * a.velocities_after["rod"]
    assert momentum == pytest.approx(0.4, rel=1e-12)


def test_rotation_terms_neglected_by_linear_theory_are_small():
    """Adding the stiffness of steady spin at ω⁻ (centrifugal stiffening − softening,
    relative size ρAω²L⁴/EI ≈ 2e-4) moves e by 3.6e-7: below 1e-5, far below the
    1e-3 spread of the modal results the reference is meant to judge."""
    base = direct_fe_transverse(25, 5e-8)
    spun = direct_fe_transverse(25, 5e-8, spin=PendulumImpact().angular_speed)
    assert 0.0 < abs(spun.e - base.e) < 1e-5


def test_stiff_pendulum_tends_to_the_rigid_hertz_impact():
    """With 100 E the beam is nearly rigid: e → 1 (measured 0.99959) and the contact
    lasts the rigid Hertz time with mass I_O/L1² (measured +0.9 %): e within 1e-3 of 1, 2 %."""
    p = PendulumImpact(youngs_modulus=100 * PendulumImpact().youngs_modulus)
    r = direct_fe_transverse(25, 5e-8, parameters=p)
    assert r.e == pytest.approx(1.0, abs=1e-3)
    assert r.contact_duration == pytest.approx(p.hertz_time, rel=0.02)


def test_richardson_does_not_extrapolate_noise():
    """Differences that do not shrink: no extrapolation, estimate = |d₁| + |d₂|."""
    rate, limit, estimate = richardson([0.1, 0.05, 0.025], [1.0, 1.0 + 1e-9, 1.0 - 1e-9])
    assert rate <= 0.0 and limit == 1.0 - 1e-9
    assert estimate == pytest.approx(3e-9)


def test_richardson_recovers_a_known_expansion():
    """e(h) = 0.5 + 3 h⁴ exactly: rate 4 and e∞ = 0.5 to round-off."""
    h = np.array([0.1, 0.05, 0.025])
    rate, limit, correction = richardson(h, 0.5 + 3 * h**4)
    assert rate == pytest.approx(4.0, abs=1e-6)
    assert limit == pytest.approx(0.5, abs=1e-12)
    assert correction == pytest.approx(3 * 0.025**4, rel=1e-6)


def test_invalid_arguments_are_rejected():
    with pytest.raises(ValueError, match="degree"):
        direct_fe_axial(10, 1e-7, degree=3)
    with pytest.raises(ValueError, match="problem"):
        direct_fe_convergence("torsion", [10, 20, 40])
    with pytest.raises(ValueError, match="time_step"):
        direct_fe_transverse(10, -1.0)
    with pytest.raises(ValueError, match="geometric"):
        richardson([0.1, 0.05, 0.01], [1.0, 1.0, 1.0])
