"""Validation of the d'Alembert reference for the axial impact (fem_impact.compare.references.wave)."""

import numpy as np
import pytest
from scipy.special import polygamma

from fem_impact.compare.references.direct_fe import direct_fe_convergence
from fem_impact.compare.references.problems import AxialImpact
from fem_impact.compare.references.wave import rod_end_displacement, wave_solution

pytestmark = pytest.mark.validation

PAPER = AxialImpact()
SHORT = AxialImpact(length=0.15, density=PAPER.density)   # m2 = 0.4 kg, 2L/c = 88 µs


@pytest.fixture(scope="module")
def paper():
    return wave_solution()


@pytest.fixture(scope="module")
def short():
    return wave_solution(length=SHORT.length, density=SHORT.density)


def test_end_response_matches_exact_modal_series():
    """u(0, t) of a free–free rod under a half-sine end force, against its modal series.

    The series (rigid mode + 20000 cos modes, Duhamel integrals in closed form, the
    quasi-static tail Σ_{n>N} 2F/(m₂ω_n²) added) is exact to O(N⁻²) ≈ 1e-10 relative;
    it checks the reflection law (factor 2, delay 2L/c) over 3.7 round trips. Tolerance
    1e-10 of the peak displacement (measured: 7e-14).
    """
    m2, c, length = PAPER.rod_mass, PAPER.wave_speed, PAPER.length
    f0, tau = 1000.0, 0.3e-3
    om = np.pi / tau

    def impulse(s):
        return 0.0 if s <= 0 else (f0 * (1 - np.cos(om * s)) / om if s <= tau else 2 * f0 / om)

    t = np.linspace(0.0, 3.7 * PAPER.round_trip, 75)[1:]
    rigid = np.where(t <= tau, f0 / om * (t - np.sin(om * t) / om),
                     f0 / om * tau + 2 * f0 / om * (t - tau))
    force = np.where(t <= tau, f0 * np.sin(om * t), 0.0)
    n = np.arange(1, 20001)
    w = n * np.pi * c / length
    tt, s1 = t[:, None], np.minimum(t, tau)[:, None]

    def primitive(s):    # ∫ sin(Ωs) sin(ω(t − s)) ds
        return 0.5 * (np.sin((om + w) * s - w * tt) / (om + w)
                      - np.sin((om - w) * s + w * tt) / (om - w))

    duhamel = f0 * (primitive(s1) - primitive(0.0)) / w
    series = (rigid / m2 + 2 / m2 * duhamel.sum(axis=1)
              + 2 / m2 * force * (length / (np.pi * c)) ** 2 * polygamma(1, n[-1] + 1))
    wave = np.array([rod_end_displacement(impulse, s, PAPER.round_trip, PAPER.impedance)
                     for s in t])
    assert np.max(np.abs(series - wave)) <= 1e-10 * np.max(np.abs(wave))


@pytest.mark.parametrize("case", ["paper", "short"])
def test_momentum_and_energy_are_conserved(case, request):
    """Striker + rod momentum to 1e-12 and energy to 1e-9 (relative).

    Momentum is a linear invariant of the Runge–Kutta stages (I and m₁v₁ see ±F), so it
    holds to round-off; a sign or bookkeeping error would be O(1). The energy balance
    ½m₁v₁² + (2/5)K_hγ^{5/2} + ∫F v₀ dt = ½m₁v⁻² is not built in: with rtol = 1e-12 the
    DOP853 global error is ~1e-11 (measured 1.5e-11), 1e-9 leaves a factor 100.
    """
    r = request.getfixturevalue(case)
    p = PAPER if case == "paper" else SHORT
    p0 = p.striker_mass * p.striker_speed
    total = p.striker_mass * r.striker_velocity_after + p.rod_mass * r.rod_velocity_after
    assert abs(total - p0) <= 1e-12 * p0
    assert r.energy_residual <= 1e-9


def test_rod_energy_from_the_wave_field_equals_the_work_done(short):
    """The short rod (contact over 1.8 round trips, so reflections act during contact):
    energy in the wave field at the end, Z ∫_{t−T}^{t} f'² ds with f' = Σ_k F(s − kT)/Z,
    equals the work ∫F v₀ dt fed through the end. The field integral is a trapezoid sum
    on the sampled force (≈ 4000 samples, F ~ s^{3/2} at the kinks): tolerance 1e-4.
    """
    p, t_end = SHORT, short.times[-1]
    s = np.linspace(t_end - p.round_trip, t_end, 40001)
    f_prime = sum(np.interp(s - k * p.round_trip, short.times, short.force, left=0.0)
                  for k in range(int(t_end / p.round_trip) + 2)) / p.impedance
    field_energy = p.impedance * np.sum(np.diff(s) * 0.5 * (f_prime[1:] ** 2 + f_prime[:-1] ** 2))
    assert field_energy == pytest.approx(short.rod_work[-1], rel=1e-4)
    assert short.rod_work[-1] >= 0.5 * p.rod_mass * short.rod_velocity_after**2


@pytest.mark.parametrize("case", ["paper", "short"])
def test_separation_for_good(case, request):
    """The premises of the stopping argument hold on the computed history: the rod end
    never moves backwards (v₀ ≥ 0, to round-off 1e-12 of its peak), the striker ends
    no faster than the rod (V₁⁺ ≤ V₂⁺) and the gap is open over the last round trip."""
    r = request.getfixturevalue(case)
    p = PAPER if case == "paper" else SHORT
    assert np.min(r.end_velocity) >= -1e-12 * np.max(r.end_velocity)
    assert r.striker_velocity_after <= r.rod_velocity_after
    window = r.times >= r.times[-1] - p.round_trip
    assert np.all(r.striker_position[window] - r.end_displacement[window] <= 1e-15)


def test_paper_case_values_and_error_estimate(paper):
    """e lies in the 0.580–0.586 bracket of the paper's 30-mode results; the error
    estimate meets the 1e-6 target with room (measured 3.6e-9), and a 100× looser run
    moves e by less than its own estimate (tolerance proportionality holds)."""
    assert 0.580 <= paper.e <= 0.586
    assert paper.e_error_estimate < 1e-7
    loose = wave_solution(rtol=1e-10, samples=3)
    assert abs(loose.e - paper.e) <= loose.e_error_estimate
    assert paper.contact_intervals == 1
    assert paper.contact_duration < PAPER.round_trip   # contact ends before any reflection


def test_modal_contact_outputs_converge_to_the_wave_solution(paper, run_scene):
    """Peak force, peak indentation, contact duration and time in contact of the
    axial-free scene (one contact interval) against the d'Alembert solution.

    The modal values converge like 1/n: relative errors at 60 and 120 modes are 5.6e-3 and
    2.8e-3 (force), 3.7e-3 and 1.9e-3 (indentation), −4.9e-3 and −2.5e-3 (duration): the
    ratio is 2 within 0.05. Richardson in 1/n, 2·x(120) − x(60), removes that term; its
    remainder (measured 9e-6, 4e-6, 7e-6) and the wave solution's sampling of the peaks
    (2001 points, ≤ (πΔt/t_c)²·3/4 ≈ 1.5e-5) stay below the bound 3e-5."""
    reference = {"peak_force_N": paper.peak_force,
                 "peak_indentation_m": np.max(paper.striker_position - paper.end_displacement),
                 "duration_s": paper.contact_duration, "time_in_contact_s": paper.contact_duration}
    runs = {n: run_scene("axial-free", (f"bodies.rod.modes.count={n}",)).contacts["impact"]
            for n in (60, 120)}
    assert runs[60]["intervals_count"] == runs[120]["intervals_count"] == paper.contact_intervals
    for key, exact in reference.items():
        coarse, fine = (runs[n][key] / exact - 1 for n in (60, 120))
        assert coarse / fine == pytest.approx(2.0, abs=0.05), key
        assert abs(2 * fine - coarse) < 3e-5, key


def test_stiff_rod_tends_to_the_rigid_hertz_impact():
    """With 100 E the rod is nearly rigid (contact over ~2 round trips): e → 1 and the
    contact lasts the two-rigid-body Hertz time. The rod's inertia-relief compliance
    L/(3EA) is then 0.8 % of the Hertz compliance γ/F at peak, which sets the size of
    the deviations: e within 1e-3 of 1, duration within 2 % (measured 0.99985, +0.8 %)."""
    p = AxialImpact(youngs_modulus=100 * PAPER.youngs_modulus)
    r = wave_solution(youngs_modulus=p.youngs_modulus, rtol=1e-10)
    assert r.e == pytest.approx(1.0, abs=1e-3)
    assert r.contact_duration == pytest.approx(p.hertz_time, rel=0.02)


def test_short_rod_agrees_with_direct_fe(short):
    """Reflections during contact: the d'Alembert e of the short rod equals the direct FE
    e∞ (P2 meshes 10/20/40, Δt-extrapolated) within the sum of both error estimates
    (measured difference 1.0e-9, estimates 1.1e-9 and 3.0e-9)."""
    fe = direct_fe_convergence("axial", [10, 20, 40], 5e-8, parameters=SHORT)
    assert abs(fe.e_extrapolated - short.e) <= fe.error_estimate + short.e_error_estimate


def test_invalid_arguments_are_rejected():
    with pytest.raises(ValueError, match="rtol"):
        wave_solution(rtol=1e-2)
    with pytest.raises(ValueError, match="striker_mass"):
        wave_solution(striker_mass=-1.0)
